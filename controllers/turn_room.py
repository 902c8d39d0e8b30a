"""The room a turn would fly through, from the walls the beams have already seen (a variant,
docs/variants.md "A commitment that looks at the turn it makes").

When both beams find a wall ahead, the commitment picks a side from the two ranges ahead
alone; what stands beside the aircraft the V does not see at that moment. But it saw it a
few seconds before: a side wall 12 m off the track meets a beam 20 degrees off the nose
about 33 m ahead, 3.3 s before the aircraft draws level at 10 m/s. So the law keeps each
beam's obstacle hits of the last `MEMORY_S` on the ground (north, east), and at the moment
of choice measures, for each side, how near those hits lie to the path that side's turn
would fly: `LAG_S` straight while the roll builds, then an arc at the committed bank's
radius through `SWEEP_DEG`. What the beams never saw (a side street's opening) counts as
room, as it does for a pilot who has not looked.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

# Hits kept this long (s): long enough to hold the walls now beside the aircraft (above).
MEMORY_S = 5.0
# The turn's path: straight for this long (s) while the roll builds (the FCS rolls at about
# 60 deg/s toward 40 deg), then an arc through this angle (deg): past 90 degrees the aircraft
# flies along the wall it turned from; the rest of a U-turn is where a narrow street ends it.
LAG_S = 0.5
SWEEP_DEG = 150.0
_G_MPS2 = 9.80665  # standard gravity: the coordinated turn's radius


class TurnRoom:
    """Recent obstacle hits on the ground, and the clearance (m) of each side's turn."""

    def __init__(self, airspeed_mps: float, bank_rad: float) -> None:
        self.airspeed_mps = airspeed_mps
        self.radius_m = airspeed_mps**2 / (_G_MPS2 * math.tan(bank_rad))  # the arc's radius
        self.reset()

    def reset(self) -> None:
        self._hits: deque[tuple[float, float, float]] = deque()  # (time s, north m, east m)

    def remember(
        self,
        time_s: float,
        hits_level_m: tuple[tuple[float, float], ...],
        north_m: float,
        east_m: float,
        heading_rad: float,
    ) -> None:
        """Keep this tick's obstacle hits (x, y in the level frame: x along the heading, y
        right; inf when none or the ground), and forget those older than MEMORY_S."""
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        for x, y in hits_level_m:
            if x < math.inf and y < math.inf:
                self._hits.append((time_s, north_m + x * c - y * s, east_m + x * s + y * c))
        while self._hits and self._hits[0][0] < time_s - MEMORY_S:
            self._hits.popleft()

    def clearance_m(self, north_m: float, east_m: float, track_rad: float) -> tuple[float, float]:
        """(left, right): the nearest remembered hit's distance (m) from the path a turn that
        way would fly, starting here along `track_rad`; inf where no hit is remembered."""
        if not self._hits:
            return math.inf, math.inf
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
