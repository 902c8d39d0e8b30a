"""Eqs. 2-5: body hit point, body->level, horizontal distance, ground rejection, saturation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim3d.controllers.conditioning import (
    LEFT,
    RIGHT,
    BeamConditioner,
    body_hit_point,
    body_to_level,
    horizontal_distance,
    is_ground_return,
    pid_input,
    saturate,
)
from sim3d.frames import body_to_ned_matrix

ALPHA = math.radians(40.0)
ranges = st.floats(0.1, 150.0)
angles = st.floats(-1.2, 1.2)  # up to ~69 deg of roll or pitch
sides = st.sampled_from([LEFT, RIGHT])


def test_eq2_body_hit_point_hand_computed():
    # alpha = 40 deg: cos(20 deg) = 0.9396926, sin(20 deg) = 0.3420201
    assert body_hit_point(50.0, ALPHA, RIGHT) == pytest.approx((46.984631, 17.101007, 0.0))
    assert body_hit_point(50.0, ALPHA, LEFT) == pytest.approx((46.984631, -17.101007, 0.0))


def test_depressed_beam_hit_point_hand_computed():
    # depression 15 deg: the point is 50 sin15 = 12.940952 m below the wing plane and its
    # in-plane part 50 cos15 = 48.296291 m splits as above (cos20, sin20).
    x_b, y_b, z_b = body_hit_point(50.0, ALPHA, RIGHT, math.radians(15.0))
    assert (x_b, y_b, z_b) == pytest.approx((45.383669, 16.518304, 12.940952), abs=1e-6)


def test_eq3_hand_computed():
    # roll 30 deg, pitch 10 deg, (x_b, y_b) = (10, 5):
    # x_h = 10 cos10 + 5 sin30 sin10 = 9.848078 + 0.434120; y_h = 5 cos30 = 4.330127;
    # z_h = -10 sin10 + 5 sin30 cos10 = -1.736482 + 2.462019
    x_h, y_h, z_h = body_to_level(10.0, 5.0, 0.0, math.radians(30.0), math.radians(10.0))
    assert (x_h, y_h, z_h) == pytest.approx((10.282198, 4.330127, 0.725537), abs=1e-6)
    assert horizontal_distance(3.0, 4.0) == 5.0


coords = st.floats(-100, 100)


@given(x_b=coords, y_b=coords, z_b=coords, roll=angles, pitch=angles)
def test_eq3_matches_the_project_frames_with_zero_yaw(x_b, y_b, z_b, roll, pitch):
    expected = body_to_ned_matrix(roll, pitch, 0.0) @ np.array([x_b, y_b, z_b])
    assert np.allclose(body_to_level(x_b, y_b, z_b, roll, pitch), expected, atol=1e-9)


@given(d=ranges, side=sides, roll=angles, pitch=angles)
def test_transform_preserves_beam_length(d, side, roll, pitch):
    point_b = body_hit_point(d, ALPHA, side, 0.3)
    assert math.hypot(*body_to_level(*point_b, roll, pitch)) == pytest.approx(d, rel=1e-12)


@given(d=ranges, side=sides)
def test_level_beam_stays_level(d, side):
    x_b, y_b, z_b = body_hit_point(d, ALPHA, side)
    x_h, y_h, z_h = body_to_level(x_b, y_b, z_b, 0.0, 0.0)
    assert (x_h, y_h, z_h) == (x_b, y_b, 0.0)


@given(d=ranges, roll=st.floats(0.01, 1.5))
def test_rolling_right_dips_the_right_beam_and_lifts_the_left(d, roll):
    assert body_to_level(*body_hit_point(d, ALPHA, RIGHT), roll, 0.0)[2] > 0.0
    assert body_to_level(*body_hit_point(d, ALPHA, LEFT), roll, 0.0)[2] < 0.0


@given(d=ranges, side=sides, pitch=st.floats(0.01, 1.5))
def test_pitching_up_lifts_both_beams(d, side, pitch):
    assert body_to_level(*body_hit_point(d, ALPHA, side), 0.0, pitch)[2] < 0.0


@given(d=ranges, side=sides, roll=angles, pitch=angles)
def test_horizontal_distance_never_exceeds_range(d, side, roll, pitch):
    x_h, y_h, _ = body_to_level(*body_hit_point(d, ALPHA, side), roll, pitch)
    assert horizontal_distance(x_h, y_h) <= d * (1.0 + 1e-12)


def test_ground_return():
    assert is_ground_return(29.0, 30.0, 2.0)
    assert not is_ground_return(27.0, 30.0, 2.0)
    assert not is_ground_return(29.0, math.nan, 2.0)  # unknown height rejects nothing


@pytest.mark.parametrize(
    ("d", "rate", "expected"),
    [
        (80.0, 3.0, (0.0, 0.0)),  # far, receding: ignored
        (80.0, -9.0, (0.0, -9.0)),  # far, closing: rate only
        (30.0, 2.0, (-20.0, 0.0)),  # near, receding: error only
        (30.0, -4.0, (-20.0, -4.0)),  # near, closing: both
    ],
)
def test_eq5_saturation_four_cases(d, rate, expected):
    assert saturate(d, rate, 50.0) == expected


def test_saturation_deadband_and_pid_input():
    assert saturate(80.0, -0.3, 50.0, rate_deadband_mps=0.5) == (0.0, 0.0)
    assert saturate(80.0, -0.7, 50.0, rate_deadband_mps=0.5) == (0.0, -0.7)
    assert pid_input(-20.0, -4.0, 1.0) == -24.0
    assert pid_input(-20.0, -4.0, 0.5) == -22.0


def make(side=RIGHT, **kw):
    return BeamConditioner(side, ALPHA, 50.0, 1.0, 2.0, **kw)


def test_conditioner_level_wall_near_and_closing():
    _, _, z_h, d_ned, ground, obst, rate, e, u = make().condition(40.0, -9.0, 0.0, 0.0, 30.0, 0.02)
    assert (z_h, ground, d_ned, obst) == (0.0, False, 40.0, 40.0)
    assert (rate, e, u) == (pytest.approx(-9.0), pytest.approx(-10.0), pytest.approx(-19.0))


def test_depressed_beam_sees_a_low_roof_as_an_obstacle_and_the_street_as_ground():
    dep = math.radians(20.0)
    beam = make(depression_rad=dep)
    # A roof 10 m below a level aircraft: range 10 / sin(20 deg) = 29.2 m, 27.5 m ahead.
    _, _, z_h, d_ned, ground, obst, *_ = beam.condition(10.0 / math.sin(dep), 0.0, 0, 0, 30, 0.02)
    assert z_h == pytest.approx(10.0) and not ground
    assert d_ned == obst == pytest.approx(10.0 / math.tan(dep))
    # The street 30 m below (87.7 m along the beam) is ground.
    out = beam.condition(30.0 / math.sin(dep), 0.0, 0.0, 0.0, 30.0, 0.02)
    assert out[4] and out[5] == math.inf


def test_conditioner_no_obstacle_gives_zero_input():
    out = make().condition(math.inf, 0.0, 0.3, 0.0, 30.0, 0.02)
    assert out[5] == math.inf and out[-1] == 0.0 and not out[4]


def test_conditioner_rejects_ground_in_a_banked_turn():
    roll = math.radians(45.0)  # the right beam dips: at 90 m it is 21.8 m below the aircraft
    out = make().condition(90.0, -5.0, roll, 0.0, 22.0, 0.02)
    assert out[2] == pytest.approx(90.0 * math.sin(ALPHA / 2) * math.sin(roll))
    assert out[4] and out[5] == math.inf and out[-1] == 0.0
    # the 2D simplification has no z, so it takes the street for a wall
    assert not make().condition(90.0, -5.0, roll, 0.0, 30.0, 0.02)[4]  # higher: not ground
    out2d = make(transform_enabled=False).condition(90.0, -5.0, roll, 0.0, 22.0, 0.02)
    assert not out2d[4] and out2d[3] == 90.0 and out2d[-1] == pytest.approx(-5.0)


def test_attitude_rate_term_is_the_rate_of_the_horizontal_distance():
    c = make(attitude_rate_term=True)
    c.condition(40.0, 0.0, 0.0, 0.0, 30.0, 0.02)
    out = c.condition(40.0, 0.0, 0.2, 0.0, 30.0, 0.02)  # rolled 0.2 rad in 20 ms
    assert out[6] == pytest.approx((out[3] - 40.0) / 0.02)
    off = make(attitude_rate_term=False)
    off.condition(40.0, 0.0, 0.0, 0.0, 30.0, 0.02)
    assert off.condition(40.0, 0.0, 0.2, 0.0, 30.0, 0.02)[6] == 0.0


# --- the roof variant (controller.roof_margin_m) ------------------------------------------------

DEP = math.radians(25.0)  # robust_3d's tilt
DT = 0.02  # the 50 Hz control tick


def _depth_per_range(side: int, roll_rad: float) -> float:
    """The level-frame depth per metre of range of a 25-degree beam at this roll."""
    x_b, y_b, z_b = body_hit_point(1.0, ALPHA, side, DEP)
    return body_to_level(x_b, y_b, z_b, roll_rad, 0.0)[2]


def _fly_over(beam, depth_at, roll_at, ticks: int = 60):
    """Feed `ticks` ticks of a surface whose hit depth below the aircraft is depth_at(t), the
    aircraft rolling roll_at(t); the range is what the beam reads at that depth and roll."""
    outs, roofs, r_prev = [], [], None
    for i in range(ticks):
        t = i * DT
        roll = roll_at(t)
        r = depth_at(t) / _depth_per_range(beam.side, roll)
        rate = 0.0 if r_prev is None else (r - r_prev) / DT  # the filter's range rate
        outs.append(beam.condition(r, rate, roll, 0.0, 30.0, DT, raw_range_m=r))
        roofs.append(beam.roof)
        r_prev = r
    return outs, roofs


def test_a_roof_below_stays_where_a_level_beam_meets_it_however_the_roll_moves_its_hit():
    """A flat roof 12.4 m below (grid_a run 190 of the calm sweep): rolling +-30 deg swings
    the right beam's hit between 20 and 46 m ahead, a phantom wall that moves with the roll.
    With the roof variant, once its depth has held for ROOF_WINDOW_S (25 ticks), the roof is
    an obstacle 12.4 / tan(25 deg) = 26.6 m ahead, not closing, whatever the roll."""
    roll_at = lambda t: math.radians(30.0) * math.sin(2.0 * math.pi * t)  # noqa: E731
    on = make(depression_rad=DEP, roof_margin_m=5.0)
    outs, roofs = _fly_over(on, lambda t: 12.4, roll_at)
    horizontal = [o[3] for o in outs]
    assert max(horizontal) - min(horizontal) > 20.0  # the phantom's swing
    assert not any(roofs[:24]) and all(roofs[24:])  # the window fills on the 25th tick
    level_m = 12.4 / math.tan(DEP)
    for o in outs[24:]:
        assert o[5] == pytest.approx(level_m) and o[6] == 0.0 and not o[4]
        assert o[7] == pytest.approx(level_m - 50.0) and o[8] == pytest.approx(level_m - 50.0)
    off = make(depression_rad=DEP)
    outs, roofs = _fly_over(off, lambda t: 12.4, roll_at)
    assert not any(roofs) and [o[5] for o in outs] == horizontal  # the paper's law: the phantom


@pytest.mark.parametrize(("closing_mps", "roof"), [(10.0, False), (3.0, False), (2.0, True)])
def test_a_wall_that_closes_moves_its_hit_depth_and_stays_an_obstacle(closing_mps, roof):
    """A wall met at 40 m, level flight: the hit depth is h tan(25 deg), 18.7 m falling at
    0.466 m per metre closed. Closing at 3 m/s or more it falls by more than ROOF_TOL_M in
    ROOF_WINDOW_S: an obstacle. At 2 m/s (a wall 11.5 deg off the track) it passes as a
    roof (not closing) until it is within 5 m of the aircraft's level."""
    beam = make(depression_rad=DEP, roof_margin_m=5.0)
    outs, roofs = _fly_over(beam, lambda t: (40.0 - closing_mps * t) * math.tan(DEP), lambda t: 0.0)
    assert all(roofs[24:]) is roof and not any(roofs[24:]) is not roof
    assert all((o[6] == 0.0) is roof for o in outs[24:])  # a roof does not close


