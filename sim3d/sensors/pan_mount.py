"""The rangefinders' pan mount: a servo that turns both beams together about the body z axis.

Hardware, not flight software: the flight software commands a pan angle each control tick
(`controllers`' `track_sensing` asks for the crab angle, so the V looks along the ground track
instead of the nose), and the servo moves toward it no faster than its rate, never beyond its
travel. Its angle at every pulse is what the rays are posed with, and the angle it reports at
the tick (a servo's position feedback) is what the flight software's geometry (eq. 2) uses.

Angles are in the body frame, about +z (down): positive pans the beams toward the right wing,
the same sense as heading, so a track to the right of the nose is a positive crab angle.

Figures (docs/rangefinder.md, "The pan mount"): a micro servo of the size a 1-2 kg MAV carries,
such as the Hitec HS-55 (8 g, 0.17 s per 60 deg at 4.8 V, i.e. ~350 deg/s unloaded; Hitec RCD,
HS-55 product data sheet), derated to 300 deg/s for the two devices' load; +-45 deg of travel,
the usual span of a hobby servo on the 1-2 ms pulse range. A mount that is never commanded
stays at 0: the paper's body-fixed beams, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np


class PanMount:
    """A rate-limited, travel-limited pan servo, moving on the simulated clock.

    `command(angle_rad)` sets the target from now on; `advance(t_s)` moves the servo to time
    `t_s` and `angles_at(times_s)` gives its angle at times within the last advance. The motion
    is piecewise linear (slewing at `rate_radps`, then holding), so any pulse time is exact.
    """

    def __init__(self, limit_rad: float, rate_radps: float) -> None:
        self.limit_rad = limit_rad
        self.rate_radps = rate_radps
        self.reset()

    def reset(self, t_s: float = 0.0) -> None:
        self.angle_rad = 0.0
        self._target_rad = 0.0
        self._t_s = t_s
        # The last advance: from (t0, a0), slewing to a1 reached at t_reach, held until t1.
        self._segment = (t_s, 0.0, t_s, 0.0)

    @property
    def target_rad(self) -> float:
        return self._target_rad

    @property
    def moving(self) -> bool:
        """The servo has moved, or is asked to: False for a mount that has only ever been at 0."""
        return self.angle_rad != 0.0 or self._target_rad != 0.0 or self._segment[1] != 0.0

    def command(self, angle_rad: float) -> None:
        """Aim at `angle_rad`, clipped to the travel; a non-finite command holds the angle."""
        if math.isfinite(angle_rad):
            self._target_rad = min(max(angle_rad, -self.limit_rad), self.limit_rad)

    def advance(self, t_s: float) -> float:
        """Move to time `t_s` (>= the last) toward the target; the angle there, rad."""
        t0, a0 = self._t_s, self.angle_rad
        travel = self._target_rad - a0
        slew_s = abs(travel) / self.rate_radps
        dt = max(t_s - t0, 0.0)
        if slew_s <= dt:
            a1, t_reach = self._target_rad, t0 + slew_s
        else:
            a1, t_reach = a0 + math.copysign(self.rate_radps * dt, travel), t_s
        self._segment = (t0, a0, t_reach, a1)
        self._t_s, self.angle_rad = t_s, a1
        return a1

    def angles_at(self, times_s: np.ndarray) -> np.ndarray:
        """The angle (rad) at each of `times_s`, which lie within the last `advance`."""
        t0, a0, t_reach, a1 = self._segment
        if t_reach <= t0:
            return np.full(np.shape(times_s), a1)
        return np.interp(times_s, (t0, t_reach), (a0, a1))
