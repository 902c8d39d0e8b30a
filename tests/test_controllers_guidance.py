"""The composed law: signs, modes, no-obstacle, ground, K = 0, determinism, a closed loop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim3d.controllers.config import FilterConfig, GuidanceConfig
from sim3d.controllers.guidance import GuidanceLaw, GuidanceOutput
from sim3d.controllers.laws import PAPER
from sim3d.controllers.logic import LogicMode
from sim3d.frames import body_to_ned_matrix

DT_PULSE = 0.002
K = 10  # pulses per 50 Hz tick
DT = K * DT_PULSE
FAR_WP = [[5000.0, 0.0]]


def run(law, left_m, right_m, n=50, roll=0.0, pitch=0.0, agl=30.0, heading=0.0, t0=0.0):
    """n ticks at constant ranges (NaN = no return); the last output."""
    out = None
    for i in range(n):
        times = t0 + (i * K + np.arange(K)) * DT_PULSE
        ranges = np.column_stack([np.full(K, left_m), np.full(K, right_m)])
        out = law.step(times, ranges, roll, pitch, np.array([0.0, 0.0, -agl]), heading, agl, DT)
    return out


def test_wall_on_the_left_rolls_right():
    out = run(GuidanceLaw(PAPER, FAR_WP), 30.0, math.nan)
    assert out.mode == LogicMode.LEFT and out.roll_cmd_rad > 0.0
    assert out.left.obstacle_m == pytest.approx(30.0) and out.left.error_m == pytest.approx(-20.0)
    assert out.left.pid_output_rad == pytest.approx(0.02 * 20.0)
    assert out.right.filtered_range_m == math.inf and out.right.pid_output_rad == 0.0


def test_wall_on_the_right_rolls_left():
    out = run(GuidanceLaw(PAPER, FAR_WP), math.nan, 30.0)
    assert out.mode == LogicMode.RIGHT and out.roll_cmd_rad == pytest.approx(-0.4)


def test_symmetric_canyon_centres():
    out = run(GuidanceLaw(PAPER, FAR_WP), 30.0, 30.0)
    assert out.mode == LogicMode.BOTH_SUM and out.roll_cmd_rad == pytest.approx(0.0, abs=1e-9)


def test_nearest_policy_follows_the_nearer_wall():
    cfg = dataclasses.replace(PAPER, logic_policy="nearest")
    out = run(GuidanceLaw(cfg, FAR_WP), 25.0, 40.0)
    assert out.mode == LogicMode.NEAREST_LEFT and out.roll_cmd_rad == pytest.approx(0.5)


def test_no_obstacle_flies_the_autopilot():
    law = GuidanceLaw(PAPER, [[0.0, 1000.0]])  # due east, heading north: turn right
    out = run(law, math.nan, 80.0)  # a far, constant wall: no threat either
    assert out.mode == LogicMode.AUTOPILOT
    assert out.roll_cmd_rad == out.phi_ap_rad == pytest.approx(PAPER.bank_limit_rad)


def test_ground_return_in_a_bank_is_not_an_obstacle():
    roll = math.radians(30.0)
    # the right beam dips; a hit 90 m along it lies 90 sin20 sin30 = 15.4 m below: the street
    out = run(GuidanceLaw(PAPER, FAR_WP), math.nan, 90.0 * 0.999, roll=roll, agl=15.0)
    assert out.right.ground and out.right.obstacle_m == math.inf and out.mode != LogicMode.RIGHT


def test_dropout_tick_with_no_pulses_then_loss_of_track():
    law = GuidanceLaw(PAPER, FAR_WP)
    run(law, 30.0, math.nan)
    pos = np.zeros(3)
    empty_t, empty_r = np.zeros(0), np.zeros((0, 2))
    out = law.step(empty_t, empty_r, 0.0, 0.0, pos, 0.0, 30.0, DT)
    assert out.left.filtered_range_m == pytest.approx(30.0)
    for _ in range(10):  # 0.2 s > coast timeout
        out = law.step(empty_t, empty_r, 0.0, 0.0, pos, 0.0, 30.0, DT)
    assert out.left.filtered_range_m == math.inf and out.mode == LogicMode.AUTOPILOT


def test_mission_complete_and_bad_shapes():
    law = GuidanceLaw(PAPER, [[5.0, 0.0]])
    out = run(law, math.nan, math.nan, n=1)
    assert out.mission_complete and out.waypoint_index == 1 and out.phi_ap_rad == 0.0
    with pytest.raises(ValueError, match="ranges_m shape"):
        law.step(np.zeros(3), np.zeros((3,)), 0.0, 0.0, np.zeros(3), 0.0, 30.0, DT)


def _flatten(out: GuidanceOutput) -> list:
    return list(dataclasses.astuple(out))


@pytest.mark.parametrize("filtering", [True, False])
def test_determinism_and_reset(filtering):
    cfg = dataclasses.replace(PAPER, filtering_enabled=filtering)
    rng = np.random.default_rng(11)
    ticks = []
    for i in range(100):
        times = (i * K + np.arange(K)) * DT_PULSE
        r = rng.uniform(5.0, 100.0, (K, 2))
        r[rng.random((K, 2)) < 0.2] = np.nan
        att = rng.uniform(-0.5, 0.5, 3)
        ticks.append((times, r, att[0], att[1], rng.uniform(-500, 500, 3), att[2], 30.0, DT))
    a, b = GuidanceLaw(cfg, [[300.0, 200.0]]), GuidanceLaw(cfg, [[300.0, 200.0]])
    outs_a = [_flatten(a.step(*t)) for t in ticks]
    outs_b = [_flatten(b.step(*t)) for t in ticks]
    b.reset()
    outs_c = [_flatten(b.step(*t)) for t in ticks]
    assert repr(outs_a) == repr(outs_b) == repr(outs_c)  # repr: NaN equals NaN, bit for bit
    assert all(type(v) is float for v in outs_a[-1][:1] + outs_a[-1][2:3])


def _ray_range(pos_ned, direction_ned, wall_east_m, max_m=100.0):
    """Range along a ray to the wall plane east = wall_east_m or the ground (z = 0); NaN if none."""
    hits = []
    if direction_ned[1] < 0.0:
        hits.append((wall_east_m - pos_ned[1]) / direction_ned[1])
    if direction_ned[2] > 0.0:
        hits.append(-pos_ned[2] / direction_ned[2])
    d = min(hits, default=math.inf)
    return d if d <= max_m else math.nan


LOWPASS = dataclasses.replace(PAPER, filter=FilterConfig(kind="lowpass"))


@pytest.mark.parametrize("cfg", [PAPER, LOWPASS])
def test_closed_loop_keeps_off_a_wall_on_the_left(cfg: GuidanceConfig):
    """Paper eq. 7 kinematics, 3D rays: start 10 m right of a wall, fly 600 m north."""
    law = GuidanceLaw(cfg, [[600.0, 0.0]])
    pos, psi, phi, v, g = np.array([0.0, 0.0, -30.0]), 0.0, 0.0, 10.0, 9.81
    half = math.radians(cfg.alpha_deg) / 2
    beams = [np.array([math.cos(half), s * math.sin(half), 0.0]) for s in (-1.0, 1.0)]
    wall_east, t, min_gap, out = -10.0, 0.0, math.inf, None
    for _ in range(3000):  # 60 s
        times = t + np.arange(1, K + 1) * DT_PULSE
        rot = body_to_ned_matrix(phi, 0.0, psi)
        ranges = np.array([[_ray_range(pos, rot @ b, wall_east) for b in beams]] * K)
        out = law.step(times, ranges, phi, 0.0, pos, psi, -pos[2], DT)
        for _ in range(4):  # integrate eq. 7 at 200 Hz
            h = DT / 4
            phi += h * 10.0 * (out.roll_cmd_rad - phi)
            psi += h * g / v * math.tan(phi)
            pos = pos + h * v * np.array([math.cos(psi), math.sin(psi), 0.0])
        t += DT
        min_gap = min(min_gap, pos[1] - wall_east)
        if out.mission_complete:
            break
    assert out.mission_complete
    assert min_gap > 8.0


# --- the variants the default preset relies on (docs/variants.md), through the composed law ---


def run_closing(law, left0_m, right0_m, rate_mps, n, t0=0.0, agl=30.0):
    """n ticks with both ranges closing at rate_mps (m/s along the beam); the last output."""
    out = None
    for i in range(n):
        times = t0 + (i * K + np.arange(K)) * DT_PULSE
        ranges = np.column_stack([left0_m + rate_mps * times, right0_m + rate_mps * times])
        out = law.step(times, ranges, 0.0, 0.0, np.array([0.0, 0.0, -agl]), 0.0, agl, DT)
    return out


def test_robust_3d_commits_away_from_the_nearer_wall_of_a_dead_end():
    """A dead end, both walls closing, the left one nearer: the default preset turns right
    (positive roll) and says so (COMMIT_RIGHT); mirrored, it turns left."""
    from sim3d.controllers.laws import preset

    out = run_closing(GuidanceLaw(preset("robust_3d"), FAR_WP), 32.0, 44.0, -8.0, 25)
    assert out.left.obstacle_m < out.right.obstacle_m < 50.0  # both inside D_safe
    assert out.mode == LogicMode.COMMIT_RIGHT and out.roll_cmd_rad > 0.1
    out = run_closing(GuidanceLaw(preset("robust_3d"), FAR_WP), 44.0, 32.0, -8.0, 25)
    assert out.mode == LogicMode.COMMIT_LEFT and out.roll_cmd_rad < -0.1


def test_the_rate_horizon_ignores_a_far_wall_closing_and_keeps_a_near_one():
    """rate_horizon_m = 30 (robust, robust_3d): inside D_safe but beyond 30 m, the PID sees the
    distance error only; nearer, the error plus the closing rate (the paper: both, at any
    range, so a wall far ahead woke both PIDs at once)."""
    from sim3d.controllers.laws import preset

    law = GuidanceLaw(preset("robust"), FAR_WP)
    far = run_closing(law, 45.0, math.nan, -6.0, 20).left  # 45 m -> 42.6 m, closing
    assert far.approach_rate_mps == pytest.approx(-6.0, abs=0.5)
    assert 30.0 < far.obstacle_m < 50.0
    assert far.pid_input_m == pytest.approx(far.error_m)  # no rate term
    law = GuidanceLaw(preset("robust"), FAR_WP)
    near = run_closing(law, 28.0, math.nan, -6.0, 20).left
    assert near.obstacle_m < 30.0
    assert near.pid_input_m == pytest.approx(near.error_m + near.approach_rate_mps, abs=0.01)
    paper = run_closing(GuidanceLaw(PAPER, FAR_WP), 45.0, math.nan, -6.0, 20).left
    assert paper.pid_input_m < paper.error_m - 5.0  # the paper keeps the rate at 43 m


def test_govern_return_flies_wings_level_for_the_return_delay_after_an_avoidance():
    """`GuidanceLaw._govern_return`: robust's return_delay_s = 2. Once the wall on the left is
    gone, the autopilot (which wants a right turn to the east) is held at 0 roll for 2 s,
    then flies; with no delay (robust_3d) it flies at once."""
    from sim3d.controllers.laws import preset

    east = [[0.0, 3000.0]]

    def after_the_wall(cfg):
        law = GuidanceLaw(cfg, east)
        run(law, 25.0, math.nan, n=25)  # 0.5 s avoiding a wall on the left
        rolls, t0 = [], 25 * DT
        for i in range(150):  # then 3 s with nothing in sight
            out = run(law, math.nan, math.nan, n=1, t0=t0 + i * DT)
            rolls.append((round((i + 1) * DT, 6), out.roll_cmd_rad, out.mode))
        return rolls

    held = after_the_wall(preset("robust"))
    # The filter coasts 0.1 s on the lost wall; 2 s after the PID's last output the hold ends.
    last = max(t for t, _, mode in held if mode != LogicMode.AUTOPILOT)
    assert 0.05 < last < 0.2
    assert all(roll == 0.0 for t, roll, _ in held if last < t <= last + 2.0 - DT)
    assert all(roll > 0.3 for t, roll, _ in held if t >= last + 2.0 + DT)
    at_once = after_the_wall(preset("robust_3d"))
    assert all(roll > 0.3 for t, roll, mode in at_once if mode == LogicMode.AUTOPILOT)


def test_govern_return_limits_the_autopilots_roll_rate():
    cfg = dataclasses.replace(PAPER, autopilot_roll_rate_radps=0.5)
    law = GuidanceLaw(cfg, [[0.0, 3000.0]])
    rolls = [run(law, math.nan, math.nan, n=1, t0=i * DT).roll_cmd_rad for i in range(80)]
    steps = np.diff([0.0, *rolls])
    assert np.max(np.abs(steps)) == pytest.approx(0.5 * DT)  # ramps at the limit ...
    assert rolls[-1] == pytest.approx(PAPER.bank_limit_rad)  # ... to the autopilot's roll


def test_d_safe_grows_to_the_turn_radii_asked_for():
    """d_safe_turn_radii = 3 at 10 m/s and a 30 deg bank: 3 x 17.66 m = 53.0 m > 50 m; a wall
    at 51.5 m is then an obstacle, and is none with the paper's fixed 50 m."""
    cfg = dataclasses.replace(PAPER, d_safe_turn_radii=3.0)
    assert cfg.effective_d_safe_m == pytest.approx(
        3 * 10.0**2 / (9.80665 * math.tan(PAPER.bank_limit_rad))
    )
    grown = run(GuidanceLaw(cfg, FAR_WP), 51.5, math.nan).left
    assert grown.error_m == pytest.approx(51.5 - cfg.effective_d_safe_m, abs=0.05)
    assert grown.pid_output_rad > 0.0
    fixed = run(GuidanceLaw(PAPER, FAR_WP), 51.5, math.nan).left
    assert fixed.error_m == 0.0 and fixed.pid_output_rad == 0.0
    small = dataclasses.replace(PAPER, d_safe_turn_radii=1.0)  # 17.7 m < 50 m: no change
    assert small.effective_d_safe_m == 50.0


