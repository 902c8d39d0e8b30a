"""The law's variants in closed-loop flight, on the missions whose failures they were built for
(JSBSim, the full pipeline; docs/variants.md, docs/where_users_fly.md)."""

from __future__ import annotations

import math

import pytest

from sim3d.config.scenario import Scenario, override
from sim3d.loop import fly

# grid_a, calm, run 190 of docs/data/where_users_fly/wp15_calm: a start 25 m short of a block
# whose near half is a roof 12.4 m below the flight level and whose far half is taller.
RUN_190 = {
    "seed": 948894711,
    "mission.start_north_m": 158.3615957029356,
    "mission.start_east_m": 577.8261243156365,
    "mission.heading_deg": 10.703116265510156,
    "mission.altitude_m": 30.0,
    "mission.waypoints": [[781.7555896092011, 695.6527590344841]],
    "mission.time_limit_s": 12.0,
}


def _scenario(keys: dict, preset: str = "robust_waypoint", city: str = "grid_a") -> Scenario:
    # The law these missions were traced on (robust_waypoint, the default then, unless named);
    # each test switches one variant on it, so the default moving on does not move the moments
    # they assert.
    s = Scenario(city=city, controller_preset=preset)
    for key, value in keys.items():
        s = override(s, key, value, "test")
    return s


@pytest.mark.parametrize(("roof_margin_m", "outcome"), [(0.0, "collision"), (5.0, "timeout")])
def test_the_roof_variant_flies_out_over_a_low_roof_robust_waypoint_weaves_into_a_wall(
    roof_margin_m, outcome
):
    """Without it the roof's phantom swings with each bank and the committed turns reverse
    over the roof (commit right, left, right, left) until a left turn meets the taller half,
    at 6.75 s; with it the roof holds still 26.6 m ahead and the aircraft is flying at 12 s
    (the whole mission reaches its goal after 64.3 s)."""
    flight = fly(_scenario({**RUN_190, "controller.roof_margin_m": roof_margin_m}))
    assert flight.result.outcome.value == outcome
    if outcome == "collision":
        assert flight.result.metrics.time_s == pytest.approx(6.75)


@pytest.mark.parametrize(("min_room_m", "outcome"), [(0.0, "collision"), (16.0, "timeout")])
def test_the_room_floor_keeps_a_commitment_off_a_side_wall_a_turn_cannot_clear(min_room_m, outcome):
    """The same start. At 2.5 s both beams close, the right obstacle the nearer (18 m against
    50), and the left beam has traced a side wall 12.8 m away: without the floor the law
    commits left, toward that wall, and meets the block at 6.75 s; with commit_min_room_m = 16
    it commits right and is flying at 12 s (the whole mission reaches its goal at 65.3 s)."""
    flight = fly(_scenario({**RUN_190, "controller.commit_min_room_m": min_room_m}))
    assert flight.result.outcome.value == outcome
    if outcome == "collision":
        assert flight.result.metrics.time_s == pytest.approx(6.75)


# grid_a, 5 m/s wind from the north with light turbulence, run 7 of
# docs/data/where_users_fly/n500_wind_5: heading west-south-west, so the wind comes from the
# right and carries every turn south.
WIND_RUN_7 = {
    "seed": 3112422837,
    "wind.speed_mps": 5.0,
    "wind.turbulence": "light",
    "wind.from_deg": 0.0,
    "mission.start_north_m": 775.5183161211253,
    "mission.start_east_m": 780.7818232327143,
    "mission.heading_deg": 246.22594156608722,
    "mission.altitude_m": 30.0,
    "mission.waypoints": [[524.0973454286826, 210.03443349862619]],
    "mission.time_limit_s": 14.0,
}


@pytest.mark.parametrize(("upwind_s", "outcome"), [(0.0, "collision"), (2.0, "timeout")])
def test_the_upwind_commitment_turns_into_the_wind_where_a_downwind_turn_meets_a_wall(
    upwind_s, outcome
):
    """At 6.36 s both beams close, the right obstacle 2.2 m the nearer (45.0 m against 47.2):
    the law commits left, downwind, and the wind carries the turn into a building at 10.2 s.
    With commit_upwind_s = 2 the right side counts farther by the crosswind as the law
    estimates it times 2 s, the commitment goes right, into the wind, and the aircraft is
    flying at 14 s (the whole mission reaches its goal at 76.0 s). (Measured with the crab's
    low-pass starting from the first course; before, the commitment came at 6.7 s.)"""
    flight = fly(_scenario({**WIND_RUN_7, "controller.commit_upwind_s": upwind_s}))
    assert flight.result.outcome.value == outcome
    if outcome == "collision":
        assert flight.result.metrics.time_s == pytest.approx(10.215)


# irregular, calm, run 39 of docs/data/where_users_fly/s2_irregular (root seed 2): a start in
# the district's north-east corner, heading south-west into it.
IRREGULAR_RUN_39 = {
    "seed": 3875138861,
    "mission.start_north_m": 844.6110589860507,
    "mission.start_east_m": 874.7319611959483,
    "mission.heading_deg": 241.0774806628,
    "mission.altitude_m": 30.0,
    "mission.waypoints": [[556.8733000205291, 353.97976901291497]],
    "mission.time_limit_s": 12.0,
}


