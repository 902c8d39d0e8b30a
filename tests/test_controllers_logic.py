"""The logic controller's truth table (eq. 6), both policies, and the bank limit."""

from __future__ import annotations

import math

import pytest

from sim3d.controllers.logic import LogicMode, logic_command

LIM = math.radians(30.0)
AP = 0.05
M = LogicMode


@pytest.mark.parametrize("policy", ["sum", "nearest"])
@pytest.mark.parametrize(
    ("u_l", "u_r", "d_l", "d_r", "cmd", "mode"),
    [
        (0.0, 0.0, math.inf, math.inf, AP, M.AUTOPILOT),
        (-0.0, 0.0, 70.0, 80.0, AP, M.AUTOPILOT),  # -0.0 from the left PID's sign is zero
        (0.0, -0.2, math.inf, 30.0, -0.2, M.RIGHT),
        (0.3, 0.0, 30.0, math.inf, 0.3, M.LEFT),
    ],
)
def test_single_or_no_pid_active(policy, u_l, u_r, d_l, d_r, cmd, mode):
    assert logic_command(u_l, u_r, d_l, d_r, AP, policy, LIM) == (pytest.approx(cmd), mode)


@pytest.mark.parametrize(
    ("policy", "d_l", "d_r", "cmd", "mode"),
    [
        ("sum", 20.0, 40.0, 0.3 - 0.1, M.BOTH_SUM),
        ("sum", 40.0, 20.0, 0.3 - 0.1, M.BOTH_SUM),
        ("nearest", 20.0, 40.0, 0.3, M.NEAREST_LEFT),
        ("nearest", 40.0, 20.0, -0.1, M.NEAREST_RIGHT),
        ("nearest", 30.0, 30.0, 0.3 - 0.1, M.BOTH_SUM),  # tie: no nearer side
    ],
)
def test_both_pids_active(policy, d_l, d_r, cmd, mode):
    assert logic_command(0.3, -0.1, d_l, d_r, AP, policy, LIM) == (pytest.approx(cmd), mode)


def test_command_is_limited_to_the_bank_limit():
    assert logic_command(0.4, 0.4, 10.0, 10.0, AP, "sum", LIM) == (LIM, M.BOTH_SUM)
    assert logic_command(0.0, 0.0, 1.0, 1.0, -1.0, "sum", LIM) == (-LIM, M.AUTOPILOT)


def test_unknown_policy_raises():
    with pytest.raises(ValueError, match="logic_policy"):
        logic_command(0.1, 0.1, 1.0, 2.0, 0.0, "fuzzy", LIM)


# --- LogicController's "commit" policy (robust and robust_3d fly it) ------------------------

CLOSING = -3.0  # both approach rates negative: both obstacles close in


def _commit():
    from sim3d.controllers.logic import LogicController

    return LogicController("commit", LIM, commit_tie_m=2.0)


def test_commit_turns_away_from_the_nearer_side_with_the_larger_output():
    """Both sides closing: the left obstacle nearer commits a RIGHT turn (positive roll), at
    the larger of the two outputs; the right one nearer, a left turn."""
    c = _commit()
    cmd, mode = c.command(0.1, -0.25, 20.0, 35.0, CLOSING, CLOSING, AP)
    assert mode is M.COMMIT_RIGHT and cmd == pytest.approx(0.25)
    c = _commit()
    cmd, mode = c.command(0.3, -0.1, 40.0, 22.0, CLOSING, CLOSING, AP)
    assert mode is M.COMMIT_LEFT and cmd == pytest.approx(-0.3)


@pytest.mark.parametrize(("phi_ap", "mode"), [(0.2, M.COMMIT_RIGHT), (-0.2, M.COMMIT_LEFT)])
def test_commit_breaks_a_tie_toward_the_autopilots_wish(phi_ap, mode):
    c = _commit()  # 1.5 m apart, within the 2 m tie
    assert c.command(0.2, -0.2, 30.0, 31.5, CLOSING, CLOSING, phi_ap)[1] is mode


def test_commit_never_turns_into_a_side_wall_nearer_than_the_floor():
    """commit_min_room_m = 16: the right obstacle is nearer (a left turn, as above), but the
    left side wall stands 10 m away, inside a turn's room, and the right one 30 m: the
    commitment goes right. Without the floor, or with the left wall 20 m away, it goes left;
    with both walls inside the floor it goes to the roomier side."""
    from sim3d.controllers.logic import LogicController

    floor = LogicController("commit", LIM, commit_tie_m=2.0, commit_min_room_m=16.0)
    args = (0.3, -0.1, 40.0, 22.0, CLOSING, CLOSING, AP)
    assert floor.command(*args, 10.0, 30.0)[1] is M.COMMIT_RIGHT
    assert _commit().command(*args, 10.0, 30.0)[1] is M.COMMIT_LEFT
    floor.reset()
    assert floor.command(*args, 20.0, 30.0)[1] is M.COMMIT_LEFT
    floor.reset()
    assert floor.command(*args, 10.0, math.inf)[1] is M.COMMIT_RIGHT  # unknown: room enough
    floor.reset()
    assert floor.command(*args, 12.0, 8.0)[1] is M.COMMIT_LEFT
    floor.reset()  # the mirror image
    assert floor.command(0.1, -0.3, 22.0, 40.0, CLOSING, CLOSING, AP, 30.0, 10.0)[1] is (
        M.COMMIT_LEFT
    )


