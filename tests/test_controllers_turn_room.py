"""The turn's room (controllers/turn_room.py): remembered hits against each side's turn path."""

from __future__ import annotations

import math

import pytest

from sim3d.controllers.turn_room import MEMORY_S, TurnRoom

BANK = math.radians(40.0)
NONE = (math.inf, math.inf)


def _wall_beside(room: TurnRoom, y_m: float) -> None:
    """Fly north for 4 s from 40 m south of the origin to it, one beam tracing a wall parallel
    to the track at y_m east, 20 m ahead (the other beam seeing nothing)."""
    for i in range(41):
        north = -40.0 + i
        room.remember(0.1 * i, ((20.0, y_m), NONE), north, 0.0, 0.0)


def test_a_wall_on_the_right_blocks_the_right_turn_not_the_left():
    """A wall 10 m east of the track, traced from 20 m ahead: the right turn's arc (12.2 m
    radius, sweeping 22.8 m across) crosses it; the left turn keeps at least its 10 m."""
    room = TurnRoom(10.0, BANK)
    assert room.radius_m == pytest.approx(10.0**2 / (9.80665 * math.tan(BANK)))
    _wall_beside(room, 10.0)
    left_m, right_m = room.clearance_m(0.0, 0.0, 0.0)
    assert right_m < 0.5
    assert 9.9 < left_m < 10.1  # the straight part passes it at 10 m
    mirrored = TurnRoom(10.0, BANK)
    _wall_beside(mirrored, -10.0)
    assert mirrored.clearance_m(0.0, 0.0, 0.0) == pytest.approx((right_m, left_m))


def test_the_turn_is_measured_along_the_track_not_the_heading():
    """The same wall seen crabbing (heading 20 deg off a northward track): the hits lie where
    they lie on the ground, and the turns start along the track."""
    room = TurnRoom(10.0, BANK)
    crab = math.radians(20.0)
    for i in range(41):  # a hit 10 m east of the northward track, given in the crabbed frame
        x = 20.0 * math.cos(crab) + 10.0 * math.sin(crab)
        y = -20.0 * math.sin(crab) + 10.0 * math.cos(crab)
        room.remember(0.1 * i, ((x, y), NONE), -40.0 + i, 0.0, crab)
    left_m, right_m = room.clearance_m(0.0, 0.0, 0.0)
    assert right_m < 0.5 and 9.9 < left_m < 10.1


def test_a_wall_far_ahead_leaves_both_turns_their_room_and_old_hits_are_forgotten():
    """A wall across the track 40 m ahead is beyond either arc (it reaches 17.2 m ahead);
    hits older than MEMORY_S are forgotten, and none remembered is no limit."""
    room = TurnRoom(10.0, BANK)
    assert room.clearance_m(0.0, 0.0, 0.0) == (math.inf, math.inf)
    for i in range(21):
        room.remember(0.0, ((40.0, -10.0 + i), NONE), 0.0, 0.0, 0.0)
    left_m, right_m = room.clearance_m(0.0, 0.0, 0.0)
    assert left_m == pytest.approx(right_m)
    assert 40.0 - 5.0 - room.radius_m - 0.1 < left_m < 40.0 - 5.0 - room.radius_m + 0.5
    room.remember(MEMORY_S + 0.01, (NONE, NONE), 0.0, 0.0, 0.0)
    assert room.clearance_m(0.0, 0.0, 0.0) == (math.inf, math.inf)


def _flown_in_wind(room: TurnRoom, wind_ne_mps: tuple[float, float], hit_ne_m) -> None:
    """4 s heading north at 10 m/s through the air to the origin, the GPS reading that plus
    the wind, one beam reporting a hit at `hit_ne_m` (in the level frame: x north, y east)."""
    velocity = (10.0 + wind_ne_mps[0], wind_ne_mps[1], 0.0)
    for i in range(41):
        t = 0.1 * i
        north, east = velocity[0] * (t - 4.0), velocity[1] * (t - 4.0)
        hit = (hit_ne_m[0] - north, hit_ne_m[1] - east)
        room.remember(t, (hit, NONE), north, east, 0.0, velocity)


def test_the_wind_estimate_is_the_gps_velocity_less_the_airspeed_along_the_heading():
    room = TurnRoom(10.0, BANK, track_wind=True)
    _flown_in_wind(room, (0.0, 5.0), (100.0, 100.0))
    assert room.wind_ne_mps == pytest.approx((0.0, 5.0))
    calm = TurnRoom(10.0, BANK)  # without track_wind the GPS velocity is not looked at
    _flown_in_wind(calm, (0.0, 5.0), (100.0, 100.0))
    assert calm.wind_ne_mps is None


def test_in_wind_the_turn_drifts_downwind_onto_a_wall_the_calm_arc_misses():
    """Heading north, a 5 m/s wind toward the east. A right turn reaches the eastward heading
    17.2 m ahead and 12.2 m right in the air mass after 2.4 s, by when the wind has carried it
    12.1 m further east: a wall point at (17.2 N, 26 E) is 1.7 m from that ground path, while
    the calm arc (at most 22.8 m east, at 11.1 m north) passes it 6.9 m off. The left turn
    drifts back east, under 5 m from where it started, and keeps its distance."""
    wall = (17.2, 26.0)
    windy = TurnRoom(10.0, BANK, track_wind=True)
    calm = TurnRoom(10.0, BANK)
    for room in (windy, calm):
        _flown_in_wind(room, (0.0, 5.0), wall)
    left_m, right_m = windy.clearance_m(0.0, 0.0, math.atan2(5.0, 10.0), 0.0)
    calm_left_m, calm_right_m = calm.clearance_m(0.0, 0.0, 0.0, 0.0)
    assert right_m < 2.5
    assert 6.0 < calm_right_m < 7.5
    assert left_m > 15.0 and calm_left_m > 15.0


def test_in_calm_air_the_drifted_path_is_the_arc():
    """No wind: the sampled air-mass path and the arc give the same clearances (to 0.2 m)."""
    for wall in ((17.2, 26.0), (20.0, -8.0), (5.0, 10.0), (40.0, 0.0)):
        windy, calm = TurnRoom(10.0, BANK, track_wind=True), TurnRoom(10.0, BANK)
        for room in (windy, calm):
            _flown_in_wind(room, (0.0, 0.0), wall)
        assert windy.wind_ne_mps == pytest.approx((0.0, 0.0))
        assert windy.clearance_m(0.0, 0.0, 0.0, 0.0) == pytest.approx(
            calm.clearance_m(0.0, 0.0, 0.0), abs=0.2
        )