def test_track_navigation_steers_the_course_not_the_crabbed_nose():
    # Waypoint due north, nose due north, but a crosswind from the west carries the aircraft
    # north-east (course 30 deg). Heading steering sees no error; track steering turns left.
    wp = [[1000.0, 0.0]]
    vel = np.array([10.0 * math.cos(math.radians(30)), 10.0 * math.sin(math.radians(30)), 0.0])
    args = ([], np.empty((0, 2)), 0.0, 0.0, [0.0, 0.0, -30.0], 0.0, 30.0, DT)
    by_heading = GuidanceLaw(PAPER, wp).step(*args, vel)
    assert by_heading.phi_ap_rad == pytest.approx(0.0, abs=1e-12)
    track = dataclasses.replace(PAPER, track_navigation=True)
    by_track = GuidanceLaw(track, wp).step(*args, vel)
    assert by_track.phi_ap_rad < -0.1  # left, toward the waypoint's bearing
    # Hovering over the ground (no course), or no GPS velocity: the heading, as the paper.
    still = GuidanceLaw(track, wp).step(*args, np.array([0.5, 0.5, 0.0]))
    blind = GuidanceLaw(track, wp).step(*args)
    assert still.phi_ap_rad == blind.phi_ap_rad == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("closing_only_m", [0.0, 35.0])
