"""Sweeps: many missions over seeds of a city family, a grid of parameters and ablations.

A sweep is a `SweepPlan`: settings (the cartesian product of the swept parameter values, times
the baseline and each named ablation) crossed with run indices 0..N-1. A task is one
(setting, run) pair and flies one mission in a worker; the result is one flat row (a dict).

Seeds, and why results pair up: run i's mission seed is
``SeedSequence(root_seed, spawn_key=(i,)).generate_state(1)[0]`` (the same integer as
``SeedSequence(root_seed).spawn(n)[i]`` would give, whatever n). It is the city's seed and the
root of the loop's random streams (``sim3d fly --seed``), and it seeds the generator that draws
the free start/goal pair. So run i flies the same city from the same start to the same goal in
every setting (unless a setting changes the city itself, e.g. ``street_m``): settings compare
paired, mission for mission. The row is a pure function of (plan, setting, run): the worker
count and the finish order cannot change it (only ``wall_s`` is measured, not computed).
"""

from __future__ import annotations

import dataclasses
import itertools
import time
import traceback
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim3d.cities.registry import resolve_city_spec
from sim3d.cities.spec import CitySpec, check_keys_used
from sim3d.config.scenario import Scenario, override
from sim3d.errors import ConfigError, UnknownNameError
from sim3d.studies.mission_draw import MissionDraw, drawn_mission
from sim3d.studies.provenance import code_identity
from sim3d.studies.sweep_row import ERROR, PARAM_PREFIX, SweepRow, result_columns
from sim3d.tomlconfig import RENAMED_KEYS, parse_override, replace_dotted

# Friendly parameter names -> scenario keys, or city-spec keys (prefix "city.").
ALIASES: dict[str, str] = {
    "alpha_deg": "sensor.alpha_deg",
    "d_safe_m": "controller.d_safe_m",
    "airspeed_mps": "mission.airspeed_mps",
    "noise_std_m": "sensor.noise_std_m",
    "logic_policy": "controller.logic_policy",
    "fdm": "aircraft.fdm",
    "street_m": "city.grid.street_m",
    "block_m": "city.grid.block_m",
    "clutter_spacing_m": "city.clutter.spacing_m",
    "clutter_fill": "city.clutter.fill_fraction",
}
CITY_PREFIX = "city."  # keys of the city spec (applied before generation), not the scenario

# Named ablations: each switches one part of the law off (or swaps it) against the baseline.
ABLATIONS: dict[str, tuple[tuple[str, Any], ...]] = {
    "no_transform": (("controller.transform_enabled", False),),
    "no_filter": (("controller.filtering_enabled", False),),
    "policy_sum": (("controller.logic_policy", "sum"),),
    "policy_nearest": (("controller.logic_policy", "nearest"),),
    "policy_commit": (("controller.logic_policy", "commit"),),
    # One variant of the robust preset switched back to the paper's behaviour (docs/variants.md)
    "no_commit": (("controller.logic_policy", "nearest"),),
    "no_rate_horizon": (("controller.rate_horizon_m", 1e9),),  # beyond any beam: the paper's
    "no_return_delay": (("controller.return_delay_s", 0.0),),
    # The robust_3d preset's own additions, one at a time back to robust's values
    "no_depression": (("controller.depression_deg", 0.0),),
    "bank_30": (("controller.bank_limit_deg", 30.0),),
    # robust_track's two, one at a time back to robust_3d's (docs/where_users_fly.md)
    "no_track_sensing": (("controller.track_sensing", False),),
    "no_track_navigation": (("controller.track_navigation", False),),
    # robust_lead's one, back to robust_track's (docs/where_users_fly.md, "Look into the turn")
    "no_turn_lead": (("controller.pan_turn_lead_s", 0.0),),
    # robust_street's one, back to robust_lead's (docs/where_users_fly.md, "A D_safe that ...")
    "no_street_d_safe": (("controller.d_safe_street_fraction", 0.0),),
    # robust_waypoint's one, back to robust_street's (docs/where_users_fly.md, "A D_safe that ...")
    "no_waypoint_d_safe": (("controller.d_safe_waypoint_margin_m", 0.0),),
    # robust_roof's one, back to robust_waypoint's (docs/where_users_fly.md, "A roof where the ...")
    "no_roof": (("controller.roof_margin_m", 0.0),),
    # robust_swing's one, back to robust_roof's (docs/where_users_fly.md, "A roof the bank moves")
    "no_swing": (("controller.roof_min_swing_m", 0.0),),
    # robust_canyon's one, back to robust_swing's (docs/where_users_fly.md, "Only where a ...")
    "no_canyon": (("controller.roof_not_nearer_than_hit", False),),
    # robust_room's two, one at a time back to robust_canyon's (docs/where_users_fly.md, "A side
    # chosen by the room of its turn"): without its choice of side, then its path undrifted
    "no_room_choice": (("controller.commit_turn_room_choose_s", 0.0),),
    "no_room_wind": (("controller.commit_turn_room_wind", False),),
    "kinematic": (("aircraft.fdm", "kinematic"),),
}
BASELINE = "baseline"


