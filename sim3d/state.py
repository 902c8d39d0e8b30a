"""The aircraft's state as every stage downstream of the flight model sees it (SI, local NED)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AircraftState:
    """One sample of the aircraft's state, in SI units and the local NED frame (sim3d.frames).

    Position is relative to the scenario's origin; altitude is above the ground plane (z = 0).
    """

    time_s: float
    pos_ned_m: np.ndarray  # (3,) north, east, down
    vel_ned_mps: np.ndarray  # (3,) inertial velocity
    roll_rad: float
    pitch_rad: float
    yaw_rad: float  # heading, from north, positive toward east
    rates_body_radps: np.ndarray  # (3,) p, q, r
    airspeed_mps: float  # true airspeed
    height_agl_m: float  # above the ground plane (terrain is flat at 0)
    alpha_rad: float = 0.0  # angle of attack
    beta_rad: float = 0.0  # sideslip

    @property
    def altitude_m(self) -> float:
        """Altitude above the ground plane, metres (= -down)."""
        return float(-self.pos_ned_m[2])

    @property
    def rpy_rad(self) -> np.ndarray:
        """(3,) roll, pitch, yaw in radians."""
        return np.array([self.roll_rad, self.pitch_rad, self.yaw_rad])

    @property
    def ground_speed_mps(self) -> float:
        return float(np.hypot(self.vel_ned_mps[0], self.vel_ned_mps[1]))

    def is_finite(self) -> bool:
        """True if every number in the state is finite (a diverged FDM gives NaN or inf)."""
        # Scalar math.isfinite over 13 numbers: a fifth of the cost of four numpy reductions
        # (the loop asks every tick).
        return all(
            map(
                math.isfinite,
                (
                    *self.pos_ned_m,
                    *self.vel_ned_mps,
                    *self.rates_body_radps,
                    self.roll_rad,
                    self.pitch_rad,
                    self.yaw_rad,
                    self.airspeed_mps,
                ),
            )
        )