def test_commit_room_tiebreak_breaks_a_tie_toward_the_roomier_side():
    from sim3d.controllers.logic import LogicController

    tie = LogicController("commit", LIM, commit_tie_m=2.0, commit_room_tiebreak=True)
    # 1.5 m apart (a tie); the autopilot wishes right, the right wall is the nearer.
    assert tie.command(0.2, -0.2, 30.0, 31.5, CLOSING, CLOSING, 0.2, 26.0, 14.0)[1] is (
        M.COMMIT_LEFT
    )
    tie.reset()  # no walls known: the autopilot's wish, as without the tiebreak
    assert tie.command(0.2, -0.2, 30.0, 31.5, CLOSING, CLOSING, 0.2)[1] is M.COMMIT_RIGHT


@pytest.mark.parametrize(
    ("upwind_m", "mode"),
    [(0.0, M.COMMIT_LEFT), (10.0, M.COMMIT_RIGHT), (1.0, M.COMMIT_LEFT), (-10.0, M.COMMIT_LEFT)],
)
def test_commit_counts_the_upwind_sides_obstacle_farther(upwind_m, mode):
    """The right obstacle 4 m nearer commits left in calm air. With the wind from the right
    (upwind_m > 0) and 10 m of drift, the right one counts 40 m against 34: a right turn, into
    the wind; 1 m of drift is not enough; a wind from the left leaves the left turn."""
    c = _commit()
    assert c.command(0.1, -0.3, 34.0, 30.0, CLOSING, CLOSING, AP, upwind_m=upwind_m)[1] is mode


def test_commit_holds_its_side_until_the_other_side_alone_or_nothing_acts():
    c = _commit()
    assert c.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP)[1] is M.COMMIT_RIGHT
    # Turning right brings the right wall nearer: a fresh choice would flip; it holds.
    cmd, mode = c.command(0.1, -0.3, 45.0, 15.0, CLOSING, CLOSING, AP)
    assert mode is M.COMMIT_RIGHT and cmd == pytest.approx(0.3)
    # Only the left PID acts, and it asks for the committed side (right): still committed.
    assert c.command(0.15, 0.0, 25.0, math.inf, CLOSING, 0.0, AP) == (
        pytest.approx(0.15),
        M.COMMIT_RIGHT,
    )
    # Only the right PID acts, asking for the other way (left): released.
    assert c.command(0.0, -0.2, math.inf, 25.0, 0.0, CLOSING, AP) == (pytest.approx(-0.2), M.RIGHT)
    # A new dead end is chosen afresh: now the right side is nearer, so left.
    assert c.command(0.1, -0.2, 40.0, 20.0, CLOSING, CLOSING, AP)[1] is M.COMMIT_LEFT
    # Nothing acts: the autopilot flies, and the commitment is gone.
    assert c.command(0.0, 0.0, math.inf, math.inf, 0.0, 0.0, AP) == (AP, M.AUTOPILOT)
    assert c.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP)[1] is M.COMMIT_RIGHT


def test_commit_centres_in_a_canyon_that_does_not_close():
    """Both active but one side opening (a street's two walls, flown along): no commitment,
    the paper's sum centres."""
    c = _commit()
    cmd, mode = c.command(0.2, -0.15, 20.0, 25.0, CLOSING, 1.0, AP)
    assert mode is M.BOTH_SUM and cmd == pytest.approx(0.05)


def test_commit_is_limited_to_the_bank_limit():
    assert _commit().command(0.9, -0.1, 10.0, 40.0, CLOSING, CLOSING, AP) == (LIM, M.COMMIT_RIGHT)


def test_commit_closing_threshold_commits_on_a_wall_ahead_not_on_a_slow_squeeze():
    """commit_closing_mps = 3: both sides closing at 1 m/s (a street's walls while the aircraft
    weaves) is not a dead end, and the sum centres; closing at 8 m/s (a wall across the path,
    about the airspeed) commits as before. Without the threshold, 1 m/s commits."""
    from sim3d.controllers.logic import LogicController

    slow = LogicController("commit", LIM, commit_tie_m=2.0, commit_closing_mps=3.0)
    cmd, mode = slow.command(0.2, -0.15, 20.0, 25.0, -1.0, -1.0, AP)
    assert mode is M.BOTH_SUM and cmd == pytest.approx(0.05)
    assert slow.command(0.2, -0.15, 20.0, 25.0, -8.0, -8.0, AP)[1] is M.COMMIT_RIGHT
    assert _commit().command(0.2, -0.15, 20.0, 25.0, -1.0, -1.0, AP)[1] is M.COMMIT_RIGHT


