"""The named guidance laws: the paper's, and each measured variant on top of the one before
(docs/variants.md), registered by name for `--controller_preset`.
"""

from __future__ import annotations

import math
from dataclasses import replace

from .config import GuidanceConfig, PIDConfig


class UnknownPresetError(ValueError):
    """A preset name that is not registered. The simulator maps it to its UnknownNameError."""


PAPER = GuidanceConfig()
"""The paper's values (alpha 40 deg, D_safe 50 m, V 10 m/s) and the project's documented
choices where the paper gives none (gains, bank limit, filter noise): see docs/controllers.md."""

JSBSIM_TUNED = replace(
    PAPER,
    # The paper's law with its parameters (D_safe 50 m, alpha 40 deg), gains tuned for the JSBSim
    # Twin Star by grid search on grid_a training cities (seeds 1-6; docs/controllers.md):
    # the avoidance PIDs' own limit is lifted so that under "sum" two saturated outputs no
    # longer cancel (the logic's bank limit still bounds the command).
    avoidance_pid=PIDConfig(kp=0.04, output_limit=1.5),
    heading_pid=PIDConfig(kp=0.5, output_limit=math.radians(30.0)),
    logic_policy="nearest",
)
"""The paper's law (no variant switched on), with gains tuned for the JSBSim airframe."""

ROBUST = replace(
    JSBSIM_TUNED,
    logic_policy="commit",
    rate_horizon_m=30.0,
    return_delay_s=2.0,
)
"""The paper's law and parameters plus three variants (docs/variants.md): the commitment
logic, a 30 m horizon on the rate of approach, and a 2 s wings-level hold before turning back
to the waypoint."""

ROBUST_3D = replace(
    ROBUST,
    # Measured on grid_a's first 100 unseen cities (docs/variants.md): 25 deg beat 10, 15, 20
    # and 30; a 40 deg bank beat 30 and 35 (45 deg overshoots to 55); with the tilted beams
    # the wings-level hold costs missions (0 s beat 1 and 2 s).
    depression_deg=25.0,
    bank_limit_deg=40.0,
    return_delay_s=0.0,
)
"""`robust` plus what the third dimension offers (docs/variants.md): both beams pitched 25
degrees down, so buildings lower than the flight altitude are obstacles rather than gaps into
a block, and a 40 degree bank limit, whose 12 m turn radius fits a 40 m street. The default of
`sim3d fly` until `robust_track`."""

ROBUST_TRACK = replace(ROBUST_3D, track_navigation=True, track_sensing=True)
"""`robust_3d` flown along the ground track (docs/where_users_fly.md, "Where users fly"): the
waypoint autopilot steers the course over the ground, and the rangefinders' pan mount turns the V to
the crab angle, so in wind the beams look where the aircraft goes rather than where its nose
points; the pan follows the crab through a 1 s low-pass and a 5 degree deadband, so calm air's
sideslip in turns leaves the beams on the nose. The default of `sim3d fly`: as good as
`robust_3d` in calm air, far better in wind (measured, docs/where_users_fly.md, "`robust_track`
everywhere.")."""

ROBUST_LEAD = replace(ROBUST_TRACK, pan_turn_lead_s=0.3)
"""`robust_track` looking into its turns (docs/where_users_fly.md, "Look into the turn"): the pan
mount leads the V by the turn 0.3 s ahead, g tan(roll) / V x 0.3 s toward the lower wing (10 degrees
at a 30 degree bank, 14 at the 40 degree limit), so a turn toward the goal sees the corner it
cuts. Ahead of `robust_track` in each of the eight distributions it was flown in
(docs/where_users_fly.md, "`robust_lead`: the 0.3 s lead everywhere."); the default of
`sim3d fly`."""

ROBUST_STREET = replace(ROBUST_LEAD, d_safe_street_fraction=0.86)
"""`robust_lead` with a D_safe that follows the street (docs/where_users_fly.md, "A D_safe that
follows the street"): 0.86 of the side walls' range on the street's centre line, so the paper's 50 m
in grid_a's 40 m streets and 34 m in a 27 m street, never below 25 m; the width comes from
straight, parallel traces of the two beams' hits along the ground track (controllers/street.py).
Measured on the same missions as `robust_lead` in the eight distributions of issue 18."""

ROBUST_WAYPOINT = replace(ROBUST_STREET, d_safe_waypoint_margin_m=15.0)
"""`robust_street` with a D_safe that knows the waypoint (docs/where_users_fly.md, "A D_safe that
knows the waypoint"): within 55 m of a waypoint D_safe is at most its distance less the 20 m
acceptance radius plus 15 m, never below 25 m, so walls and roofs beyond a goal no longer turn
the aircraft away from it. Measured on `robust_street`'s missions in the eight distributions
of issue 18 (2,500 paired): ahead or even in each, old_town and narrow most. The default of
`sim3d fly` until `robust_canyon`."""

