"""Factor builders: pure functions of the settings, the geometry and the values they are given.

Keys: :mod:`f2f_track.graph.keys`; noise models: :mod:`f2f_track.graph.noise`. A frame is a
:class:`~f2f_track.tracker.state.FrameRef` ``(i, t_s)``; a camera motion a
:class:`~f2f_track.tracker.state.CameraStep` (``cam2prevcam``, covariance rotation first) or None.
"""

from __future__ import annotations

import gtsam
import numpy as np

from f2f_track.anthropometry import RatioPrior, segment_stats
from f2f_track.geometry.body import cross
from f2f_track.graph import factors, keys, noise
from f2f_track.keypoints import LEFT_HIP, N_KEYPOINTS, NECK, NOSE_BRIDGE, RIGHT_HIP, RIGHT_SHOULDER
from f2f_track.tracker.config import MotionConfig, ShapeConfig
from f2f_track.tracker.geometry import PixelNoise, RectifiedGeometry
from f2f_track.tracker.state import CameraStep, FrameRef

__all__ = [
    "GAUGE_SIGMA_M",
    "keypoint_key",
    "motion_factor",
    "slow_diver_factor",
    "init_motion_graph",
    "head_factor",
    "measurement_factors",
    "gauge_factors",
    "torso_length_prior",
    "symmetry_factors",
    "epoch_link_factors",
    "body_priors",
]

GAUGE_SIGMA_M = 1e-4


def keypoint_key(k: int, i: int, epoch: int) -> int:
    """Graph key of keypoint k at frame i: the nose bridge moves with the head every frame."""
    return keys.head(i) if k == NOSE_BRIDGE else keys.landmark(epoch, k)


def motion_factor(cfg: MotionConfig, a: FrameRef, b: FrameRef, X: gtsam.Pose3, before: FrameRef | None = None,
                  lin=None, motions: tuple[CameraStep | None, CameraStep | None] = (None, None)):  # fmt: skip
    """The motion prior from frame ``a`` to frame ``b``.

    A random walk; for constant velocity, a bounded relative velocity over the first interval of
    a track (``before`` None), else the second difference over ``before, a, b`` linearised at the
    poses ``lin``. The body-axis noise is mapped into the camera pose's tangent at ``X``.
    ``motions``: the camera's own motion over the interval before ``a`` and over ``a`` to ``b``;
    where known it is taken out of the relative motion (the prior is then on the diver's motion,
    with the diver's accelerations where both are known) and its covariance is added; and where
    the second interval's is known, the second-difference factor also carries
    :func:`slow_diver_factor`'s prior (one linearised factor instead of two).
    """
    dt = b.t_s - a.t_s
    D1, D2 = motions
    if cfg.motion_model == "random_walk" or before is None:
        if cfg.motion_model == "random_walk":
            root = np.sqrt(dt)
            sigmas = cfg.body_rot_sigma_rad_per_sqrt_s * root, cfg.body_trans_sigma_m_per_sqrt_s * root
        else:
            sigmas = cfg.init_rot_speed_rad_per_s * dt, cfg.init_trans_speed_m_per_s * dt
        model = noise.pose_random_walk(*sigmas, X.inverse().AdjointMap(), None if D2 is None else D2.covariance)
        measured = gtsam.Pose3() if D2 is None else D2.cam2prevcam
        return gtsam.BetweenFactorPose3(keys.pose(a.i), keys.pose(b.i), measured, model)
    dts = (a.t_s - before.t_s, dt)
    if D1 is not None and D2 is not None:  # the diver's own motion
        accel = cfg.diver_rot_accel_rad_per_s2, cfg.diver_trans_accel_m_per_s2
    else:  # the relative motion, the camera's included
        accel = cfg.body_rot_accel_rad_per_s2, cfg.body_trans_accel_m_per_s2
    poses_of = tuple(None if D is None else D.cam2prevcam for D in (D1, D2))
    cov1 = None if D1 is None else D1.covariance
    slow = None
    if D2 is None:
        W = noise.twist_change_whitener(*accel, X.AdjointMap(), *dts, cov1, None)
    else:  # the diver's motion is slow too: slow_diver_factor's prior, here in the same factor
        W, slow = noise.motion_whiteners(*accel, X.inverse().AdjointMap(), *dts, cov1, D2.covariance,
                                         cfg.diver_rate_rad_per_s * dt, cfg.diver_speed_m_per_s * dt)  # fmt: skip
    return factors.second_difference_factor((keys.pose(before.i), keys.pose(a.i), keys.pose(b.i)), lin, dts, W,
                                            poses_of, slow)  # fmt: skip


