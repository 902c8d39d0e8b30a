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
yes         yes         ``commit``          a variant (docs/variants.md): while both
                                            obstacles close, turn away from the nearer
                                            (a tie: toward the autopilot's wish) with the
                                            larger output, and keep that way until an
                                            output on the other side alone, or none, acts;
                                            COMMIT_LEFT / COMMIT_RIGHT. Both active but
                                            not both closing (a canyon): u_L + u_R.
==========  ==========  ==================  ==========================================

The commitment's side may also weigh what the beams ahead do not show (variants, off by
default; docs/where_users_fly.md): the side walls' room beside the aircraft (`commit_min_room_m`,
`commit_room_tiebreak`), the room of each way's turn past the walls the beams saw in the last
seconds (`commit_turn_room_m` as a floor, `commit_turn_room_choose` the way with more) and a
crosswind's drift (`upwind_m`: the upwind side's obstacle counts that much farther). Once
made, it may hold against one side alone asking the other way for `commit_hold_s` after it
began, and bank to its limit at once (`commit_full_bank`).

The result is limited to the bank limit. The default policy (`sum`) is provisional until the
success rates of both are measured by a sweep over many cities.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable

# Two turns' rooms (commit_turn_room_choose) closer than this (m) are a tie: the ranges decide.
TURN_ROOM_TIE_M = 1.0


class LogicMode(enum.IntEnum):
    """Which branch of the logic controller produced the roll command."""

    AUTOPILOT = 0
    LEFT = 1  # only the left PID is active (obstacle on the left)
    RIGHT = 2  # only the right PID is active
    BOTH_SUM = 3  # both active, command = u_L + u_R
    NEAREST_LEFT = 4  # both active, policy "nearest", left obstacle nearer
    NEAREST_RIGHT = 5  # both active, policy "nearest", right obstacle nearer
    COMMIT_LEFT = 6  # policy "commit": committed to a left turn (negative roll)
    COMMIT_RIGHT = 7  # policy "commit": committed to a right turn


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


def follow_agreeing_autopilot(
    cmd_rad: float, u_left_rad: float, u_right_rad: float, phi_ap_rad: float
) -> float:
    """The variant `follow_agreeing_autopilot` (docs/variants.md) on a limited command: when one
    side's PID alone acts and the autopilot asks for a harder turn the same way, away from that
    obstacle, the autopilot's roll (itself within the bank limit); else `cmd_rad`. In a street
    narrower than 2 x D_safe a wall is always seen, so the autopilot alone never gets to turn
    into a side street toward the goal; this turn only leaves the one obstacle seen faster."""
    one_side = (u_left_rad == 0.0) != (u_right_rad == 0.0)
    if one_side and cmd_rad * phi_ap_rad > 0.0 and abs(phi_ap_rad) > abs(cmd_rad):
        return phi_ap_rad
    return cmd_rad