@dataclass(frozen=True)
class Param:
    """One swept parameter: the name the user gave, the key it sets, its values in order."""

    name: str
    key: str  # a scenario dotted key, or "city.<spec key>"
    values: tuple[Any, ...]


@dataclass(frozen=True)
class Setting:
    """One point of the grid: a value per swept parameter, and an ablation (or the baseline)."""

    id: str  # "alpha_deg=30;d_safe_m=40;ablate=no_filter", or "baseline"
    values: tuple[tuple[str, Any], ...]  # (param name, value), in the order of --param
    ablation: str = BASELINE


@dataclass(frozen=True)
class SweepTask:
    """Everything one worker needs for one mission (picklable: frozen dataclasses only)."""

    setting_id: str
    run: int
    seed: int
    scenario: Scenario  # the setting's scenario; the mission's start and goal are drawn here
    city_spec: CitySpec  # with the setting's city keys applied
    draw: MissionDraw
    columns: tuple[tuple[str, Any], ...]  # (column, value) to copy into the row: the setting


# One sweep's missions (runs x settings): its tasks are built up front, ~1 KB each, and a
# million missions already take weeks on a workstation.
MAX_MISSIONS = 1_000_000


def mission_seed(root_seed: int, run: int) -> int:
    """Run `run`'s seed: the city's and every stream's (see the module docstring)."""
    ss = np.random.SeedSequence(root_seed, spawn_key=(run,))
    return int(ss.generate_state(1, np.uint32)[0])


def resolve_param_name(name: str) -> str:
    """A --param name (alias or dotted key) -> the key it sets; UnknownNameError if neither."""
    key = ALIASES.get(name, name)
    if key.startswith(CITY_PREFIX):
        _check_key(CitySpec(name="check"), key[len(CITY_PREFIX) :], name)
        return key
    if key in ("city", "seed"):
        raise ConfigError(f"--param {name}: the city is --city and seeds come from --seed")
    if key != "controller_preset":
        _check_key(Scenario(), key, name)
    return key


