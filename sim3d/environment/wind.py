"""Wind: a steady wind, JSBSim's own turbulence models, and discrete 1-cosine gusts.

The scenario's ``[wind]`` table (every key also a ``sim3d fly --wind.KEY`` option)::

    [wind]
    speed_mps = 5.0          # steady wind ...
    from_deg = 90.0          # ... blowing from the east (meteorological: where it comes from)
    turbulence = "light"     # JSBSim's MIL-F-8785C Dryden turbulence: none/light/moderate/severe
    [[wind.gusts]]           # discrete gusts, each a 1-cosine rise, a hold and a 1-cosine fall
    start_s = 20.0
    east_mps = -4.0

Turbulence is JSBSim's own (FGWinds, ``atmosphere/turb-type`` 3 = "milspec" or 4 = "tustin",
two implementations of the Dryden spectrum of MIL-F-8785C), seeded from the run's "wind"
stream through ``atmosphere/randomseed``. The severity presets are the reference values of
JSBSim's FGWinds.h documentation (after MIL-F-8785C figs. 7 and 9): light = 15 kt wind at 20 ft
and exceedance curve 3, moderate = 30 kt and 4, severe = 45 kt and 6. The paper's kinematic model
(eq. 7) has no turbulence: asking for it there is an error, not a silent no-op.

Gusts are this module's, not JSBSim's ``cosine-gust``: computed here from the simulated time and
added to the steady wind through the flight model's `set_wind`, so they act the same on both
backends and their exact shape is testable. Turbulence that moves the aircraft moves the beams
as well: the rangefinders are posed from the flight model's state every pulse.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from sim3d.errors import ConfigError
from sim3d.tomlconfig import finite, require

if TYPE_CHECKING:
    from sim3d.vehicle.model import FlightModel

_KT_TO_MPS = 0.514444
# (wind speed at 20 ft m/s, probability-of-exceedance index): JSBSim FGWinds.h reference table.
TURBULENCE_PRESETS: dict[str, tuple[float, int]] = {
    "light": (15.0 * _KT_TO_MPS, 3),
    "moderate": (30.0 * _KT_TO_MPS, 4),
    "severe": (45.0 * _KT_TO_MPS, 6),
}
# JSBSim's FGWinds::tType: ttNone, ttStandard, ttCulp, ttMilspec, ttTustin.
TURBULENCE_TYPE_CODES: dict[str, int] = {"milspec": 3, "tustin": 4}


@dataclass(frozen=True)
class GustConfig:
    """One discrete gust: the air's velocity change (NED, m/s) at full strength, reached by a
    1-cosine rise of `rise_s`, held `hold_s`, and faded by a 1-cosine fall of `fall_s`."""

    start_s: float  # simulated time the gust begins (s from the mission start)
    north_mps: float = 0.0
    east_mps: float = 0.0
    down_mps: float = 0.0
    rise_s: float = 1.0
    hold_s: float = 2.0
    fall_s: float = 1.0

    def __post_init__(self) -> None:
        require(
            "start_s", self.start_s, finite(self.start_s) and (self.start_s >= 0), "a time >= 0 s"
        )
        for name in ("north_mps", "east_mps", "down_mps"):
            v = getattr(self, name)
            require(name, v, finite(v) and (abs(v) <= 50.0), "a speed within +-50 m/s")
        for name in ("rise_s", "fall_s"):
            require(
                name,
                getattr(self, name),
                finite(getattr(self, name)) and (getattr(self, name) > 0),
                "a duration > 0 s",
            )
        require(
            "hold_s", self.hold_s, finite(self.hold_s) and (self.hold_s >= 0), "a duration >= 0 s"
        )

    @property
    def end_s(self) -> float:
        return self.start_s + self.rise_s + self.hold_s + self.fall_s

    def strength(self, time_s: float) -> float:
        """0 before and after the gust, 1 while it holds, 1-cosine ramps between."""
        t = time_s - self.start_s
        if t <= 0.0 or time_s >= self.end_s:
            return 0.0
        if t < self.rise_s:
            return 0.5 * (1.0 - math.cos(math.pi * t / self.rise_s))
        t -= self.rise_s
        if t <= self.hold_s:
            return 1.0
        t -= self.hold_s
        return 0.5 * (1.0 + math.cos(math.pi * t / self.fall_s))

    @property
    def peak_ned_mps(self) -> np.ndarray:
        return np.array([self.north_mps, self.east_mps, self.down_mps])


@dataclass(frozen=True)
class WindConfig:
    """The air the aircraft flies in. All defaults: calm air (and the flight is unchanged)."""

    speed_mps: float = 0.0  # steady horizontal wind
    from_deg: float = 0.0  # where the steady wind blows from, clockwise from north (270 = west)
    # JSBSim's Dryden turbulence, MIL-F-8785C severity (the Literal is spelled out for --help).
    turbulence: Literal["none", "light", "moderate", "severe"] = "none"
    turbulence_model: Literal["milspec", "tustin"] = "milspec"  # JSBSim's two implementations
    gusts: tuple[GustConfig, ...] = ()  # discrete gusts ([[wind.gusts]] tables)

    def __post_init__(self) -> None:
        require(
            "speed_mps",
            self.speed_mps,
            finite(self.speed_mps) and (0 <= self.speed_mps <= 50.0),
            "0 to 50 m/s",
        )
        require(
            "from_deg",
            self.from_deg,
            finite(self.from_deg) and (-360.0 <= self.from_deg <= 360.0),
            "-360 to 360 deg",
        )
        if self.turbulence not in ("none", *TURBULENCE_PRESETS):
            raise ValueError(
                f"turbulence = {self.turbulence!r}: expected 'none', 'light', 'moderate' or "
                "'severe'"
            )
        if self.turbulence_model not in TURBULENCE_TYPE_CODES:
            raise ValueError(
                f"turbulence_model = {self.turbulence_model!r}: expected 'milspec' or 'tustin'"
            )
        for i, gust in enumerate(self.gusts):
            if not isinstance(gust, GustConfig):
                raise ValueError(f"gusts[{i}] = {gust!r}: expected a table (a GustConfig)")

    @property
    def is_calm(self) -> bool:
        return self.speed_mps == 0.0 and self.turbulence == "none" and not self.gusts

    def steady_ned_mps(self) -> np.ndarray:
        """(3,) the steady wind's velocity (where the air goes, NED m/s)."""
        toward = math.radians(self.from_deg) + math.pi
        return np.array([self.speed_mps * math.cos(toward), self.speed_mps * math.sin(toward), 0.0])

    def wind_ned_mps(self, time_s: float) -> np.ndarray:
        """(3,) the steady wind plus every gust at `time_s` (turbulence is JSBSim's, not here)."""
        wind = self.steady_ned_mps()
        for gust in self.gusts:
            s = gust.strength(time_s)
            if s:
                wind = wind + s * gust.peak_ned_mps
        return wind


