"""What a flight model is to the loop: `FlightModel`, the protocol both backends satisfy
(JSBSim, `sim3d.vehicle.jsbsim.JSBSimFDM`, and the paper's eq. 7,
`sim3d.vehicle.kinematic.KinematicFDM`), and `FlightStart`, the initial condition they share.

The loop and the wind driver talk to a flight model only through this protocol: a test may
pass any object that satisfies it (a scripted stub), and a backend without a capability says
so with a clear error from its own method (the kinematic model has no turbulence).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sim3d.errors import AircraftError
from sim3d.state import AircraftState, StateSample


@dataclass(frozen=True)
class FlightStart:
    """Initial condition: local NED position, heading and airspeed, wings level, level flight,
    moving with the air mass: the airspeed is along the nose and the ground velocity is that
    air velocity plus the wind (so a wind at t = 0 is not a step the aircraft must fly out of).
    """

    north_m: float
    east_m: float
    altitude_m: float
    heading_rad: float
    airspeed_mps: float
    wind_north_mps: float = 0.0  # horizontal velocity of the air mass at t = 0 (NED, m/s)
    wind_east_mps: float = 0.0

    def air_velocity_ned_mps(self) -> np.ndarray:
        """(3,) the aircraft's velocity relative to the air: level, along the heading."""
        h = self.heading_rad
        return self.airspeed_mps * np.array([math.cos(h), math.sin(h), 0.0])

    def wind_ned_mps(self) -> np.ndarray:
        return np.array([self.wind_north_mps, self.wind_east_mps, 0.0])

    def ground_velocity_ned_mps(self) -> np.ndarray:
        return self.air_velocity_ned_mps() + self.wind_ned_mps()


def check_start(start: FlightStart, min_airspeed_mps: float, model: str, why: str = "") -> None:
    """Refuse a start a flight model cannot fly: under the ground, or too slow for `model`."""
    if not math.isfinite(start.altitude_m) or start.altitude_m <= 1.0:
        raise AircraftError(
            f"start altitude {start.altitude_m} m is at or under the ground: expected > 1 m"
        )
    if not start.airspeed_mps >= min_airspeed_mps:
        raise AircraftError(
            f"start airspeed {start.airspeed_mps} m/s is below what {model} can fly: "
            f"expected at least {min_airspeed_mps:.1f} m/s{why}"
        )


class FlightModel(Protocol):
    """An aircraft the loop can fly: reset to a start, commanded, stepped, read."""

    aircraft: str  # a name for messages ("twinstar", "kinematic (Kownacki eq. 7)")
    dt_s: float  # one step, s
    min_airspeed_mps: float  # the slowest start `reset` accepts

    def reset(self, start: FlightStart) -> AircraftState:
        """Place the aircraft at `start`, moving with the air mass; the state at t = 0."""
        ...

    def command(
        self,
        roll_rad: float | None = None,
        altitude_m: float | None = None,
        airspeed_mps: float | None = None,
    ) -> None:
        """Set any of the autopilot's commands; None leaves one unchanged."""
        ...

    def set_bank_limit(self, bank_limit_rad: float) -> None:
        """The autopilot limits the roll command to +/- this."""
        ...

    def set_wind(self, wind_ned_mps: np.ndarray) -> None:
        """The air mass's velocity (NED, m/s) from now on."""
        ...

    def set_turbulence(
        self, type_code: int, wind_20ft_mps: float, severity: int, seed: int
    ) -> None:
        """JSBSim's turbulence model; a backend without turbulence raises `ConfigError`."""
        ...

    def step(self, n: int = 1) -> None:
        """Advance `n` steps of `dt_s`."""
        ...

    def state(self) -> AircraftState:
        """The current state, SI units, local NED."""
        ...

    def sample(self) -> StateSample:
        """The current pose and the record `state_of` turns into the state: the loop samples
        every step and makes states only of the samples it uses. `state_of(sample())` equals
        `state()` exactly (`sim3d.state.sample_of` serves a model whose state is cheap)."""
        ...

    def state_of(self, sample: StateSample) -> AircraftState:
        """The full state of a sample this model took."""
        ...
