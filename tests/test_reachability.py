"""The mission draw's reachability rule (sim3d.cities.reachability): what no law can fly is
refused, what a law can fly is kept."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
from shapely.geometry import Polygon, box

from sim3d.cities.model import Building
from sim3d.cities.reachability import FreeSpace, Reach, ReachRule, mission_reach

RULE = ReachRule()  # turn radius 10.2 m, clearance 1 m
NORTH = 0.0  # headings (rad from north toward east)
SOUTH = math.pi


def city_of(*footprints, heights=None, size_m=200.0, wall_m=50.0):
    """A square map of the given building footprints (shapely, east/north m), 40 m tall."""
    heights = heights or [40.0] * len(footprints)
    buildings = tuple(Building(f, h) for f, h in zip(footprints, heights, strict=True))
    return SimpleNamespace(
        buildings=buildings, clutter=(), extent_m=(size_m, size_m), wall_height_m=wall_m
    )


def dead_end(width_m: float):
    """A street `width_m` wide running north from y = 20 to a wall at y = 120, between two
    blocks; open to the south, where the map is open."""
    west = box(60.0, 20.0, 100.0 - width_m / 2, 140.0)
    east = box(100.0 + width_m / 2, 20.0, 140.0, 140.0)
    end = box(60.0, 120.0, 140.0, 140.0)
    return city_of(west.union(end), east)


def reach(city, start, heading_rad, goal, altitude_m=30.0, rule=RULE):
    return mission_reach(FreeSpace(city, altitude_m, rule), start, heading_rad, goal, 20.0, rule)


def test_open_map_is_reachable_in_any_direction():
    city = city_of()
    assert reach(city, (100.0, 100.0), NORTH, (20.0, 100.0)) is Reach.REACHABLE  # behind it


@pytest.mark.parametrize("width_m, expected", [(16.0, Reach.TRAPPED), (28.0, Reach.REACHABLE)])
def test_a_dead_end_is_a_trap_only_when_too_narrow_to_turn_in(width_m, expected):
    # Facing the closed end 70 m ahead, the goal back out to the south: a U-turn needs
    # 2 x 10.2 m plus the clearance on each side, 22.4 m.
    city = dead_end(width_m)
    assert reach(city, (50.0, 100.0), NORTH, (5.0, 30.0)) is expected


def test_the_same_dead_end_facing_out_is_reachable():
    assert reach(dead_end(16.0), (50.0, 100.0), SOUTH, (5.0, 30.0)) is Reach.REACHABLE


def test_a_tighter_aircraft_turns_in_the_narrow_dead_end():
    tight = ReachRule(turn_radius_m=6.0)
    assert reach(dead_end(16.0), (50.0, 100.0), NORTH, (5.0, 30.0), rule=tight) is (Reach.REACHABLE)


def test_a_closed_courtyard_is_disconnected():
    ring = Polygon(
        [(60, 60), (140, 60), (140, 140), (60, 140)], [[(80, 80), (120, 80), (120, 120), (80, 120)]]
    )
    assert reach(city_of(ring), (20.0, 20.0), NORTH, (100.0, 100.0)) is Reach.DISCONNECTED


def test_a_roof_below_the_altitude_is_flown_over_a_tall_one_is_not():
    # A block fills the map's width between start and goal but for a gap too narrow to fly.
    wall = [box(0.0, 90.0, 99.0, 110.0), box(100.5, 90.0, 200.0, 110.0)]
    start, goal = (40.0, 100.0), (170.0, 100.0)
    assert reach(city_of(*wall, heights=[40.0, 40.0]), start, NORTH, goal) is (Reach.DISCONNECTED)
    assert reach(city_of(*wall, heights=[27.0, 27.0]), start, NORTH, goal) is Reach.REACHABLE
    # Within the height margin (2 m) the roof counts as an obstacle.
    assert reach(city_of(*wall, heights=[28.5, 28.5]), start, NORTH, goal) is (Reach.DISCONNECTED)


def test_the_map_edge_wall_blocks_only_when_it_stands_above_the_altitude():
    # Start 12 m from the west wall, heading into it: no room to turn either way but along it.
    city = city_of(box(15.0, 0.0, 200.0, 200.0))  # a strip 15 m wide along the west edge
    assert reach(city, (60.0, 7.0), NORTH, (180.0, 7.0)) is Reach.REACHABLE  # straight along
    assert reach(city, (60.0, 7.0), SOUTH, (180.0, 7.0)) is Reach.TRAPPED  # would need a U-turn
    no_wall = city_of(box(15.0, 0.0, 200.0, 200.0), wall_m=0.0)
    assert reach(no_wall, (60.0, 7.0), SOUTH, (180.0, 7.0)) is Reach.REACHABLE  # off the map


def test_a_search_out_of_budget_keeps_the_mission():
    small = ReachRule(max_expansions=5)
    assert reach(dead_end(16.0), (50.0, 100.0), NORTH, (5.0, 30.0), rule=small) is (Reach.UNDECIDED)


def test_a_start_inside_an_obstacle_is_trapped():
    city = city_of(box(90.0, 90.0, 110.0, 110.0))
    assert reach(city, (100.0, 100.0), NORTH, (20.0, 20.0)) is Reach.TRAPPED


@pytest.mark.parametrize(
    "field, value",
    [("turn_radius_m", 0.0), ("step_m", math.nan), ("clearance_m", -1.0), ("heading_bins", 4)],
)
def test_bad_rules_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        ReachRule(**{field: value})
