"""The logic controller (paper eq. 6; the equation was lost, its prose survives).

It chooses the commanded roll among the waypoint autopilot and the two avoidance PIDs from
whether each PID output is zero and which obstacle is nearer. The paper's prose contradicts
itself when both PIDs are active (NOTES.md), so that case is a named policy:

==========  ==========  ==================  ==========================================
u_L != 0    u_R != 0    policy              command, mode
==========  ==========  ==================  ==========================================
no          no          any                 phi_ap, AUTOPILOT
no          yes         any                 u_R, RIGHT
yes         no          any                 u_L, LEFT
yes         yes         ``sum``             u_L + u_R, BOTH_SUM (canyon centring)
yes         yes         ``nearest``         D_L < D_R: u_L, NEAREST_LEFT;
                                            D_L > D_R: u_R, NEAREST_RIGHT;
                                            D_L == D_R: u_L + u_R, BOTH_SUM (no nearer)
==========  ==========  ==================  ==========================================

The result is limited to the bank limit. The default policy (`sum`) is provisional until the
success rates of both are measured by a sweep over many cities.
"""

from __future__ import annotations

import enum


class LogicMode(enum.IntEnum):
    """Which branch of the logic controller produced the roll command."""

    AUTOPILOT = 0
    LEFT = 1  # only the left PID is active (obstacle on the left)
    RIGHT = 2  # only the right PID is active
    BOTH_SUM = 3  # both active, command = u_L + u_R
    NEAREST_LEFT = 4  # both active, policy "nearest", left obstacle nearer
    NEAREST_RIGHT = 5  # both active, policy "nearest", right obstacle nearer


def logic_command(
    u_left_rad: float,
    u_right_rad: float,
    d_left_m: float,
    d_right_m: float,
    phi_ap_rad: float,
    policy: str,
    bank_limit_rad: float,
) -> tuple[float, LogicMode]:
    """(roll command rad, mode) per the table in the module docstring.

    `d_*_m` are the horizontal obstacle distances (inf = none).
    """
    left, right = u_left_rad != 0.0, u_right_rad != 0.0
    if not left and not right:
        cmd, mode = phi_ap_rad, LogicMode.AUTOPILOT
    elif not left:
        cmd, mode = u_right_rad, LogicMode.RIGHT
    elif not right:
        cmd, mode = u_left_rad, LogicMode.LEFT
    elif policy == "sum" or d_left_m == d_right_m:
        cmd, mode = u_left_rad + u_right_rad, LogicMode.BOTH_SUM
    elif policy == "nearest":
        if d_left_m < d_right_m:
            cmd, mode = u_left_rad, LogicMode.NEAREST_LEFT
        else:
            cmd, mode = u_right_rad, LogicMode.NEAREST_RIGHT
    else:
        raise ValueError(f"logic_policy = {policy!r}: expected 'sum' or 'nearest'")
    return min(max(cmd, -bank_limit_rad), bank_limit_rad), mode
