"""Signal conditioning after the filter: paper eqs. 2-5, per beam, on floats.

Frames: body x forward, y right wing, z down; the *level* frame is the body frame rotated by
roll and pitch only (heading-free, z down), so its z is the depth below the aircraft.
Beam sides: ``LEFT = -1`` (y_b < 0), ``RIGHT = +1`` (y_b > 0).

Everything here is linear in the range D: the hit point is D times a unit vector fixed by
alpha, roll and pitch, so the horizontal distance is ``D * horizontal_scale(...)``.
"""

from __future__ import annotations

import math
from collections import deque

LEFT = -1
RIGHT = 1
INF = math.inf
# The closing-only variant: an obstacle counts when it closes faster than this (m/s), well
# above the rate's noise (about 0.5 m/s at q = 20, controllers/config.py FilterConfig).
CLOSING_MIN_MPS = 1.0
# The roof variant: a return that has held its depth below the aircraft within ROOF_TOL_M for
# ROOF_WINDOW_S is a flat surface the beam slides over (a roof), whatever the roll does to its
# horizontal distance. A wall's hit depth moves: with the beams 25 degrees down a wall closing
# at 2.6 m/s or faster moves it by more than ROOF_TOL_M in ROOF_WINDOW_S (0.466 m of depth per
# metre closed), well above the reading's 0.1 m noise.
ROOF_WINDOW_S = 0.5
ROOF_TOL_M = 0.6


def body_hit_point(
    range_m: float,
    alpha_rad: float,
    side: int,
    depression_rad: float = 0.0,
    pan_rad: float = 0.0,
) -> tuple[float, float, float]:
    """Eq. 2: the hit point (x_b, y_b, z_b) m in the body frame.

    The paper's beams lie in the wing plane (z_b = 0); the depression variant pitches both
    down by `depression_rad` (z_b > 0, below the wing plane); a pan mount turns both about
    body z by `pan_rad` (positive toward the right wing), so a beam's azimuth from the nose is
    side * alpha / 2 + pan.
    """
    horizontal = math.cos(depression_rad) * range_m
    z_b = math.sin(depression_rad) * range_m
    if pan_rad == 0.0:  # the paper's fixed beams (kept apart: the same numbers as ever)
        half = 0.5 * alpha_rad
        return math.cos(half) * horizontal, side * math.sin(half) * horizontal, z_b
    azimuth = side * 0.5 * alpha_rad + pan_rad
    return math.cos(azimuth) * horizontal, math.sin(azimuth) * horizontal, z_b


def body_to_level(
    x_b: float, y_b: float, z_b: float, roll_rad: float, pitch_rad: float
) -> tuple[float, float, float]:
    """Eq. 3, read as NOTES.md says: (x_h, y_h, z_h) = R_y(pitch) @ R_x(roll) @ (x_b, y_b, z_b).

    The paper's printed eq. 3 multiplies the transposed matrices (the NED-to-body direction);
    this is the body-to-level rotation. z_h is positive below the aircraft (z down), so rolling
    right (roll > 0) dips the right beam and pitching up (pitch > 0) lifts both.
    """
    sp, cp = math.sin(roll_rad), math.cos(roll_rad)
    st, ct = math.sin(pitch_rad), math.cos(pitch_rad)
    z_r = y_b * sp + z_b * cp  # after the roll
    return x_b * ct + z_r * st, y_b * cp - z_b * sp, -x_b * st + z_r * ct


def horizontal_distance(x_h: float, y_h: float) -> float:
    """Eq. 4: D_ned = sqrt(x_h^2 + y_h^2), the hit point's horizontal distance, m."""
    return math.hypot(x_h, y_h)


def horizontal_scale(
    alpha_rad: float, side: int, roll_rad: float, pitch_rad: float, depression_rad: float = 0.0
) -> float:
    """Horizontal distance per metre of range along the beam (<= 1; 1 when level, no depression)."""
    x_b, y_b, z_b = body_hit_point(1.0, alpha_rad, side, depression_rad)
    x_h, y_h, _ = body_to_level(x_b, y_b, z_b, roll_rad, pitch_rad)
    return math.hypot(x_h, y_h)


def is_ground_return(depth_m: float, height_agl_m: float, margin_m: float) -> bool:
    """A hit whose depth below the aircraft (z_h, m) reaches height AGL minus a margin.

    Such a hit is the street, not a wall (NOTES.md, "what 3D adds"). An unknown height
    (NaN) rejects nothing.
    """
    return depth_m >= height_agl_m - margin_m