@pytest.mark.parametrize(("turn_room_m", "outcome"), [(0.0, "collision"), (8.0, "timeout")])
def test_the_turn_room_commits_to_the_turn_the_remembered_walls_leave_room_for(
    turn_room_m, outcome
):
    """The fourth commitment: the left obstacle is the farther (24.6 m against 19.0), so the
    law turns left, and meets a building at 8.96 s; with commit_turn_room_m = 8 the left turn's
    path passes 0.2 m from a wall the beams saw in the last 5 s and the right's 1.4 m, so it
    turns right and is flying at 12 s (the whole mission reaches its goal at 77.8 s)."""
    flight = fly(
        _scenario(
            {**IRREGULAR_RUN_39, "city": "irregular", "controller.commit_turn_room_m": turn_room_m}
        )
    )
    assert flight.result.outcome.value == outcome
    if outcome == "collision":
        assert flight.result.metrics.time_s == pytest.approx(8.955)


# grid_b, calm, run 0 of docs/data/where_users_fly/unseen_grid_b: 20 m streets between 60-120 m
# towers, a low house beside the first street.
GRID_B_RUN_0 = {
    "city": "grid_b",
    "seed": 1641411168,
    "mission.start_north_m": 166.92732899129314,
    "mission.start_east_m": 9.86094724462577,
    "mission.heading_deg": 62.76233433550394,
    "mission.altitude_m": 30.0,
    "mission.waypoints": [[433.1898166823006, 527.1150354085245]],
    "mission.time_limit_s": 5.0,
}


@pytest.mark.parametrize("at_hit", [False, True])
def test_a_roof_at_its_hit_lets_a_bank_away_from_it_ease_in_a_narrow_street(at_hit):
    """robust_swing at 4.94 s: banked left, away from a low house's roof 9.5 m below on the
    right, the raised right beam meets it 32.9 m ahead. robust_swing counts it where a level
    beam would, 20.3 m, inside the street's 36.9 m D_safe, and commands -37.9 deg; with the
    roof at its hit below a 45 m D_safe it counts 32.9 m and commands -9.0, as robust_waypoint
    does (which reaches the goal at 73.2 s; robust_swing meets a tower at 120.1 s)."""
    from sim3d.output.recorder import MemoryRecorder

    keys = {**GRID_B_RUN_0, "controller.roof_not_nearer_than_hit": at_hit,
            "controller.roof_at_hit_below_d_safe_m": 45.0}  # fmt: skip
    rec = MemoryRecorder()
    fly(_scenario(keys, "robust_swing"), recorder=rec)
    out = next(o for st, o in zip(rec.states, rec.outputs, strict=True) if st.time_s >= 4.935)
    assert out.right.roof
    if at_hit:
        assert out.right.obstacle_m == pytest.approx(32.9, abs=0.3)
        assert math.degrees(out.roll_cmd_rad) == pytest.approx(-9.0, abs=1.0)
    else:
        assert out.right.obstacle_m == pytest.approx(20.3, abs=0.3)
        assert math.degrees(out.roll_cmd_rad) == pytest.approx(-37.9, abs=1.0)


# helsinki at 10 m, run 14 of docs/data/where_users_fly/hit45_unseen_helsinki_10m: the case
# traced in docs/where_users_fly.md, "In families it was never tuned or measured on".
HELSINKI_10M_RUN_14 = {
    "seed": 944647869,
    "mission.start_north_m": 910.9772016038747,
    "mission.start_east_m": 48.27217916861796,
    "mission.heading_deg": 62.012913244263714,
    "mission.altitude_m": 10.0,
    "mission.waypoints": [[1172.9688905577336, 541.2749014189134]],
    "mission.time_limit_s": 15.0,
}


@pytest.mark.parametrize(("ground_m", "outcome"), [(0.0, "collision"), (50.0, "timeout")])
def test_beams_for_a_low_flight_see_the_wall_a_25_degree_tilt_meets_too_late(ground_m, outcome):
    """robust_canyon, the default, at 10 m. With its beams at 25 degrees (the rule off) they meet
    the street 21 m ahead and the aircraft meets a wall at 9.33 s; tilted to meet the ground
    50 m ahead (11.3 degrees) it is flying at 15 s (the whole mission reaches its goal at
    68.3 s)."""
    keys = {**HELSINKI_10M_RUN_14, "controller.depression_ground_min_m": ground_m}
    flight = fly(_scenario(keys, "robust_canyon", city="helsinki"))
    assert flight.result.outcome.value == outcome
    if outcome == "collision":
        assert flight.result.metrics.time_s == pytest.approx(9.33)


# grid_a, `sim3d fly`'s own mission (two waypoints, ~1.3 km) for the city of run 59 of
# docs/data/where_users_fly/hit45_s2_default_mission (held out): a failure of the default.
DEFAULT_MISSION_RUN_59 = {"seed": 3256326646, "mission.time_limit_s": 22.0}


@pytest.mark.parametrize(("choose_s", "outcome"), [(0.0, "collision"), (3.0, "timeout")])
def test_a_side_chosen_by_its_turn_s_room_turns_the_way_a_wall_does_not_close(choose_s, outcome):
    """The default, `robust_canyon`: its second commitment (13.2 s) finds the right obstacle
    the nearer (46.3 m against 49.9), turns left, and meets a building at 19.54 s; with
    commit_turn_room_choose_s = 3 the left turn's path passes 7.6 m from a wall the beams saw in
    the last 3 s and the right's 13.5 m, so it turns right and is flying at 22 s (the mission
    reaches its goal)."""
    keys = {**DEFAULT_MISSION_RUN_59, "controller.commit_turn_room_choose_s": choose_s}
    flight = fly(_scenario(keys, preset="robust_canyon"))
    assert flight.result.outcome.value == outcome
    if outcome == "collision":
        assert flight.result.metrics.time_s == pytest.approx(19.54)