def heading_on_course_rad(
    course_rad: float, airspeed_mps: float, wind_ned_mps: np.ndarray
) -> float | None:
    """The heading whose air velocity (`airspeed_mps` along the nose) plus the wind's
    horizontal part moves over the ground along `course_rad` (from north toward east): the
    crab an aircraft already tracking that course flies. None if no heading makes good the
    course (a crosswind at least the airspeed, or a headwind that stops the aircraft)."""
    cross_mps = -wind_ned_mps[0] * math.sin(course_rad) + wind_ned_mps[1] * math.cos(course_rad)
    along_mps = wind_ned_mps[0] * math.cos(course_rad) + wind_ned_mps[1] * math.sin(course_rad)
    if abs(cross_mps) >= airspeed_mps:
        return None
    # Air velocity across the course cancels the wind's: airspeed * sin(heading - course) = -cross.
    crab_rad = -math.asin(cross_mps / airspeed_mps)
    if airspeed_mps * math.cos(crab_rad) + along_mps <= 0.0:
        return None
    return (course_rad + crab_rad) % (2.0 * math.pi)


def check_wind_backend(config: WindConfig, fdm_name: str) -> None:
    """Refuse turbulence on a flight model that has none (the paper's kinematic model)."""
    if config.turbulence != "none" and fdm_name != "jsbsim":
        raise ConfigError(
            f"wind.turbulence = {config.turbulence!r} with aircraft.fdm = {fdm_name!r}: "
            "expected aircraft.fdm = 'jsbsim' (only JSBSim models turbulence) or "
            "wind.turbulence = 'none'"
        )


class WindDriver:
    """Applies a `WindConfig` to a flight model: call `start` after its reset, `update` at the
    start of every control tick (gusts change the wind; nothing else does)."""

    def __init__(self, config: WindConfig, fdm: FlightModel, rng: np.random.Generator) -> None:
        self.config = config
        self.fdm = fdm
        self._rng = rng
        self._gust_end_s = max((g.end_s for g in config.gusts), default=-math.inf)
        self._last_wind: np.ndarray | None = None
        self._settled = False  # every gust is over and the steady wind is set

    def start(self) -> None:
        """Turbulence on, and the wind of t = 0 as the run-time wind.

        The flight model already started moving with that air mass (`FlightStart`'s wind,
        from `WindConfig.wind_ned_mps(0)`), so this changes nothing at t = 0: no step.
        The turbulence seed is the "wind" stream's first draw.
        """
        cfg = self.config
        if cfg.turbulence != "none":
            wind20_mps, severity = TURBULENCE_PRESETS[cfg.turbulence]
            seed = int(self._rng.integers(1, 2**31 - 1))
            self.fdm.set_turbulence(
                TURBULENCE_TYPE_CODES[cfg.turbulence_model], wind20_mps, severity, seed
            )
        self.update(0.0)

    def update(self, time_s: float) -> None:
        """Set the wind for `time_s` if it changed (steady wind once; gusts while they blow)."""
        if self._settled:
            return
        wind = self.config.wind_ned_mps(time_s)
        if self._last_wind is None or not np.array_equal(wind, self._last_wind):
            self.fdm.set_wind(wind)
            self._last_wind = wind
        self._settled = time_s >= self._gust_end_s


def wind_driver(
    config: WindConfig, fdm: FlightModel, rng: np.random.Generator
) -> WindDriver | None:
    """A driver for `config`, or None in calm air (the loop then touches no wind at all)."""
    return None if config.is_calm else WindDriver(config, fdm, rng)