def saturate(
    distance_m: float, rate_mps: float, d_safe_m: float, rate_deadband_mps: float = 0.0
) -> tuple[float, float]:
    """Eq. 5: (E, kept rate). E = D - D_safe where negative, else 0; the rate only if closing.

    Closing means rate < -rate_deadband_mps (the paper: deadband 0, any negative rate).
    """
    e = distance_m - d_safe_m
    return (e if e < 0.0 else 0.0), (rate_mps if rate_mps < -rate_deadband_mps else 0.0)


def pid_input(error_m: float, rate_mps: float, rate_weight_s: float) -> float:
    """The PID input E + w * dD/dt, m (the paper adds them with w = 1 s)."""
    return error_m + rate_weight_s * rate_mps


class BeamConditioner:
    """Eqs. 2-5 for one beam, remembering the last attitude for the rate's tilt term.

    `condition` returns the tuple (x_h m, y_h m, z_h m, D_ned m, ground, obstacle distance m,
    rate of approach m/s, E m, PID input m); the obstacle distance is D_ned, or inf for no
    obstacle or a ground return. Switches: `transform_enabled` False uses the range as if
    level (the paper's 2D simplification: D_ned = range, times the cosine of a mount
    depression if any; z_h = 0, no ground rejection); `roof_margin_m` > 0, the roof variant: a
    hit at least that far below the aircraft that holds its depth (`ROOF_WINDOW_S`) is a roof
    (`roof` says so; `raw_range_m`, the tick's last reading, feeds the test): its obstacle
    distance is where the beams meet it wings level, depth / tan(depression), not closing. A
    tilted beam's hit on a flat roof moves with the roll (rolling toward a side brings that
    side's hit in), a phantom wall that reverses every committed turn over a low block; the
    roof stays an obstacle, as what stands beyond it is hidden from the beam (with
    `roof_not_nearer_than_hit`, never nearer than the hit itself, while D_safe is below
    `roof_at_hit_below_d_safe_m`);
    `attitude_rate_term` adds D * d(scale)/dt to the rate, so the rate of D_ned is that of the
    horizontal distance, not of the slant range that the beam's tilt also changes. `pan_rad`
    is the pan mount's reported angle (0: the paper's body-fixed beams).
    """

    def __init__(
        self,
        side: int,
        alpha_rad: float,
        d_safe_m: float,
        rate_weight_s: float,
        ground_margin_m: float,
        transform_enabled: bool = True,
        attitude_rate_term: bool = True,
        rate_deadband_mps: float = 0.0,
        rate_horizon_m: float = INF,
        depression_rad: float = 0.0,
        closing_only_m: float = 0.0,
        roof_margin_m: float = 0.0,
        roof_min_swing_m: float = 0.0,
        roof_not_nearer_than_hit: bool = False,
        roof_at_hit_below_d_safe_m: float = INF,
    ) -> None:
        if side not in (LEFT, RIGHT):
            raise ValueError(f"side = {side!r}: expected LEFT (-1) or RIGHT (+1)")
        self.side = side
        self.alpha_rad = alpha_rad
        self.d_safe_m = d_safe_m
        self.rate_weight_s = rate_weight_s
        self.ground_margin_m = ground_margin_m
        self.transform_enabled = transform_enabled
        self.attitude_rate_term = attitude_rate_term
        self.rate_deadband_mps = rate_deadband_mps
        self.rate_horizon_m = rate_horizon_m
        self.depression_rad = depression_rad
        self.closing_only_m = closing_only_m
        self.roof_margin_m = roof_margin_m
        self.roof_min_swing_m = roof_min_swing_m
        self.roof_not_nearer_than_hit = roof_not_nearer_than_hit
        self.roof_at_hit_below_d_safe_m = roof_at_hit_below_d_safe_m
        self._pan_rad = 0.0
        self._x_b, self._y_b, self._z_b = body_hit_point(1.0, alpha_rad, side, depression_rad)
        self.reset()

    def reset(self) -> None:
        self._scale_prev: float | None = None
        self._depths: deque[float] = deque()  # the roof variant's raw hit depths, m
        self._reaches: deque[float] = deque()  # and their horizontal distances, m
        self.roof = False  # the last tick's hit was a roof (the roof variant)

    def _holds_depth(
        self, raw_depth_m: float, raw_reach_m: float, depth_m: float, dt_s: float
    ) -> bool:
        """The roof variant: the last ROOF_WINDOW_S of raw hit depths (this tick's included)
        lie within ROOF_TOL_M of each other and of `depth_m`, at least roof_margin_m down; and
        with `roof_min_swing_m`, their horizontal distances spread at least that much (the bank
        moved the hit while its depth held: a roof, not a wall the beam slides along)."""
        window, reaches = self._depths, self._reaches
        window.append(raw_depth_m)
        reaches.append(raw_reach_m)
        ticks = max(1, round(ROOF_WINDOW_S / dt_s)) if dt_s > 0.0 else 1
        while len(window) > ticks:
            window.popleft()
            reaches.popleft()
        if len(window) < ticks or not depth_m >= self.roof_margin_m:
            return False
        if math.isnan(sum(window)):  # a pulse without a return: the depth is not known to hold
            return False
        low, high = min(window), max(window)
        if not (high - low <= ROOF_TOL_M and low - ROOF_TOL_M <= depth_m <= high + ROOF_TOL_M):
            return False
        return self.roof_min_swing_m <= 0.0 or max(reaches) - min(reaches) >= self.roof_min_swing_m

    def condition(
        self,
        range_m: float,
        range_rate_mps: float,
        roll_rad: float,
        pitch_rad: float,
        height_agl_m: float,
        dt_s: float,
        pan_rad: float = 0.0,
        raw_range_m: float = math.nan,
    ) -> tuple[float, float, float, float, bool, float, float, float, float]:
        if pan_rad != self._pan_rad:  # the pan mount turned the beam: eq. 2's unit vector
            self._pan_rad = pan_rad
            self._x_b, self._y_b, self._z_b = body_hit_point(
                1.0, self.alpha_rad, self.side, self.depression_rad, pan_rad
            )
        if self.transform_enabled:
            ux, uy, uz = body_to_level(self._x_b, self._y_b, self._z_b, roll_rad, pitch_rad)
            scale = math.hypot(ux, uy)
        else:
            ux, uy, uz, scale = self._x_b, self._y_b, 0.0, math.hypot(self._x_b, self._y_b)
        scale_prev, self._scale_prev = self._scale_prev, scale
        roof = self.roof_margin_m > 0.0 and self.transform_enabled
        if roof:  # every tick, so the window is the last ROOF_WINDOW_S
            roof = self._holds_depth(uz * raw_range_m, scale * raw_range_m, uz * range_m, dt_s)
        self.roof = roof
        if range_m == INF:
            return INF, INF, math.nan, INF, False, INF, 0.0, 0.0, 0.0
        x_h, y_h, z_h = ux * range_m, uy * range_m, uz * range_m
        d_ned = scale * range_m
        ground = self.transform_enabled and is_ground_return(
            z_h, height_agl_m, self.ground_margin_m
        )
        if ground:
            return x_h, y_h, z_h, d_ned, True, INF, 0.0, 0.0, 0.0
        if roof:  # variant: where the beam meets the roof wings level, and not closing
            obstacle_m, rate = self._roof_distance_m(z_h), 0.0
            narrow = self.d_safe_m < self.roof_at_hit_below_d_safe_m  # no room for full bank
            if self.roof_not_nearer_than_hit and narrow:  # a raised beam's hit moves it out
                obstacle_m = max(obstacle_m, d_ned)
        else:
            obstacle_m, rate = d_ned, scale * range_rate_mps
            if self.attitude_rate_term and scale_prev is not None and dt_s > 0.0:
                rate += range_m * (scale - scale_prev) / dt_s
        e, rate_kept = saturate(obstacle_m, rate, self.d_safe_m, self.rate_deadband_mps)
        if obstacle_m >= self.closing_only_m > 0.0 and rate > -CLOSING_MIN_MPS:
            e = 0.0  # variant: beyond closing_only_m a wall that does not close (a street's side)
        if obstacle_m >= self.rate_horizon_m:  # variant: a far obstacle's closing rate is ignored
            rate_kept = 0.0
        u_in = pid_input(e, rate_kept, self.rate_weight_s)
        return x_h, y_h, z_h, d_ned, False, obstacle_m, rate, e, u_in

    def _roof_distance_m(self, depth_m: float) -> float:
        """The roof variant: how far ahead a beam at the mount's depression, wings level, meets
        a roof `depth_m` below: depth / tan(depression); never, for level beams."""
        if self.depression_rad <= 0.0:
            return INF
        return depth_m / math.tan(self.depression_rad)
