"""Custom factors: Jacobians against numerical derivatives, and the factors inside GTSAM.

Reference: central differences on the manifold (Pose3.retract, vector addition), as in gtsam's
own numericalDerivative.
"""


from f2f_track.graph.keys import head, landmark, pose, scale


def test_keys_are_distinct():
    ks = [pose(0), pose(1), head(0), landmark(0, 0), landmark(0, 5), landmark(1, 0), scale(0), scale(1)]
    assert len(set(ks)) == len(ks)
