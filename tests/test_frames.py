"""sim3d.frames: the body-to-NED rotations the sensor poses its rays with."""

from __future__ import annotations

import math

import numpy as np

from sim3d import frames


def test_a_yaw_of_90_degrees_turns_the_nose_east_and_a_right_roll_the_wing_down():
    m = frames.body_to_ned_matrices([[0.0, 0.0, math.pi / 2], [math.pi / 2, 0.0, 0.0]])
    np.testing.assert_allclose(m[0] @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(m[1] @ [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], atol=1e-15)


def test_the_scalar_path_for_a_few_poses_gives_the_vectorised_numbers_bit_for_bit():
    """The loop's 10 poses a tick take the scalar path; flights must not change with it."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        rpy = rng.uniform(-math.pi, math.pi, (10, 3))
        scalar = frames.body_to_ned_matrices(rpy)
        np.testing.assert_array_equal(scalar, frames._body_to_ned_vectorised(rpy))
        np.testing.assert_array_equal(scalar[4], frames.body_to_ned_matrix(*rpy[4]))
    many = rng.uniform(-math.pi, math.pi, (frames._SCALAR_POSES_MAX + 1, 3))
    np.testing.assert_array_equal(
        frames.body_to_ned_matrices(many), frames._body_to_ned_scalar(many)
    )
