"""The two laser rangefinders: body-fixed beams in a V, modelled on the MRL100 (paper Table 1).

Three stages, wired by the loop (the sensor never calls the world itself):

1. `Rangefinders.pulse_times` gives the pulse time stamps of one control interval, on the fixed
   500 Hz grid of the simulated clock;
2. `Rangefinders.rays` poses the precomputed body-frame fan of rays (both beams, every divergence
   ray) at the aircraft pose of each pulse, all in one batch for
   `sim3d.environment.world.World.cast_rays`;
3. `Rangefinders.measure` turns the world's `RayHits` into a `RangeScan`: the nearest significant
   return per pulse and beam, range limits, noise, quantisation and dropouts, with the truth
   beside it.

Frames (sim3d.frames): the fan is built in the body frame (x forward, y right wing, z down) and
posed into NED. Ray order everywhere is pulse-major, then beam ([left, right]), then divergence
ray (ray 0 is the beam's axis), so a flat (K * 2 * R,) array reshapes to (K, 2, R).

Device figures, unless marked otherwise, are the paper's Table 1 for the AERIUS MRL100 (Kownacki,
"Guidance and obstacle avoidance of MAV in uncertain urban environment", Table 1, ref. [11]).
docs/rangefinder.md explains every parameter and the return rule.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sim3d.cities.model import ObstacleKind
from sim3d.frames import body_to_ned_matrices
from sim3d.sensors.beam_fan import beam_fan_body, pan_matrices
from sim3d.tomlconfig import finite, require

if TYPE_CHECKING:
    from sim3d.environment.world import RayHits

# A pulse time stamp within this fraction of a pulse period of a grid point counts as on it, so
# control-tick times that are n * dt in floating point do not gain or lose a pulse.
_GRID_SNAP_PERIODS = 1e-6
_NONE = np.int8(ObstacleKind.NONE)


class Beam(enum.IntEnum):
    """Index of a beam in every (..., 2, ...) array."""

    LEFT = 0  # port, toward -y body
    RIGHT = 1  # starboard, toward +y body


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


@dataclass(frozen=True, eq=False)
class BeamRays:
    """Every ray of a batch of pulses, posed in NED, in the order pulse, beam, divergence ray.

    `origins_ned_m` and `directions_ned` (unit) are (K * 2 * R, 3), ready for
    `World.cast_rays`; `rays_per_beam` is R. Ray 0 of each beam is its axis.
    """

    time_s: np.ndarray  # (K,) pulse time stamps
    origins_ned_m: np.ndarray  # (K * 2 * R, 3)
    directions_ned: np.ndarray  # (K * 2 * R, 3) unit vectors
    rays_per_beam: int

    @property
    def n_pulses(self) -> int:
        return self.time_s.shape[0]

    @property
    def axis_origins_ned_m(self) -> np.ndarray:
        """(K, 2, 3) the mount point at each pulse, per beam."""
        return self.origins_ned_m.reshape(-1, 2, self.rays_per_beam, 3)[:, :, 0]

    @property
    def axis_directions_ned(self) -> np.ndarray:
        """(K, 2, 3) unit beam axes at each pulse, [left, right]."""
        return self.directions_ned.reshape(-1, 2, self.rays_per_beam, 3)[:, :, 0]


@dataclass(frozen=True, eq=False)
class RangeScan:
    """What the two rangefinders reported for a batch of pulses, and the truth beside it.

    Arrays are per pulse (K) and beam (2, `Beam.LEFT`, `Beam.RIGHT`). NaN in `range_m` means no
    return (nothing within range, blanked below the minimum, or dropped): never a made-up value.
    """

    time_s: np.ndarray  # (K,) pulse time stamps, s
    range_m: np.ndarray  # (K, 2) reading: noisy, quantised; NaN = no return
    truth_range_m: np.ndarray  # (K, 2) exact distance along the beam axis; NaN = axis hit nothing
    truth_kind: np.ndarray  # (K, 2) int8 ObstacleKind the axis hit (NONE if nothing)
    return_kind: np.ndarray  # (K, 2) int8 ObstacleKind that produced the reading (NONE if none)
    dropped: np.ndarray  # (K, 2) bool, the pulse was lost to a random dropout
    beam_origin_ned_m: np.ndarray  # (K, 2, 3) mount point
    beam_axis_ned: np.ndarray  # (K, 2, 3) unit beam axis

    @property
    def n_pulses(self) -> int:
        return self.time_s.shape[0]

    @property
    def hit_point_ned_m(self) -> np.ndarray:
        """(K, 2, 3) where the sensor believes it hit: origin + axis * range_m; NaN if none.

        Computed on demand (the recorder wants it, the control loop does not).
        """
        return self.beam_origin_ned_m + self.beam_axis_ned * self.range_m[:, :, None]


class Rangefinders:
    """The pair of body-fixed rangefinders; holds the precomputed body-frame fan of rays.

    `rng` is the sensor's own stream (noise and dropouts); the same seed and the same calls give
    identical scans. Each `measure` call draws a fixed number of values per pulse and beam,
    whatever was hit, so the stream stays aligned across runs that see different worlds.
    """

    def __init__(self, config: RangefinderConfig, rng: np.random.Generator) -> None:
        self.config = config
        self._rng = rng
        self._fan_body = beam_fan_body(config)  # (2 * R, 3)
        self._fan_body_t = np.ascontiguousarray(self._fan_body.T)  # (3, 2 * R)
        self._mount_body_m = np.asarray(config.mount_body_m, dtype=float)

    @property
    def rays_per_beam(self) -> int:
        return self.config.divergence_rays

    def beam_directions_body(self) -> np.ndarray:
        """(2, 3) unit beam axes in the body frame, [left (-y), right (+y)], at +-alpha/2."""
        return self._fan_body.reshape(2, self.rays_per_beam, 3)[:, 0].copy()

    def fan_body(self) -> np.ndarray:
        """(2 * R, 3) every ray's unit direction in the body frame, beam-major (a copy)."""
        return self._fan_body.copy()

    def pulse_times(self, t0_s: float, t1_s: float) -> np.ndarray:
        """Time stamps (s) of the pulses in (t0_s, t1_s], on the grid n / pulse_rate_hz.

        Computed from the integer pulse index, so consecutive intervals tile the grid with no
        pulse lost, repeated or drifting, however long the run.
        """
        rate = self.config.pulse_rate_hz
        first = _grid_index_at_or_before(t0_s * rate) + 1
        last = _grid_index_at_or_before(t1_s * rate)
        return np.arange(first, last + 1, dtype=float) / rate

    def rays(
        self,
        times_s: np.ndarray,
        pos_ned_m: np.ndarray,
        rpy_rad: np.ndarray,
        pan_rad: np.ndarray | None = None,
    ) -> BeamRays:
        """Pose the fan at each pulse: `pos_ned_m` (K, 3) of the centre of gravity and
        `rpy_rad` (K, 3) roll, pitch, yaw at `times_s` (K,), the fan turned about body z by
        the pan mount's `pan_rad` (K,) (None: body-fixed). One batch of K * 2 * R rays.
        """
        times_s = np.asarray(times_s, dtype=float)
        pos = np.asarray(pos_ned_m, dtype=float)
        k = times_s.shape[0]
        if pos.shape != (k, 3) or np.shape(rpy_rad) != (k, 3):
            raise ValueError(
                f"pos_ned_m {pos.shape} and rpy_rad {np.shape(rpy_rad)}: expected ({k}, 3) each, "
                "one pose per pulse time"
            )
        body_to_ned = body_to_ned_matrices(rpy_rad)  # (K, 3, 3)
        beams_to_ned = body_to_ned
        if pan_rad is not None and np.any(pan_rad):
            beams_to_ned = body_to_ned @ pan_matrices(np.asarray(pan_rad, dtype=float))
        n_fan = self._fan_body.shape[0]
        # (K, 3, 3) @ (3, 2R) -> (K, 3, 2R); the transpose view then copies once, into (K*2R, 3).
        directions = (beams_to_ned @ self._fan_body_t).transpose(0, 2, 1).reshape(k * n_fan, 3)
        mount_ned = body_to_ned @ self._mount_body_m + pos  # (K, 3)
        origins = np.repeat(mount_ned, n_fan, axis=0)
        return BeamRays(times_s, origins, directions, self.rays_per_beam)

    def measure(self, rays: BeamRays, hits: RayHits) -> RangeScan:
        """The reading of every pulse and beam from the world's hits for `rays`.

        Per pulse and beam (the return rule, docs/rangefinder.md): ray hits nearer than
        `min_range_m` (blanked) or from a ray that started inside an obstacle are discarded; the
        reading is the nearest hit distance d such that at least `min_return_rays` rays hit
        within [d, d + return_gate_m]. It then gets Gaussian noise, is clipped to the device's
        span, quantised to `resolution_m`, and dropped with probability `dropout_rate`.
        """
        cfg = self.config
        k, r = rays.n_pulses, rays.rays_per_beam
        n = 2 * k  # (pulse, beam) rows; arrays below are (n, R) or (n,) and reshaped at the end
        dist = np.asarray(hits.distance_m, dtype=float).reshape(n, r)
        kind = np.asarray(hits.kind).reshape(n * r)
        inside = np.asarray(hits.started_inside).reshape(n, r)

        truth_range = dist[:, 0].copy()
        # A ray that started inside a solid keeps the world's kind (the solid it is in).
        truth_kind = np.where(np.isnan(truth_range) & ~inside[:, 0], _NONE, kind[::r])

        # Usable hits; everything else is +inf, which sorts last and never forms a return.
        usable = dist >= cfg.min_range_m
        usable &= dist <= cfg.max_range_m
        usable &= ~inside
        d = np.where(usable, dist, np.inf)
        ret_range, ret_ray = _nearest_significant(d, cfg.min_return_rays, cfg.return_gate_m)

        # Fixed draws per pulse and beam keep the stream aligned whatever was hit.
        noise = self._rng.standard_normal(n)
        dropped = self._rng.random(n) < cfg.dropout_rate
        valid = ret_range <= cfg.max_range_m  # False for +inf: no return
        valid &= ~dropped
        reading = noise
        reading *= cfg.noise_std_m
        reading += ret_range  # +inf where no return; masked to NaN below
        np.maximum(reading, cfg.min_range_m, out=reading)
        np.minimum(reading, cfg.max_range_m, out=reading)
        reading *= 1.0 / cfg.resolution_m
        np.rint(reading, out=reading)
        reading *= cfg.resolution_m
        reading = np.where(valid, reading, np.nan).reshape(k, 2)
        ret_kind = np.where(valid, kind[np.arange(0, n * r, r) + ret_ray], _NONE)

        origin = rays.axis_origins_ned_m
        axis = rays.axis_directions_ned
        return RangeScan(
            time_s=rays.time_s,
            range_m=reading,
            truth_range_m=truth_range.reshape(k, 2),
            truth_kind=truth_kind.reshape(k, 2),
            return_kind=ret_kind.reshape(k, 2),
            dropped=dropped.reshape(k, 2),
            beam_origin_ned_m=origin,
            beam_axis_ned=axis,
        )


