"""The whole guidance law in one object: pulses and attitude in, roll command out.

Per tick, in the order of the paper's Figs. 4 and 5::

    pulses --filter--> range, rate --eqs. 2-4--> D_ned, z_h --ground?--> --eq. 5--> PID input
    PID input --left/right PID--> u_L, u_R --logic (eq. 6) + autopilot (eq. 8)--> roll command

Every intermediate signal is returned, so the recorder and the tests can see inside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .conditioning import LEFT, RIGHT, BeamConditioner
from .config import GuidanceConfig
from .filters import RangeFilter, RawRange
from .health import BeamHealthMonitor, BeamStatus
from .logic import LogicController, LogicMode, follow_agreeing_autopilot
from .pid import PID
from .street import StreetSafeDistance
from .turn_room import MEMORY_S, TurnRoom
from .waypoint import HeadingAutopilot, WaypointList

# Below this ground speed the course is undefined: track navigation falls back on the heading.
_MIN_COURSE_SPEED_MPS = 1.0
# Track sensing follows the crab angle through a first-order low-pass of this time constant:
# a wind's crab changes over seconds (a turn), sideslip in a turn's entry within a second.
_CRAB_TAU_S = 1.0
_G_MPS2 = 9.80665  # standard gravity: the coordinated turn rate of the turn-lead pan


@dataclass(frozen=True, slots=True)
class BeamSignals:
    """One beam's signals this tick. Level frame: heading-free, z down (see conditioning)."""

    raw_range_m: float  # last pulse's range; NaN = no return or no pulse yet
    filtered_range_m: float  # along the beam; inf = no obstacle
    range_rate_mps: float  # of the filtered range; negative = closing
    x_level_m: float  # hit point in the level frame (inf when no obstacle)
    y_level_m: float
    z_level_m: float  # depth of the hit below the aircraft (NaN when no obstacle)
    horizontal_m: float  # eq. 4 D_ned of the hit; inf = no obstacle
    ground: bool  # the hit is the ground (ignored as an obstacle)
    obstacle_m: float  # D_ned used by saturation and logic; inf = none or ground
    approach_rate_mps: float  # dD_ned/dt; negative = closing
    error_m: float  # eq. 5 saturated E (<= 0)
    pid_input_m: float  # E + w * kept rate (<= 0)
    pid_output_rad: float  # this side's PID output (signed roll)
    status: BeamStatus = BeamStatus.OK  # the health monitor's verdict (controllers/health.py)
    roof: bool = False  # the roof variant: a flat roof below, counted where a level beam meets it


@dataclass(frozen=True, slots=True)
class GuidanceOutput:
    """The law's output for one tick."""

    roll_cmd_rad: float  # commanded roll, limited to the bank limit; positive = right
    mode: LogicMode
    phi_ap_rad: float  # the waypoint autopilot's roll
    waypoint_index: int  # index of the active waypoint (== count once all are reached)
    mission_complete: bool
    left: BeamSignals
    right: BeamSignals
    pan_cmd_rad: float = 0.0  # the rangefinders' pan mount command (track_sensing); 0 = fixed
    d_safe_m: float = math.nan  # D_safe this tick's errors used (m)