def test_follow_agreeing_autopilot_turns_as_hard_as_the_autopilot_asks_away_from_the_wall():
    """The left wall alone asks for 0.1 rad right, the goal lies 0.5 rad right (a side street
    toward it): the command is the autopilot's 0.5. The autopilot asking the other way, or
    for less, or both PIDs acting, or none: the logic's command stands."""
    from sim3d.controllers.logic import follow_agreeing_autopilot as follow

    assert follow(0.1, 0.1, 0.0, 0.5) == 0.5
    assert follow(-0.1, 0.0, -0.1, -0.6) == -0.6  # the right wall, the goal to the left
    assert follow(0.1, 0.1, 0.0, -0.5) == 0.1  # the goal beyond the wall: away from it
    assert follow(0.3, 0.3, 0.0, 0.2) == 0.3  # the PID turns harder already
    assert follow(0.1, 0.2, -0.1, 0.5) == 0.1  # both sides act: the logic's choice
    assert follow(0.2, 0.0, 0.0, 0.2) == 0.2  # neither: the autopilot's own command


def test_a_committed_turn_banks_to_its_own_limit_and_no_other_mode_does():
    """commit_bank_limit_rad (45 deg over a 30 deg bank limit): a committed turn's saturated
    output is limited to 45 deg, its one-sided continuation too; one side alone before any
    commitment, the sum and the autopilot keep 30 deg."""
    from sim3d.controllers.logic import LogicController

    big = 1.0  # a saturated PID, beyond both limits
    c = LogicController("commit", LIM, commit_bank_limit_rad=math.radians(45.0))
    cmd, mode = c.command(big, -big, 20.0, 35.0, CLOSING, CLOSING, AP)
    assert mode is M.COMMIT_RIGHT and cmd == pytest.approx(math.radians(45.0))
    cmd, mode = c.command(big, 0.0, 20.0, math.inf, CLOSING, 0.0, AP)  # the left side alone
    assert mode is M.COMMIT_RIGHT and cmd == pytest.approx(math.radians(45.0))
    fresh = LogicController("commit", LIM, commit_bank_limit_rad=math.radians(45.0))
    assert fresh.command(big, 0.0, 20.0, math.inf, CLOSING, 0.0, AP) == (LIM, M.LEFT)
    assert fresh.command(0.0, 0.0, math.inf, math.inf, 0.0, 0.0, big) == (LIM, M.AUTOPILOT)
    assert fresh.command(big, -0.4, 20.0, 35.0, 0.0, 0.0, AP) == (LIM, M.BOTH_SUM)
    off = LogicController("commit", LIM)  # off: the bank limit everywhere
    assert off.command(big, -big, 20.0, 35.0, CLOSING, CLOSING, AP)[0] == pytest.approx(LIM)


def test_the_flight_model_is_told_the_largest_bank_the_law_commands():
    from sim3d.controllers.config import GuidanceConfig

    cfg = GuidanceConfig(bank_limit_deg=40.0, commit_bank_limit_deg=45.0)
    assert cfg.roll_limit_rad == pytest.approx(math.radians(45.0))
    assert GuidanceConfig(bank_limit_deg=40.0).roll_limit_rad == pytest.approx(math.radians(40.0))
    with pytest.raises(ValueError, match="commit_bank_limit_deg"):
        GuidanceConfig(bank_limit_deg=40.0, commit_bank_limit_deg=35.0)


def test_a_full_bank_commitment_banks_to_its_limit_while_both_sides_act():
    """commit_full_bank: the committed turn commands the commit limit whatever the outputs
    (0.2 and -0.1 rad here); once one side alone acts it follows that side's output again;
    the sum and one side before a commitment are unchanged. Off: the larger output."""
    from sim3d.controllers.logic import LogicController

    c = LogicController("commit", LIM, commit_full_bank=True)
    assert c.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP) == (LIM, M.COMMIT_RIGHT)
    assert c.command(0.15, 0.0, 25.0, math.inf, CLOSING, 0.0, AP) == (
        pytest.approx(0.15),
        M.COMMIT_RIGHT,
    )
    fresh = LogicController("commit", LIM, commit_full_bank=True)
    assert fresh.command(0.2, 0.0, 20.0, math.inf, CLOSING, 0.0, AP) == (0.2, M.LEFT)
    assert fresh.command(0.2, -0.15, 20.0, 25.0, CLOSING, 1.0, AP) == (
        pytest.approx(0.05),
        M.BOTH_SUM,
    )
    off = LogicController("commit", LIM)
    assert off.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP) == (0.2, M.COMMIT_RIGHT)


