"""D_safe that follows the street (controllers/street.py): the wall traces and the width."""

from __future__ import annotations

import math

import pytest

from sim3d.controllers.street import (
    FOLLOW_TAU_S,
    SIDE_HOLD_S,
    StreetSafeDistance,
    wall_trace,
)

ALPHA = math.radians(40.0)
DT = 0.02  # the control tick


def test_a_straight_trace_gives_its_direction_and_a_scattered_or_short_one_none():
    along_east = [(0.0, 5.0 + 0.01 * (i % 3), 0.3 * i) for i in range(20)]  # 5.7 m, straight
    direction, mn, me = wall_trace(along_east)
    assert math.remainder(direction - math.pi / 2, math.pi) == pytest.approx(0.0, abs=0.01)
    assert (mn, me) == pytest.approx((5.01, 2.85), abs=0.01)
    zigzag = [(0.0, 5.0 + (2.0 if i % 2 else 0.0), 0.3 * i) for i in range(20)]
    assert wall_trace(zigzag) is None  # 1 m RMS off any line: not a wall
    assert wall_trace(along_east[:5]) is None  # too few hits
    assert wall_trace([(0.0, 5.0, 0.1 * i) for i in range(20)]) is None  # 1.9 m: too short


def _fly_street(
    street: StreetSafeDistance,
    west_m: float,
    east_m: float,
    seconds: float,
    yaw_deg: float = 0.0,
    t0_s: float = 0.0,
    across_m: float | None = None,
) -> float:
    """Fly north at 10 m/s between walls at east = west_m and east_m, the nose `yaw_deg` off
    the street; each beam reads where it meets its wall (or, `across_m`: a wall across the
    street at that north, both beams on it). Returns the last D_safe."""
    half_v = 0.5 * ALPHA
    heading = math.radians(yaw_deg)
    d_safe = street.value_m
    for i in range(round(seconds / DT)):
        t = t0_s + i * DT
        north = 10.0 * t
        hits = []
        for side, wall_east in ((-1, west_m), (1, east_m)):
            az = heading + side * half_v  # beam azimuth from north
            side_wall_m = wall_east / math.sin(az)  # horizontal range to the side wall
            r = side_wall_m if across_m is None else (across_m - north) / math.cos(az)
            x, y = r * math.cos(az - heading), r * math.sin(az - heading)  # level frame
            hits.append((x, y))
        d_safe = street.update(t, tuple(hits), north, 0.0, heading, 0.0, DT)
    return d_safe


@pytest.mark.parametrize(
    "west_m, east_m, yaw_deg",
    [(-13.5, 13.5, 0.0), (-9.0, 18.0, 0.0), (-13.5, 13.5, 8.0), (-18.0, 9.0, -8.0)],
)
def test_a_27_m_street_gives_the_same_d_safe_wherever_in_it_and_whichever_way_the_nose(
    west_m, east_m, yaw_deg
):
    """27 m between the walls: D_safe = 0.86 x 27 / (2 sin 20 deg) = 33.9 m, on the centre
    line, 4.5 m off it, and with the nose 8 degrees off the street."""
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    d_safe = _fly_street(street, west_m, east_m, seconds=10 * FOLLOW_TAU_S)
    assert street.width_m == pytest.approx(27.0, abs=0.05)
    assert d_safe == pytest.approx(0.86 * 27.0 / (2.0 * math.sin(0.5 * ALPHA)), abs=0.1)


def test_a_wide_street_keeps_the_configured_d_safe_and_the_floor_holds_in_a_narrow_one():
    wide = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    assert _fly_street(wide, -20.0, 20.0, seconds=5.0) == pytest.approx(50.0)  # 40 m: 50.3
    alley = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    assert _fly_street(alley, -6.0, 6.0, seconds=5.0) == pytest.approx(25.0, abs=0.01)


def test_a_wall_across_the_path_says_nothing_about_the_width():
    """Both beams on a wall across the street, 60 m ahead and closing: no side wall, so D_safe
    stays the configured one (a wall ahead is avoided at the full D_safe)."""
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    assert _fly_street(street, 0.0, 0.0, seconds=3.0, across_m=60.0) == 50.0
    assert street.width_m == math.inf


