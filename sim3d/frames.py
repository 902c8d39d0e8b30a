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


def wrap_pi(angle_rad: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle to (-pi, pi]."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle_rad, dtype=float), 2.0 * np.pi)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped
