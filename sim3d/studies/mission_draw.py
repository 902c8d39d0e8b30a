"""Where each run of a sweep (and each episode of sim3d.envs) flies: a start and a goal drawn
from the run's seed, free of obstacles, a set distance apart, with a free runway toward the goal,
and a path between them that the aircraft can fly (sim3d.cities.reachability).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from sim3d.cities.reachability import ReachRule
from sim3d.config.scenario import Scenario
from sim3d.environment.wind import heading_on_course_rad
from sim3d.errors import ConfigError

# The start/goal generator's stream, beside the loop's (seed_streams spawns from the same seed).
_START_GOAL_STREAM = 0x5EED
REACH_RULE = ReachRule()  # the aircraft's limits the draw's reachability rule assumes


@dataclass(frozen=True)
class MissionDraw:
    """How each run's start and goal are drawn (metres).

    `source` "drawn": a random free start and goal per run, as below; "city": each run flies
    its city's own default mission (the spec's [mission]: grid_a's two waypoints across the
    grid, `sim3d fly`'s mission) in the city of the run's seed, and the distances are unused.
    """

    source: Literal["drawn", "city"] = "drawn"
    distance_m: float = 600.0  # straight line start to goal
    tolerance_m: float = 50.0  # the distance varies uniformly by up to this much
    min_clearance_m: float = 15.0  # of both points from every obstacle and the map-edge wall
    # The first runway_m along the initial heading (toward the goal) keep runway_clearance_m
    # from every obstacle: no mission starts facing a wall closer than the aircraft can turn
    # (radius about v^2 / (g tan 30 deg) = 18 m at 10 m/s), which would test the draw, not the law.
    runway_m: float = 60.0
    runway_clearance_m: float = 5.0
    # Refuse a pair no law can fly (sim3d.cities.reachability: no path that turns no tighter
    # than 10.2 m, 45 deg of bank at 10 m/s, from the start's heading to the goal's
    # acceptance radius). False draws as before the rule (sweeps of issue 18's first sessions).
    refuse_unreachable: bool = True
    # In wind, start crabbed as an aircraft already tracking the course to the goal flies
    # (sim3d.environment.wind.heading_on_course_rad), so the first ground track runs along the
    # runway checked above; nose at the goal, a 5 m/s crosswind carries it off that line by up
    # to 30 deg (docs/sweeps.md). False: nose at the goal (sweeps before the rule). Calm: same.
    start_on_course: bool = True

    def __post_init__(self) -> None:
        if self.source not in ("drawn", "city"):
            raise ConfigError(f"--mission {self.source!r}: expected 'drawn' or 'city'")
        if not (math.isfinite(self.distance_m) and self.distance_m > 0):
            raise ConfigError(f"--distance-m {self.distance_m}: expected a distance > 0 m")
        if not 0 <= self.tolerance_m < self.distance_m:
            raise ConfigError(f"--tolerance-m {self.tolerance_m}: expected in [0, distance_m)")
        if not self.min_clearance_m >= 0:
            raise ConfigError(f"--min-clearance-m {self.min_clearance_m}: expected >= 0 m")
        if not (0 <= self.runway_m <= self.distance_m and self.runway_clearance_m >= 0):
            raise ConfigError(
                f"runway_m {self.runway_m}: expected in [0, distance_m], clearance >= 0"
            )


def drawn_mission(
    scenario: Scenario, city, seed: int, draw: MissionDraw
) -> tuple[Scenario, dict[str, float]]:
    """`scenario` flying `seed`'s drawn mission in `city` (generated from `seed`): a free start
    and goal `draw.distance_m` apart, heading toward the goal (in the scenario's wind crabbed so
    the track does, `draw.start_on_course`), the city's altitude unless the scenario sets one;
    and where (the row's start, goal, altitude and heading columns). What a sweep's run flies,
    and a sim3d.envs episode with the same seed.

    With ``draw.source == "city"`` the mission is the city's default (the scenario's own
    [mission] keys still apply over it); a city without one is a `MissionError`."""
    if draw.source == "city":
        return _city_mission(scenario, city, seed)
    altitude_m = _mission_value(scenario, city, "altitude_m", 30.0)
    acceptance_m = _mission_value(scenario, city, "acceptance_radius_m", 20.0)
    start, goal = draw_start_goal(city, seed, altitude_m, draw, acceptance_m)
    course_rad = math.atan2(goal[1] - start[1], goal[0] - start[0])
    heading_rad = _start_heading_rad(scenario, city, course_rad, draw, seed)
    heading_deg = math.degrees(heading_rad) % 360.0
    mission = dataclasses.replace(
        scenario.mission,
        start_north_m=start[0],
        start_east_m=start[1],
        altitude_m=altitude_m,
        heading_deg=heading_deg,
        waypoints=(goal,),
    )
    where = {
        "start_north_m": start[0],
        "start_east_m": start[1],
        "goal_north_m": goal[0],
        "goal_east_m": goal[1],
        "altitude_m": altitude_m,
        "heading_deg": heading_deg,
    }
    return dataclasses.replace(scenario, seed=seed, mission=mission), where


def _mission_value(scenario: Scenario, city, name: str, default: float | None = None):
    """The scenario's [mission] `name`, else the city's default mission's, else `default`."""
    value = getattr(scenario.mission, name)
    if value is None and city.mission is not None:
        value = getattr(city.mission, name)
    return default if value is None else value