ROBUST_ROOF = replace(ROBUST_WAYPOINT, roof_margin_m=5.0)
"""`robust_waypoint` with its roofs where the beams meet them level (docs/where_users_fly.md, "A
roof where the beams meet it level"): a return at least 5 m below the aircraft whose depth holds is
a flat roof, counted depth / tan(25 deg) ahead and not closing, so a bank no longer moves it
in and out and a committed turn over a low block no longer reverses. Measured on
`robust_waypoint`'s missions in the eight distributions of issue 18: even (+46 / -49 of
2,500), so not the default."""

ROBUST_SWING = replace(ROBUST_ROOF, roof_min_swing_m=2.0)
"""`robust_roof` whose roofs the bank must move (docs/where_users_fly.md, "A roof the bank moves"):
a roof's hits must also spread 2 m in horizontal distance over the depth test's window, what
5 degrees of bank does to a roof 12 m below, so a street's side wall, which the beam slides
along at a steady depth, is no longer taken for a roof. Against `robust_waypoint` on the same
missions: ahead in the eight distributions of issue 18 (+154 / -122 of 6,300 over root seeds
1 and 2), behind in grid_b, a family never tuned on (+15 / -34 of 400), so not the default."""

ROBUST_CANYON = replace(
    ROBUST_SWING,
    roof_not_nearer_than_hit=True,
    roof_at_hit_below_d_safe_m=45.0,
    # Below 23 m (50 m x tan 25 deg) the beams tilt less, to meet the ground 50 m ahead; at
    # every city's own altitude (25-30 m) they stay at 25 deg, so the hit45_* rows are its own.
    depression_ground_min_m=50.0,
)
"""`robust_swing` whose roofs, in a street narrower than about 36 m (D_safe below 45 m) or near a
waypoint, count where the beam meets them, never nearer (docs/where_users_fly.md, "Only where a
full-bank turn has no room"): there a roof counted at its level-beam distance held a full-bank
turn away from a low house across a 20 m street. Flown as `--controller_preset robust_swing
--controller.roof_not_nearer_than_hit true --controller.roof_at_hit_below_d_safe_m 45` on
`robust_waypoint`'s missions: ahead in the eight distributions of issue 18 (+139 / -108 of
5,900 over root seeds 1 and 2; 12 of the 16 targets met against 10), behind in grid_b, a family
never tuned on (+18 / -26 of 400, not resolved). Flown lower than 23 m its beams tilt no
steeper than meets the ground 50 m ahead (docs/where_users_fly.md, "Beams for a low flight";
helsinki at 10 m 68.5 -> 86.0 %). The default of `sim3d fly` until `robust_room`."""

ROBUST_ROOM = replace(ROBUST_CANYON, commit_turn_room_choose_s=3.0, commit_turn_room_wind=True)
"""`robust_canyon` whose commitment turns the way with more room (docs/where_users_fly.md, "A
side chosen by the room of its turn", "`robust_room`: the default"): when both beams close, the
side is the one whose committed-bank path (0.5 s straight, then 150 degrees at 12.2 m, drifted
by the wind the GPS velocity shows) passes farther from the walls the beams saw in the last 3 s,
the nearer obstacle deciding only a tie (within 1 m, or nothing seen). Flown as
`--controller_preset robust_canyon` plus those two keys on `robust_canyon`'s own missions
(docs/data/where_users_fly/choose3w_*). The default of `sim3d fly`."""

PRESETS: dict[str, GuidanceConfig] = {
    "paper": PAPER,
    "jsbsim_tuned": JSBSIM_TUNED,
    "robust": ROBUST,
    "robust_3d": ROBUST_3D,
    "robust_track": ROBUST_TRACK,
    "robust_lead": ROBUST_LEAD,
    "robust_street": ROBUST_STREET,
    "robust_waypoint": ROBUST_WAYPOINT,
    "robust_roof": ROBUST_ROOF,
    "robust_swing": ROBUST_SWING,
    "robust_canyon": ROBUST_CANYON,
    "robust_room": ROBUST_ROOM,
}


def preset(name: str) -> GuidanceConfig:
    """The registered preset `name`; `UnknownPresetError` (a ValueError) lists the names."""
    try:
        return PRESETS[name]
    except KeyError:
        raise UnknownPresetError(
            f"controller preset {name!r} is not registered; expected one of "
            + ", ".join(sorted(PRESETS))
        ) from None
