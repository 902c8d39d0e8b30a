"""A scenario: everything one flight needs, as one TOML file or its defaults.

    city = "grid_a"          # a preset name or a path to a city spec (.toml)
    seed = 3                 # optional: the city's own seed otherwise
    [mission]                # optional: every key defaults to the city's default mission
    [aircraft]  [sensor]  [controller]  [rates]  [wind]  [faults]  [world]

Every key has a default in the dataclasses below, and `sim3d fly --help` lists them all (the
CLI's options are generated from these fields, so help cannot drift from the code). A few values
exist once only, where two stages need them: the beams' gap angle is `sensor.alpha_deg` (the
controller's eq. 2 uses the same); their depression below the wing plane is
`controller.depression_deg` (a variant of the law, so presets set it; the sensor is mounted as
the law asks); and the airspeed and waypoint acceptance radius belong to the mission (the
controller's copies are filled from it).
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from sim3d.config.controller_presets import OWNED_ELSEWHERE, apply_keys, flatten
from sim3d.config.controller_presets import resolve_controller_preset as controller_preset
from sim3d.controllers.config import GuidanceConfig
from sim3d.environment import embree_rays
from sim3d.environment.wind import WindConfig
from sim3d.errors import ConfigError, UnknownNameError
from sim3d.sensors.faults import FaultConfig
from sim3d.sensors.rangefinder_config import RangefinderConfig
from sim3d.tomlconfig import from_mapping, load_toml, replace_dotted

DEFAULT_CONTROLLER_PRESET = "robust_room"
# Controller keys that are set from elsewhere in the scenario (see the module docstring).
_CONTROLLER_KEYS_FROM_ELSEWHERE = OWNED_ELSEWHERE
# Sensor keys that are set from the controller (the layout a guidance variant asks for).
_SENSOR_KEYS_FROM_ELSEWHERE = {"depression_deg": "controller.depression_deg"}


# A flight's time limit is bounded: a recording grows ~55 kB per simulated second (4 h is about
# 0.8 GB), and 4 h is ten times the longest mission a 10 km map allows at 10 m/s.
MAX_TIME_LIMIT_S = 14_400.0


@dataclass(frozen=True)
class MissionConfig:
    """The flight; None takes the city's default mission (its spec's [mission] table)."""

    start_north_m: float | None = None
    start_east_m: float | None = None
    altitude_m: float | None = None  # above the ground, held by the autopilot
    heading_deg: float | None = None  # initial heading, from north toward east
    airspeed_mps: float | None = None  # held by the autopilot; the paper flies 10 m/s
    waypoints: tuple[tuple[float, float], ...] | None = None  # [north_m, east_m] each
    acceptance_radius_m: float | None = None
    time_limit_s: float | None = None  # None: 3x the straight-line flight time + 60 s

    def __post_init__(self) -> None:
        for name in ("altitude_m", "airspeed_mps", "acceptance_radius_m", "time_limit_s"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ValueError(f"{name} = {v}: expected a number > 0")
        if self.time_limit_s is not None and self.time_limit_s > MAX_TIME_LIMIT_S:
            raise ValueError(
                f"time_limit_s = {self.time_limit_s:g}: expected at most {MAX_TIME_LIMIT_S:g} s "
                "(4 h; a longer flight's recording would not fit a disk)"
            )
        if self.waypoints is not None and not self.waypoints:
            raise ValueError("waypoints = []: expected at least one [north_m, east_m] point")


@dataclass(frozen=True)
class AircraftConfig:
    name: str = "twinstar"  # a model under aircraft/ (JSBSim's layout)
    fdm: Literal["jsbsim", "kinematic"] = "jsbsim"  # kinematic: the paper's eq. 7 model
    collision_radius_m: float = 0.71  # the aircraft's sphere: half the Twin Star's 1.42 m span

    def __post_init__(self) -> None:
        if not self.collision_radius_m > 0:
            raise ValueError(f"collision_radius_m = {self.collision_radius_m}: expected > 0 m")


@dataclass(frozen=True)
class RatesConfig:
    """The loop's clocks. Pulse rate is the sensor's (sensor.pulse_rate_hz)."""

    fdm_hz: float = 200.0  # flight-model step
    control_hz: float = 50.0  # flight software tick; must divide fdm_hz

    def __post_init__(self) -> None:
        for name in ("fdm_hz", "control_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}: expected a number > 0 Hz")
        ratio = self.fdm_hz / self.control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"control_hz = {self.control_hz}: expected a divisor of fdm_hz ({self.fdm_hz}), "
                f"e.g. {self.fdm_hz / max(1, round(ratio)):g}"
            )

    @property
    def fdm_steps_per_tick(self) -> int:
        return round(self.fdm_hz / self.control_hz)


@dataclass(frozen=True)
class WorldConfig:
    """How the simulator answers the world's questions (not a property of the aircraft)."""

    # The rangefinders' first hits: "pybullet" (the reference) or "embree" (~10x faster for
    # the loop's 100 rays, float32, agrees within 1e-3 m; the [embree] extra). Containment,
    # clearance and collisions are PyBullet's either way (docs/benchmarks.md).
    ray_engine: Literal["pybullet", "embree"] = "pybullet"

    def __post_init__(self) -> None:
        if self.ray_engine == "embree" and not embree_rays.available():
            raise ValueError(
                f"ray_engine = 'embree': embreex is not installed; {embree_rays.INSTALL_HINT}"
            )


