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
