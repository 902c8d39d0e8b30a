"""The project's one frame convention, stated once.

* **NED** (x north, y east, z down) is the frame of guidance, the paper's equations, mission
  points and `AircraftState`. Heading (yaw) is measured from north, positive toward east; roll is
  positive right wing down; pitch positive nose up (the aerospace ZYX Euler convention).
* **ENU** (x east, y north, z up) is the frame of geometry: city meshes, PyBullet and Rerun are
  z-up. Converting between the two happens only through the functions below.
* **Body** (x forward, y right wing, z down) is the frame of sensor mounts and beam directions.

Altitudes are metres above the ground plane, which sits at z_enu = 0 (so z_ned = -altitude).
"""

from __future__ import annotations

import math

import numpy as np

# NED <-> ENU is its own inverse: swap x and y, negate z.
_SWAP = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_SWAP_ORDER = np.array([1, 0, 2])


def ned_to_enu(v_ned: np.ndarray) -> np.ndarray:
    """Vectors or points of shape (..., 3) from NED to ENU (a new array)."""
    # take + in-place negation: the same numbers as indexing and multiplying by [1, 1, -1],
    # at a third of the cost (the loop converts every ray batch).
    v = np.asarray(v_ned, dtype=float).take(_SWAP_ORDER, axis=-1)
    v[..., 2] *= -1.0
    return v


def enu_to_ned(v_enu: np.ndarray) -> np.ndarray:
    """Vectors or points of shape (..., 3) from ENU to NED."""
    return ned_to_enu(v_enu)


def body_to_ned_matrix(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """Rotation matrix (3, 3) taking body-frame vectors to NED: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll_rad), np.sin(roll_rad)
    cp, sp = np.cos(pitch_rad), np.sin(pitch_rad)
    cy, sy = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def body_to_ned_matrices(rpy_rad: np.ndarray) -> np.ndarray:
    """Batched `body_to_ned_matrix`: (K, 3) roll, pitch, yaw in radians to (K, 3, 3)."""
    rpy = np.atleast_2d(np.asarray(rpy_rad, dtype=float))
    if rpy.shape[0] <= _SCALAR_POSES_MAX:
        return _body_to_ned_scalar(rpy)
    return _body_to_ned_vectorised(rpy)


def _body_to_ned_vectorised(rpy: np.ndarray) -> np.ndarray:
    cr, sr = np.cos(rpy[:, 0]), np.sin(rpy[:, 0])
    cp, sp = np.cos(rpy[:, 1]), np.sin(rpy[:, 1])
    cy, sy = np.cos(rpy[:, 2]), np.sin(rpy[:, 2])
    m = np.empty((rpy.shape[0], 3, 3))
    m[:, 0, 0] = cy * cp
    m[:, 0, 1] = cy * sp * sr - sy * cr
    m[:, 0, 2] = cy * sp * cr + sy * sr
    m[:, 1, 0] = sy * cp
    m[:, 1, 1] = sy * sp * sr + cy * cr
    m[:, 1, 2] = sy * sp * cr - cy * sr
    m[:, 2, 0] = -sp
    m[:, 2, 1] = cp * sr
    m[:, 2, 2] = cp * cr
    return m


# Up to this many poses, scalar Python costs less than numpy's ~40 calls (the sensor poses 10
# a tick: 28 -> 17 us); the same numbers, the same expressions in the same order (tested).
_SCALAR_POSES_MAX = 32


def _body_to_ned_scalar(rpy: np.ndarray) -> np.ndarray:
    cos, sin = math.cos, math.sin
    rows = []
    for roll, pitch, yaw in rpy.tolist():
        cr, sr, cp, sp = cos(roll), sin(roll), cos(pitch), sin(pitch)
        cy, sy = cos(yaw), sin(yaw)
        # fmt: off
        rows.append((
            cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr,
        ))
        # fmt: on
    return np.array(rows).reshape(-1, 3, 3)


def wrap_pi(angle_rad: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle to (-pi, pi]."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle_rad, dtype=float), 2.0 * np.pi)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


def body_to_enu_quaternions(rpy_rad: np.ndarray) -> np.ndarray:
    """(T, 3) roll, pitch, yaw (rad) to (T, 4) unit quaternions (x, y, z, w, Rerun's order)
    rotating body vectors (x forward, y right, z down) into ENU."""
    r_ned = body_to_ned_matrices(rpy_rad)  # columns: body axes in NED
    r_enu = np.swapaxes(ned_to_enu(np.swapaxes(r_ned, 1, 2)), 1, 2)  # columns in ENU
    return _matrices_to_quaternions(r_enu)


def _matrices_to_quaternions(m: np.ndarray) -> np.ndarray:
    """(T, 3, 3) proper rotations to (T, 4) quaternions (x, y, z, w), w >= 0.

    Each component's magnitude from the diagonal, its sign from the largest component's row of
    off-diagonal sums (numerically safe at every angle, unlike the trace formula alone).
    """
    m00, m11, m22 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    mag = 0.5 * np.sqrt(
        np.maximum(
            0.0,
            np.stack(
                [
                    1 + m00 - m11 - m22,
                    1 - m00 + m11 - m22,
                    1 - m00 - m11 + m22,
                    1 + m00 + m11 + m22,
                ],
                axis=1,
            ),
        )
    )  # (T, 4): |x|, |y|, |z|, |w|
    # 4 q_i q_j for every pair, from the off-diagonal terms.
    xy = m[:, 1, 0] + m[:, 0, 1]
    xz = m[:, 0, 2] + m[:, 2, 0]
    yz = m[:, 2, 1] + m[:, 1, 2]
    wx = m[:, 2, 1] - m[:, 1, 2]
    wy = m[:, 0, 2] - m[:, 2, 0]
    wz = m[:, 1, 0] - m[:, 0, 1]
    products = np.stack(
        [
            np.stack([mag[:, 0] ** 2 * 4, xy, xz, wx], axis=1),
            np.stack([xy, mag[:, 1] ** 2 * 4, yz, wy], axis=1),
            np.stack([xz, yz, mag[:, 2] ** 2 * 4, wz], axis=1),
            np.stack([wx, wy, wz, mag[:, 3] ** 2 * 4], axis=1),
        ],
        axis=1,
    )  # (T, 4, 4): 4 q_i q_j
    big = np.argmax(mag, axis=1)
    rows = products[np.arange(len(m)), big]  # 4 q_big q_j
    q = rows / (4.0 * mag[np.arange(len(m)), big])[:, None]
    q *= np.where(q[:, 3] < 0, -1.0, 1.0)[:, None]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def quaternion_z_to(direction: np.ndarray) -> tuple[float, float, float, float]:
    """The (x, y, z, w) rotation taking the z axis to the unit `direction` (the shortest arc)."""
    x, y, z = (float(c) for c in direction)
    if z < -1.0 + 1e-12:  # straight down: half a turn about x
        return (1.0, 0.0, 0.0, 0.0)
    # q = (z_hat x d, 1 + z_hat . d), normalised: z_hat x d = (-y, x, 0).
    w = 1.0 + z
    norm = math.sqrt(x * x + y * y + w * w)
    return (-y / norm, x / norm, 0.0, w / norm)
