"""One test per formula that would fail if a sign, an index, an order or a square root were
wrong: the ones a mutation campaign (issue 12) found no test for.

Assumptions: conventions of docs/conventions.md (rotation before translation in covariances,
left optical frame, likelihood-weighted pixel noise sigma / likelihood**power).
"""

import numpy as np

from f2f_track.graph import noise


def test_the_random_walk_pose_noise_is_rotation_first():
    model = noise.pose_random_walk(0.01, 0.5, np.eye(6))
    np.testing.assert_allclose(np.diag(model.covariance()), [1e-4] * 3 + [0.25] * 3, rtol=1e-6)