def _grid_index_at_or_before(x: float) -> int:
    """floor(x), but x within `_GRID_SNAP_PERIODS` below an integer counts as that integer."""
    return math.floor(x + _GRID_SNAP_PERIODS)


def _nearest_significant(
    d: np.ndarray, min_rays: int, gate_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per row of `d` (n, R; +inf = no usable hit): the nearest distance that starts a group of
    at least `min_rays` hits within `gate_m`, and the ray index it came from.

    Returns (n,) distances (+inf if none) and (n,) ray indices (0 if none).
    """
    rows = np.arange(d.shape[0])
    if min_rays == 1:  # Gazebo's range sensor: the nearest hit of any ray
        ray = d.argmin(axis=1)
        return d[rows, ray], ray
    order = d.argsort(axis=1)
    ds = d[rows[:, None], order]
    n_start = d.shape[1] - min_rays + 1
    # Sorted, so hit i starts a significant return iff hit i + min_rays - 1 is within the gate.
    lead, tail = ds[:, :n_start], ds[:, min_rays - 1 :]
    significant = np.isfinite(tail) & (tail <= lead + gate_m)
    first = significant.argmax(axis=1)  # 0 when none: masked to +inf below
    dist = np.where(significant[rows, first], lead[rows, first], np.inf)
    return dist, order[rows, first]
