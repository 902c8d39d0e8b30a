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

from sim3d import kernels
from sim3d.cities.model import ObstacleKind
from sim3d.frames import body_to_ned_matrices
from sim3d.sensors.beam_fan import beam_fan_body, pan_matrices
from sim3d.sensors.rangefinder_config import RangefinderConfig

if TYPE_CHECKING:
    from sim3d.environment.answers import RayHits

# A pulse time stamp within this fraction of a pulse period of a grid point counts as on it, so
# control-tick times that are n * dt in floating point do not gain or lose a pulse.
_GRID_SNAP_PERIODS = 1e-6
_NONE = np.int8(ObstacleKind.NONE)


class Beam(enum.IntEnum):
    """Index of a beam in every (..., 2, ...) array."""

    LEFT = 0  # port, toward -y body
    RIGHT = 1  # starboard, toward +y body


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
        # The return rule's figures for the compiled kernel (the numpy code's own expressions).
        self._return_figures = (
            config.min_range_m, config.max_range_m, config.noise_std_m,
            1.0 / config.resolution_m, config.resolution_m, int(_NONE),
        )  # fmt: skip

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
        pose = np.empty((k, 6))
        pose[:, :3], pose[:, 3:] = pos, rpy_rad
        return self.rays_at_poses(times_s, pose, pan_rad)

    def rays_at_poses(
        self, times_s: np.ndarray, pose: np.ndarray, pan_rad: np.ndarray | None = None
    ) -> BeamRays:
        """`rays` with each pulse's pose in one (K, 6) float array: north, east, down (m) of
        the centre of gravity, roll, pitch, yaw (rad); what the loop interpolates."""
        if pan_rad is not None and not np.any(pan_rad):
            pan_rad = None  # a mount at 0: the body-fixed fan, without the pan's products
        k, n_fan = times_s.shape[0], self._fan_body.shape[0]
        if kernels.KERNELS is not None:
            rays = kernels.pose_rays(pose, pan_rad, self._fan_body, self._mount_body_m)
            return BeamRays(times_s, *rays, self.rays_per_beam)
        pos, rpy = pose[:, :3], pose[:, 3:]
        body_to_ned = body_to_ned_matrices(rpy)  # (K, 3, 3)
        beams_to_ned = body_to_ned
        if pan_rad is not None:
            beams_to_ned = body_to_ned @ pan_matrices(np.asarray(pan_rad, dtype=float))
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
        if kernels.KERNELS is not None and cfg.min_return_rays == 1:
            return self._measure_compiled(rays, hits)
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

    def _measure_compiled(self, rays: BeamRays, hits: RayHits) -> RangeScan:
        """`measure` (one return ray) in one pass of sim3d/_kernels.c: the same draws of the
        stream, in the same order, and the same numbers."""
        cfg = self.config
        k, r = rays.n_pulses, rays.rays_per_beam
        n = 2 * k
        noise = self._rng.standard_normal(n)
        dropped = self._rng.random(n) < cfg.dropout_rate
        reading, truth = np.empty((k, 2)), np.empty((k, 2))
        truth_kind, ret_kind = np.empty((k, 2), np.int8), np.empty((k, 2), np.int8)
        kernels.KERNELS.returns(
            np.ascontiguousarray(hits.distance_m, dtype=float),
            np.ascontiguousarray(hits.kind, dtype=np.int8),
            np.ascontiguousarray(hits.started_inside, dtype=bool),
            r, noise, dropped, self._return_figures, reading, truth, truth_kind, ret_kind,
        )  # fmt: skip
        return RangeScan(
            time_s=rays.time_s,
            range_m=reading,
            truth_range_m=truth,
            truth_kind=truth_kind,
            return_kind=ret_kind,
            dropped=dropped.reshape(k, 2),
            beam_origin_ned_m=rays.axis_origins_ned_m,
            beam_axis_ned=rays.axis_directions_ned,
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
