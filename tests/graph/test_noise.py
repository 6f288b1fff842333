"""Noise models built from named sigmas: each would fail the test if a sign, an order or a
square root were wrong.

Assumptions: GTSAM's Pose3 tangent order, rotation before translation (docs/conventions.md).
"""

import numpy as np

from f2f_track.graph import noise


def test_the_random_walk_pose_noise_is_rotation_first():
    model = noise.pose_random_walk(0.01, 0.5, np.eye(6))
    np.testing.assert_allclose(np.diag(model.covariance()), [1e-4] * 3 + [0.25] * 3, rtol=1e-6)