def test_closing_only_ignores_a_street_side_that_does_not_close(closing_only_m):
    """A wall 45 m along the left beam that stays there (a street's side, flown parallel): an
    obstacle for the paper's law; with closing_only_m = 35 no threat. Closing at 8 m/s, or
    nearer than 35 m, it counts either way."""
    cfg = dataclasses.replace(PAPER, closing_only_m=closing_only_m)
    side = run(GuidanceLaw(cfg, FAR_WP), 45.0, math.nan)
    assert side.left.obstacle_m == pytest.approx(45.0)
    if closing_only_m:
        assert side.left.error_m == 0.0 and side.mode == LogicMode.AUTOPILOT
    else:
        assert side.left.error_m == pytest.approx(-5.0) and side.mode == LogicMode.LEFT
    closing = run_closing(GuidanceLaw(cfg, FAR_WP), 60.0, math.nan, -8.0, 70)
    assert closing.left.obstacle_m < 50.0 and closing.mode == LogicMode.LEFT
    near = run(GuidanceLaw(cfg, FAR_WP), 30.0, math.nan)
    assert near.left.error_m == pytest.approx(-20.0) and near.mode == LogicMode.LEFT


def test_d_safe_follows_a_narrow_street_so_its_side_walls_are_not_obstacles_on_the_centre():
    """Flying north down the centre of a 27 m street, each level beam meets its wall at
    13.5 / sin 20 deg = 39.5 m: inside the paper's 50 m, so both PIDs act all the way; with
    d_safe_street_fraction 0.86 D_safe comes down to 0.86 x 39.5 = 33.9 m, and the walls give
    no error."""

    def fly_street(cfg):
        law, wall_m = GuidanceLaw(cfg, FAR_WP), 13.5 / math.sin(math.radians(20.0))
        rng = np.random.default_rng(0)  # the device's 0.1 m noise (a constant reads as stuck)
        for i in range(150):
            times = (i * K + np.arange(K)) * DT_PULSE
            position = np.array([10.0 * i * DT, 0.0, -30.0])
            ranges = wall_m + rng.normal(0.0, 0.1, (K, 2))
            out = law.step(times, ranges, 0.0, 0.0, position, 0.0, 30.0, DT)
        return out

    street = fly_street(dataclasses.replace(PAPER, d_safe_street_fraction=0.86))
    assert street.d_safe_m == pytest.approx(0.86 * 39.47, abs=0.2)
    assert street.left.error_m == 0.0 and street.right.error_m == 0.0
    fixed = fly_street(PAPER)
    assert fixed.d_safe_m == 50.0
    assert fixed.left.error_m == pytest.approx(39.47 - 50.0, abs=0.5)
    assert fixed.right.error_m == pytest.approx(39.47 - 50.0, abs=0.5)