@dataclass(frozen=True)
class Scenario:
    city: str = "grid_a"  # a preset name or a path to a city spec (.toml)
    seed: int | None = None  # root seed: the city's (and every random stream's); None = city's
    # The base of [controller]: a preset name or a preset file (docs/variants.md); None: the
    # preset the city's default mission names, else "robust_room".
    controller_preset: str | None = None
    mission: MissionConfig = field(default_factory=MissionConfig)
    aircraft: AircraftConfig = field(default_factory=AircraftConfig)
    sensor: RangefinderConfig = field(default_factory=RangefinderConfig)
    controller: GuidanceConfig = field(
        default_factory=lambda: controller_preset(DEFAULT_CONTROLLER_PRESET)
    )
    rates: RatesConfig = field(default_factory=RatesConfig)
    wind: WindConfig = field(default_factory=WindConfig)  # calm by default (environment.wind)
    faults: FaultConfig = field(default_factory=FaultConfig)  # none by default (sensors.faults)
    world: WorldConfig = field(default_factory=WorldConfig)  # the simulator's own engines
    # The [controller] keys set on top of the preset, in order: re-applied if the preset changes.
    controller_overrides: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if self.seed is not None and self.seed < 0:
            raise ValueError(f"seed = {self.seed}: expected an integer >= 0")


def load_scenario(path: Path) -> Scenario:
    """Read a scenario file (one-line `ConfigError` on any bad key, type or value)."""
    data = load_toml(path)
    return scenario_from_mapping(data, str(path))


def scenario_from_mapping(data: dict[str, Any], source: str) -> Scenario:
    data = dict(data)
    preset_name = data.pop("controller_preset", None)
    controller_table = data.pop("controller", {})
    if not isinstance(controller_table, dict):
        raise ConfigError(f"{source}: controller = {controller_table!r}: expected a table")
    for hidden in ("controller_overrides",):
        if hidden in data:
            raise ConfigError(f"{source}: {hidden}: unknown key; use a [controller] table")
    sensor_table = data.get("sensor", {})
    for key in _SENSOR_KEYS_FROM_ELSEWHERE:
        if isinstance(sensor_table, dict) and key in sensor_table:
            _refuse_owned_elsewhere(f"sensor.{key}", _SENSOR_KEYS_FROM_ELSEWHERE[key], source)
    scenario = from_mapping(Scenario, data, source)
    if preset_name is not None:
        scenario = with_controller_preset(scenario, preset_name, source)
    for key, value in flatten(controller_table):
        scenario = override(scenario, f"controller.{key}", value, source)
    return scenario


