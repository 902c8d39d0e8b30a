"""The room a turn would fly through, from the walls the beams have already seen (a variant,
docs/where_users_fly.md "A commitment that looks at the turn it makes").

When both beams find a wall ahead, the commitment picks a side from the two ranges ahead
alone; what stands beside the aircraft the V does not see at that moment. But it saw it a
few seconds before: a side wall 12 m off the track meets a beam 20 degrees off the nose
about 33 m ahead, 3.3 s before the aircraft draws level at 10 m/s. So the law keeps each
beam's obstacle hits of the last `MEMORY_S` (or `memory_s`) on the ground (north, east), and
at the moment of choice measures, for each side, how near those hits lie to the path that
side's turn would fly: `LAG_S` straight while the roll builds, then an arc at the committed
bank's radius through `SWEEP_DEG`. What the beams never saw (a side street's opening) counts as
room, as it does for a pilot who has not looked. The law uses the two clearances as a floor
(never into a turn with less than `commit_turn_room_m`) or, with `commit_turn_room_choose_s`,
to choose: the way with more room, from the hits of the last 3 s (docs/where_users_fly.md, "A side
chosen by the room of its turn").

In wind the path is not a circle on the ground: the air mass carries it, 16 m in the 3.2 s
of a 150 degree turn at 40 degrees in 5 m/s, more than the arc's radius. With a wind estimate
(`remember`'s GPS velocity, `track_wind`) the path is flown in the air mass from the heading
and drifted with the wind: the ground track a turn that way would really fly.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np

# Hits kept this long (s): long enough to hold the walls now beside the aircraft (above).
MEMORY_S = 5.0
# The turn's path: straight for this long (s) while the roll builds (the FCS rolls at about
# 60 deg/s toward 40 deg), then an arc through this angle (deg): past 90 degrees the aircraft
# flies along the wall it turned from; the rest of a U-turn is where a narrow street ends it.
LAG_S = 0.5
SWEEP_DEG = 150.0
_G_MPS2 = 9.80665  # standard gravity: the coordinated turn's radius
# The wind estimate (GPS velocity less the airspeed along the heading) is low-passed this long
# (s): a turn's sideslip and the FCS's airspeed error are gusts of a second, the wind is not.
WIND_TAU_S = 2.0
# The drifted path is sampled this often (s): 0.5 m of flight at 10 m/s.
PATH_STEP_S = 0.05


class TurnRoom:
    """Recent obstacle hits on the ground, and the clearance (m) of each side's turn."""

    def __init__(
        self,
        airspeed_mps: float,
        bank_rad: float,
        track_wind: bool = False,
        memory_s: float = MEMORY_S,
    ) -> None:
        self.airspeed_mps = airspeed_mps
        self.memory_s = memory_s  # hits are kept this long (s)
        self.radius_m = airspeed_mps**2 / (_G_MPS2 * math.tan(bank_rad))  # the arc's radius
        self.track_wind = track_wind  # the path drifts with the estimated wind (above)
        self.reset()

    def reset(self) -> None:
        self._hits: deque[tuple[float, float, float]] = deque()  # (time s, north m, east m)
        self.wind_ne_mps: tuple[float, float] | None = None  # low-passed; None until a GPS fix
        self._last_s: float | None = None

    def remember(
        self,
        time_s: float,
        hits_level_m: tuple[tuple[float, float], ...],
        north_m: float,
        east_m: float,
        heading_rad: float,
        velocity_ned_mps: np.ndarray | Sequence[float] | None = None,
    ) -> None:
        """Keep this tick's obstacle hits (x, y in the level frame: x along the heading, y
        right; inf when none or the ground), and forget those older than `memory_s`. With
        `track_wind`, the GPS velocity (NED, m/s; None: unknown) updates the wind estimate."""
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        if self.track_wind and velocity_ned_mps is not None:
            raw = (velocity_ned_mps[0] - self.airspeed_mps * c,
                   velocity_ned_mps[1] - self.airspeed_mps * s)  # fmt: skip
            if self.wind_ne_mps is None or self._last_s is None:
                self.wind_ne_mps = raw
            else:
                k = min(1.0, max(0.0, time_s - self._last_s) / WIND_TAU_S)
                w = self.wind_ne_mps
                self.wind_ne_mps = (w[0] + k * (raw[0] - w[0]), w[1] + k * (raw[1] - w[1]))
            self._last_s = time_s
        for x, y in hits_level_m:
            if x < math.inf and y < math.inf:
                self._hits.append((time_s, north_m + x * c - y * s, east_m + x * s + y * c))
        while self._hits and self._hits[0][0] < time_s - self.memory_s:
            self._hits.popleft()

    def clearance_m(
        self, north_m: float, east_m: float, track_rad: float, heading_rad: float | None = None
    ) -> tuple[float, float]:
        """(left, right): the nearest remembered hit's distance (m) from the path a turn that
        way would fly, starting here along `track_rad`; inf where no hit is remembered. With
        `track_wind` and a wind estimate, the path drifts with it from `heading_rad`."""
        if not self._hits:
            return math.inf, math.inf
        if self.track_wind and self.wind_ne_mps is not None and heading_rad is not None:
            return self._drifted_clearance_m(north_m, east_m, heading_rad)
        pts = np.asarray(self._hits)[:, 1:] - (north_m, east_m)
        c, s = math.cos(track_rad), math.sin(track_rad)
        fwd = pts[:, 0] * c + pts[:, 1] * s  # along the track
        right = -pts[:, 0] * s + pts[:, 1] * c  # across it, positive right
        lag_m, r = self.airspeed_mps * LAG_S, self.radius_m
        # The straight part: the distance to the segment from here to lag_m ahead.
        along = np.clip(fwd, 0.0, lag_m)
        straight = np.hypot(fwd - along, right)
        out = []
        for side in (-1.0, 1.0):
            dx, dy = fwd - lag_m, side * (right - side * r)  # from the centre, mirrored right
            # The angle turned to reach a point's bearing from the centre, from the arc's start.
            turned = np.arctan2(dx, -dy)
            on_arc = (turned >= 0.0) & (turned <= math.radians(SWEEP_DEG))
            ring = np.abs(np.hypot(dx, dy) - r)
            end = math.radians(SWEEP_DEG)
            end_dist = np.hypot(dx - r * math.sin(end), dy + r * math.cos(end))
            arc = np.where(on_arc, ring, np.minimum(end_dist, np.hypot(dx, dy + r)))
            out.append(float(np.min(np.minimum(arc, straight))))
        return out[0], out[1]

    def _drifted_clearance_m(
        self, north_m: float, east_m: float, heading_rad: float
    ) -> tuple[float, float]:
        """clearance_m's (left, right) for the path flown in the air mass from `heading_rad`
        (LAG_S straight, then the committed-bank circle through SWEEP_DEG) and drifted with
        the estimated wind, sampled every PATH_STEP_S."""
        pts = np.asarray(self._hits)[:, 1:] - (north_m, east_m)
        v, r = self.airspeed_mps, self.radius_m
        arc_s = math.radians(SWEEP_DEG) * r / v
        t = np.arange(0.0, LAG_S + arc_s + PATH_STEP_S / 2, PATH_STEP_S)
        turned = np.clip(t - LAG_S, 0.0, None) * v / r  # rad turned by time t
        straight = np.minimum(t, LAG_S) * v
        fwd = straight + r * np.sin(turned)  # in the air mass: along the heading
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        out = []
        for side in (-1.0, 1.0):
            across = side * r * (1.0 - np.cos(turned))  # and to the right of it
            path = np.stack(
                [fwd * c - across * s + self.wind_ne_mps[0] * t,
                 fwd * s + across * c + self.wind_ne_mps[1] * t], axis=1
            )  # fmt: skip
            out.append(float(np.min(_distance_to_polyline(pts, path))))
        return out[0], out[1]


def _distance_to_polyline(pts: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Each point's (N, 2) distance (m) to the polyline through `path` (M, 2)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
    ap = pts[:, None, :] - a[None, :, :]
    u = np.clip(np.einsum("nmj,mj->nm", ap, ab) / length2, 0.0, 1.0)
    nearest = a[None, :, :] + u[..., None] * ab[None, :, :]
    return np.min(np.linalg.norm(pts[:, None, :] - nearest, axis=2), axis=1)
