"""D_safe that follows the street (a variant, docs/where_users_fly.md "A D_safe that follows the
street").

The paper's D_safe is one distance for every street. Flying down the centre of a street of
width W, each beam (alpha / 2 off the nose) meets its side wall at the horizontal range
W / (2 sin(alpha / 2)): 58 m in grid_a's 40 m streets, 39 m in a 27 m street. A D_safe near
or above that range keeps a wall inside it nearly all the time, and the aircraft avoids,
weaves and wanders instead of flying the street; one well below it in every street reacts too
late in the wide ones (both measured, docs/where_users_fly.md, "A D_safe that follows the street").
The paper's 50 m is 0.86 of grid_a's side-wall range: this keeps D_safe at that fraction of the
street the aircraft flies in.

The street's width comes from the walls themselves. Each beam's recent hit points, placed on
the ground (north, east) from the aircraft's position and heading, trace the surface the beam
slides along; a straight trace within `SIDE_WALL_MAX_DEG` of the ground track is a side wall,
and its perpendicular distance from the aircraft is that side's half of the street. The sum of
the two sides is the width wherever in the street the aircraft is and whichever way its nose
swings (a beam's range is not: it changes with every degree of yaw). A trace across the track
(a wall ahead) says nothing about the width and is not used; nor are two traces that are not
parallel (a street's walls are), which keeps out a wall at a shallow angle ahead.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

# A beam's trace: its hits over this long (s), at least this many, spanning at least this far
# (m) and within this RMS of a straight line (m), is a wall; a wall within this angle of the
# ground track (deg) is a side wall.
TRACE_S = 0.6
TRACE_MIN_HITS = 10
TRACE_MIN_SPAN_M = 4.0
TRACE_MAX_RMS_M = 0.5
SIDE_WALL_MAX_DEG = 20.0
# A street's two walls are parallel: the two sides' traces within this angle of each other
# (deg). A wall at a shallow angle ahead (whose line, extended, passes near the aircraft) is
# within SIDE_WALL_MAX_DEG of the track but seldom parallel to the wall on the other side.
PARALLEL_MAX_DEG = 8.0
# A side's distance stays known this long after its last side-wall trace (s): across a
# junction of a narrow grid (2-3 s at 10 m/s) the street is still the street.
SIDE_HOLD_S = 3.0
# D_safe follows the width's target through a low-pass of FOLLOW_TAU_S, and relaxes back to
# the configured D_safe through RELAX_TAU_S while the width is unknown (open ground).
FOLLOW_TAU_S = 0.5
RELAX_TAU_S = 2.0


def wall_trace(hits: Sequence[tuple[float, float, float]]) -> tuple[float, float, float] | None:
    """A straight trace through `hits` ((time s, north m, east m) each): (direction rad from
    north, mean north, mean east) of the principal axis, or None if too few, too short or not
    straight."""
    n = len(hits)
    if n < TRACE_MIN_HITS:
        return None
    sum_n = sum_e = 0.0
    for _, p_n, p_e in hits:
        sum_n += p_n
        sum_e += p_e
    mn, me = sum_n / n, sum_e / n
    snn = see = sne = 0.0
    for _, p_n, p_e in hits:
        dn, de = p_n - mn, p_e - me
        snn += dn**2  # ** as the reference: CPython's pow(x, 2) is not always x * x
        see += de**2
        sne += dn * de
    snn, see, sne = snn / n, see / n, sne / n
    # Eigenvalues of the 2x2 covariance: the spread along and across the principal axis.
    half_trace, det = 0.5 * (snn + see), snn * see - sne * sne
    root = math.sqrt(max(half_trace * half_trace - det, 0.0))
    along, across = half_trace + root, max(half_trace - root, 0.0)
    if math.sqrt(12.0 * along) < TRACE_MIN_SPAN_M or math.sqrt(across) > TRACE_MAX_RMS_M:
        return None  # sqrt(12 var) is the length of evenly spread points
    return 0.5 * math.atan2(2.0 * sne, snn - see), mn, me


def _line_distance_m(
    north_m: float, east_m: float, direction_rad: float, line_n_m: float, line_e_m: float
) -> float:
    """Perpendicular distance (m) from a point to the line through (line_n_m, line_e_m) in
    `direction_rad` (from north)."""
    return abs(
        (north_m - line_n_m) * math.sin(direction_rad)
        - (east_m - line_e_m) * math.cos(direction_rad)
    )


class _SideWall:
    """One side's last side-wall trace: when (s), its line (direction rad from north, mod pi;
    a point north, east m) and the aircraft's distance from it then (m)."""

    __slots__ = ("direction_rad", "distance_m", "point_ne_m", "time_s")

    def __init__(self) -> None:
        self.time_s = -math.inf
        self.distance_m = math.inf
        self.direction_rad = 0.0
        self.point_ne_m = (0.0, 0.0)