def test_a_roof_nearer_than_the_margin_is_a_plain_obstacle():
    """4 m below with a 5 m margin: not safely below, an obstacle at its hit as ever."""
    beam = make(depression_rad=DEP, roof_margin_m=5.0)
    outs, roofs = _fly_over(beam, lambda t: 4.0, lambda t: 0.0)
    assert not any(roofs) and all(o[5] == o[3] for o in outs)


def test_a_return_lost_in_the_window_is_no_roof():
    """A pulse with no return (NaN) in the last ROOF_WINDOW_S: the depth is not known to hold."""
    beam = make(depression_rad=DEP, roof_margin_m=5.0)
    r = 12.4 / _depth_per_range(RIGHT, 0.0)
    for i in range(40):
        raw = math.nan if i == 30 else r
        beam.condition(r, 0.0, 0.0, 0.0, 30.0, DT, raw_range_m=raw)
        assert beam.roof is (24 <= i < 30)


def test_with_a_minimum_swing_only_a_hit_the_bank_moves_is_a_roof():
    """roof_min_swing_m = 2: the rolling roof (its hit swings 20-46 m) is a roof; the same roof
    under a steady aircraft, or a side wall the beam slides along, holds its horizontal
    distance too, and stays an obstacle at its hit."""
    roll_at = lambda t: math.radians(30.0) * math.sin(2.0 * math.pi * t)  # noqa: E731
    beam = make(depression_rad=DEP, roof_margin_m=5.0, roof_min_swing_m=2.0)
    _, roofs = _fly_over(beam, lambda t: 12.4, roll_at)
    assert all(roofs[24:])
    steady = make(depression_rad=DEP, roof_margin_m=5.0, roof_min_swing_m=2.0)
    outs, roofs = _fly_over(steady, lambda t: 12.4, lambda t: 0.0)
    assert not any(roofs) and all(o[5] == o[3] for o in outs)


