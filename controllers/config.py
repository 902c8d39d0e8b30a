"""Every parameter of the guidance law, in frozen dataclasses (the named presets: laws.py).

The dataclasses are built either in code or from a TOML table by ``sim3d.tomlconfig`` (which
checks keys and types); the range checks live in each ``__post_init__`` and raise
``ValueError("field = value: expected ...")`` so the loader can prefix the file and key.

Where the paper (Kownacki, *Guidance and obstacle avoidance of MAV in uncertain urban
environment*) gives a value, it is cited; it gives no PID gain, no bank limit and no filter
noise, so those are the project's choices, each justified at its field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from .health import HealthConfig

FilterKind = Literal["kalman", "lowpass"]
KalmanImplementation = Literal["closed_form", "filterpy"]
LogicPolicy = Literal["sum", "nearest", "commit"]


def require(name: str, value: object, ok: bool, expected: str) -> None:
    """Unless `ok`, ``ValueError("name = value: expected ...")``: sim3d.tomlconfig.require, copied
    because the flight software imports nothing of the simulator."""
    if not ok:
        raise ValueError(f"{name} = {value!r}: expected {expected}")


def finite(x: object) -> bool:
    """A real, finite number."""
    return isinstance(x, int | float) and math.isfinite(x)


@dataclass(frozen=True)
class PIDConfig:
    """Gains and limits of one PID. Units follow the PID's input and output.

    For the avoidance PIDs the input is metres (E + w dD/dt) and the output radians of roll; for
    the heading PID the input is radians of heading error and the output radians of roll.
    """

    kp: float = 0.0
    ki: float = 0.0  # per second
    kd: float = 0.0  # seconds
    output_limit: float = math.radians(30.0)  # |output| <= this
    integral_limit: float = math.inf  # |ki * integral| <= this (clamping anti-windup)
    derivative_tau_s: float = 0.0  # first-order filter on the derivative term; 0 = raw

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd"):
            v = getattr(self, name)
            require(name, v, finite(v) and v >= 0.0, "a finite number >= 0")
        require(
            "output_limit",
            self.output_limit,
            finite(self.output_limit) and self.output_limit > 0.0,
            "a finite number > 0",
        )
        require("integral_limit", self.integral_limit, self.integral_limit > 0.0, "a number > 0")
        require(
            "derivative_tau_s",
            self.derivative_tau_s,
            finite(self.derivative_tau_s) and self.derivative_tau_s >= 0.0,
            "a finite number >= 0 (seconds)",
        )


@dataclass(frozen=True)
class FilterConfig:
    """Per-beam range filter: estimator, gate, (re)acquisition, loss of track.

    Defaults: the MRL100 resolves better than 0.2 m (paper Table 1), so the range noise is
    taken as sigma = 0.1 m. The process noise is a white acceleration of the range; q = 20
    m^2/s^3 was chosen by measurement (docs/controllers.md): at 500 Hz the rate then follows a
    10 m/s change to 63 % in about 60 ms with about 0.5 m/s of noise (q = 200: 35 ms, 1.1 m/s).
    """

    kind: FilterKind = "kalman"
    implementation: KalmanImplementation = "closed_form"  # "filterpy" = reference, slower
    range_sigma_m: float = 0.1
    accel_psd_m2ps3: float = 20.0  # q in Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]
    initial_rate_sigma_mps: float = 10.0  # rate uncertainty at (re)acquisition
    gate_sigma: float = 4.0  # reject |innovation| > gate_sigma * sqrt(S) ...
    gate_floor_m: float = 1.0  # ... unless |innovation| <= this; the low-pass filter's gate
    confirm_pulses: int = 8  # consecutive consistent gated returns that (re)acquire a surface
    confirm_tol_m: float = 1.0  # how close each such return must be to the previous one
    confirm_max_gap_s: float = 0.01  # no-returns longer than this between them break the row
    coast_timeout_s: float = 0.1  # no accepted return for this long -> "no obstacle"
    lowpass_tau_s: float = 0.02  # time constant of the low-pass filter (kind = "lowpass")

    def __post_init__(self) -> None:
        require("kind", self.kind, self.kind in ("kalman", "lowpass"), "'kalman' or 'lowpass'")
        require(
            "implementation",
            self.implementation,
            self.implementation in ("closed_form", "filterpy"),
            "'closed_form' or 'filterpy'",
        )
        for name in (
            "range_sigma_m",
            "accel_psd_m2ps3",
            "initial_rate_sigma_mps",
            "gate_sigma",
            "gate_floor_m",
            "confirm_tol_m",
            "confirm_max_gap_s",
            "coast_timeout_s",
            "lowpass_tau_s",
        ):
            v = getattr(self, name)
            require(name, v, finite(v) and v > 0.0, "a finite number > 0")
        require(
            "confirm_pulses",
            self.confirm_pulses,
            isinstance(self.confirm_pulses, int) and self.confirm_pulses >= 1,
            "an integer >= 1",
        )


@dataclass(frozen=True)
class GuidanceConfig:
    """The whole law: geometry, saturation, PIDs, logic, waypoint autopilot, switches."""

    alpha_deg: float = 40.0  # V gap between the beams; paper's simulations used 40 deg
    # Both beams pitched down from the wing plane (deg); 0 = the paper's beams in the wing
    # plane. Owned here, not by the sensor, because it is part of a variant (docs/variants.md):
    # tilted down, the beams see the roofs of buildings lower than the flight altitude.
    depression_deg: float = 0.0
    # > 0: at the mission's altitude, tilted no steeper than meets level ground this far ahead
    # (m), so a low flight still sees walls beyond D_safe (sim3d/config/flight.py); 0 = off.
    depression_ground_min_m: float = 0.0
    d_safe_m: float = 50.0  # paper: D_safe = 50 m
    rate_weight_s: float = 1.0  # w in PID input E + w dD/dt; the paper adds them, w = 1 s
    rate_deadband_mps: float = 0.0  # closing slower than this is ignored; 0 = the paper
    bank_limit_deg: float = 30.0  # limit of the final roll command (deg; bank_limit_rad below)
    avoidance_pid: PIDConfig = field(
        default_factory=lambda: PIDConfig(kp=0.02, output_limit=math.radians(30.0))
    )
    heading_pid: PIDConfig = field(
        default_factory=lambda: PIDConfig(kp=0.7, output_limit=math.radians(30.0))
    )
    filter: FilterConfig = field(default_factory=FilterConfig)
    filtering_enabled: bool = True  # False: raw range, rate by finite difference
    transform_enabled: bool = True  # False: the paper's 2D simplification (range as if level)
    attitude_rate_term: bool = True  # rate of D_ned includes the change of the beam's tilt
    ground_margin_m: float = 2.0  # a hit deeper than height_agl - margin is the ground
    logic_policy: LogicPolicy = "sum"  # provisional until measured by sweep (NOTES.md)
    # --- Variants beyond the paper (docs/variants.md, docs/where_users_fly.md); defaults: the paper
    # Keep the rate of approach only for obstacles nearer than this (m); inf = at any range,
    # as NOTES.md reads eq. 5. A wall far ahead then no longer wakes both PIDs at once.
    rate_horizon_m: float = math.inf
    # "commit": once both sides act on a closing obstacle, turn one way (away from the nearer
    # side) and keep that way until both PIDs are idle; commit_tie_m: |D_L - D_R| below this is
    # a tie, broken toward the autopilot's wish.
    commit_tie_m: float = 2.0
    # "commit" starts only when both obstacles close faster than this (m/s): a wall across the
    # path closes at about the airspeed, a street's two side walls hardly at all while the
    # aircraft weaves between them (there, the sum centres). 0 = any closing.
    commit_closing_mps: float = 0.0
    # A committed turn may bank up to this (deg; 0 = bank_limit_deg): 45 deg at 10 m/s is a
    # 10.2 m radius against 40's 12.2 m, within the airframe's load-factor limit (52 deg,
    # aircraft/twinstar/systems/autopilot.xml); even at 45 ("A committed turn that banks ...").
    commit_bank_limit_deg: float = 0.0
    # A committed turn banks to its limit at once while both sides act (False: the larger PID
    # output, which reaches the limit only 17.5 m inside D_safe at kp 0.04): a wall ahead is
    # then turned from with the whole room the beams found, not the room left once the error
    # has grown (docs/where_users_fly.md, "A commitment at full bank, a commitment that holds").
    commit_full_bank: bool = False
    # A commitment holds this long (s, 0 = off) against one side alone asking the other way:
    # in a gap narrower than two turn radii a turn reversed after a fraction of a second has
    # spent the room both ways (docs/where_users_fly.md, the same section).
    commit_hold_s: float = 0.0
    # The side walls' distances (controllers/street.py's traces, needs d_safe_street_fraction)
    # in the commitment: commit_room_tiebreak breaks a tie toward the side with more room
    # instead of the autopilot's wish; commit_min_room_m (m, 0 = off): never commit toward a
    # side wall nearer than this while the other side has more room.
    commit_room_tiebreak: bool = False
    commit_min_room_m: float = 0.0
    # The commitment never turns a way whose path (a committed-bank arc, controllers/
    # turn_room.py) passes nearer than this (m, 0 = off) to a wall the beams saw in the last
    # few seconds, while the other way's passes farther; commit_turn_room_wind: that path drifts
    # with the wind (GPS velocity less the airspeed along the heading), as the turn will (it
    # shapes the path of this and of commit_turn_room_choose_s; with neither on, it does nothing,
    # so `--ablate no_room_choice` may leave it on).
    commit_turn_room_m: float = 0.0
    commit_turn_room_wind: bool = False
    # (s, 0 = off) The commitment turns the way whose arc passes farther from the walls seen in
    # the last this long (the floor's memory too); rooms within 1 m are a tie (the nearer rule).
    commit_turn_room_choose_s: float = 0.0
    # A crosswind in the commitment (s, 0 = off): the upwind side's obstacle counts the
    # crosswind (GPS ground speed x sin of the shaped crab angle) times this farther, the drift
    # a turn downwind takes over that long; about 2 s is a 90 degree turn at the bank limit.
    commit_upwind_s: float = 0.0
    # One side's PID alone acts and the waypoint autopilot asks for a harder turn the same
    # way, away from that obstacle: command the autopilot's roll (controllers/logic.py).
    # False = the paper (the PID's output).
    follow_agreeing_autopilot: bool = False
    # After an avoidance ends, fly wings level this long before the autopilot may turn back
    # toward the waypoint (s); and limit how fast the autopilot's roll may change (rad/s).
    return_delay_s: float = 0.0
    autopilot_roll_rate_radps: float = math.inf
    # The waypoint autopilot steers the ground track (the course of the GPS velocity) at the
    # waypoint instead of the nose (the paper's heading): in a crosswind the nose is crabbed
    # into the wind and a heading-steered path bends downwind. Below 1 m/s ground speed the
    # course is undefined and the heading is used.
    track_navigation: bool = False
    # The beams follow the ground track: the law commands the rangefinders' pan mount (hardware,
    # sim3d/sensors/pan_mount.py) to the crab angle, the course of the GPS velocity less the
    # heading, so the V looks where the aircraft goes, not where its nose points; eq. 2 uses the
    # angle the mount reports. Below 1 m/s ground speed the mount is commanded to 0.
    track_sensing: bool = False
    # Track sensing pans only for a crab angle beyond this (deg), faded in to the whole angle
    # at twice it: a steady wind's crab (up to 30 deg at 5 m/s) is followed, calm air's few
    # degrees of sideslip in turns are not. 0 = follow every crab.
    pan_deadband_deg: float = 5.0
    # The crab's low-pass time constant once a wind's crab is established (s): blended from
    # the 1 s that keeps calm air's sideslip off the beams (below the deadband) to this (above
    # twice it): in a wind a turn swings the crab tens of degrees in a couple of seconds. 1.0 =
    # one low-pass (no better at 0.25: docs/where_users_fly.md, "A wind's crab followed faster").
    crab_tau_wind_s: float = 1.0
    # Look into the turn: the pan mount leads the V by the turn this many seconds ahead, the
    # coordinated turn rate g tan(roll) / V (V = airspeed_cmd_mps) times this, toward the
    # lower wing, on top of track sensing's crab. A turn toward the goal at a junction then
    # sees the corner it is about to cut, which the V on the nose does not. 0 = off.
    pan_turn_lead_s: float = 0.0
    # Track navigation through the same shaping: the autopilot steers heading + the shaped crab
    # (the course in a wind, the heading in calm air, where the course differs only by a turn's
    # sideslip). Used only with track_navigation.
    track_navigation_shaped: bool = False
    # No weave along a street: beyond this distance (m) an obstacle that is not closing (a
    # street's side wall seen by the side beam, a kerbside tree the beam slides along) is no
    # threat; it counts again once it closes faster than 1 m/s or comes nearer. 0 = off.
    closing_only_m: float = 0.0
    # Truly 3D returns: a hit at least this far (m) below the aircraft whose depth holds is a
    # flat roof (controllers/conditioning.py ROOF_WINDOW_S); it counts where the beams meet it
    # wings level, not closing, not where the roll has put the hit. 0 = off.
    roof_margin_m: float = 0.0
    # With roof_margin_m: a roof also needs its hit's horizontal distance to have spread this
    # much (m) over the window while the depth held (the bank moved the hit: a roof, not a side
    # wall the beam slides along in straight flight, whose depth holds too). 0 = not needed.
    roof_min_swing_m: float = 0.0
    # With roof_margin_m: a roof never counts nearer than its own hit, max(depth / tan(dep),
    # the hit's horizontal distance). A bank toward the roof still does not pull it in (the
    # level-beam distance holds); a bank away moves it out with the raised beam's hit, instead of
    # holding it at the level-beam distance, inside a narrow street's D_safe, at full bank.
    roof_not_nearer_than_hit: bool = False
    # With roof_not_nearer_than_hit: only while D_safe is below this (m), that is in a street
    # narrower than the paper's D_safe fits (controllers/street.py) or near a waypoint, where a
    # full-bank turn has no room; in wider streets a roof keeps its level-beam distance. inf =
    # always.
    roof_at_hit_below_d_safe_m: float = math.inf
    # D_safe grows with the turn radius at the bank limit: max(d_safe_m, k * V^2/(g tan(bank)))
    # with V = airspeed_cmd_mps; 0 = fixed D_safe (the paper).
    d_safe_turn_radii: float = 0.0
    # D_safe follows the street (controllers/street.py): this fraction of the side walls'
    # range on the street's centre line, the width from straight, parallel traces of both
    # beams' hits, never below d_safe_street_floor_m nor above D_safe (the paper's 50 m is 0.86
    # of a 40 m street's). 0 = fixed D_safe (the paper).
    d_safe_street_fraction: float = 0.0
    d_safe_street_floor_m: float = 25.0
    # The width is unknown while either side's share of it is under this (m): a wall closing
    # in at a shallow angle ahead, whose line runs through the aircraft, is no street side.
    # 0 = any share (robust_street as measured).
    d_safe_street_min_side_m: float = 0.0
    # Near a waypoint, D_safe is at most the waypoint's distance less the acceptance radius plus
    # this margin (m), never below d_safe_street_floor_m: a wall beyond the waypoint does not
    # stand between the aircraft and it, and the floor still leaves room to turn once it is
    # reached (the street D_safe's floor). 0 = off (the paper).
    d_safe_waypoint_margin_m: float = 0.0
    acceptance_radius_m: float = 20.0  # a waypoint this near (horizontally) is reached
    airspeed_cmd_mps: float = 10.0  # for the autopilot's airspeed hold; paper V = 10 m/s
    # The beam health monitor (controllers/health.py): reports dead and stuck beams, and a
    # stuck beam's readings are withheld; no effect at all on healthy beams.
    health: HealthConfig = field(default_factory=HealthConfig)

    @property
    def bank_limit_rad(self) -> float:
        """The bank limit in radians, as the logic, the autopilot and the FDM use it."""
        return math.radians(self.bank_limit_deg)

    @property
    def commit_bank_limit_rad(self) -> float:
        """The bank limit of a committed turn, radians (the bank limit unless raised)."""
        return math.radians(max(self.commit_bank_limit_deg, self.bank_limit_deg))

    @property
    def roll_limit_rad(self) -> float:
        """The largest roll the law ever commands, radians: the flight model's own limit (the
        committed turn's, never below the bank limit)."""
        return self.commit_bank_limit_rad

    @property
    def effective_d_safe_m(self) -> float:
        """D_safe in use: the configured one, or k turn radii at the bank limit if larger."""
        if self.d_safe_turn_radii <= 0.0:
            return self.d_safe_m
        radius_m = self.airspeed_cmd_mps**2 / (9.80665 * math.tan(self.bank_limit_rad))
        return max(self.d_safe_m, self.d_safe_turn_radii * radius_m)

    def __post_init__(self) -> None:
        require(
            "alpha_deg",
            self.alpha_deg,
            finite(self.alpha_deg) and 0.0 < self.alpha_deg < 180.0,
            "a number in (0, 180) degrees",
        )
        require(
            "depression_deg",
            self.depression_deg,
            finite(self.depression_deg) and -45.0 < self.depression_deg < 45.0,
            "a number in (-45, 45) degrees",
        )
        for name in (
            "d_safe_m",
            "d_safe_street_floor_m",
            "acceptance_radius_m",
            "airspeed_cmd_mps",
        ):
            v = getattr(self, name)
            require(name, v, finite(v) and v > 0.0, "a finite number > 0")
        require(
            "crab_tau_wind_s",
            self.crab_tau_wind_s,
            finite(self.crab_tau_wind_s) and self.crab_tau_wind_s >= 0.02,
            "a time >= 0.02 s (1 = the calm-air low-pass everywhere)",
        )
        for name in (
            "depression_ground_min_m",
            "rate_weight_s",
            "rate_deadband_mps",
            "ground_margin_m",
            "commit_tie_m",
            "commit_closing_mps",
            "commit_min_room_m",
            "commit_turn_room_m",
            "commit_turn_room_choose_s",
            "commit_hold_s",
            "commit_upwind_s",
            "return_delay_s",
            "d_safe_turn_radii",
            "d_safe_street_fraction",
            "d_safe_street_min_side_m",
            "d_safe_waypoint_margin_m",
            "closing_only_m",
            "roof_margin_m",
            "roof_min_swing_m",
            "pan_deadband_deg",
            "pan_turn_lead_s",
        ):
            v = getattr(self, name)
            require(name, v, finite(v) and v >= 0.0, "a finite number >= 0")
        v = self.roof_at_hit_below_d_safe_m
        require("roof_at_hit_below_d_safe_m", v, v > 0.0, "a number > 0 (inf: always)")
        require(
            "bank_limit_deg",
            self.bank_limit_deg,
            finite(self.bank_limit_deg) and 0.0 < self.bank_limit_deg < 90.0,
            "a number in (0, 90) degrees",
        )
        require(
            "logic_policy",
            self.logic_policy,
            self.logic_policy in ("sum", "nearest", "commit"),
            "'sum', 'nearest' or 'commit'",
        )
        require(
            "commit_bank_limit_deg",
            self.commit_bank_limit_deg,
            finite(self.commit_bank_limit_deg)
            and (self.commit_bank_limit_deg == 0.0 or self.bank_limit_deg
                 <= self.commit_bank_limit_deg <= 60.0),
            f"0 (off) or a bank in [bank_limit_deg = {self.bank_limit_deg:g}, 60] degrees",
        )  # fmt: skip
        for name in ("rate_horizon_m", "autopilot_roll_rate_radps"):
            v = getattr(self, name)
            require(name, v, isinstance(v, int | float) and v > 0.0, "a number > 0 (inf = off)")
        for name in (
            "filtering_enabled",
            "transform_enabled",
            "attitude_rate_term",
            "track_navigation",
            "track_sensing",
            "track_navigation_shaped",
            "follow_agreeing_autopilot",
            "commit_room_tiebreak",
            "commit_full_bank",
            "commit_turn_room_wind",
        ):
            v = getattr(self, name)
            require(name, v, isinstance(v, bool), "true or false")
        # The room and the wind come from parts of the law that must be on, not silently absent.
        needs_street = self.commit_min_room_m > 0.0 or self.commit_room_tiebreak is True
        require(
            "commit_min_room_m / commit_room_tiebreak",
            (self.commit_min_room_m, self.commit_room_tiebreak),
            not needs_street or self.d_safe_street_fraction > 0.0,
            "off unless d_safe_street_fraction > 0 (the side walls come from its traces)",
        )
        require(
            "commit_upwind_s",
            self.commit_upwind_s,
            self.commit_upwind_s == 0.0 or self.track_sensing or self.track_navigation_shaped,
            "0 unless track_sensing or track_navigation_shaped (the crab angle comes from them)",
        )
        for name, typ in (
            ("avoidance_pid", PIDConfig),
            ("heading_pid", PIDConfig),
            ("filter", FilterConfig),
            ("health", HealthConfig),
        ):
            v = getattr(self, name)
            require(name, v, isinstance(v, typ), f"a {typ.__name__}")
