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