def test_d_safe_holds_across_a_junction_then_relaxes_back_in_open_ground():
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    narrow = _fly_street(street, -13.5, 13.5, seconds=5.0)
    # No returns: the junction (held for SIDE_HOLD_S), then open ground.
    t = 5.0
    for i in range(round(SIDE_HOLD_S / DT) - 1):
        held = street.update(t + i * DT, ((math.inf,) * 2,) * 2, 50.0 + i * 0.2, 0.0, 0.0, 0.0, DT)
    assert held == pytest.approx(narrow, abs=0.01)
    t += SIDE_HOLD_S
    for i in range(round(30.0 / DT)):
        relaxed = street.update(t + i * DT, ((math.inf,) * 2,) * 2, 0.0, 0.0, 0.0, 0.0, DT)
    assert relaxed == pytest.approx(50.0, abs=0.1)


def test_side_room_is_the_distance_to_each_traced_side_wall_while_it_is_held():
    """Walls 9 m west and 18 m east: each side's room is its wall's distance from where the
    aircraft is now (moved 4 m east: 13 and 14 m); unknown (inf) after SIDE_HOLD_S without a
    side-wall trace, and before any."""
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    assert street.side_room_m(0.0, 0.0, 0.0) == (math.inf, math.inf)
    _fly_street(street, -9.0, 18.0, seconds=3.0)
    t = 3.0 - DT
    assert street.side_room_m(t, 30.0, 0.0) == pytest.approx((9.0, 18.0), abs=0.05)
    assert street.side_room_m(t, 30.0, 4.0) == pytest.approx((13.0, 14.0), abs=0.05)
    assert street.side_room_m(t + SIDE_HOLD_S + DT, 30.0, 0.0) == (math.inf, math.inf)


def test_reset_forgets_the_street():
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    _fly_street(street, -13.5, 13.5, seconds=5.0)
    street.reset()
    assert street.value_m == 50.0 and street.width_m == math.inf
    assert _fly_street(street, -13.5, 13.5, seconds=0.1, t0_s=100.0) == 50.0  # no trace yet


def test_a_floor_above_d_safe_is_refused():
    with pytest.raises(ValueError, match="d_safe_street_floor_m = 60"):
        StreetSafeDistance(50.0, 0.86, 60.0, ALPHA)


def test_a_long_straight_wall_at_45_degrees_to_the_track_is_not_a_side_wall():
    """The left beam slides along a wall at 45 degrees to the track (a straight, long trace),
    the right beam along a true side wall: the left side stays unknown, so does the width."""
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    for i in range(round(3.0 / DT)):
        t = i * DT
        north = 10.0 * t
        left_hit_ne = (north + 30.0, -(north + 30.0) + 2.0 * north)  # on east = north - 2 t v
        right_hit_ne = (north + 37.1, 13.5)
        hits = tuple((n - north, e) for n, e in (left_hit_ne, right_hit_ne))  # heading north
        street.update(t, hits, north, 0.0, 0.0, 0.0, DT)
    assert street.width_m == math.inf and street.value_m == 50.0


def test_a_wall_at_a_shallow_angle_ahead_is_not_half_a_street():
    """The right beam slides along a wall 12 degrees off the track that closes in on it (20 m
    to the right at the start, its line meets the track 94 m on), the left along a true side
    wall 14 m away: the two are not parallel, so no width (without the rule: about 30 m, and
    a D_safe of about 38 m, falling)."""
    street = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    slope = math.tan(math.radians(12.0))
    for i in range(round(3.0 / DT)):
        t = i * DT
        north = 10.0 * t
        ahead = 37.0  # both hits 37 m ahead of the aircraft
        right_east = 20.0 - slope * (north + ahead)  # a wall converging from the right
        hits = ((ahead, -14.0), (ahead, right_east))
        street.update(t, hits, north, 0.0, 0.0, 0.0, DT)
    assert street.width_m == math.inf and street.value_m == 50.0


def test_a_minimum_share_keeps_out_a_side_the_aircraft_almost_touches():
    """Walls 2 m to the left and 13.5 m to the right, parallel: a 15.5 m street and D_safe at
    the floor; with min_side_m = 4 no side nearer than 4 m makes a street, and D_safe stays."""
    plain = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA)
    assert _fly_street(plain, -2.0, 13.5, seconds=5.0) == pytest.approx(25.0, abs=0.01)
    guarded = StreetSafeDistance(50.0, 0.86, 25.0, ALPHA, min_side_m=4.0)
    assert _fly_street(guarded, -2.0, 13.5, seconds=5.0) == 50.0
    assert _fly_street(StreetSafeDistance(50.0, 0.86, 25.0, ALPHA, 4.0), -13.5, 13.5, 5.0) < 35.0