def test_a_held_commitment_outlasts_a_reversal_until_its_hold_ends():
    """commit_hold_s = 1: committed right at t = 10 s; at 10.4 s the right side alone asks for
    a left turn (-0.2 rad) and the turn goes on right at 0.2 rad; a tick with nothing acting
    keeps the side, so the next dead end at 10.6 s (right side now nearer) goes on right too.
    At 11.2 s, past the hold, the reversal releases it. Off (0 s), or with no clock given, it
    releases at once."""
    from sim3d.controllers.logic import LogicController

    held = LogicController("commit", LIM, commit_hold_s=1.0)
    assert held.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP, time_s=10.0)[1] is (
        M.COMMIT_RIGHT
    )
    reverse = (0.0, -0.2, math.inf, 25.0, 0.0, CLOSING, AP)
    assert held.command(*reverse, time_s=10.4) == (pytest.approx(0.2), M.COMMIT_RIGHT)
    assert held.command(0.0, 0.0, math.inf, math.inf, 0.0, 0.0, AP, time_s=10.5) == (
        AP,
        M.AUTOPILOT,
    )
    assert held.command(0.1, -0.2, 40.0, 20.0, CLOSING, CLOSING, AP, time_s=10.6)[1] is (
        M.COMMIT_RIGHT
    )
    assert held.command(*reverse, time_s=11.2) == (pytest.approx(-0.2), M.RIGHT)
    off = LogicController("commit", LIM)
    off.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP, time_s=10.0)
    assert off.command(*reverse, time_s=10.4) == (pytest.approx(-0.2), M.RIGHT)
    untimed = LogicController("commit", LIM, commit_hold_s=1.0)  # no clock given: no hold
    untimed.command(0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP)
    assert untimed.command(*reverse) == (pytest.approx(-0.2), M.RIGHT)


def test_a_commitment_with_turn_room_never_turns_into_a_blocked_turn():
    """commit_turn_room_m = 4: the left obstacle is nearer (turn right), but the right turn's
    path passes 1 m from a remembered wall and the left's 10 m: it turns left. When both have
    room, or the blocked side has more than the other, or off, the nearer obstacle decides; the
    room is measured only when a commitment is chosen."""
    from sim3d.controllers.logic import LogicController

    calls = []

    def room(left_m, right_m):
        def measure():
            calls.append(1)
            return left_m, right_m

        return measure

    both = (0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP)
    on = LogicController("commit", LIM, commit_turn_room_m=4.0)
    assert on.command(*both, turn_room_m=room(10.0, 1.0))[1] is M.COMMIT_LEFT
    assert on.command(*both, turn_room_m=room(10.0, 1.0))[1] is M.COMMIT_LEFT  # kept
    assert len(calls) == 1
    for left_m, right_m in ((10.0, 5.0), (0.5, 1.0)):
        fresh = LogicController("commit", LIM, commit_turn_room_m=4.0)
        assert fresh.command(*both, turn_room_m=room(left_m, right_m))[1] is M.COMMIT_RIGHT
    off = LogicController("commit", LIM)
    assert off.command(*both, turn_room_m=room(10.0, 1.0))[1] is M.COMMIT_RIGHT
    assert len(calls) == 3  # off: never measured


def test_a_commitment_that_chooses_by_turn_room_turns_the_roomier_way():
    """commit_turn_room_choose: the left obstacle is nearer (turn right), but the left turn's path
    passes 6 m from the walls seen and the right's 4 m, both above any floor: it turns left.
    Rooms within 1 m of each other, or none seen either way, are a tie: the nearer decides."""
    from sim3d.controllers.logic import LogicController

    both = (0.2, -0.1, 20.0, 40.0, CLOSING, CLOSING, AP)
    for (left_m, right_m), mode in (
        ((6.0, 4.0), M.COMMIT_LEFT),
        ((4.0, 6.0), M.COMMIT_RIGHT),
        ((4.5, 4.0), M.COMMIT_RIGHT),  # a tie
        ((math.inf, math.inf), M.COMMIT_RIGHT),  # nothing seen
        ((math.inf, 30.0), M.COMMIT_LEFT),  # nothing seen on the left
    ):
        law = LogicController("commit", LIM, commit_turn_room_choose=True)
        assert law.command(*both, turn_room_m=lambda lr=(left_m, right_m): lr)[1] is mode
    off = LogicController("commit", LIM)
    assert off.command(*both, turn_room_m=lambda: (6.0, 4.0))[1] is M.COMMIT_RIGHT
