"""The JSBSim edge: the only module that talks to JSBSim.

It loads a model from the package's aircraft folder, starts it from a local NED start about a
reference latitude/longitude, passes the three autopilot commands, steps, and returns the state
in SI units and local NED (`sim3d.state.AircraftState`). JSBSim's feet, knots and geodetic
position are converted here, once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from sim3d.errors import AircraftError, UnknownNameError
from sim3d.quiet import quiet_native
from sim3d.state import AircraftState, StateSample
from sim3d.vehicle import jsbsim_props as jp
from sim3d.vehicle.model import FlightStart, check_start

DEFAULT_AIRCRAFT = "twinstar"
DEFAULT_DT_S = 1.0 / 120.0
_SPIN_UP_S = 4.0  # motor spin-up before a flight starts (not part of the mission's time)

_STATE_PROPS = (
    jp.LAT, jp.LON, jp.ALT, jp.SIM_TIME, jp.V_N, jp.V_E, jp.V_D, jp.PHI, jp.THETA, jp.PSI,
    jp.P, jp.Q, jp.R, jp.VT, jp.AGL, jp.ALPHA, jp.BETA,
)  # fmt: skip

# WGS84 ellipsoid, for the local tangent plane about the reference point.
_WGS84_A_M = 6378137.0
_WGS84_E2 = 6.69437999014e-3


@dataclass(frozen=True)
class GeoReference:
    """Where local NED (0, 0, 0) is on Earth. Default: Białystok, the paper's home town."""

    lat_deg: float = 53.1170
    lon_deg: float = 23.1460

    def __post_init__(self) -> None:
        if not -85.0 <= self.lat_deg <= 85.0:
            raise ValueError(f"lat_deg = {self.lat_deg}: expected -85 to 85 degrees")
        if not -180.0 <= self.lon_deg <= 180.0:
            raise ValueError(f"lon_deg = {self.lon_deg}: expected -180 to 180 degrees")

    def metres_per_rad(self) -> tuple[float, float]:
        """(north, east) metres per radian of latitude and longitude at the reference."""
        lat = math.radians(self.lat_deg)
        s2 = math.sin(lat) ** 2
        meridian = _WGS84_A_M * (1 - _WGS84_E2) / (1 - _WGS84_E2 * s2) ** 1.5
        normal = _WGS84_A_M / math.sqrt(1 - _WGS84_E2 * s2)
        return meridian, normal * math.cos(lat)

    def to_geodetic(self, north_m: float, east_m: float) -> tuple[float, float]:
        """Local north/east metres to (lat_rad, lon_rad)."""
        m_n, m_e = self.metres_per_rad()
        return math.radians(self.lat_deg) + north_m / m_n, math.radians(self.lon_deg) + east_m / m_e

    def to_local(self, lat_rad: float, lon_rad: float) -> tuple[float, float]:
        """(lat_rad, lon_rad) to local (north_m, east_m)."""
        m_n, m_e = self.metres_per_rad()
        return (lat_rad - math.radians(self.lat_deg)) * m_n, (
            lon_rad - math.radians(self.lon_deg)
        ) * m_e


def aircraft_root() -> Path:
    """The installed package's aircraft folder (JSBSim's aircraft path)."""
    return Path(str(resources.files("sim3d.aircraft")))


def available_aircraft() -> list[str]:
    """Names of the aircraft models shipped with the package."""
    root = aircraft_root()
    return sorted(p.name for p in root.iterdir() if (p / f"{p.name}.xml").is_file())


def _new_exec():
    import jsbsim

    jsbsim.FGJSBBase().debug_lvl = 0  # no banner, no chatter on stdout
    # Our own aircraft folder as JSBSim's root: the model is self-contained, so nothing of
    # JSBSim's data folder is needed, and JSBSim need not find it (it looks beside its own
    # site-packages, which fails for a package reached through a path entry, a --target
    # install or a zip).
    fdm = jsbsim.FGFDMExec(str(aircraft_root()))
    fdm.set_debug_level(0)
    return fdm