@pytest.mark.parametrize("margin_m", [0.0, 15.0])
def test_d_safe_near_a_waypoint_leaves_a_wall_beyond_it_alone(margin_m):
    """A wall 40 m along the left beam, the waypoint 45 m ahead: beyond the acceptance radius
    (20 m) it is 25 m away, so with a 15 m margin D_safe is 40 m and the wall, no nearer than
    that, gives no error; without it (the paper) D_safe is 50 m and the wall is an obstacle.
    Far from the waypoint D_safe is the paper's; near it, never below the 25 m floor."""
    cfg = dataclasses.replace(PAPER, d_safe_waypoint_margin_m=margin_m)
    near = run(GuidanceLaw(cfg, [[45.0, 0.0]]), 40.0, math.nan)
    if margin_m:
        assert near.d_safe_m == pytest.approx(40.0)
        assert near.left.error_m == 0.0 and near.mode == LogicMode.AUTOPILOT
    else:
        assert near.d_safe_m == 50.0 and near.left.error_m == pytest.approx(-10.0)
    assert run(GuidanceLaw(cfg, FAR_WP), 40.0, math.nan).d_safe_m == 50.0
    at = run(GuidanceLaw(cfg, [[25.0, 0.0]]), 20.0, math.nan)
    assert at.d_safe_m == (25.0 if margin_m else 50.0)


