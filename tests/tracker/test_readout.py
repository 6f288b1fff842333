"""The estimate from the track's values: the published body frame, its shape, the setpoint, the
covariance in its documented frame and order; and the mirror test's score of one frame.

Assumptions: ``camL2model`` the left camera's pose in the model frame; ``Estimate.covariance``
the covariance of ``body2cam`` as a right perturbation ``body2cam * Exp(xi)``, xi rotation first
(docs/conventions.md); the 640x480 example rig.
"""

import gtsam
import numpy as np

from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.geometry.stereo import triangulate
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.mirror import mirror_rotation
from f2f_track.tracker.readout import estimate_at, mirror_score

CFG = TrackerConfig()


def _scene():
    """A shape in an arbitrary model frame and the camera's pose in it."""
    rng = np.random.default_rng(3)
    model2body = np.eye(4)
    model2body[:3, :3] = gtsam.Rot3.Expmap(rng.normal(0, 1, 3)).matrix()
    model2body[:3, 3] = rng.normal(0, 0.3, 3)
    landmarks = transform_points(invert_transform(model2body), mean_shape())  # the shape in the model frame
    body2cam = canonical_body2cam("upright_facing", 2.5)
    body2cam[:3, :3] = body2cam[:3, :3] @ axis_rotation(1, 0.5)
    camL2model = invert_transform(body2cam @ model2body)
    return camL2model, landmarks, body2cam


def test_the_estimate_is_the_published_body_frame_of_the_estimated_shape(paper_rig):
    camL2model, landmarks, body2cam = _scene()
    est = estimate_at(CFG, paper_rig.left, 1.0, "tracking", ("x",), camL2model, invert_transform(camL2model),
                      landmarks)  # fmt: skip
    P_cam = transform_points(invert_transform(camL2model), landmarks)
    np.testing.assert_allclose(est.body2cam, body_frame(P_cam), atol=1e-9)
    np.testing.assert_allclose(est.body2cam, body2cam, atol=1e-9)  # the model frame does not matter
    np.testing.assert_allclose(transform_points(est.body2cam, est.shape_body), P_cam, atol=1e-9)
    np.testing.assert_allclose(est.features_px, paper_rig.left.project(P_cam), atol=1e-9)
    np.testing.assert_allclose(est.depth_m, P_cam[:, 2], atol=1e-12)
    np.testing.assert_allclose(est.setpoint_px, setpoint(est.shape_body, paper_rig.left, CFG.ibvs.standoff_m).px)
    assert est.covariance is None and est.flags == ("x",) and est.status == "tracking"


def test_the_covariance_is_that_of_body2cam_as_documented_against_sampled_poses(paper_rig):
    """Sample the camera pose's tangent (``camL2model * Exp(xi)``, GTSAM's right perturbation),
    map each sample to ``body2cam`` and take the perturbation that reaches it from the estimate:
    its sample covariance is the estimate's (unmapped, it would be off by the adjoint: the
    translation variances change about 1000x)."""
    camL2model, landmarks, _ = _scene()
    rng = np.random.default_rng(7)
    A = rng.normal(0, 1, (6, 6))
    scale = np.diag(np.r_[np.full(3, 3e-3), np.full(3, 1e-3)])  # a few mrad, a few mm
    C = scale @ (A @ A.T / 6 + np.eye(6)) @ scale
    est = estimate_at(CFG, paper_rig.left, 0.0, "tracking", (), camL2model, invert_transform(camL2model), landmarks,
                      C)  # fmt: skip
    X, B = gtsam.Pose3(camL2model), gtsam.Pose3(est.body2cam)
    body2model = body_frame(landmarks)
    xs = rng.multivariate_normal(np.zeros(6), C, 20000)
    ys = np.array([gtsam.Pose3.Logmap(B.between(gtsam.Pose3(invert_transform(X.compose(gtsam.Pose3.Expmap(x)).matrix())
                                                            @ body2model))) for x in xs])  # fmt: skip
    sampled = np.cov(ys.T)
    assert np.abs(sampled - est.covariance).max() < 0.05 * np.abs(est.covariance).max()
    assert np.abs(C - est.covariance).max() > 0.5 * np.abs(est.covariance).max()  # not the unmapped one


def test_a_frames_evidence_backs_the_true_turn_over_its_mirror(paper_rig):
    _, _, body2cam = _scene()
    P_cam = transform_points(body2cam, mean_shape())
    left, right = project_stereo(paper_rig, P_cam)
    pts = triangulate(paper_rig, left, right)
    camL2model = invert_transform(body2cam)  # the model frame is the body's
    est = estimate_at(CFG, paper_rig.left, 0.0, "tracking", (), camL2model, body2cam, mean_shape())
    cfg = TrackerConfig.create(sigma_px=2.0)
    evidence, deviation = mirror_score(cfg, paper_rig.rectification, 1.0, mean_shape(), est, left, right, pts)
    assert evidence > 5.0 and deviation > np.radians(20.0)
    mirrored = body2cam.copy()
    mirrored[:3, :3] = mirror_rotation(body2cam[:3, :3], body2cam[:3, 3])
    wrong = estimate_at(CFG, paper_rig.left, 0.0, "tracking", (), invert_transform(mirrored), mirrored, mean_shape())
    assert mirror_score(cfg, paper_rig.rectification, 1.0, mean_shape(), wrong, left, right, pts)[0] < -5.0