def test_a_roof_not_nearer_than_its_hit_moves_out_with_a_raised_beam_never_in():
    """roof_not_nearer_than_hit: the rolling roof of the test above is counted at its 26.6 m
    level-beam distance while the roll lowers the right beam (its hit nearer, 20 m at 30 deg
    right), and at the hit itself while the roll raises it (up to 46 m at 30 deg left): a bank
    away from a roof lets it recede, a bank toward it never pulls it in; still not closing."""
    roll_at = lambda t: math.radians(30.0) * math.sin(2.0 * math.pi * t)  # noqa: E731
    beam = make(depression_rad=DEP, roof_margin_m=5.0, roof_not_nearer_than_hit=True)
    outs, roofs = _fly_over(beam, lambda t: 12.4, roll_at)
    level_m = 12.4 / math.tan(DEP)
    assert all(roofs[24:])
    counted = [(o[3], o[5]) for o in outs[24:]]
    assert all(obstacle == pytest.approx(max(level_m, hit)) for hit, obstacle in counted)
    assert any(hit < level_m - 3.0 for hit, _ in counted)  # lowered: held at the level distance
    assert max(obstacle for _, obstacle in counted) > level_m + 15.0  # raised: out with the hit
    assert all(o[6] == 0.0 for o in outs[24:])


