"""The mission draw's rules (sim3d.studies.mission_draw): free points, a runway, and a path
the aircraft can fly."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.reachability import Reach
from sim3d.cities.registry import load_preset
from sim3d.config.scenario import Scenario
from sim3d.environment.wind import WindConfig
from sim3d.errors import MissionError
from sim3d.loop import fly
from sim3d.studies import mission_draw
from sim3d.studies.mission_draw import MissionDraw, draw_start_goal, drawn_mission

SEEDS = range(8)


@pytest.fixture(scope="module")
def cities():
    return {seed: generate_city(load_preset("grid_a"), seed) for seed in SEEDS}


def test_where_every_mission_is_flyable_the_rule_changes_no_draw(cities):
    # So rows drawn before the rule stand wherever it refuses none of their missions.
    for seed, city in cities.items():
        kept = draw_start_goal(city, seed, 30.0, MissionDraw(refuse_unreachable=False))
        assert draw_start_goal(city, seed, 30.0, MissionDraw()) == kept


def test_an_unreachable_pair_is_drawn_again(cities, monkeypatch):
    city, seed = cities[0], 0
    first = draw_start_goal(city, seed, 30.0, MissionDraw())
    verdicts = iter([Reach.TRAPPED, Reach.DISCONNECTED])
    asked = []

    def judged(space, start, heading_rad, goal, acceptance_m, rule):
        asked.append((start, goal, acceptance_m))
        assert heading_rad == pytest.approx(
            math.atan2(goal[1] - start[1], goal[0] - start[0])
        )  # the heading the mission starts on
        return next(verdicts, Reach.REACHABLE)

    monkeypatch.setattr("sim3d.cities.reachability.mission_reach", judged)
    third = draw_start_goal(city, seed, 30.0, MissionDraw(), acceptance_radius_m=25.0)
    assert len(asked) == 3 and asked[0][:2] == first and asked[2][:2] == third != first
    assert {a[2] for a in asked} == {25.0}
    # Switched off, the first pair stands without being judged.
    assert draw_start_goal(city, seed, 30.0, MissionDraw(refuse_unreachable=False)) == first
    assert len(asked) == 3


def test_an_undecided_search_keeps_the_pair(cities, monkeypatch):
    city = cities[1]
    first = draw_start_goal(city, 1, 30.0, MissionDraw())
    monkeypatch.setattr("sim3d.cities.reachability.mission_reach", lambda *a, **k: Reach.UNDECIDED)
    assert draw_start_goal(city, 1, 30.0, MissionDraw()) == first


def test_a_city_where_nothing_is_flyable_is_one_clear_error(cities, monkeypatch):
    monkeypatch.setattr("sim3d.cities.reachability.mission_reach", lambda *a, **k: Reach.TRAPPED)
    with pytest.raises(MissionError, match=r"a flyable path after 200 tries.*--keep-unreachable"):
        draw_start_goal(cities[2], 2, 30.0, MissionDraw())


def test_the_free_space_is_built_once_per_city_and_altitude(cities):
    a = mission_draw.free_space(cities[3], 30.0)
    assert mission_draw.free_space(cities[3], 30.0) is a
    assert mission_draw.free_space(cities[3], 40.0) is not a
    assert mission_draw.free_space(cities[4], 30.0) is not a


@pytest.mark.parametrize(
    "flag, expected",
    [
        ([], MissionDraw()),
        (["--keep-unreachable"], MissionDraw(refuse_unreachable=False)),
        (["--nose-at-goal"], MissionDraw(start_on_course=False)),
    ],
)
def test_the_sweep_command_draws_with_the_rules_unless_told(flag, expected):
    from sim3d.cli.main import build_parser
    from sim3d.cli.sweep import plan_from_args

    args = build_parser().parse_args(["sweep", "--runs", "2", "--out", "sw", *flag])
    assert plan_from_args(args).draw == expected  # the one switch moved, nothing else


def _windy(speed_mps: float, from_deg: float) -> Scenario:
    return Scenario(wind=WindConfig(speed_mps=speed_mps, from_deg=from_deg))


def test_in_wind_the_start_is_crabbed_so_the_air_and_wind_make_good_the_course(cities):
    city = cities[1]
    calm, where = drawn_mission(Scenario(), city, 1, MissionDraw())
    course_rad = math.atan2(
        where["goal_east_m"] - where["start_east_m"], where["goal_north_m"] - where["start_north_m"]
    )
    assert calm.mission.heading_deg == pytest.approx(math.degrees(course_rad) % 360)
    for from_deg in (0.0, 90.0, 200.0, 300.0):
        windy = _windy(5.0, from_deg)
        flown, flown_where = drawn_mission(windy, city, 1, MissionDraw())
        assert flown_where["start_north_m"] == where["start_north_m"]  # the same mission
        heading_rad = math.radians(flown.mission.heading_deg)
        airspeed_mps = city.mission.airspeed_mps
        ground = airspeed_mps * np.array([math.cos(heading_rad), math.sin(heading_rad)])
        ground += windy.wind.steady_ned_mps()[:2]
        across = -ground[0] * math.sin(course_rad) + ground[1] * math.cos(course_rad)
        along = ground[0] * math.cos(course_rad) + ground[1] * math.sin(course_rad)
        assert abs(across) < 1e-9 and along > 0
        assert flown_where["heading_deg"] == flown.mission.heading_deg  # the row replays it
        nose, _ = drawn_mission(windy, city, 1, MissionDraw(start_on_course=False))
        assert nose.mission.heading_deg == calm.mission.heading_deg


def test_a_course_no_heading_holds_is_one_clear_error(cities):
    with pytest.raises(MissionError, match=r"no heading holds the course.*lower wind.speed_mps"):
        drawn_mission(_windy(30.0, 0.0), cities[1], 1, MissionDraw())


def test_the_crabbed_start_flies_along_the_runway_the_draw_checked(cities):
    """JSBSim, 5 m/s across, a start with nothing in the beams' way for 4 s (grid_a seed 2):
    crabbed, it stays on the start-goal line (the autopilot tracks the course from the first
    tick); nose at the goal, the wind carries it off before the autopilot has crabbed."""
    city = cities[2]
    _, where = drawn_mission(Scenario(), city, 2, MissionDraw())
    course_rad = math.atan2(
        where["goal_east_m"] - where["start_east_m"], where["goal_north_m"] - where["start_north_m"]
    )
    # A wind from the course's left, straight across it.
    windy = _windy(5.0, (math.degrees(course_rad) - 90.0) % 360)
    off_m = {}
    for on_course in (True, False):
        scenario, _ = drawn_mission(windy, city, 2, MissionDraw(start_on_course=on_course))
        scenario = dataclasses.replace(
            scenario, mission=dataclasses.replace(scenario.mission, time_limit_s=4.0)
        )
        flight = fly(scenario, city=city)
        rel = flight.pos_ned_m[:, :2] - [where["start_north_m"], where["start_east_m"]]
        across = -rel[:, 0] * math.sin(course_rad) + rel[:, 1] * math.cos(course_rad)
        off_m[on_course] = float(np.max(np.abs(across)))
    assert off_m[True] < 1.0, off_m
    assert off_m[False] > 4.0, off_m