class StreetSafeDistance:
    """D_safe = `fraction` x W / (2 sin(alpha / 2)), W the street's width from the two side
    walls' traces, within [`floor_m`, `d_safe_m`]; the configured D_safe when W is unknown."""

    def __init__(
        self,
        d_safe_m: float,
        fraction: float,
        floor_m: float,
        alpha_rad: float,
        min_side_m: float = 0.0,
    ):
        if not 0.0 < floor_m <= d_safe_m:
            raise ValueError(
                f"d_safe_street_floor_m = {floor_m!r}: expected in (0, d_safe_m = {d_safe_m!r}]"
            )
        self.d_safe_m, self.fraction, self.floor_m = d_safe_m, fraction, floor_m
        self.min_side_m = min_side_m  # a side's share below this: no street (0 = any)
        self._range_per_width = 1.0 / (2.0 * math.sin(0.5 * alpha_rad))
        self.reset()

    def reset(self) -> None:
        self.value_m = self.d_safe_m
        self.width_m = math.inf  # the last street width seen (inf: unknown)
        self._traces = (deque(), deque())  # per beam [left, right]: (time s, north m, east m)
        self._walls = (_SideWall(), _SideWall())  # per side [left, right]

    def side_room_m(self, time_s: float, north_m: float, east_m: float) -> tuple[float, float]:
        """Each side's room (m): the aircraft's distance from the side wall last traced on that
        side within SIDE_HOLD_S, inf where none."""
        left, right = (
            math.inf
            if time_s - w.time_s > SIDE_HOLD_S
            else _line_distance_m(north_m, east_m, w.direction_rad, *w.point_ne_m)
            for w in self._walls
        )
        return left, right

    def update(
        self,
        time_s: float,
        hits_level_m: tuple[tuple[float, float], tuple[float, float]],
        north_m: float,
        east_m: float,
        heading_rad: float,
        track_rad: float,
        dt_s: float,
    ) -> float:
        """D_safe for the next tick. `hits_level_m` is each beam's obstacle hit (x, y) in the
        level frame (x along the heading, y right; inf when none or the ground)."""
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        for (x, y), trace, side in zip(hits_level_m, self._traces, self._walls, strict=True):
            if x < math.inf and y < math.inf:
                trace.append((time_s, north_m + x * c - y * s, east_m + x * s + y * c))
            while trace and trace[0][0] < time_s - TRACE_S:
                trace.popleft()
            wall = wall_trace(trace)
            if wall is None:
                continue
            direction, wn, we = wall
            off_track = math.remainder(direction - track_rad, math.pi)  # a line has no sense
            if abs(off_track) <= math.radians(SIDE_WALL_MAX_DEG):
                side.distance_m = _line_distance_m(north_m, east_m, direction, wn, we)
                side.time_s = time_s
                side.direction_rad = direction
                side.point_ne_m = (wn, we)
        left, right = self._walls
        parallel = abs(math.remainder(left.direction_rad - right.direction_rad, math.pi))
        known = all(time_s - w.time_s <= SIDE_HOLD_S for w in self._walls)
        known = known and parallel <= math.radians(PARALLEL_MAX_DEG)
        if self.min_side_m > 0.0:
            known = known and min(left.distance_m, right.distance_m) >= self.min_side_m
        if known:
            self.width_m = left.distance_m + right.distance_m
            target = self.fraction * self.width_m * self._range_per_width
            target, tau = min(max(target, self.floor_m), self.d_safe_m), FOLLOW_TAU_S
        else:
            target, tau = self.d_safe_m, RELAX_TAU_S
        self.value_m += (target - self.value_m) * min(dt_s / tau, 1.0)
        return self.value_m