def slow_diver_factor(cfg: MotionConfig, ia: int, ib: int, dt: float, X: gtsam.Pose3, motion: CameraStep
                      ) -> gtsam.NonlinearFactor:  # fmt: skip
    """With the camera's motion known, the diver's own motion over one interval is small:
    ``x(ib) ~ x(ia) * cam2prevcam``, spread by the diver's speed over ``dt`` (body axes, mapped
    into the camera pose's tangent at ``X``) and the motion's own covariance."""
    model = noise.pose_random_walk(cfg.diver_rate_rad_per_s * dt, cfg.diver_speed_m_per_s * dt,
                                   X.inverse().AdjointMap(), motion.covariance)  # fmt: skip
    return gtsam.BetweenFactorPose3(keys.pose(ia), keys.pose(ib), motion.cam2prevcam, model)


def init_motion_graph(cfg: MotionConfig, poses: list[FrameRef], chain: list[gtsam.Pose3],
                      motions: list[CameraStep | None]) -> gtsam.NonlinearFactorGraph:  # fmt: skip
    """The motion factors of the initialisation window, linearised at ``chain`` (the candidate
    pose moved by the camera's motion where known: the diver at rest). A linearised prior must
    be made per candidate (they differ by up to 180 degrees). Without the constant-velocity prior
    inside the window each frame's depth would be nearly free and noisy disparities would
    inflate the body scale from the start (docs/experiments.md, "Initialisation")."""
    g = gtsam.NonlinearFactorGraph()
    for n in range(1, len(poses)):
        before = poses[n - 2] if n >= 2 else None
        lin = (chain[max(n - 2, 0)], chain[n - 1], chain[n])
        pair = (motions[n - 1] if n >= 2 else None, motions[n])
        g.add(motion_factor(cfg, poses[n - 1], poses[n], chain[n - 1], before, lin, pair))
        if motions[n] is not None and (before is None or cfg.motion_model == "random_walk"):
            dt = poses[n].t_s - poses[n - 1].t_s
            g.add(slow_diver_factor(cfg, poses[n - 1].i, poses[n].i, dt, chain[n - 1], motions[n]))
    return g


def head_factor(cfg: ShapeConfig, last: FrameRef, i: int, t_s: float) -> gtsam.NonlinearFactor:
    """The nose bridge of frame i, a random walk from frame ``last``'s."""
    sigma = cfg.head_drift_m_per_sqrt_s * np.sqrt(t_s - last.t_s) + 1e-6
    return gtsam.BetweenFactorPoint3(keys.head(last.i), keys.head(i), np.zeros(3), noise.point_random_walk(sigma))


def measurement_factors(geo: RectifiedGeometry, pixel_noise: PixelNoise, i: int, epoch: int, pts, left: np.ndarray,
                        right: np.ndarray) -> tuple[list, int, int]:  # fmt: skip
    """Frame i's factors: a stereo factor per keypoint usable in both views, a projection factor
    per view for the others; returns (factors, number stereo, number mono)."""
    x = keys.pose(i)
    out, n_stereo, n_mono = [], 0, 0
    uvL, uvR = pts.uv_rect_left.tolist(), pts.uv_rect_right.tolist()
    likL, likR = left[:, 2].tolist(), right[:, 2].tolist()
    valid, left_ok, right_ok = pts.valid.tolist(), pts.left_ok.tolist(), pts.right_ok.tolist()
    for k in range(N_KEYPOINTS):
        lm = keypoint_key(k, i, epoch)
        if valid[k]:
            (uL, vL), (uR, vR) = uvL[k], uvR[k]
            z = gtsam.StereoPoint2(uL, uR, 0.5 * (vL + vR))
            model = pixel_noise.model("stereo", min(likL[k], likR[k]))
            out.append(gtsam.GenericStereoFactor3D(z, model, x, lm, geo.K_stereo, geo.rectL_in_camL))
            n_stereo += 1
            continue
        for ok, uv, lik, sensor in ((left_ok[k], uvL[k], likL[k], geo.rectL_in_camL),
                                    (right_ok[k], uvR[k], likR[k], geo.rectR_in_camL)):  # fmt: skip
            if ok:
                model = pixel_noise.model("mono", lik)
                out.append(gtsam.GenericProjectionFactorCal3_S2(np.array(uv), model, x, lm, geo.K_mono, sensor))
                n_mono += 1
    return out, n_stereo, n_mono


