"""The mission draw's rules (sim3d.studies.mission_draw): free points, a runway, and a path
the aircraft can fly."""

from __future__ import annotations

import math

import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.reachability import Reach
from sim3d.cities.registry import load_preset
from sim3d.errors import MissionError
from sim3d.studies import mission_draw
from sim3d.studies.mission_draw import MissionDraw, draw_start_goal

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


@pytest.mark.parametrize("flag, refused", [([], True), (["--keep-unreachable"], False)])
def test_the_sweep_command_draws_with_the_rule_unless_told(flag, refused):
    from sim3d.cli.main import build_parser
    from sim3d.cli.sweep import plan_from_args

    args = build_parser().parse_args(["sweep", "--runs", "2", "--out", "sw", *flag])
    draw = plan_from_args(args).draw
    assert draw.refuse_unreachable is refused
    assert draw == MissionDraw(refuse_unreachable=refused)  # nothing else moved