class JSBSimFDM:
    """One JSBSim aircraft with its own autopilot, commanded by roll, altitude and airspeed."""

    def __init__(
        self,
        aircraft: str = DEFAULT_AIRCRAFT,
        dt_s: float = DEFAULT_DT_S,
        reference: GeoReference | None = None,
    ) -> None:
        if aircraft not in available_aircraft():
            raise UnknownNameError(
                f"unknown aircraft {aircraft!r}: expected one of {', '.join(available_aircraft())}"
            )
        if not (0.0 < dt_s <= 0.05):
            raise AircraftError(f"JSBSim step dt_s = {dt_s}: expected 0 < dt_s <= 0.05 s")
        self.aircraft = aircraft
        self.dt_s = dt_s
        self.reference = reference or GeoReference()
        self._fdm = _new_exec()
        self._fdm.set_aircraft_path(str(aircraft_root()))
        with quiet_native():
            loaded = self._fdm.load_model(aircraft)
        if not loaded:
            raise AircraftError(
                f"JSBSim failed to load aircraft {aircraft!r} from {aircraft_root()}"
            )
        self._fdm.set_dt(dt_s)
        self.props = jp.BoundProperties(self._fdm, aircraft)
        # Bound getters of the state's properties, in `state`'s order: the loop reads the
        # state after every step, and this skips a dict lookup per property.
        self._state_readers = tuple(self.props.node(p).get_double_value for p in _STATE_PROPS)
        self._m_per_rad = self.reference.metres_per_rad()
        self._lat0 = math.radians(self.reference.lat_deg)
        self._lon0 = math.radians(self.reference.lon_deg)
        self.min_airspeed_mps = self.props.get(jp.MIN_AIRSPEED)
        self._ready = False
        self._time_origin_s = 0.0

    def reset(self, start: FlightStart) -> AircraftState:
        """Place the aircraft at `start` in level flight with the motors running."""
        check_start(start, self.min_airspeed_mps, repr(self.aircraft), " (1 g stall plus margin)")
        lat, lon = self.reference.to_geodetic(start.north_m, start.east_m)
        p = self.props
        p.set(jp.IC_TERRAIN, 0.0)
        p.set(jp.IC_LAT, math.degrees(lat))
        p.set(jp.IC_LON, math.degrees(lon))
        p.set(jp.IC_ALT, start.altitude_m / jp.FT_TO_M)
        p.set(jp.ROLL_CMD, 0.0)
        p.set(jp.ALTITUDE_CMD, start.altitude_m)
        p.set(jp.AIRSPEED_CMD, start.airspeed_mps)
        self._run_ic(start)
        # Spin the propellers up before the flight starts: the motors soft-start from rest
        # (autopilot.xml), then the aircraft is placed at its start again. JSBSim keeps the
        # propeller speed across run_ic, so the mission starts with the motors at speed.
        for _ in range(round(_SPIN_UP_S / self.dt_s)):
            self._fdm.run()
        self._run_ic(start)
        self._time_origin_s = self.props.get(jp.SIM_TIME)
        self._ready = True
        return self.state()

    def _run_ic(self, start: FlightStart) -> None:
        """Place the aircraft at `start`, in the moving air.

        Wings level, pitched to a level-flight alpha, ground velocity = air velocity + wind.
        The orientation and the ground velocity are written, then the IC's wind: JSBSim's IC
        wind is ic/vt's vector less the ground velocity, the opposite sense of the run-time
        wind, and run_ic copies it into the run-time wind as it is. So the IC wind written is
        the run-time wind wanted, and the IC's own vt (|air + 2 wind|) is never used: the
        first state computed from the run-time wind has the airspeed along the nose.
        tests/test_fdm.py checks the airspeed and ground velocity at t = 0, not the properties.
        """
        p = self.props
        p.set(jp.IC_WIND_MAG, 0.0)  # so the ground velocity below is set against no IC wind
        p.set(jp.IC_PSI, start.heading_rad)
        p.set(jp.IC_THETA, _level_alpha_guess_rad(start.airspeed_mps))
        p.set(jp.IC_PHI, 0.0)
        ground = start.ground_velocity_ned_mps() / jp.FT_TO_M
        p.set(jp.IC_V_N, ground[0])
        p.set(jp.IC_V_E, ground[1])
        p.set(jp.IC_V_D, ground[2])
        wind = start.wind_ned_mps()
        speed = math.hypot(wind[0], wind[1])
        if speed > 0.0:
            p.set(jp.IC_WIND_MAG, speed / jp.FT_TO_M)
            p.set(jp.IC_WIND_DIR, math.degrees(math.atan2(wind[1], wind[0])))
        with quiet_native():
            if not self._fdm.run_ic():
                raise AircraftError(f"JSBSim refused the initial condition {start}")

    def command(
        self,
        roll_rad: float | None = None,
        altitude_m: float | None = None,
        airspeed_mps: float | None = None,
    ) -> None:
        """Set any of the three autopilot commands; None leaves one unchanged."""
        if roll_rad is not None:
            self.props.set(jp.ROLL_CMD, roll_rad)
        if altitude_m is not None:
            self.props.set(jp.ALTITUDE_CMD, altitude_m)
        if airspeed_mps is not None:
            self.props.set(jp.AIRSPEED_CMD, airspeed_mps)

    def set_bank_limit(self, bank_limit_rad: float) -> None:
        self.props.set(jp.BANK_LIMIT, bank_limit_rad)

    def set_wind(self, wind_ned_mps: np.ndarray) -> None:
        """Steady wind, the velocity of the air mass in NED, m/s."""
        self.props.set(jp.WIND_N, wind_ned_mps[0] / jp.FT_TO_M)
        self.props.set(jp.WIND_E, wind_ned_mps[1] / jp.FT_TO_M)
        self.props.set(jp.WIND_D, wind_ned_mps[2] / jp.FT_TO_M)

    def set_turbulence(
        self, type_code: int, wind_20ft_mps: float, severity: int, seed: int
    ) -> None:
        """JSBSim's own turbulence model `type_code` (3 milspec, 4 tustin; 0 off) at the
        intensity of `wind_20ft_mps` and exceedance curve `severity`, from random `seed`."""
        self.props.set(jp.RANDOM_SEED, seed)
        self.props.set(jp.TURB_TYPE, type_code)
        self.props.set(jp.TURB_WIND_20FT, wind_20ft_mps / jp.FT_TO_M)
        self.props.set(jp.TURB_SEVERITY, severity)

    def step(self, n: int = 1) -> None:
        """Advance `n` JSBSim steps of `dt_s`."""
        if not self._ready:
            raise AircraftError("JSBSimFDM.step before reset: call reset(start) first")
        run = self._fdm.run
        for _ in range(n):
            run()

    def state(self) -> AircraftState:
        """The current state, in SI units and local NED."""
        return self.state_of(self.sample())

    def sample(self) -> StateSample:
        """The current pose, and the raw property values `state_of` makes the state of."""
        raw = [read() for read in self._state_readers]
        return StateSample(
            raw[3] - self._time_origin_s,
            (raw[0] - self._lat0) * self._m_per_rad[0],
            (raw[1] - self._lon0) * self._m_per_rad[1],
            -raw[2],
            raw[7],
            raw[8],
            raw[9],
            raw,
        )

    def state_of(self, sample: StateSample) -> AircraftState:
        _, _, _, _, v_n, v_e, v_d, _, _, _, p, q, r, vt, agl, alpha, beta = sample.record
        return AircraftState(
            time_s=sample.time_s,
            pos_ned_m=np.array([sample.north_m, sample.east_m, sample.down_m]),
            vel_ned_mps=np.array([v_n * jp.FT_TO_M, v_e * jp.FT_TO_M, v_d * jp.FT_TO_M]),
            roll_rad=sample.roll_rad,
            pitch_rad=sample.pitch_rad,
            yaw_rad=sample.yaw_rad,
            rates_body_radps=np.array([p, q, r]),
            airspeed_mps=vt * jp.FT_TO_M,
            height_agl_m=agl * jp.FT_TO_M,
            alpha_rad=alpha,
            beta_rad=beta,
        )

    def controls(self) -> dict[str, float]:
        """Surface and throttle positions (diagnostics for docs and tests)."""
        g = self.props.get
        return {
            "throttle": g(jp.THROTTLE),
            "elevator_rad": g(jp.ELEVATOR),
            "aileron_rad": g(jp.AILERON),
            "rudder_rad": g(jp.RUDDER),
        }


def _level_alpha_guess_rad(airspeed_mps: float) -> float:
    """A first guess of trim alpha so the start does not begin with a large transient.

    The autopilot's integrators settle the exact trim within a second; this only has to be
    close. Uses the Twin Star's 1.5 kg, 0.437 m^2, CL = 0.30 + 4.28 alpha (twinstar.xml).
    """
    cl = 1.5 * 9.80665 / (0.5 * 1.225 * airspeed_mps**2 * 0.437)
    return float(np.clip((cl - 0.30) / 4.28, -0.05, 0.15))