def _start_heading_rad(
    scenario: Scenario, city, course_rad: float, draw: MissionDraw, seed: int
) -> float:
    """The start's heading: along the course, crabbed for the wind of t = 0 if the draw says so."""
    wind = scenario.wind
    wind_ned_mps = wind.wind_ned_mps(0.0)
    if not draw.start_on_course or not wind_ned_mps[:2].any():
        return course_rad
    airspeed_mps = _mission_value(scenario, city, "airspeed_mps")
    if airspeed_mps is None:
        return course_rad  # the flight refuses the mission for its missing airspeed
    heading_rad = heading_on_course_rad(course_rad, airspeed_mps, wind_ned_mps)
    if heading_rad is None:
        from sim3d.errors import MissionError

        raise MissionError(
            f"seed {seed}: no heading holds the course to the goal "
            f"({math.degrees(course_rad) % 360:.0f} deg) in the wind of {wind.speed_mps:g} m/s "
            f"from {wind.from_deg:g} deg at {airspeed_mps:g} m/s airspeed: lower "
            "wind.speed_mps or raise mission.airspeed_mps"
        )
    return heading_rad


def _city_mission(scenario: Scenario, city, seed: int) -> tuple[Scenario, dict[str, float]]:
    from sim3d.errors import MissionError

    if city.mission is None:
        raise MissionError(
            f"city {city.name!r} has no default mission to fly: sweep it with --mission drawn"
        )
    # The flight's own resolution (the scenario's keys over the city's, every point checked
    # free), so the row records what flies.
    from sim3d.config.flight import resolve_mission

    mission = resolve_mission(scenario.mission, city)
    goal_north_m, goal_east_m = (float(v) for v in mission.waypoints_ne_m[-1])
    where = {
        "start_north_m": mission.start_north_m,
        "start_east_m": mission.start_east_m,
        "goal_north_m": goal_north_m,
        "goal_east_m": goal_east_m,
        "altitude_m": mission.altitude_m,
        "heading_deg": math.degrees(mission.heading_rad),
    }
    return dataclasses.replace(scenario, seed=seed), where


def draw_start_goal(
    city,
    seed: int,
    altitude_m: float,
    draw: MissionDraw,
    acceptance_radius_m: float = 20.0,
    max_tries: int = 200,
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Run `seed`'s free start and goal (north_m, east_m) in `city`, with a free runway and,
    if `draw.refuse_unreachable`, a flyable path to within `acceptance_radius_m` of the goal."""
    from sim3d.cities.mission import plan_index, random_start_goal
    from sim3d.cities.reachability import Reach, mission_reach
    from sim3d.errors import MissionError

    rng = np.random.default_rng([seed, _START_GOAL_STREAM])
    index = plan_index(city)
    d = draw
    steps = np.arange(0.0, d.runway_m + 1e-9, 2.0)
    for _ in range(max_tries):
        start, goal = random_start_goal(
            city, rng, altitude_m, d.distance_m, d.min_clearance_m, d.tolerance_m
        )
        dn, de = goal[0] - start[0], goal[1] - start[1]
        norm = math.hypot(dn, de)
        if not all(
            index.clearance(
                start[0] + s * dn / norm, start[1] + s * de / norm, altitude_m
            ).distance_m
            >= d.runway_clearance_m
            for s in steps
        ):
            continue
        if not d.refuse_unreachable:
            return start, goal
        reach = mission_reach(
            free_space(city, altitude_m),
            start,
            math.atan2(de, dn),
            goal,
            acceptance_radius_m,
            REACH_RULE,
        )
        if reach not in (Reach.DISCONNECTED, Reach.TRAPPED):
            return start, goal
    raise MissionError(
        f"no start/goal pair in {city.name!r} with a free {d.runway_m:g} m runway"
        f"{' and a flyable path' if d.refuse_unreachable else ''} after {max_tries} tries: lower "
        f"runway_m or min_clearance_m{' (or --keep-unreachable)' if d.refuse_unreachable else ''}"
    )


def free_space(city, altitude_m: float):
    """The (cached: the last city and altitude) `FreeSpace` the draw's rule searches."""
    from sim3d.cities.reachability import FreeSpace

    key = (id(city), altitude_m)
    cached = _FREE_SPACE.get(key)
    if cached is None or cached[0] is not city:
        _FREE_SPACE.clear()  # one city at a time is the common case; keep memory bounded
        cached = _FREE_SPACE[key] = (city, FreeSpace(city, altitude_m, REACH_RULE))
    return cached[1]


_FREE_SPACE: dict = {}
