"""Which code runs the per-tick sensor pipeline: the compiled kernels, or numpy.

`KERNELS` is the compiled module `sim3d._kernels` (sim3d/_kernels.c, built by pip with the
package) or None: where the machine had no C compiler, or with SIM3D_NO_KERNELS=1 set. Each
stage that has a kernel (the loop's pose interpolation, `Rangefinders.rays` and `.measure`,
`World.cast_rays` with PyBullet's rays) looks it up here on every call and otherwise runs its
numpy code. Both give the same numbers bit for bit (tests/test_kernels.py): the kernels are a
speed-up (docs/benchmarks.md), never a different model.
"""

from __future__ import annotations

import os
from types import ModuleType

import numpy as np


def _load() -> ModuleType | None:
    if os.environ.get("SIM3D_NO_KERNELS", "") not in ("", "0"):
        return None
    try:
        from sim3d import _kernels
    except ImportError:
        return None
    return _kernels


KERNELS: ModuleType | None = _load()


# The kernels' Python faces: each allocates its outputs and calls one kernel. Call them only
# when `KERNELS` is not None.


def interp_poses(pulse_t_s: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(K, 6) north, east, down, roll, pitch, yaw at the pulse times, from the tick's (M, 7)
    samples (time first): np.interp of each column."""
    out = np.empty((len(pulse_t_s), 6))
    KERNELS.interp_poses(pulse_t_s, np.ascontiguousarray(poses, dtype=float), out)
    return out


def pose_rays(
    pose: np.ndarray, pan_rad: np.ndarray | None, fan_body: np.ndarray, mount_body_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(origins, unit directions), both (K * F, 3) NED: the body fan (F, 3) posed at each of
    the (K, 6) poses, turned by the pan mount's angle (None: body-fixed)."""
    n = len(pose) * len(fan_body)
    origins, directions = np.empty((n, 3)), np.empty((n, 3))
    pan = None if pan_rad is None else np.ascontiguousarray(pan_rad, dtype=float)
    KERNELS.pose_rays(
        np.ascontiguousarray(pose, dtype=float), pan, fan_body, mount_body_m, origins, directions
    )
    return origins, directions


def ray_segments_enu(
    origins_ned_m: np.ndarray, directions_ned: np.ndarray, max_range_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """(start, end), both (N, 3) ENU: each ray's origin and its point max_range_m along it.
    ValueError if a direction is not a unit vector."""
    start, end = np.empty(origins_ned_m.shape), np.empty(origins_ned_m.shape)
    origins = np.ascontiguousarray(origins_ned_m, dtype=float)
    directions = np.ascontiguousarray(directions_ned, dtype=float)
    if not KERNELS.ray_segments_enu(origins, directions, float(max_range_m), start, end):
        raise ValueError("directions_ned: expected unit vectors")
    return start, end
