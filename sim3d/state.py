"""The aircraft's state as every stage downstream of the flight model sees it (SI, local NED)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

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


class StateSample(NamedTuple):
    """One flight-model step as the loop reads it between control ticks: the pose (SI, local
    NED, as `AircraftState`) and the backend's own record, from which the flight model's
    `state_of` makes the full state. Cheaper than a state: the loop takes a sample after every
    step and makes a state only of the samples it uses (the tick's last, or a contact's).
    """

    time_s: float
    north_m: float
    east_m: float
    down_m: float
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    record: Any  # the backend's: what its `state_of` needs


def sample_of(state: AircraftState) -> StateSample:
    """The sample of a state already made (a flight model whose `state()` is cheap)."""
    n, e, d = state.pos_ned_m
    return StateSample(state.time_s, n, e, d, state.roll_rad, state.pitch_rad, state.yaw_rad, state)