@pytest.mark.parametrize(("d_safe_m", "at_hit"), [(25.0, True), (50.0, False)])
def test_a_roof_keeps_its_level_distance_in_a_street_wide_enough_for_full_bank(d_safe_m, at_hit):
    """roof_at_hit_below_d_safe_m = 45: the rolling roof counts at max(level, hit) while D_safe
    is a 20 m street's 25 m, and at its level-beam distance alone at the paper's 50 m."""
    roll_at = lambda t: math.radians(30.0) * math.sin(2.0 * math.pi * t)  # noqa: E731
    beam = make(
        depression_rad=DEP, roof_margin_m=5.0, roof_not_nearer_than_hit=True,
        roof_at_hit_below_d_safe_m=45.0,
    )  # fmt: skip
    beam.d_safe_m = d_safe_m  # what the street estimator sets each tick
    outs, _ = _fly_over(beam, lambda t: 12.4, roll_at)
    level_m = 12.4 / math.tan(DEP)
    counted = [(o[3], o[5]) for o in outs[24:]]
    expected = [max(level_m, hit) if at_hit else level_m for hit, _ in counted]
    assert [obstacle for _, obstacle in counted] == pytest.approx(expected)


def test_the_roof_threshold_rejects_nonsense():
    from sim3d.controllers.config import GuidanceConfig

    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="roof_at_hit_below_d_safe_m"):
            GuidanceConfig(roof_at_hit_below_d_safe_m=bad)