def test_turn_room_remembers_the_law_s_own_obstacle_hits():
    """commit_turn_room_m on: a wall 20 m along the right beam (7 m right, 19 m ahead) sits on
    the right turn's path at the paper's 30 deg (17.7 m radius), not the left's; the ground is
    not remembered; reset forgets."""
    cfg = dataclasses.replace(PAPER, logic_policy="commit", commit_turn_room_m=4.0)
    law = GuidanceLaw(cfg, FAR_WP)
    run(law, math.nan, 20.0)
    left_m, right_m = law._turn_room.clearance_m(0.0, 0.0, 0.0)
    assert right_m < 1.0 < 4.0 < left_m
    law.reset()
    run(law, math.nan, 90.0 * 0.999, roll=math.radians(30.0), agl=15.0)  # the ground
    assert law._turn_room.clearance_m(0.0, 0.0, 0.0) == (math.inf, math.inf)


def test_turn_room_choose_remembers_only_its_own_seconds():
    """commit_turn_room_choose_s = 3: the law keeps a turn room whose hits last 3 s (not the
    floor's 5 s), and hands the logic the choice; off, no turn room is kept at all."""
    cfg = dataclasses.replace(PAPER, logic_policy="commit", commit_turn_room_choose_s=3.0)
    law = GuidanceLaw(cfg, FAR_WP)
    assert law._turn_room.memory_s == 3.0 and law.logic.commit_turn_room_choose
    run(law, math.nan, 20.0)
    assert law._turn_room.clearance_m(0.0, 0.0, 0.0)[1] < 1.0
    last_s = law._turn_room._hits[-1][0]
    law._turn_room.remember(last_s + 2.9, (), 0.0, 0.0, 0.0)  # within 3 s: kept
    assert law._turn_room.clearance_m(0.0, 0.0, 0.0)[1] < 1.0
    law._turn_room.remember(last_s + 3.1, (), 0.0, 0.0, 0.0)  # past 3 s: forgotten
    assert law._turn_room.clearance_m(0.0, 0.0, 0.0) == (math.inf, math.inf)
    assert (
        GuidanceLaw(dataclasses.replace(cfg, commit_turn_room_choose_s=0.0), FAR_WP)._turn_room
        is None
    )


