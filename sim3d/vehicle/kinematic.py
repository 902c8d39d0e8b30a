"""The paper's own aircraft model (Kownacki, eq. 7) as a second flight-model backend.

    dx/dt = V cos(psi)      dy/dt = V sin(psi)      dpsi/dt = (g / V) tan(phi)
    dV/dt = a_V (V_cmd - V)                         dphi/dt = a_phi (phi_cmd - phi)

x north, y east (NED), heading from north, altitude constant: the paper's 2D world inside ours.
The paper calls a_V = a_phi = 0.1 "time constants"; read as rates they would give a 10 s roll
lag, which no MAV has, so (as ../shared/paper/NOTES.md reads it) they are time constants
tau = 0.1 s, a = 1 / tau = 10 1/s, configurable. It offers the same interface as `JSBSimFDM`,
so the loop, sensors and flight software are the same for both backends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim3d.errors import AircraftError, ConfigError
from sim3d.state import AircraftState, StateSample, sample_of
from sim3d.vehicle.model import FlightStart, check_start

G_MPS2 = 9.80665


@dataclass(frozen=True)
class KinematicParams:
    roll_time_constant_s: float = 0.1  # paper: a_phi = 0.1, read as tau (NOTES.md)
    speed_time_constant_s: float = 0.1  # paper: a_V = 0.1, read as tau
    min_airspeed_mps: float = 3.0  # below this g/V tan(phi) is meaningless

    def __post_init__(self) -> None:
        for name in ("roll_time_constant_s", "speed_time_constant_s", "min_airspeed_mps"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)}: expected > 0")


class KinematicFDM:
    """Eq. 7 integrated at `dt_s`: exact first-order lags for roll and speed, midpoint heading."""

    aircraft = "kinematic (Kownacki eq. 7)"

    def __init__(self, dt_s: float, params: KinematicParams | None = None) -> None:
        if not 0.0 < dt_s <= 0.05:
            raise AircraftError(f"flight-model step dt_s = {dt_s}: expected 0 < dt_s <= 0.05 s")
        self.dt_s = dt_s
        self.params = params or KinematicParams()
        self.min_airspeed_mps = self.params.min_airspeed_mps
        self._roll_gain = 1.0 - math.exp(-dt_s / self.params.roll_time_constant_s)
        self._speed_gain = 1.0 - math.exp(-dt_s / self.params.speed_time_constant_s)
        self._bank_limit_rad = math.radians(35.0)
        self._wind_ne_mps = np.zeros(2)
        self._ready = False

    def reset(self, start: FlightStart) -> AircraftState:
        check_start(start, self.min_airspeed_mps, "the kinematic model")
        self._t = 0.0
        self._n, self._e, self._alt = start.north_m, start.east_m, start.altitude_m
        self._psi, self._phi = start.heading_rad, 0.0
        self._v = self._v_cmd = start.airspeed_mps
        self._phi_cmd = 0.0
        self._psi_rate = self._phi_rate = 0.0
        self._wind_ne_mps = start.wind_ned_mps()[:2]  # it starts moving with the air mass
        self._ready = True
        return self.state()

    def command(self, roll_rad=None, altitude_m=None, airspeed_mps=None) -> None:
        """Roll and airspeed commands; the altitude is constant in this 2D model."""
        if roll_rad is not None:
            lim = self._bank_limit_rad
            self._phi_cmd = min(max(float(roll_rad), -lim), lim)
        if airspeed_mps is not None:
            self._v_cmd = float(airspeed_mps)

    def set_bank_limit(self, bank_limit_rad: float) -> None:
        self._bank_limit_rad = float(bank_limit_rad)

    def set_wind(self, wind_ned_mps: np.ndarray) -> None:
        """A steady wind drifts the aircraft over the ground (not in the paper's model)."""
        self._wind_ne_mps = np.asarray(wind_ned_mps, dtype=float)[:2].copy()

    def set_turbulence(
        self, type_code: int, wind_20ft_mps: float, severity: int, seed: int
    ) -> None:
        """The paper's model has no turbulence: refused, never silently ignored."""
        raise ConfigError(
            f"wind.turbulence: flight model {self.aircraft!r} has no turbulence; expected "
            "aircraft.fdm = 'jsbsim' or wind.turbulence = 'none'"
        )

    def step(self, n: int = 1) -> None:
        if not self._ready:
            raise AircraftError("KinematicFDM.step before reset: call reset(start) first")
        dt = self.dt_s
        for _ in range(n):
            phi_new = self._phi + (self._phi_cmd - self._phi) * self._roll_gain
            v_new = self._v + (self._v_cmd - self._v) * self._speed_gain
            phi_mid, v_mid = 0.5 * (self._phi + phi_new), 0.5 * (self._v + v_new)
            psi_rate = G_MPS2 / max(v_mid, self.min_airspeed_mps) * math.tan(phi_mid)
            psi_mid = self._psi + 0.5 * psi_rate * dt
            self._n += (v_mid * math.cos(psi_mid) + self._wind_ne_mps[0]) * dt
            self._e += (v_mid * math.sin(psi_mid) + self._wind_ne_mps[1]) * dt
            self._psi = math.remainder(self._psi + psi_rate * dt, 2.0 * math.pi)
            self._phi_rate = (phi_new - self._phi) / dt
            self._phi, self._v, self._psi_rate = phi_new, v_new, psi_rate
            self._t += dt

    def sample(self) -> StateSample:
        return sample_of(self.state())  # a state is as cheap as a sample here

    def state_of(self, sample: StateSample) -> AircraftState:
        return sample.record

    def state(self) -> AircraftState:
        psi = self._psi % (2.0 * math.pi)
        vel = np.array(
            [
                self._v * math.cos(psi) + self._wind_ne_mps[0],
                self._v * math.sin(psi) + self._wind_ne_mps[1],
                0.0,
            ]
        )
        # Body rates of a level turn: p = dphi/dt; q and r split the turn rate by the bank.
        q = self._psi_rate * math.sin(self._phi)
        r = self._psi_rate * math.cos(self._phi)
        return AircraftState(
            time_s=self._t,
            pos_ned_m=np.array([self._n, self._e, -self._alt]),
            vel_ned_mps=vel,
            roll_rad=self._phi,
            pitch_rad=0.0,
            yaw_rad=psi,
            rates_body_radps=np.array([self._phi_rate, q, r]),
            airspeed_mps=self._v,
            height_agl_m=self._alt,
        )