class LogicController:
    """The logic controller with its one piece of memory: the "commit" policy's turn direction.

    For "sum" and "nearest" it is `logic_command` (no memory).
    """

    def __init__(
        self,
        policy: str,
        bank_limit_rad: float,
        commit_tie_m: float = 2.0,
        commit_closing_mps: float = 0.0,
        commit_room_tiebreak: bool = False,
        commit_min_room_m: float = 0.0,
        commit_bank_limit_rad: float = 0.0,
        commit_full_bank: bool = False,
        commit_hold_s: float = 0.0,
        commit_turn_room_m: float = 0.0,
        commit_turn_room_choose: bool = False,
    ) -> None:
        if policy not in ("sum", "nearest", "commit"):
            raise ValueError(f"logic_policy = {policy!r}: expected 'sum', 'nearest' or 'commit'")
        self.policy, self.bank_limit_rad, self.commit_tie_m = policy, bank_limit_rad, commit_tie_m
        self.commit_closing_mps = commit_closing_mps  # both must close faster to commit
        self.commit_room_tiebreak, self.commit_min_room_m = commit_room_tiebreak, commit_min_room_m
        self.commit_bank_limit_rad = max(commit_bank_limit_rad, bank_limit_rad)
        self.commit_full_bank = commit_full_bank  # a commitment banks to its limit at once
        self.commit_hold_s = commit_hold_s  # a commitment outlasts a reversal this long (s)
        self.commit_turn_room_m = commit_turn_room_m  # a turn's clearance it needs (m, 0 = any)
        self.commit_turn_room_choose = commit_turn_room_choose  # the way with more room
        self.reset()

    def reset(self) -> None:
        self._turn_sign = 0.0  # +1 committed right, -1 committed left, 0 none
        self._commit_time_s = -math.inf  # when the commitment began (s)

    def command(
        self,
        u_left_rad: float,
        u_right_rad: float,
        d_left_m: float,
        d_right_m: float,
        rate_left_mps: float,
        rate_right_mps: float,
        phi_ap_rad: float,
        room_left_m: float = float("inf"),
        room_right_m: float = float("inf"),
        upwind_m: float = 0.0,
        time_s: float | None = None,
        turn_room_m: Callable[[], tuple[float, float]] | None = None,
    ) -> tuple[float, LogicMode]:
        if self.policy != "commit":
            return logic_command(
                u_left_rad, u_right_rad, d_left_m, d_right_m, phi_ap_rad, self.policy,
                self.bank_limit_rad,
            )  # fmt: skip
        left, right = u_left_rad != 0.0, u_right_rad != 0.0
        if left and right:
            closing = -self.commit_closing_mps
            if self._turn_sign == 0.0 and rate_left_mps < closing and rate_right_mps < closing:
                self._turn_sign = self._choose(
                    d_left_m + max(-upwind_m, 0.0),
                    d_right_m + max(upwind_m, 0.0),
                    phi_ap_rad,
                    room_left_m,
                    room_right_m,
                    turn_room_m,
                )
                self._commit_time_s = -math.inf if time_s is None else time_s
            if self._turn_sign != 0.0:
                magnitude = (
                    self.commit_bank_limit_rad
                    if self.commit_full_bank
                    else max(abs(u_left_rad), abs(u_right_rad))
                )
                cmd = self._turn_sign * magnitude
                mode = LogicMode.COMMIT_RIGHT if self._turn_sign > 0 else LogicMode.COMMIT_LEFT
                return self._limit(cmd, self.commit_bank_limit_rad), mode
            return self._limit(u_left_rad + u_right_rad), LogicMode.BOTH_SUM
        held = time_s is not None and time_s - self._commit_time_s < self.commit_hold_s
        if not left and not right:
            if not held:
                self._turn_sign = 0.0  # released; within a hold the side is kept
            return self._limit(phi_ap_rad), LogicMode.AUTOPILOT
        u = u_left_rad if left else u_right_rad
        if self._turn_sign != 0.0 and u * self._turn_sign < 0.0:
            if held:  # the turn goes on its way, as hard as the one side asks
                u = -u
            else:
                self._turn_sign = 0.0  # the one obstacle left now asks for the other way
        if self._turn_sign != 0.0:
            mode = LogicMode.COMMIT_RIGHT if self._turn_sign > 0 else LogicMode.COMMIT_LEFT
            return self._limit(u, self.commit_bank_limit_rad), mode
        return self._limit(u), (LogicMode.LEFT if left else LogicMode.RIGHT)

    def _choose(
        self,
        d_left_m: float,
        d_right_m: float,
        phi_ap_rad: float,
        room_left_m: float = float("inf"),
        room_right_m: float = float("inf"),
        turn_room_m: Callable[[], tuple[float, float]] | None = None,
    ) -> float:
        floor = self.commit_min_room_m
        if floor > 0.0:  # never into a side wall nearer than a turn needs, if the other has more
            if room_left_m < floor and room_right_m > room_left_m:
                return 1.0
            if room_right_m < floor and room_left_m > room_right_m:
                return -1.0
        need = self.commit_turn_room_m
        if (need > 0.0 or self.commit_turn_room_choose) and turn_room_m is not None:
            left_m, right_m = turn_room_m()  # measured only here: it costs
            if left_m < need and right_m > left_m:  # never into a turn with less than it needs,
                return 1.0  # if the other has more
            if right_m < need and left_m > right_m:
                return -1.0
            if self.commit_turn_room_choose and abs(left_m - right_m) >= TURN_ROOM_TIE_M:
                return 1.0 if right_m > left_m else -1.0  # (inf - inf is nan: a tie)
        if d_left_m < d_right_m - self.commit_tie_m:
            return 1.0  # the left obstacle is nearer: turn right
        if d_right_m < d_left_m - self.commit_tie_m:
            return -1.0
        if self.commit_room_tiebreak and room_left_m != room_right_m:
            return 1.0 if room_right_m > room_left_m else -1.0
        return -1.0 if phi_ap_rad < 0.0 else 1.0

    def _limit(self, cmd: float, limit_rad: float | None = None) -> float:
        lim = self.bank_limit_rad if limit_rad is None else limit_rad
        return min(max(cmd, -lim), lim)