def test_turn_room_wind_estimates_the_wind_from_the_law_s_gps_velocity():
    """commit_turn_room_wind on: the law hands the turn room its GPS velocity, and the wind it
    estimates is that less the commanded airspeed along the heading; off, none is estimated."""
    cfg = dataclasses.replace(
        PAPER, logic_policy="commit", commit_turn_room_m=4.0, commit_turn_room_wind=True
    )
    law = GuidanceLaw(cfg, FAR_WP)
    heading = math.radians(90.0)  # east, in a wind toward the north-east
    velocity = np.array([3.0, cfg.airspeed_cmd_mps + 4.0, 0.0])
    for i in range(50):
        times = (i * K + np.arange(K)) * DT_PULSE
        ranges = np.full((K, 2), math.nan)
        law.step(times, ranges, 0.0, 0.0, np.array([0.0, 0.0, -30.0]), heading, 30.0, DT,
                 velocity_ned_mps=velocity)  # fmt: skip
    assert law._turn_room.wind_ne_mps == pytest.approx((3.0, 4.0))
    off = GuidanceLaw(dataclasses.replace(cfg, commit_turn_room_wind=False), FAR_WP)
    off.step(np.zeros(1), np.full((1, 2), math.nan), 0.0, 0.0, np.array([0.0, 0.0, -30.0]),
             heading, 30.0, DT, velocity_ned_mps=velocity)  # fmt: skip
    assert off._turn_room.wind_ne_mps is None


def test_the_roof_switches_reach_both_beams():
    """The roof variant's keys are the conditioners' (each beam's), not the default's."""
    cfg = dataclasses.replace(
        GuidanceConfig(),
        roof_margin_m=5.0,
        roof_min_swing_m=2.0,
        roof_not_nearer_than_hit=True,
        roof_at_hit_below_d_safe_m=45.0,
    )
    for beam in GuidanceLaw(cfg, [[100.0, 0.0]])._conditioners:
        assert (beam.roof_margin_m, beam.roof_min_swing_m) == (5.0, 2.0)
        assert (beam.roof_not_nearer_than_hit, beam.roof_at_hit_below_d_safe_m) == (True, 45.0)