class GuidanceLaw:
    """Kownacki's guidance law with the project's readings (docs/controllers.md).

    `waypoints_ne_m` is (N, 2) [north, east] m in NED. Deterministic: no randomness, no
    clock; the same calls give the same outputs.
    """

    def __init__(
        self, config: GuidanceConfig, waypoints_ne_m: Sequence[Sequence[float]] | np.ndarray
    ) -> None:
        self.config = config
        cfg = config
        self.waypoints = WaypointList(waypoints_ne_m, cfg.acceptance_radius_m)
        self.autopilot = HeadingAutopilot(cfg.heading_pid, cfg.bank_limit_rad)
        alpha = math.radians(cfg.alpha_deg)
        self._filters = tuple(
            RangeFilter(cfg.filter) if cfg.filtering_enabled else RawRange(cfg.filter)
            for _ in (LEFT, RIGHT)
        )
        self._conditioners = tuple(
            BeamConditioner(
                side,
                alpha,
                cfg.effective_d_safe_m,
                cfg.rate_weight_s,
                cfg.ground_margin_m,
                cfg.transform_enabled,
                cfg.attitude_rate_term,
                cfg.rate_deadband_mps,
                cfg.rate_horizon_m,
                math.radians(cfg.depression_deg),
                cfg.closing_only_m,
                cfg.roof_margin_m,
                cfg.roof_min_swing_m,
                cfg.roof_not_nearer_than_hit,
                cfg.roof_at_hit_below_d_safe_m,
            )
            for side in (LEFT, RIGHT)
        )
        # An obstacle on the left (negative input on the left beam) must roll right (> 0):
        # the left PID's output sign is -1, the right's +1 (paper sec. 2.4).
        self._pids = (
            PID(cfg.avoidance_pid, sign=-1.0, reset_on_zero=True),
            PID(cfg.avoidance_pid, sign=1.0, reset_on_zero=True),
        )
        self.logic = LogicController(
            cfg.logic_policy, cfg.bank_limit_rad, cfg.commit_tie_m, cfg.commit_closing_mps,
            cfg.commit_room_tiebreak, cfg.commit_min_room_m, cfg.commit_bank_limit_rad,
            cfg.commit_full_bank, cfg.commit_hold_s, cfg.commit_turn_room_m,
            cfg.commit_turn_room_choose_s > 0.0,
        )  # fmt: skip
        self.health = BeamHealthMonitor(cfg.health)
        self._turn_room = None
        if cfg.commit_turn_room_m > 0.0 or cfg.commit_turn_room_choose_s > 0.0:
            self._turn_room = TurnRoom(
                cfg.airspeed_cmd_mps, cfg.commit_bank_limit_rad, cfg.commit_turn_room_wind,
                cfg.commit_turn_room_choose_s or MEMORY_S,
            )  # fmt: skip
        self._street = None
        if cfg.d_safe_street_fraction > 0.0:
            self._street = StreetSafeDistance(
                cfg.effective_d_safe_m, cfg.d_safe_street_fraction,
                min(cfg.d_safe_street_floor_m, cfg.effective_d_safe_m), alpha,
                cfg.d_safe_street_min_side_m,
            )  # fmt: skip
        self.reset()

    def reset(self) -> None:
        """Back to the state after construction (first waypoint, no tracks, PIDs at rest)."""
        self.waypoints.reset()
        self.autopilot.reset()
        for part in (*self._filters, *self._conditioners, *self._pids, self.logic, self.health):
            part.reset()
        if self._turn_room is not None:
            self._turn_room.reset()
        if self._street is not None:
            self._street.reset()
            for cond in self._conditioners:
                cond.d_safe_m = self._street.value_m
        self._clock_s: float | None = None
        self._since_avoidance_s = math.inf  # time since an avoidance PID last acted
        self._phi_ap_prev = 0.0
        # The low-passed crab angle (track sensing, shaped navigation); None until the first
        # course, which it starts from: a flight that starts crabbed is already tracking.
        self._crab_rad: float | None = None

    def _shaped_crab(self, crab_rad: float, dt_s: float) -> float:
        """This tick's crab angle (course less heading), low-passed (`_CRAB_TAU_S`) and faded in
        above the deadband: what track sensing pans to (and shaped track navigation steers by),
        so the beams follow a wind's steady crab but not the few degrees of sideslip that come
        and go in every calm-air turn (which, followed, cost missions: docs/where_users_fly.md,
        "The pan in calm air.")."""
        crab = crab_rad if self._crab_rad is None else self._crab_rad
        dead = math.radians(self.config.pan_deadband_deg)
        tau_s = _CRAB_TAU_S
        if self.config.crab_tau_wind_s != _CRAB_TAU_S:  # a wind's crab: follow it faster
            tau_s += _fade(crab, dead) * (self.config.crab_tau_wind_s - _CRAB_TAU_S)
        crab += math.remainder(crab_rad - crab, 2.0 * math.pi) * min(dt_s / tau_s, 1.0)
        # Kept within +-pi: a wind near the airspeed can turn the course through 180 degrees
        # of the nose, and an angle that walked past it would pan the beams by 360 degrees
        # more than the crab (the mount then holds its travel limit instead of the crab).
        crab = math.remainder(crab, 2.0 * math.pi)
        self._crab_rad = crab
        return crab * _fade(crab, dead)

    def _govern_return(
        self, phi_ap_rad: float, left: BeamSignals, right: BeamSignals, dt_s: float
    ) -> float:
        """The return-to-waypoint variant: after an avoidance, wings level for
        `return_delay_s`, and the autopilot's roll rate-limited (both off in the paper)."""
        cfg = self.config
        if left.pid_output_rad != 0.0 or right.pid_output_rad != 0.0:
            self._since_avoidance_s = 0.0
        else:
            self._since_avoidance_s += dt_s
        if self._since_avoidance_s < cfg.return_delay_s:
            phi_ap_rad = 0.0
        max_step = cfg.autopilot_roll_rate_radps * dt_s
        prev = self._phi_ap_prev
        phi_ap_rad = min(max(phi_ap_rad, prev - max_step), prev + max_step)
        self._phi_ap_prev = phi_ap_rad
        return phi_ap_rad

    def step(
        self,
        pulse_times_s: np.ndarray | Sequence[float],
        ranges_m: np.ndarray,
        roll_rad: float,
        pitch_rad: float,
        position_ned_m: np.ndarray | Sequence[float],
        heading_rad: float,
        height_agl_m: float,
        dt_s: float,
        velocity_ned_mps: np.ndarray | Sequence[float] | None = None,
        pan_rad: float = 0.0,
    ) -> GuidanceOutput:
        """One control tick.

        pulse_times_s (K,) s, non-decreasing, the pulses since the last tick (K may be 0);
        ranges_m (K, 2) m, columns [left, right], NaN = no return; roll, pitch and heading in
        rad (NED Euler angles); position_ned_m (3,); height_agl_m (NaN if unknown: no ground
        rejection); dt_s the time since the last tick (PIDs, rate of the beams' tilt);
        velocity_ned_mps (3,) the GPS velocity, m/s (used by `track_navigation` and
        `track_sensing`; None: unknown); pan_rad the angle the rangefinders' pan mount reports
        (0 for body-fixed beams).
        """
        roll_rad, pitch_rad, heading_rad = float(roll_rad), float(pitch_rad), float(heading_rad)
        height_agl_m, dt_s = float(height_agl_m), float(dt_s)
        times = np.asarray(pulse_times_s, dtype=float).reshape(-1)
        ranges = np.asarray(ranges_m, dtype=float)
        if ranges.shape != (times.shape[0], 2):
            raise ValueError(
                f"ranges_m shape {ranges.shape}: expected ({times.shape[0]}, 2) [left, right]"
            )
        north, east = float(position_ned_m[0]), float(position_ned_m[1])
        if times.shape[0]:
            t_list = times.tolist()
            cols = ranges.T.tolist()
            self._clock_s = t_list[-1]
            status = self.health.update(t_list, cols, north, east, self._clock_s)
            for f, col, st in zip(self._filters, cols, status, strict=True):
                # A stuck beam's readings are withheld (as no return); healthy ones pass as is.
                f.feed(t_list, [math.nan] * len(col) if st is BeamStatus.STUCK else col)
        else:
            if self._clock_s is not None:
                self._clock_s += dt_s
                for f in self._filters:
                    f.coast_to(self._clock_s)
            status = self.health.update((), ((), ()), north, east, self._clock_s)

        if self.waypoints.update(north, east):
            self.autopilot.reset()
        course_rad = _course(velocity_ned_mps)  # over the ground; None if unknown or too slow
        cfg = self.config
        shaped_nav = cfg.track_navigation and cfg.track_navigation_shaped
        steer_rad, pan_cmd, shaped_crab = heading_rad, 0.0, 0.0
        if course_rad is not None and (cfg.track_sensing or shaped_nav):
            shaped_crab = self._shaped_crab(course_rad - heading_rad, dt_s)
            if cfg.track_sensing:
                pan_cmd = shaped_crab
            if shaped_nav:  # the course, but only for a wind's crab
                steer_rad = heading_rad + shaped_crab
        if cfg.pan_turn_lead_s > 0.0:  # look into the turn: where the track will be
            turn_rate_radps = _G_MPS2 * math.tan(roll_rad) / cfg.airspeed_cmd_mps
            pan_cmd += cfg.pan_turn_lead_s * turn_rate_radps
        if cfg.track_navigation and not shaped_nav and course_rad is not None:
            steer_rad = course_rad
        phi_ap = self.autopilot.step(self.waypoints.current, north, east, steer_rad, dt_s)
        pan_rad = float(pan_rad)

        beams = []
        for f, cond, pid, st in zip(
            self._filters, self._conditioners, self._pids, status, strict=True
        ):
            r, rate = f.range_m, f.rate_mps
            x_h, y_h, z_h, d_ned, ground, obst, d_rate, e, u_in = cond.condition(
                r, rate, roll_rad, pitch_rad, height_agl_m, dt_s, pan_rad, f.last_raw_m
            )
            u = pid.step(u_in, dt_s)
            beams.append(
                BeamSignals(
                    f.last_raw_m,
                    r,
                    rate,
                    x_h,
                    y_h,
                    z_h,
                    d_ned,
                    ground,
                    obst,
                    d_rate,
                    e,
                    u_in,
                    u,
                    st,
                    cond.roof,
                )
            )
        left, right = beams
        d_safe_m = self._conditioners[0].d_safe_m
        next_d_safe_m = cfg.effective_d_safe_m
        hits = tuple(
            (b.x_level_m, b.y_level_m) if b.obstacle_m < math.inf else (math.inf,) * 2
            for b in (left, right)
        )
        turn_room = None
        if self._turn_room is not None:
            self._turn_room.remember(
                self._clock_s or 0.0, hits, north, east, heading_rad, velocity_ned_mps
            )
            track_rad = heading_rad if course_rad is None else course_rad
            turn_room = lambda: self._turn_room.clearance_m(  # noqa: E731
                north, east, track_rad, heading_rad
            )
        if self._street is not None:  # next tick's D_safe, from this tick's walls
            next_d_safe_m = self._street.update(
                self._clock_s or 0.0,
                hits,
                north, east, heading_rad, heading_rad if course_rad is None else course_rad,
                dt_s,
            )  # fmt: skip
        if cfg.d_safe_waypoint_margin_m > 0.0 and not self.waypoints.done:
            wp_north, wp_east = self.waypoints.current
            reach_m = math.hypot(wp_north - north, wp_east - east) - cfg.acceptance_radius_m
            next_d_safe_m = min(
                next_d_safe_m,
                max(reach_m + cfg.d_safe_waypoint_margin_m, cfg.d_safe_street_floor_m),
            )
        if self._street is not None or cfg.d_safe_waypoint_margin_m > 0.0:
            for cond in self._conditioners:
                cond.d_safe_m = next_d_safe_m
        phi_ap = self._govern_return(phi_ap, left, right, dt_s)
        # A crosswind carries a turn downwind: over commit_upwind_s of turning the drift is the
        # crosswind times that, so the upwind side's obstacle counts that much farther.
        upwind_m = 0.0
        if cfg.commit_upwind_s > 0.0 and shaped_crab != 0.0 and velocity_ned_mps is not None:
            ground_mps = math.hypot(float(velocity_ned_mps[0]), float(velocity_ned_mps[1]))
            upwind_m = -ground_mps * math.sin(shaped_crab) * cfg.commit_upwind_s  # > 0: from right
        room = (math.inf, math.inf)
        if self._street is not None and (cfg.commit_room_tiebreak or cfg.commit_min_room_m > 0.0):
            room = self._street.side_room_m(self._clock_s or 0.0, north, east)
        cmd, mode = self.logic.command(
            left.pid_output_rad,
            right.pid_output_rad,
            left.obstacle_m,
            right.obstacle_m,
            left.approach_rate_mps,
            right.approach_rate_mps,
            phi_ap,
            *room,
            upwind_m,
            self._clock_s,
            turn_room,
        )
        if cfg.follow_agreeing_autopilot:
            cmd = follow_agreeing_autopilot(cmd, left.pid_output_rad, right.pid_output_rad, phi_ap)
        return GuidanceOutput(
            cmd, mode, phi_ap, self.waypoints.index, self.waypoints.done, left, right, pan_cmd,
            d_safe_m,
        )  # fmt: skip


def _fade(crab_rad: float, deadband_rad: float) -> float:
    """How much of a low-passed crab is a wind's: 0 below the deadband, 1 above twice it (and
    always 1 without a deadband), linear between."""
    if deadband_rad <= 0.0:
        return 1.0
    return min(max((abs(crab_rad) - deadband_rad) / deadband_rad, 0.0), 1.0)


def _course(velocity_ned_mps: np.ndarray | Sequence[float] | None) -> float | None:
    """The course over the ground (rad from north) of a GPS velocity; None when unknown or
    slower than `_MIN_COURSE_SPEED_MPS`, where the course is undefined."""
    if velocity_ned_mps is None:
        return None
    v_n, v_e = float(velocity_ned_mps[0]), float(velocity_ned_mps[1])
    if math.hypot(v_n, v_e) <= _MIN_COURSE_SPEED_MPS:
        return None
    return math.atan2(v_e, v_n)