def with_controller_preset(scenario: Scenario, name: Any, source: str) -> Scenario:
    """`scenario` flown with controller preset `name`, its [controller] keys re-applied."""
    if not isinstance(name, str):
        raise ConfigError(f"{source}: controller_preset = {name!r}: expected a preset name")
    controller = controller_of_preset(name, scenario.controller_overrides, source)
    return dataclasses.replace(scenario, controller_preset=name, controller=controller)


def controller_of_preset(name: str, overrides, source: str) -> GuidanceConfig:
    where = source if source.endswith("controller_preset") else f"{source}: controller_preset"
    try:
        config = controller_preset(name)
    except UnknownNameError as e:
        raise UnknownNameError(f"{where}: {e}") from None
    except ConfigError as e:
        raise ConfigError(f"{where}: {e}") from None
    return apply_keys(config, list(overrides), source)


def override(scenario: Scenario, dotted_key: str, value: Any, source: str) -> Scenario:
    """`scenario` with one key replaced, validated as if read from a file."""
    if dotted_key == "controller_preset":
        return with_controller_preset(scenario, value, source)
    if dotted_key == "controller_overrides":
        raise ConfigError(f"{source}: controller_overrides: unknown key; set controller.KEY")
    head, _, rest = dotted_key.partition(".")
    if head == "controller" and rest in _CONTROLLER_KEYS_FROM_ELSEWHERE:
        _refuse_owned_elsewhere(dotted_key, _CONTROLLER_KEYS_FROM_ELSEWHERE[rest], source)
    if head == "sensor" and rest in _SENSOR_KEYS_FROM_ELSEWHERE:
        _refuse_owned_elsewhere(dotted_key, _SENSOR_KEYS_FROM_ELSEWHERE[rest], source)
    if head == "controller" and rest and scenario.controller_preset is not None:
        # On the named preset (a Scenario made with one directly still holds the default's
        # config): the key is validated against, and lands on, the law that will fly.
        overrides = (*scenario.controller_overrides, (rest, value))
        controller = controller_of_preset(scenario.controller_preset, overrides, source)
        return dataclasses.replace(scenario, controller=controller, controller_overrides=overrides)
    new = replace_dotted(scenario, dotted_key, value, source)
    if head == "controller" and rest:
        new = dataclasses.replace(
            new, controller_overrides=(*scenario.controller_overrides, (rest, value))
        )
    return new


def _refuse_owned_elsewhere(dotted_key: str, owner_key: str, source: str) -> None:
    raise ConfigError(
        f"{source}: {dotted_key}: set {owner_key} instead (one value for the whole scenario)"
    )


def leaf_options(obj: Any = None, prefix: str = "") -> list[tuple[str, Any, str]]:
    """(dotted key, default, what it takes) of every leaf of the default scenario, for
    `fly --help`: "float", "int", "true or false", "an array", or the choices of a Literal."""
    obj = Scenario() if obj is None else obj
    hints = typing.get_type_hints(type(obj))
    rows = []
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            rows.extend(leaf_options(value, f"{prefix}{f.name}."))
        elif f.name == "controller_overrides":
            continue
        elif not (
            (prefix == "controller." and f.name in _CONTROLLER_KEYS_FROM_ELSEWHERE)
            or (prefix == "sensor." and f.name in _SENSOR_KEYS_FROM_ELSEWHERE)
        ):
            rows.append((f"{prefix}{f.name}", value, _takes(hints[f.name])))
    return rows


def _takes(annotation: Any) -> str:
    """What a key's annotation accepts, in words (None, "unset", is left out: it is a default)."""
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType) and len(args) == 1:
        return _takes(args[0])
    if origin is typing.Literal:
        return "one of " + ", ".join(str(a) for a in args)
    if origin is tuple:
        return "an array"
    return {bool: "true or false", int: "int", float: "float", str: "text"}.get(
        annotation, getattr(annotation, "__name__", str(annotation))
    )