def gauge_factors(landmarks: np.ndarray, epoch: int) -> list:
    """Fix the model frame to the shape itself: the neck where it is, the left hip on its line
    from the neck, the right shoulder in its plane with that line. Any shape can be moved to meet
    these 3 + 2 + 1 constraints, so they fix the gauge without shaping the body; and the pose
    covariance is then the camera's relative to the diver's body."""
    L = landmarks
    u = (L[LEFT_HIP] - L[NECK]) / np.linalg.norm(L[LEFT_HIP] - L[NECK])
    n = cross(u, L[RIGHT_SHOULDER] - L[NECK])
    n /= np.linalg.norm(n)
    tight, loose = GAUGE_SIGMA_M**2, 1e6
    line = tight * (np.eye(3) - np.outer(u, u)) + loose * np.outer(u, u)
    plane = tight * np.outer(n, n) + loose * (np.eye(3) - np.outer(n, n))
    return [
        gtsam.PriorFactorPoint3(keys.landmark(epoch, NECK), L[NECK], noise.isotropic(3, GAUGE_SIGMA_M)),
        gtsam.PriorFactorPoint3(keys.landmark(epoch, LEFT_HIP), L[LEFT_HIP], noise.covariance(line)),
        gtsam.PriorFactorPoint3(keys.landmark(epoch, RIGHT_SHOULDER), L[RIGHT_SHOULDER], noise.covariance(plane)),
    ]


def torso_length_prior(cfg: ShapeConfig, key: int) -> gtsam.NonlinearFactor:
    """The body's absolute size, weakly: the torso length (the latent scale) near the survey's
    mean, its spread ``torso_prior_spread`` times the survey's, Huber beyond two sigmas. Without
    it only the disparities fix the scale, and at 10 px a body 30 % too large, turned or tilted
    to fit the image, fits about as well (docs/experiments.md, "Shape priors")."""
    stats = segment_stats(cfg.anthropometry_group)
    sigma = float(np.sqrt(stats.cov[2, 2])) * cfg.torso_prior_spread
    model = noise.robust(noise.isotropic(1, sigma), "huber", 2.0)
    return gtsam.PriorFactorVector(key, np.array([float(stats.mean[2])]), model)


def symmetry_factors(cfg: ShapeConfig, epoch: int, landmarks: np.ndarray) -> list:
    """An epoch's torso bilaterally symmetric (:func:`f2f_track.graph.factors.symmetry_error`),
    linearised at the shape it starts from (``landmarks``, 6 x 3, model frame); none where
    ``cfg`` turns it off. Per epoch, not once per track: unlike the survey's ratios, symmetry is
    a fact of this diver's body, and it holds where the data are weakest (each side's depth) at
    every epoch."""
    if not cfg.symmetric:
        return []
    torso = [keys.landmark(epoch, k) for k in range(1, N_KEYPOINTS)]
    return [factors.symmetry_factor(torso, cfg.symmetry_sigma_rad, cfg.symmetry_sigma_m, at=landmarks[1:])]


def epoch_link_factors(cfg: ShapeConfig, prev_epoch: int, epoch: int, dt_s: float, landmarks: np.ndarray) -> list:
    """The torso keypoints of a new epoch, a random walk from the previous epoch's, and the new
    epoch's symmetry."""
    sigma = cfg.torso_drift_m_per_sqrt_s * np.sqrt(dt_s) + 1e-6
    model = noise.point_random_walk(sigma)
    return [gtsam.BetweenFactorPoint3(keys.landmark(prev_epoch, k), keys.landmark(epoch, k), np.zeros(3), model)
            for k in range(1, N_KEYPOINTS)] + symmetry_factors(cfg, epoch, landmarks)  # fmt: skip


def body_priors(cfg: ShapeConfig, ratios: tuple[RatioPrior, ...], landmarks: np.ndarray, epoch: int, i: int,
                prior_sigma_m: float, torso_prior: bool) -> list:  # fmt: skip
    """A track's first epoch: priors on the shape it starts from, the gauge, the latent scale
    tied to the torso, the ANSUR II ratios, the symmetry and (``torso_prior``) the absolute
    torso length. The
    anthropometric priors belong to the body, not to each epoch: once per track (the random walk
    carries them on); stacking them per epoch would pull a diver toward the average ratios harder
    the longer the track."""
    prior = noise.isotropic(3, prior_sigma_m)
    out = [gtsam.PriorFactorPoint3(keys.head(i), landmarks[NOSE_BRIDGE], prior)]
    out += gauge_factors(landmarks, epoch)
    out += [gtsam.PriorFactorPoint3(keys.landmark(epoch, k), landmarks[k], prior) for k in range(1, N_KEYPOINTS)]
    s = keys.scale(epoch)
    if torso_prior and cfg.torso_prior_spread > 0:
        out.append(torso_length_prior(cfg, s))
    out.append(factors.torso_scale_factor(keys.landmark(epoch, NECK), keys.landmark(epoch, LEFT_HIP),
                                          keys.landmark(epoch, RIGHT_HIP), s, 1.0, cfg.torso_scale_sigma))  # fmt: skip
    tails = noise.robust(gtsam.noiseModel.Unit.Create(1), cfg.ratio_kernel, 1.0)
    out += [factors.ratio_factor(keypoint_key(r.i, i, epoch), keypoint_key(r.j, i, epoch), s, r.mean,
                                 r.std * cfg.ratio_spread, tails) for r in ratios]  # fmt: skip
    return out + symmetry_factors(cfg, epoch, landmarks)
