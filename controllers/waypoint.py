"""The waypoint autopilot (paper eq. 8) and the mission's waypoint list.

NED horizontal plane: x north, y east; heading from north, positive toward east (the
paper's eq. 7 measures heading from its map's x axis, which the project takes as north).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .config import PIDConfig
from .pid import PID

TWO_PI = 2.0 * math.pi


def wrap_pi(angle_rad: float) -> float:
    """The angle wrapped to (-pi, pi] (pi stays pi, -pi becomes pi)."""
    return math.pi - (math.pi - angle_rad) % TWO_PI


def bearing_rad(north_m: float, east_m: float, wp_north_m: float, wp_east_m: float) -> float:
    """Eq. 8's psi_wp = atan2(y_wp - y, x_wp - x): the paper's arctan loses the quadrant."""
    return math.atan2(wp_east_m - east_m, wp_north_m - north_m)


def heading_error_rad(bearing: float, heading_rad: float) -> float:
    """psi_err = psi_wp - psi wrapped to (-pi, pi]; positive = waypoint to the right."""
    return wrap_pi(bearing - heading_rad)


class WaypointList:
    """Waypoints (N, 2) [north, east] m flown in order; one is reached within the radius."""

    def __init__(self, waypoints_ne_m: Sequence[Sequence[float]] | np.ndarray, radius_m: float):
        wps = np.asarray(waypoints_ne_m, dtype=float)
        if wps.ndim != 2 or wps.shape[1] != 2 or not np.all(np.isfinite(wps)):
            raise ValueError(f"waypoints_ne_m: expected finite (N, 2) [north, east] m, got {wps!r}")
        self._wps = [(float(n), float(e)) for n, e in wps]
        self.radius_m = radius_m
        self.index = 0

    def __len__(self) -> int:
        return len(self._wps)

    @property
    def done(self) -> bool:
        return self.index >= len(self._wps)

    @property
    def current(self) -> tuple[float, float] | None:
        """The active waypoint (north, east) m, None once all are reached."""
        return None if self.done else self._wps[self.index]

    def update(self, north_m: float, east_m: float) -> bool:
        """Advance past every waypoint within the radius; True if the index changed."""
        start = self.index
        while not self.done:
            n, e = self._wps[self.index]
            if math.hypot(n - north_m, e - east_m) > self.radius_m:
                break
            self.index += 1
        return self.index != start

    def reset(self) -> None:
        self.index = 0


class HeadingAutopilot:
    """phi_ap = PID(psi_err) limited to the bank limit; wings level once the mission is done.

    The heading PID is reset when the active waypoint changes (no integral carried from one
    leg to the next, no derivative kick from the bearing's jump).
    """

    def __init__(self, cfg: PIDConfig, bank_limit_rad: float) -> None:
        self.pid = PID(cfg, angular=True)
        self.bank_limit_rad = bank_limit_rad

    def reset(self) -> None:
        self.pid.reset()

    def step(
        self,
        waypoint_ne_m: tuple[float, float] | None,
        north_m: float,
        east_m: float,
        heading_rad: float,
        dt_s: float,
    ) -> float:
        """Roll command phi_ap, rad; 0 if there is no waypoint left."""
        if waypoint_ne_m is None:
            return 0.0
        err = heading_error_rad(bearing_rad(north_m, east_m, *waypoint_ne_m), heading_rad)
        lim = self.bank_limit_rad
        return min(max(self.pid.step(err, dt_s), -lim), lim)
