"""The rangefinders' configuration: the V geometry, the MRL100's figures and the divergence
model, each checked when set (docs/rangefinder.md explains every parameter).

Device figures, unless marked otherwise, are the paper's Table 1 for the AERIUS MRL100 (Kownacki,
"Guidance and obstacle avoidance of MAV in uncertain urban environment", Table 1, ref. [11]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim3d.tomlconfig import finite, require


def v_gap_angle_deg(width_m: float, distance_m: float) -> float:
    """The paper's eq. 1: alpha = 2 atan(W / (2 D)), in degrees.

    `width_m` (W) is the narrowest obstacle to detect, `distance_m` (D) the least distance that
    still allows avoidance; W = D = 10 m gives about 53 degrees.
    """
    if not (width_m > 0 and math.isfinite(width_m)):
        raise ValueError(f"width_m = {width_m!r}: expected a positive finite width in metres")
    if not (distance_m > 0 and math.isfinite(distance_m)):
        raise ValueError(f"distance_m = {distance_m!r}: expected a positive finite distance in m")
    return math.degrees(2.0 * math.atan(width_m / (2.0 * distance_m)))


# Ray casts a beam may ask for per simulated second (pulse rate x rays per pulse). At ~1.5 us a
# ray (docs/cities.md) the bound costs 0.6 s of CPU per simulated second for both beams; the
# default (500 Hz x 5 rays) is 80 times below it.
MAX_RAYS_PER_S = 200_000.0


@dataclass(frozen=True)
class RangefinderConfig:
    """The pair of rangefinders: V geometry, device figures and the divergence model.

    Sources (see docs/rangefinder.md): MRL100 figures from the paper's Table 1; alpha from its
    simulations; the rest are this project's modelling choices, justified in the docs.
    """

    alpha_deg: float = 40.0  # V gap angle between the beams; the paper's simulations use 40
    # Both beams pitched down from the wing plane by this angle (deg, body frame); 0 = the
    # paper's beams in the wing plane. A variant (docs/variants.md): tilted down, the beams
    # also see buildings a little lower than the flight altitude (their roofs).
    depression_deg: float = 0.0
    pulse_rate_hz: float = 500.0  # MRL100 pulse repetition (Table 1)
    min_range_m: float = 0.1  # MRL100 "~0.1 m" (Table 1): nearer hits are blanked
    max_range_m: float = 100.0  # MRL100 ">100 m" (Table 1): no return beyond
    resolution_m: float = 0.2  # MRL100 "<0.2 m" (Table 1): readings are multiples of this
    # Assumed: Table 1 gives no accuracy; 1 sigma = half the resolution step, so noise and
    # quantisation are of one size (quantisation alone is 0.2 / sqrt(12) = 0.058 m rms).
    noise_std_m: float = 0.1
    divergence_mrad: float = 10.0  # MRL100 full angle, 10 x 10 mrad (Table 1)
    # Axis + a ring of 4 on the footprint's edge: the fewest that see a thin pole anywhere in
    # the footprint. 1 (the axis alone, a fifth of the rays) flies no worse in paired studies
    # of robust_3d and robust_track, nor resolved better (docs/rangefinder.md, "One ray or the
    # cone"): the cone stays, the device's footprint and the sensor of every documented flight.
    divergence_rays: int = 5
    min_return_rays: int = 1  # rays that must return within one gate: 1 = Gazebo's range sensor
    return_gate_m: float = 1.0  # rays returning within this of the nearest form one return
    dropout_rate: float = 0.0  # probability that a pulse gives no return, per pulse and beam
    # The Twin Star II's nose, ~0.4 m ahead of its CG (aircraft/twinstar/twinstar.xml puts the
    # CG 0.415 m behind the nose); both devices side by side there, on the body x axis.
    mount_body_m: tuple[float, float, float] = (0.4, 0.0, 0.0)
    # The pan servo that turns both beams about body z (sim3d/sensors/pan_mount.py: a micro
    # servo's travel and derated slew rate). It moves only when the flight software commands
    # it (controller.track_sensing); otherwise the beams are body-fixed, as in the paper.
    pan_limit_deg: float = 45.0
    pan_rate_dps: float = 300.0

    def __post_init__(self) -> None:
        require(
            "alpha_deg",
            self.alpha_deg,
            finite(self.alpha_deg) and (0.0 < self.alpha_deg < 180.0),
            "in (0, 180) degrees",
        )
        require(
            "depression_deg",
            self.depression_deg,
            finite(self.depression_deg) and (-45.0 < self.depression_deg < 45.0),
            "in (-45, 45) degrees below the wing plane",
        )
        require(
            "pulse_rate_hz",
            self.pulse_rate_hz,
            finite(self.pulse_rate_hz) and (self.pulse_rate_hz > 0),
            "> 0 Hz",
        )
        require(
            "min_range_m",
            self.min_range_m,
            finite(self.min_range_m) and (self.min_range_m >= 0),
            ">= 0 m",
        )
        require(
            "max_range_m",
            self.max_range_m,
            finite(self.max_range_m) and (self.max_range_m > self.min_range_m),
            f"> min_range_m ({self.min_range_m} m)",
        )
        require(
            "resolution_m",
            self.resolution_m,
            finite(self.resolution_m) and (self.resolution_m > 0),
            "> 0 m",
        )
        require(
            "noise_std_m",
            self.noise_std_m,
            finite(self.noise_std_m) and (self.noise_std_m >= 0),
            ">= 0 m",
        )
        require(
            "divergence_mrad",
            self.divergence_mrad,
            finite(self.divergence_mrad) and (0 <= self.divergence_mrad < 1000),
            "in [0, 1000)",
        )
        rays_per_s = self.pulse_rate_hz * self.divergence_rays
        if rays_per_s > MAX_RAYS_PER_S:
            raise ValueError(
                f"pulse_rate_hz = {self.pulse_rate_hz:g} with divergence_rays = "
                f"{self.divergence_rays}: {rays_per_s:.3g} rays a second per beam, expected at "
                f"most {MAX_RAYS_PER_S:,.0f} (rangefinders for MAVs pulse at most ~40 kHz; "
                "more would take hours per simulated minute)"
            )
        if not (self.divergence_rays == 1 or self.divergence_rays >= 4):
            raise ValueError(
                f"divergence_rays = {self.divergence_rays!r}: expected 1 (axis only) or >= 4 "
                "(axis and a ring of at least 3)"
            )
        if not 1 <= self.min_return_rays <= self.divergence_rays:
            raise ValueError(
                f"min_return_rays = {self.min_return_rays!r}: expected 1 to divergence_rays "
                f"({self.divergence_rays})"
            )
        require(
            "return_gate_m",
            self.return_gate_m,
            finite(self.return_gate_m) and (self.return_gate_m > 0),
            "> 0 m",
        )
        require(
            "dropout_rate",
            self.dropout_rate,
            finite(self.dropout_rate) and (0 <= self.dropout_rate <= 1),
            "in [0, 1]",
        )
        require(
            "pan_limit_deg",
            self.pan_limit_deg,
            finite(self.pan_limit_deg) and (0.0 <= self.pan_limit_deg <= 90.0),
            "in [0, 90] degrees either side of the nose (0 = a fixed mount)",
        )
        require(
            "pan_rate_dps",
            self.pan_rate_dps,
            finite(self.pan_rate_dps) and (self.pan_rate_dps > 0.0),
            "> 0 degrees a second",
        )
        if len(self.mount_body_m) != 3 or not all(math.isfinite(v) for v in self.mount_body_m):
            raise ValueError(
                f"mount_body_m = {self.mount_body_m!r}: expected 3 finite numbers (x, y, z body, m)"
            )

    @classmethod
    def from_obstacle_size(cls, width_m: float, distance_m: float, **fields) -> RangefinderConfig:
        """A config whose alpha follows the paper's eq. 1 from W and D (see `v_gap_angle_deg`)."""
        return cls(alpha_deg=v_gap_angle_deg(width_m, distance_m), **fields)