def _check_key(obj: Any, dotted: str, name: str) -> None:
    for part in dotted.split("."):
        fields = {f.name for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(obj) else ()
        if part not in fields and part in RENAMED_KEYS:
            raise UnknownNameError(f"--param {name}: {part} was renamed; use {RENAMED_KEYS[part]}")
        if part not in fields:
            raise UnknownNameError(
                f"--param {name}: unknown parameter; expected an alias "
                f"({', '.join(sorted(ALIASES))}), a scenario key like sensor.alpha_deg, "
                "or a city spec key like city.grid.street_m"
            )
        obj = getattr(obj, part)


def parse_param(text: str) -> Param:
    """``NAME=V1,V2,...`` -> a `Param` (values read as TOML, bare words as strings)."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name or not raw.strip():
        raise ConfigError(f"--param {text!r}: expected NAME=V1,V2,..., e.g. alpha_deg=20,30,40")
    key = resolve_param_name(name)
    values = []
    for item in raw.split(","):
        if not item.strip():
            raise ConfigError(f"--param {text!r}: empty value; expected NAME=V1,V2,...")
        values.append(parse_override(f"{name}={item}")[1])
    if len(set(map(repr, values))) != len(values):
        raise ConfigError(f"--param {text!r}: a value is repeated")
    return Param(name, key, tuple(values))


def check_ablation(name: str) -> str:
    if name not in ABLATIONS:
        raise UnknownNameError(
            f"--ablate {name}: no such ablation; expected one of {', '.join(ABLATIONS)}"
        )
    return name


def make_settings(params: tuple[Param, ...], ablations: tuple[str, ...]) -> tuple[Setting, ...]:
    """The grid: every combination of parameter values, each with the baseline and ablations."""
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise ConfigError(f"--param: a parameter is given twice ({', '.join(names)})")
    settings = []
    for combo in itertools.product(*(p.values for p in params)):
        values = tuple(zip(names, combo, strict=True))
        for ablation in (BASELINE, *dict.fromkeys(ablations)):
            parts = [f"{n}={_fmt(v)}" for n, v in values]
            if ablation != BASELINE:
                parts.append(f"ablate={ablation}")
            settings.append(Setting(";".join(parts) or BASELINE, values, ablation))
    return tuple(settings)


def _fmt(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class SweepPlan:
    """A whole sweep: base scenario, fixed overrides, the grid, runs, seeds, the mission draw."""

    base: Scenario  # --scenario file (or defaults) with --city applied
    fixed: tuple[tuple[str, Any], ...]  # scenario keys set for every setting (--sensor.x V)
    params: tuple[Param, ...]
    settings: tuple[Setting, ...]
    runs: int
    root_seed: int = 0
    draw: MissionDraw = field(default_factory=MissionDraw)

    def __post_init__(self) -> None:
        if self.runs < 1:
            raise ConfigError(f"--runs {self.runs}: expected >= 1")
        missions = self.runs * len(self.settings)
        if missions > MAX_MISSIONS:
            raise ConfigError(
                f"--runs {self.runs} x {len(self.settings)} setting"
                f"{'s' if len(self.settings) > 1 else ''} = {missions:,} missions: "
                f"expected at most {MAX_MISSIONS:,} in one sweep (split it across --seed values)"
            )
        if self.root_seed < 0:
            raise ConfigError(f"--seed {self.root_seed}: expected an integer >= 0")

    @property
    def param_columns(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    def identity(self) -> dict[str, Any]:
        """What fixes every row's content: a resumed sweep must match it (runs may grow)."""
        return {
            "city": self.base.city,
            "root_seed": self.root_seed,
            "draw": dataclasses.asdict(self.draw),
            "fixed": [[k, v] for k, v in self.fixed],
            "base_scenario": repr(self.base),
            # The code that flies the rows (studies.provenance): a resume by other code is refused.
            "code": code_identity(),
        }

    def check_first_draw(self) -> None:
        """Draw the first task's start and goal now (one city's generation): a draw that cannot
        succeed (5000 m in an 800 m city) is a one-line `MissionError` before anything flies."""
        from sim3d.cities.generate import generate_city

        task = self.first_task()
        city = generate_city(task.city_spec, task.seed)
        drawn_mission(task.scenario, city, task.seed, task.draw)  # or the city's has none

    def tasks(self) -> list[SweepTask]:
        """Every (setting, run) task, run-major so a partial sweep has every setting alike."""
        built = {s.id: self.setting_inputs(s) for s in self.settings}
        return [self._task(s, run, *built[s.id]) for run in range(self.runs) for s in self.settings]

    def first_task(self) -> SweepTask:
        """Run 0 of the first setting, without building the others."""
        setting = self.settings[0]
        return self._task(setting, 0, *self.setting_inputs(setting))

    def _task(self, s: Setting, run: int, scenario: Scenario, spec: CitySpec) -> SweepTask:
        cols = (("ablation", s.ablation), *((f"p.{n}", v) for n, v in s.values))
        seed = mission_seed(self.root_seed, run)
        return SweepTask(s.id, run, seed, scenario, spec, self.draw, cols)

    def setting_inputs(self, setting: Setting) -> tuple[Scenario, CitySpec]:
        """The setting's scenario and city spec, validated (one-line ConfigError if bad).

        Order: a controller_preset (fixed or swept) first, since it replaces the whole
        controller table; then fixed keys, swept keys, and the ablation's keys last.
        """
        pairs = [*self.fixed]
        keys = {p.name: p.key for p in self.params}
        pairs += [(keys[n], v) for n, v in setting.values]
        pairs += list(ABLATIONS.get(setting.ablation, ()))
        pairs.sort(key=lambda kv: kv[0] != "controller_preset")  # stable
        scenario = self.base
        spec, _ = resolve_city_spec(self.base.city)
        for key, value in pairs:
            source = f"setting {setting.id}"
            if key.startswith(CITY_PREFIX):
                check_keys_used(spec, [key[len(CITY_PREFIX) :]], source)
                spec = replace_dotted(spec, key[len(CITY_PREFIX) :], value, source)
            else:
                scenario = override(scenario, key, value, source)
        return scenario, spec


RESULT_COLUMNS = result_columns()

# The cities this worker generated last, by (spec, seed): run i is the same city in every
# setting, and a worker often flies several settings of one run in a row (tasks are run-major),
# so it generates that city once. A City is never changed by a flight. Two, for interleaving.
_CITIES: dict[tuple[CitySpec, int], Any] = {}
_CITIES_KEPT = 2


def _worker_city(spec: CitySpec, seed: int, generate):
    key = (spec, seed)
    city = _CITIES.get(key)
    if city is None:
        while len(_CITIES) >= _CITIES_KEPT:
            del _CITIES[next(iter(_CITIES))]  # the oldest
        city = _CITIES[key] = generate(spec, seed)
    return city


def run_task(task: SweepTask) -> SweepRow:
    """Fly one task's mission in this process -> its row. Never raises for a failed mission:
    any exception becomes a row with outcome "error" and the message."""
    from sim3d.cities.generate import generate_city  # heavy: in the worker only
    from sim3d.loop import fly

    key = _task_key(task)
    drawn: dict[str, Any] = {}
    t0 = time.perf_counter()
    try:
        city = _worker_city(task.city_spec, task.seed, generate_city)
        drawn["city"] = city.name
        scenario, where = drawn_mission(task.scenario, city, task.seed, task.draw)
        drawn.update(where)
        result = fly(scenario, city=city).result
        m = result.metrics
        return SweepRow(
            **key,
            **drawn,
            outcome=result.outcome.value,
            time_s=m.time_s,
            path_length_m=m.path_length_m,
            straight_line_m=m.straight_line_m,
            min_clearance_m=m.min_clearance_m,
            goal_distance_m=m.goal_distance_m,
            waypoints_reached=m.waypoints_reached,
            max_roll_deg=m.max_roll_deg,
            min_altitude_m=m.min_altitude_m,
            collided_with=m.collided_with,
            mode_time_s=dict(sorted(m.mode_time_s.items())),
            wall_s=time.perf_counter() - t0,
        )
    except Exception as e:  # one bad mission must not end the sweep: it becomes a row
        traceback.clear_frames(e.__traceback__)
        return error_row(task, e, **drawn, wall_s=time.perf_counter() - t0)


def error_row(task: SweepTask, error: BaseException, **known: Any) -> SweepRow:
    """The row of a task whose mission raised (or whose worker did)."""
    return SweepRow(**_task_key(task), **known, outcome=ERROR, error=error_text(error))


def _task_key(task: SweepTask) -> dict[str, Any]:
    """The row's key and parameter values, from the task (its columns: ablation, p.NAME...)."""
    columns = dict(task.columns)
    params = {
        name[len(PARAM_PREFIX) :]: value
        for name, value in columns.items()
        if name.startswith(PARAM_PREFIX)
    }
    return {
        "setting": task.setting_id,
        "run": task.run,
        "seed": task.seed,
        "ablation": columns["ablation"],
        "params": params,
    }


def error_text(e: BaseException) -> str:
    """An exception as one line for the table."""
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__
