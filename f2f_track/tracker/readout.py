"""From the track's values to the :class:`~f2f_track.Estimate`: the published body frame of the
estimated shape, the pose covariance in that frame, the setpoint; and the mirror test's score of
a frame.

Outputs use the published body frame computed from the estimated shape, so ``body2cam`` means
exactly what it means for :func:`f2f_track.per_frame_setpoint` (docs/conventions.md).
"""

from __future__ import annotations

import numpy as np

from f2f_track.anthropometry import torso_length
from f2f_track.estimate import Estimate
from f2f_track.geometry.body import body_frame
from f2f_track.geometry.camera import Camera
from f2f_track.geometry.rig import Rectification
from f2f_track.geometry.se3 import pose_adjoint
from f2f_track.geometry.stereo import StereoPoints
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.mirror import facing_deviation_rad, mirror_evidence, template_from_shape

__all__ = ["estimate_at", "mirror_score", "TEMPLATE_SIGMA_M"]

#: How far the mirror test's anatomical template may be from a diver's own keypoints, metres: the
#: nose bridge's offset in front of the chest varies with the head and with how it is labelled.
TEMPLATE_SIGMA_M = np.array([0.03, 0.02, 0.02, 0.02, 0.02, 0.02])


def estimate_at(cfg: TrackerConfig, camera: Camera, t_s: float, status: str, flags: tuple[str, ...],
                camL2model: np.ndarray, model2cam: np.ndarray, landmarks: np.ndarray,
                pose_covariance: np.ndarray | None = None) -> Estimate:  # fmt: skip
    """The estimate of a frame whose left camera is at ``camL2model`` (4, 4; ``model2cam`` its
    inverse) and whose keypoints are ``landmarks`` (6, 3), model frame.

    ``pose_covariance`` (6, 6): the marginal covariance of ``camL2model`` (GTSAM's, rotation
    first); the estimate's is that of ``body2cam``'s inverse, mapped by the adjoint
    (docs/conventions.md)."""
    body2model = body_frame(landmarks)
    R, origin = body2model[:3, :3], body2model[:3, 3]
    shape_body = (landmarks - origin) @ R  # R^T (L - origin), row-wise
    body2cam = model2cam @ body2model
    P_cam = landmarks @ model2cam[:3, :3].T + model2cam[:3, 3]
    covariance = None
    if pose_covariance is not None:
        cam2body = np.eye(4)  # inv(body2cam) = inv(body2model) camL2model
        cam2body[:3, :3], cam2body[:3, 3] = R.T, -R.T @ origin
        Ad = pose_adjoint(cam2body @ camL2model)
        covariance = Ad @ pose_covariance @ Ad.T
    sp = setpoint(shape_body, camera, cfg.ibvs.standoff_m, cfg.ibvs.anchor)
    return Estimate(
        t_s=t_s, status=status, body2cam=body2cam, shape_body=shape_body, setpoint_px=sp.px,
        setpoint_norm=sp.norm, setpoint_depth_m=sp.depth_m, features_px=camera.project(P_cam),
        depth_m=P_cam[:, 2], covariance=covariance, flags=flags,
    )  # fmt: skip


def mirror_score(cfg: TrackerConfig, rect: Rectification, px_scale: float, survey_shape: np.ndarray,
                 estimate: Estimate, left: np.ndarray, right: np.ndarray, points: StereoPoints
                 ) -> tuple[float, float]:  # fmt: skip
    """One frame's evidence for the estimate's turn over its mirror (:mod:`.mirror`), and how far
    the estimate is turned from facing the camera (rad): what :meth:`MirrorTest.add` takes.

    ``survey_shape``: the survey's mean shape (6, 3), body frame, whose depths the template takes
    at the estimate's torso length; ``left``, ``right``: the frame's detections (6, 3) as used."""
    torso = torso_length(estimate.shape_body)
    lik = np.nan_to_num(np.minimum(left[:, 2], right[:, 2]))
    nc = cfg.noise
    sigma = nc.sigma_px * px_scale / np.maximum(lik, nc.pcutoff) ** nc.likelihood_power
    template = template_from_shape(estimate.shape_body, survey_shape * (torso / torso_length(survey_shape)))
    m = cfg.mirror
    evidence = mirror_evidence(estimate.body2cam, template, rect, points.uv_rect_left, points.uv_rect_right, sigma,
                               TEMPLATE_SIGMA_M, m.refit_iterations, m.refit_sigma_rad, m.refit_sigma_m)  # fmt: skip
    return evidence, facing_deviation_rad(estimate.body2cam)
