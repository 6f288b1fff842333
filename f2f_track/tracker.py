"""The probabilistic diver tracker: a fixed-lag factor graph over the diver's body frame.

Unknowns (keys in :mod:`f2f_track.graph.keys`): per frame the left camera's pose in the model
body frame (``camL2model``, Pose3) and the nose bridge (the head moves); per shape epoch the five
torso keypoints (Point3); per track a latent body scale (the torso length). Factors are GTSAM
built-ins evaluated in C++, but for the few anthropometric ratio factors (Python, once per
track; Jacobians tested against numerical derivatives):

- a stereo factor (rectified ``uL, uR, v``) per keypoint usable in both views, a projection
  factor per keypoint usable in one; noise ``sigma_px / likelihood**likelihood_power``, robust
  kernel;
- constant-velocity motion without velocity variables: the change of the mean twist between
  consecutive intervals of three consecutive frames, its noise a white-noise acceleration of
  the diver about and along its own axes over the time between them (drops and jitter), held
  as a linearised ``LinearContainerFactor``;
- torso epochs linked by slow random walks, the head by a per-frame random walk;
- anthropometric ratio priors (ANSUR II) on shoulder width, hip width and neck-to-nose-bridge
  distance relative to the latent torso length, once per track; stereo determines the scale;
- a gauge fixed on the shape itself.

Before measurements go in, each view's detections are compared with the prediction: a left/right
label swap (shoulders or hips) is corrected and flagged, a detection far from the prediction is
dropped and flagged. Outputs use the published body frame computed from the estimated shape, so
``body2cam`` means exactly what it means for :func:`f2f_track.per_frame_setpoint`.
See docs/conventions.md and docs/tracker.md.
"""

from __future__ import annotations

import dataclasses
import logging
from collections import Counter
from dataclasses import dataclass

import cv2
import gtsam
import numpy as np

from f2f_track.anthropometry import mean_shape, ratio_priors, segment_stats, torso_length
from f2f_track.body import body_frame, check_standoff, cross, invert_transform, kabsch, transform_points
from f2f_track.errors import GeometryError, KeypointError
from f2f_track.estimate import Estimate
from f2f_track.gate import Frame, FrameGate
from f2f_track.graph import factors, keys, noise
from f2f_track.graph.smoother import BlockFixedLagSmoother
from f2f_track.ibvs import IBVSCommand, ibvs_command
from f2f_track.keypoints import (
    KEYPOINTS,
    LEFT_HIP,
    LEFT_SHOULDER,
    N_KEYPOINTS,
    NECK,
    NOSE_BRIDGE,
    RIGHT_HIP,
    RIGHT_SHOULDER,
    detected_mask,
)
from f2f_track.mirror import MirrorTest, mirror_evidence
from f2f_track.motion import CameraMotion, MotionAccumulator, MotionLimits, check_camera_motion
from f2f_track.rig import StereoRig
from f2f_track.setpoint import held_setpoint, setpoint
from f2f_track.stereo import MAX_EPIPOLAR_RAD, triangulate_checked

__all__ = ["TrackerConfig", "Tracker", "ibvs_damping"]

log = logging.getLogger(__name__)
_PAIRS = {"shoulders": (LEFT_SHOULDER, RIGHT_SHOULDER), "hips": (LEFT_HIP, RIGHT_HIP)}
_VIEWS = ("left", "right")
GAUGE_SIGMA_M = 1e-4
#: How far the mirror test's anatomical template may be from a diver's own keypoints, metres: the
#: nose bridge's offset in front of the chest varies with the head and with how it is labelled.
_TEMPLATE_SIGMA_M = np.array([0.03, 0.02, 0.02, 0.02, 0.02, 0.02])
MOTION_MODELS = ("constant_velocity", "random_walk")


@dataclass(frozen=True)
class TrackerConfig:
    """Settings of :class:`Tracker`; units in every name. Pose sigmas: rotation, then translation.

    Attributes
    ----------
    standoff_m, anchor : float, str
        Setpoint distance along the optical axis, and which point sits on it.
    pcutoff : float
        Detections with a lower likelihood are not used.
    sigma_px : float
        Detector noise per image axis at likelihood 1, raw pixels.
    likelihood_power : float
        A detection's sigma is ``sigma_px / likelihood**likelihood_power``.
    robust_kernel, robust_k : str, float
        ``"cauchy"``, ``"huber"`` or ``"none"``; kernel width in sigmas.
    lag_s : float
        Fixed-lag smoother window, seconds: every frame stays in it at least this long.
    block_s : float
        The smoother's step: on the first update of every block of this many seconds, frames
        older than ``lag_s`` leave the window and the window is relinearised; the updates in
        between only add their frame (:class:`~f2f_track.graph.smoother.BlockFixedLagSmoother`;
        marginalising every update re-eliminates the whole window every update).
    relinearize_threshold : float
        Variables whose linear update exceeds this (tangent norm) are relinearised at the next
        block; relinearising matters at 10 px noise.
    motion_model : str
        ``"constant_velocity"`` (white-noise acceleration on three consecutive poses) or
        ``"random_walk"`` (consecutive poses; with a nearly free depth per frame it lets noisy
        disparities inflate the body scale, see docs/tracker.md).
    body_rot_accel_rad_per_s2, body_trans_accel_m_per_s2 : float
        Constant velocity: white-noise acceleration density of the diver relative to the camera,
        about and along its own body axes (per sqrt(Hz)).
    init_rot_speed_rad_per_s, init_trans_speed_m_per_s : float
        Constant velocity: spread of the relative velocity over the first interval of a track.
    body_rot_sigma_rad_per_sqrt_s, body_trans_sigma_m_per_sqrt_s : float
        Random walk: diffusion of the diver's pose relative to the camera.
    shape_epoch_s : float
        A new set of shape variables every this many seconds.
    torso_drift_m_per_sqrt_s, head_drift_m_per_sqrt_s : float
        Random walk of the torso keypoints between shape epochs, and of the nose bridge (the head
        moves relative to the torso: it has a variable every frame).
    ratio_spread : float
        Multiplies the ANSUR II spreads of the ratio priors (1 = the survey's).
    anthropometry_group : str
        ``"pooled"``, ``"female"`` or ``"male"``.
    shape_prior_sigma_m : float
        Prior on each keypoint of the initial (mean) shape; weak: it fixes the gauge.
    learned_shape_sigma_m : float
        Prior on the learned shape when a lost track is re-acquired.
    torso_scale_sigma : float
        Spread of torso length / latent scale (a near-definition).
    torso_prior_spread : float
        A weak prior on the absolute torso length: the survey's mean, this many times its
        standard deviation, Huber beyond two sigmas (0: none, the disparities alone set the
        scale). Not applied when re-acquiring with a learned shape.
    min_init_points : int
        Keypoints triangulated in one frame needed to (re)initialise the pose.
    gate_rad, gate_growth_rad_per_s : float
        A detection farther than ``gate_rad + gate_growth_rad_per_s * (time since last
        measurement)`` from its prediction is dropped; angles, converted to raw pixels with the
        left camera's focal length (60 px and 200 px/s at 464 px), so that one setting serves
        every resolution.
    swap_ratio : float
        A swapped assignment is taken when its pixel cost is below this fraction of the given one.
    initializing_s : float
        Status stays ``initializing`` this long after (re)initialisation.
    init_window_s, init_iterations : float, int
        Frames covering this span are solved in one batch (at most this many Levenberg-Marquardt
        iterations) before the smoother starts; no estimate before that.
    lost_after_s : float
        Without accepted measurements for this long the track is ``lost``.
    max_epipolar_rad : float
        Stereo pairs further apart (rectified rows, as an angle: 40 px at a 464 px focal length)
        enter as two monocular measurements.
    covariance : bool
        Compute the 6x6 covariance of ``body2cam`` every update (costs a marginal).
    keep_history : bool
        Keep every factor and estimate, for :meth:`Tracker.smooth` (memory grows with the log).
    ibvs_gain, ibvs_interaction, ibvs_dof : float, str, tuple of bool
        Control law of :meth:`Tracker.ibvs`: lambda (1/s), which L, actuated axes.
    ibvs_damp_sigma_rad : float
        :meth:`Tracker.ibvs` scales its twist by ``(this / sigma)^2`` where the orientation's
        largest standard deviation ``sigma`` exceeds this (0: never).
    max_camera_speed_m_per_s, max_camera_rate_rad_per_s : float
        A ``camera_motion`` faster than this over its interval is refused as absurd.
    diver_rot_accel_rad_per_s2, diver_trans_accel_m_per_s2 : float
        Constant velocity where the camera's motion is known over both intervals: the white-noise
        acceleration of the diver's own motion, about and along its body axes (half the
        relative motion's, which includes a hovering robot's sway).
    diver_speed_m_per_s, diver_rate_rad_per_s : float
        Where the camera's motion is known: spread of the diver's own speed, about and along its
        body axes, per frame (a between factor from the camera's motion), so that the camera's
        motion is not explained as the diver's; with the constant-velocity prior it acts as a
        spread of about a third of this on the diver's velocity over a second.
    mirror_tau_s, mirror_ambiguous_below, mirror_flip_below, mirror_min_deviation_rad : float
        The mirror test (:mod:`f2f_track.mirror`): the stereo evidence for the estimated turn
        over its mirror, a log-likelihood ratio forgotten over ``mirror_tau_s``. Below
        ``mirror_ambiguous_below`` with the body turned more than ``mirror_min_deviation_rad``
        from facing, the estimate is ``orientation_ambiguous`` (and :meth:`Tracker.ibvs` holds
        the turn); below ``mirror_flip_below`` the data back the mirror and the track is
        re-initialised (``stats["mirror_flips"]``).
    mirror_every : int
        The mirror test scores every this many frames (it accumulates over seconds; 5 Hz at 15 Hz
        costs a third of scoring each frame).
    """

    standoff_m: float = 2.0
    anchor: str = "centroid"
    pcutoff: float = 0.05
    sigma_px: float = 10.0
    likelihood_power: float = 0.5
    robust_kernel: str = "cauchy"
    robust_k: float = 3.0
    lag_s: float = 1.5
    block_s: float = 0.5
    relinearize_threshold: float = 0.01
    motion_model: str = "constant_velocity"
    body_rot_accel_rad_per_s2: float = 0.5
    body_trans_accel_m_per_s2: float = 0.3
    init_rot_speed_rad_per_s: float = 0.5
    init_trans_speed_m_per_s: float = 0.5
    body_rot_sigma_rad_per_sqrt_s: float = 0.6
    body_trans_sigma_m_per_sqrt_s: float = 0.4
    shape_epoch_s: float = 2.0
    torso_drift_m_per_sqrt_s: float = 0.003
    head_drift_m_per_sqrt_s: float = 0.01
    ratio_spread: float = 1.0
    anthropometry_group: str = "pooled"
    shape_prior_sigma_m: float = 0.3
    learned_shape_sigma_m: float = 0.02
    torso_scale_sigma: float = 0.01
    torso_prior_spread: float = 1.5
    min_init_points: int = 4
    gate_rad: float = 60.0 / 464.0
    gate_growth_rad_per_s: float = 200.0 / 464.0
    swap_ratio: float = 0.5
    initializing_s: float = 0.3
    init_window_s: float = 0.6
    init_iterations: int = 30
    lost_after_s: float = 2.0
    max_epipolar_rad: float = MAX_EPIPOLAR_RAD
    covariance: bool = True
    keep_history: bool = False
    ibvs_gain: float = 0.5
    ibvs_interaction: str = "mean"
    ibvs_dof: tuple[bool, ...] = (True, True, True, True, True, True)
    ibvs_damp_sigma_rad: float = np.radians(10.0)
    max_camera_speed_m_per_s: float = 3.0
    max_camera_rate_rad_per_s: float = 3.0
    diver_rot_accel_rad_per_s2: float = 0.25
    diver_trans_accel_m_per_s2: float = 0.15
    diver_speed_m_per_s: float = 1.0
    diver_rate_rad_per_s: float = 1.0
    mirror_tau_s: float = 3.0
    mirror_ambiguous_below: float = 3.0
    mirror_flip_below: float = -6.0
    mirror_min_deviation_rad: float = np.radians(10.0)
    mirror_every: int = 3

    def __post_init__(self):
        check_standoff(self.standoff_m)
        positive = (
            "sigma_px",
            "lag_s",
            "block_s",
            "shape_epoch_s",
            "lost_after_s",
            "gate_rad",
            "ratio_spread",
            "shape_prior_sigma_m",
            "learned_shape_sigma_m",
            "torso_scale_sigma",
        )
        for name in positive:
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value}")
        if self.robust_kernel not in ("cauchy", "huber", "none"):
            raise ValueError(f"robust_kernel must be 'cauchy', 'huber' or 'none', got {self.robust_kernel!r}")
        if self.motion_model not in MOTION_MODELS:
            raise ValueError(f"motion_model must be one of {MOTION_MODELS}, got {self.motion_model!r}")
        if self.min_init_points < 3:
            raise ValueError(f"min_init_points must be at least 3, got {self.min_init_points}")


class _Geometry:
    """The rig's rectified stereo camera for GTSAM, computed once."""

    def __init__(self, rig: StereoRig):
        rect = rig.rectification
        f, cx, cy = rect.f_px, rect.P1[0, 2], rect.P1[1, 2]
        self.K_stereo = gtsam.Cal3_S2Stereo(f, f, 0.0, cx, cy, rect.baseline_m)
        self.K_mono = gtsam.Cal3_S2(f, f, 0.0, cx, cy)
        self.rectL_in_camL = gtsam.Pose3(gtsam.Rot3(rect.R1.T), np.zeros(3))
        R_rectR = rect.R2 @ rig.R  # camL -> rectified right
        self.rectR_in_camL = gtsam.Pose3(gtsam.Rot3(R_rectR.T), -rig.R.T @ rig.T)
        # raw pixel noise -> rectified pixel noise, to first order
        self.px_scale = f / float(np.mean([rig.left.K[0, 0], rig.right.K[0, 0]]))


class Tracker:
    """Causal diver tracker: one stereo frame in, one :class:`~f2f_track.Estimate` out.

    Parameters
    ----------
    rig : StereoRig
    standoff_m : float
        Desired standoff (also settable through ``config``).
    config : TrackerConfig, optional
    **overrides
        Fields of :class:`TrackerConfig`.

    Notes
    -----
    :meth:`update` returns None for a frame the gate rejects (counted in ``gate.rejected``) and
    before the first frame with ``min_init_points`` triangulated keypoints; otherwise an Estimate
    with status ``initializing`` (just (re)initialised), ``tracking`` (measurements used this
    frame), ``coasting`` (none: prediction) or ``lost`` (none for ``lost_after_s``: the last
    estimate, held). A lost track is re-initialised at the next frame that allows it, keeping the
    learned shape. Counters of what was noticed are in ``stats``.
    """

    def __init__(
        self, rig: StereoRig, standoff_m: float | None = None, config: TrackerConfig | None = None, **overrides
    ):
        if standoff_m is not None:
            overrides["standoff_m"] = standoff_m
        self.rig = rig
        self.config = dataclasses.replace(config or TrackerConfig(), **overrides)
        self._geo = _Geometry(rig)
        # the config's angles in pixels: raw left pixels for the gate, rectified rows for stereo
        self._f_raw_px = float(rig.left.K[0, 0])
        self._max_epipolar_px = self.config.max_epipolar_rad * rig.rectification.f_px
        self._ratios = ratio_priors(self.config.anthropometry_group)
        self._template = mean_shape(self.config.anthropometry_group)
        self._template_torso_m = torso_length(self._template)
        self._noise_models: dict[tuple[str, float], gtsam.noiseModel.Base] = {}
        self._torso_ratio = 1.0
        self.gate = FrameGate()
        self.stats: Counter[str] = Counter()
        self.learned_shape: np.ndarray | None = None
        self._frame_index = 0
        self._epoch = -1
        self._motion_limits = MotionLimits(self.config.max_camera_speed_m_per_s, self.config.max_camera_rate_rad_per_s)
        self._odometry = MotionAccumulator()
        self._last_call_t: float | None = None
        self._motion: tuple[gtsam.Pose3, np.ndarray] | None = None  # this frame's camera motion, if known
        self._motion_raw: CameraMotion | None = None
        self._history_graph = gtsam.NonlinearFactorGraph()
        self._history_values = gtsam.Values()
        # per frame: t_s, pose index, epoch, status, flags, factors in the history when it was estimated
        self._history_frames: list[tuple[float, int | None, int, str, tuple[str, ...], int]] = []
        self.reset()

    # ---- state ------------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget the track and the learned shape (gate counts and history are kept)."""
        self.learned_shape = None
        self._drop_track()
        self.gate.reset()

    def _drop_track(self) -> None:
        cfg = self.config
        self._smoother = BlockFixedLagSmoother(cfg.lag_s, cfg.block_s, cfg.relinearize_threshold)
        self._initialized = False
        self._pose: gtsam.Pose3 | None = None  # latest camL2model
        self._pose_before: gtsam.Pose3 | None = None  # the one before, as estimated with it
        self._velocity = np.zeros(6)  # its twist, per second
        self._prev: tuple[int, float] | None = None  # (i, t_s) of the frame before the last
        self._landmarks: np.ndarray | None = None  # (6, 3) current epoch, model frame
        self._scale = 1.0
        self._last_i: int | None = None
        self._last_t: float | None = None
        self._last_measured_t: float | None = None
        self._init_t: float | None = None
        self._epoch_t: float | None = None
        # (frame, triangulation, camera motion since the previous buffered frame or None)
        self._init_buffer: list[tuple[Frame, object, tuple | None]] = []
        self._init_pending = MotionAccumulator()
        self._current_frame: Frame | None = None
        self._stamp_scale: tuple[int, float] | None = None
        self._last_estimate: Estimate | None = None
        self._prediction: tuple[tuple[float, int | None], gtsam.Pose3] | None = None
        self._motion_last: tuple[gtsam.Pose3, np.ndarray] | None = None  # the last interval's
        self._mirror_count = 0
        self._mirror = MirrorTest(cfg.mirror_tau_s, cfg.mirror_ambiguous_below, cfg.mirror_flip_below,
                                  cfg.mirror_min_deviation_rad)  # fmt: skip

    # ---- frame in ---------------------------------------------------------------------------

    def update(self, t_s, left, right, camera_motion=None) -> Estimate | None:
        """Take one stereo frame and return the current estimate.

        Parameters
        ----------
        t_s : float
            Timestamp, seconds, strictly increasing.
        left, right : array_like, shape (6, 3)
            ``(u_px, v_px, likelihood)`` per keypoint in raw pixels of each view; NaN rows or
            likelihoods below ``pcutoff`` are not detected.
        camera_motion : CameraMotion, (cam2prevcam, covariance) or 4x4, optional
            The left camera's motion since the previous call (:mod:`f2f_track.motion`;
            covariance rotation first). With it the motion prior models the diver's own motion
            and the camera's is not mistaken for it; a motion that is not rigid, not finite or
            absurd is refused (``stats["camera_motion_rejected"]``, logged) and the interval
            treated as one of unknown motion.

        Returns
        -------
        Estimate or None
            None for a rejected frame (non-finite or non-increasing timestamp, malformed arrays:
            logged and counted in ``gate.rejected``) and before the first initialisation.
        """
        self._take_camera_motion(t_s, camera_motion)
        frame = self.gate.check(t_s, left, right)
        if frame is None:
            return None
        self._current_frame = frame
        self._motion_raw = self._odometry.take()
        self._motion = self._as_pose(self._motion_raw)
        try:
            return self._update(frame)
        except (RuntimeError, KeypointError, GeometryError) as exc:  # a numerical failure must not stop the loop
            self.stats["solver_failures"] += 1
            log.warning("t=%.3f s: update failed (%s); re-initialising at the next frame", frame.t_s, exc)
            shape = self.learned_shape
            self._drop_track()
            self.learned_shape = shape
            return None

    def _take_camera_motion(self, t_s, camera_motion) -> None:
        """Check this call's camera motion and add it to the interval since the last used frame."""
        try:
            t = float(t_s)
        except (TypeError, ValueError, OverflowError):
            t = float("nan")
        dt = t - self._last_call_t if self._last_call_t is not None and np.isfinite(t) else None
        if np.isfinite(t):
            self._last_call_t = t
        if camera_motion is None:
            self._odometry.add(None)
            return
        motion, reason = check_camera_motion(camera_motion, dt, self._motion_limits)
        if motion is None:
            self.stats["camera_motion_rejected"] += 1
            log.warning("t=%s s: camera_motion refused (%s); interval of unknown motion", t_s, reason)
        else:
            self.stats["camera_motion_used"] += 1
        self._odometry.add(motion)

    @staticmethod
    def _as_pose(motion: CameraMotion | None) -> tuple[gtsam.Pose3, np.ndarray] | None:
        return None if motion is None else (gtsam.Pose3(motion.cam2prevcam), motion.covariance)

    def _update(self, frame: Frame) -> Estimate | None:
        cfg = self.config
        if self._initialized and frame.t_s - self._last_measured_t >= cfg.lost_after_s:
            self._lose(frame.t_s)
        flags: list[str] = []
        left, right = frame.left, frame.right
        self._count_outside(frame.t_s, left, right)
        if self._initialized:
            left, right = self._associate(frame.t_s, left, right, flags)
        pts = triangulate_checked(self.rig, left, right, cfg.pcutoff, self._max_epipolar_px)
        self._used = (left.copy(), right.copy())
        if not self._initialized:
            return self._buffer_for_init(frame, pts)
        graph, values, stamps = gtsam.NonlinearFactorGraph(), gtsam.Values(), {}
        i = self._next_index()
        self._add_motion(graph, values, i, frame.t_s)
        self._add_head(graph, values, i, frame.t_s)
        if frame.t_s - self._epoch_t >= cfg.shape_epoch_s:
            self._new_epoch(graph, values, frame.t_s, i)
        n_meas = self._add_measurements(graph, i, pts, left, right)
        self._stamp(stamps, [(i, frame.t_s)], frame.t_s)
        self._commit(graph, values, stamps, i, frame.t_s)
        if n_meas:
            self._last_measured_t = frame.t_s
        status = self._status(frame.t_s, n_meas)
        estimate = self._finish(frame.t_s, status, i, tuple(flags), pts)
        if self._mirror.mirrored:
            self._flip(frame.t_s)
        return estimate

    def _mirror_check(self, t_s: float, estimate: Estimate, pts) -> Estimate:
        """Add this frame's stereo evidence for the estimated turn over its mirror, and mark the
        estimate ``orientation_ambiguous`` while it is weak."""
        self._mirror_count += 1
        if pts is not None and self._mirror_count % self.config.mirror_every == 0:
            cfg = self.config
            S = estimate.shape_body
            torso = float(np.linalg.norm(S[NECK] - 0.5 * (S[LEFT_HIP] + S[RIGHT_HIP])))
            left, right = self._used
            lik = np.nan_to_num(np.minimum(left[:, 2], right[:, 2]))
            sigma = cfg.sigma_px / np.maximum(lik, cfg.pcutoff) ** cfg.likelihood_power
            for det in (left, right):  # not detected: NaN, not used
                det[det[:, 2] < cfg.pcutoff] = np.nan
            evidence = mirror_evidence(estimate.body2cam, self._template * (torso / self._template_torso_m), self.rig,
                                       left, right, sigma, _TEMPLATE_SIGMA_M)  # fmt: skip
            self._mirror.add(t_s, evidence)
        if not self._mirror.ambiguous(estimate.body2cam):
            return estimate
        return dataclasses.replace(estimate, orientation_ambiguous=True,
                                   flags=estimate.flags + ("ambiguous:orientation",))  # fmt: skip

    def _flip(self, t_s: float) -> None:
        """The stereo evidence backs the mirror of the estimated turn: start the track again,
        from the template rather than the shape learned in the wrong turn."""
        self.stats["mirror_flips"] += 1
        log.info("t=%.3f s: the stereo evidence backs the mirrored turn (%.1f); re-initialising", t_s,
                 self._mirror.log_ratio)  # fmt: skip
        last = self._last_estimate
        self._drop_track()
        self.learned_shape, self._last_estimate = None, last

    def _count_outside(self, t_s: float, left: np.ndarray, right: np.ndarray) -> None:
        """Detections outside the image are not used; count and log them (a detector never
        answers outside its image, so they point at a mismatched rig or a corrupt log)."""
        for view, det, cam in (("left", left, self.rig.left), ("right", right, self.rig.right)):
            outside = ~(cam.in_image(det[:, :2]) | np.isnan(det[:, :2]).any(axis=1))
            if outside.any():
                self.stats["outside_image"] += int(outside.sum())
                log.info("t=%.3f s: %s view: %s outside the image, not used", t_s, view,
                         ", ".join(KEYPOINTS[k] for k in np.flatnonzero(outside)))  # fmt: skip

    def _key(self, k: int, i: int) -> int:
        """Graph key of keypoint k at frame i: the nose bridge moves with the head every frame."""
        return keys.head(i) if k == NOSE_BRIDGE else keys.landmark(self._epoch, k)

    def _add_head(self, graph, values, i: int, t_s: float) -> None:
        """The head's keypoint of frame i, a random walk from the previous frame's."""
        values.insert(keys.head(i), self._landmarks[NOSE_BRIDGE])
        if self._last_i is not None:
            sigma = self.config.head_drift_m_per_sqrt_s * np.sqrt(t_s - self._last_t) + 1e-6
            graph.add(
                gtsam.BetweenFactorPoint3(
                    keys.head(self._last_i), keys.head(i), np.zeros(3), noise.point_random_walk(sigma)
                )
            )

    def _next_index(self) -> int:
        self._frame_index += 1
        return self._frame_index - 1

    def _stamp(self, stamps: dict[int, float], poses: list[tuple[int, float]], t_s: float) -> None:
        """Smoother time stamps: a frame's variables carry its time; the current torso epoch is
        renewed every frame."""
        for i, t in poses:
            stamps[keys.pose(i)] = stamps[keys.head(i)] = t
        for k in range(1, N_KEYPOINTS):
            stamps[keys.landmark(self._epoch, k)] = t_s
        if self._stamp_scale is not None:
            stamps.update([self._stamp_scale])
            self._stamp_scale = None

    def _commit(self, graph, values, stamps, i: int, t_s: float) -> None:
        self._smoother.update(graph, values, stamps, t_s)
        if self.config.keep_history:
            self._history_graph.push_back(graph)
            self._history_values.insert(values)
        self._read_back(i, t_s)
        self._last_i, self._last_t = i, t_s
        self._motion_last = self._motion

    def _finish(self, t_s: float, status: str, i: int, flags: tuple[str, ...], pts=None) -> Estimate:
        estimate = self._mirror_check(t_s, self._estimate(t_s, status, i, flags), pts)
        self._last_estimate = estimate
        self.learned_shape = estimate.shape_body
        self._record_history(t_s, i, status, flags)
        return estimate

    def _status(self, t_s: float, n_meas: int) -> str:
        if not n_meas:
            return "coasting"
        return "initializing" if t_s - self._init_t < self.config.initializing_s else "tracking"

    def _lose(self, t_s: float) -> None:
        self.stats["lost"] += 1
        log.info("t=%.3f s: track lost after %.2f s without measurements", t_s, t_s - self._last_measured_t)
        last, shape = self._last_estimate, self.learned_shape
        self._drop_track()
        self.learned_shape, self._last_estimate = shape, last

    def _last_lost(self, t_s: float) -> Estimate | None:
        if self._last_estimate is None:
            return None
        return dataclasses.replace(self._last_estimate, t_s=t_s, status="lost", covariance=None, flags=())

    # ---- initialisation ---------------------------------------------------------------------

    def _buffer_for_init(self, frame: Frame, pts) -> Estimate | None:
        """Collect frames until ``init_window_s`` is covered, then solve them in one batch."""
        cfg = self.config
        self._init_pending.add(self._motion_raw)
        if pts.valid.sum() >= cfg.min_init_points:
            self._init_buffer.append((frame, pts, self._as_pose(self._init_pending.take())))
        while self._init_buffer and frame.t_s - self._init_buffer[0][0].t_s > 2 * cfg.init_window_s:
            self._init_buffer.pop(0)
        span = frame.t_s - self._init_buffer[0][0].t_s if self._init_buffer else 0.0
        if len(self._init_buffer) < 2 or span < cfg.init_window_s:
            self._record_history(frame.t_s, None, "initializing", ())
            return self._last_lost(frame.t_s)
        i = self._initialize()
        return self._finish(frame.t_s, "initializing", i, ())

    def _initial_poses(self, buffer, template: np.ndarray) -> list[gtsam.Pose3]:
        """Candidate ``camL2model`` poses of the first buffered frame.

        Rigid alignment of the template to the median triangulated keypoints, and PnP of the
        template on the median left-image keypoints (all solutions of IPPE and SQPnP): with
        noisy disparities, a foreshortened torso (prone, head toward the camera) is otherwise
        easily initialised back to front.
        """
        # each frame's points in the first buffered frame's camera, where the camera's motion is known
        P, cam2first = [], np.eye(4)
        for n, (_, pts, motion) in enumerate(buffer):
            if n and motion is not None:
                cam2first = cam2first @ motion[0].matrix()
            P.append(transform_points(cam2first, pts.P_cam))
        P = np.stack(P)
        seen = (~np.isnan(P[..., 0])).any(axis=0)
        candidates = []
        if seen.sum() >= 3:
            B = np.nanmedian(P[:, seen], axis=0)
            A = template[seen]
            R = kabsch(A - A.mean(axis=0), B - B.mean(axis=0))
            candidates.append((R, B.mean(axis=0) - R @ A.mean(axis=0)))
        uv = np.stack([np.where(pts.left_ok[:, None], frame.left[:, :2], np.nan) for frame, pts, _ in buffer])
        left_seen = (~np.isnan(uv[..., 0])).sum(axis=0) > len(buffer) // 2
        if left_seen.sum() >= 4:
            xy = self.rig.left.undistort(np.nanmedian(uv[:, left_seen], axis=0))
            obj = np.ascontiguousarray(template[left_seen])
            for flag in (cv2.SOLVEPNP_IPPE, cv2.SOLVEPNP_SQPNP):
                try:
                    _, rvecs, tvecs, _ = cv2.solvePnPGeneric(obj, np.ascontiguousarray(xy), np.eye(3), None, flags=flag)
                except cv2.error:
                    continue
                candidates += [(cv2.Rodrigues(r)[0], t.ravel()) for r, t in zip(rvecs, tvecs, strict=True)]
        poses = []
        for R, t in candidates:
            body2cam = np.eye(4)
            body2cam[:3, :3], body2cam[:3, 3] = R, t
            if (transform_points(body2cam, template)[:, 2] > 0).all():
                poses.append(gtsam.Pose3(invert_transform(body2cam)))
        return poses

    def _initialize(self) -> int:
        """Batch-solve the buffered frames (Levenberg-Marquardt) and seed the smoother with them.

        Linearising the first frames at a single-frame triangulation would freeze its depth error
        into the marginals of the fixed-lag smoother; a small batch first avoids that. Each
        candidate initial pose is solved; the one with the lowest final error wins.
        """
        cfg = self.config
        buffer, self._init_buffer = self._init_buffer, []
        template = self.learned_shape if self.learned_shape is not None else mean_shape(cfg.anthropometry_group)
        candidates = self._initial_poses(buffer, template)
        if not candidates:
            raise RuntimeError("no initial pose: too few keypoints in the buffered frames")
        self._pose = candidates[0]
        self._landmarks, self._scale = template.copy(), torso_length(template)
        self._velocity = np.zeros(6)
        graph, values, stamps = gtsam.NonlinearFactorGraph(), gtsam.Values(), {}
        prior_sigma_m = cfg.learned_shape_sigma_m if self.learned_shape is not None else cfg.shape_prior_sigma_m
        poses, motions = [], []
        for frame, pts, motion in buffer:
            i = self._next_index()
            motions.append(motion if poses else None)
            values.insert(keys.pose(i), self._pose)
            self._add_head(graph, values, i, frame.t_s)
            if not poses:
                self._new_epoch(graph, values, frame.t_s, i, prior_sigma_m)
            self._add_measurements(graph, i, pts, frame.left, frame.right)
            self._last_i, self._last_t = i, frame.t_s
            poses.append((i, frame.t_s))
        params = gtsam.LevenbergMarquardtParams()
        params.setMaxIterations(cfg.init_iterations)
        solutions = []
        for pose in candidates:
            start = gtsam.Values(values)
            chain = [pose]
            for motion in motions[1:]:  # the diver at rest, the camera moving as it is told
                chain.append(chain[-1] if motion is None else chain[-1].compose(motion[0]))
            for (i, _), X in zip(poses, chain, strict=True):
                start.update(keys.pose(i), X)
            full = gtsam.NonlinearFactorGraph(graph)
            full.push_back(self._init_motion(poses, chain, motions))
            result = gtsam.LevenbergMarquardtOptimizer(full, start, params).optimize()
            solutions.append((full.error(result), full, result))
        _, graph, values = min(solutions, key=lambda s: s[0])
        self._prev = poses[-2] if cfg.motion_model == "constant_velocity" else None
        t_last = buffer[-1][0].t_s
        self._stamp(stamps, poses, t_last)
        self._initialized = True
        self._init_t = self._last_measured_t = t_last
        self._commit(graph, values, stamps, poses[-1][0], t_last)
        self._motion_last = motions[-1]
        if buffer[-1][0] is not self._current_frame:  # the current frame was not buffered
            self._odometry.known = False
        if self._prev is not None:  # the window's last interval: the first motion factor's and prediction's
            self._pose_before = self._smoother.pose3(keys.pose(self._prev[0]))
            dt = t_last - self._prev[1]
            self._velocity = self._relative_velocity(self._pose_before, self._pose, dt, motions[-1])
        for i, t in poses[:-1]:
            self._record_history(t, i, "initializing", ())
        self.stats["initializations"] += 1
        log.info("t=%.3f s: initialised from %d frames (%d candidate poses)", t_last, len(buffer), len(candidates))
        return poses[-1][0]

    # ---- graph building ---------------------------------------------------------------------

    def _new_epoch(self, graph, values, t_s: float, i: int, prior_sigma_m: float | None = None) -> None:
        """Torso variables of a new epoch, linked to the previous one or anchored by a prior, and
        the epoch's anthropometric priors (the head keypoint is frame i's)."""
        cfg = self.config
        prev, self._epoch = self._epoch, self._epoch + 1
        e = self._epoch
        if prior_sigma_m is not None:
            prior = noise.isotropic(3, prior_sigma_m)
            graph.add(gtsam.PriorFactorPoint3(keys.head(i), self._landmarks[NOSE_BRIDGE], prior))
            self._add_gauge(graph, e)
        for k in range(1, N_KEYPOINTS):
            values.insert(keys.landmark(e, k), self._landmarks[k])
            if prior_sigma_m is not None:
                graph.add(gtsam.PriorFactorPoint3(keys.landmark(e, k), self._landmarks[k], prior))
            else:
                sigma = cfg.torso_drift_m_per_sqrt_s * np.sqrt(t_s - self._epoch_t) + 1e-6
                graph.add(
                    gtsam.BetweenFactorPoint3(
                        keys.landmark(prev, k), keys.landmark(e, k), np.zeros(3), noise.point_random_walk(sigma)
                    )
                )
        if prior_sigma_m is None:
            self._epoch_t = t_s
            return
        # the anthropometric priors belong to the body, not to each epoch: once per track, on
        # its first epoch (the random walk carries them on); stacking them per epoch would pull
        # a diver toward the average ratios harder the longer the track
        values.insert(keys.scale(e), np.array([self._scale]))
        self._stamp_scale = (keys.scale(e), t_s)
        if cfg.torso_prior_spread > 0 and self.learned_shape is None:
            graph.add(self._torso_length_prior(keys.scale(e)))
        graph.add(
            factors.torso_scale_factor(
                keys.landmark(e, NECK),
                keys.landmark(e, LEFT_HIP),
                keys.landmark(e, RIGHT_HIP),
                keys.scale(e),
                self._torso_ratio,
                cfg.torso_scale_sigma,
            )
        )
        for ratio in self._ratios:
            graph.add(
                factors.ratio_factor(
                    self._key(ratio.i, i),
                    self._key(ratio.j, i),
                    keys.scale(e),
                    ratio.mean,
                    ratio.std * cfg.ratio_spread,
                )
            )
        self._epoch_t = t_s

    def _torso_length_prior(self, key: int) -> gtsam.NonlinearFactor:
        """The body's absolute size, weakly: the torso length (the latent scale) near the
        survey's mean, its spread ``torso_prior_spread`` times the survey's, Huber beyond two
        sigmas. Without it only the disparities fix the scale, and at 10 px a body 30 % too large,
        turned or tilted to fit the image, fits about as well (docs/tracker.md)."""
        stats = segment_stats(self.config.anthropometry_group)
        sigma = float(np.sqrt(stats.cov[2, 2])) * self.config.torso_prior_spread
        model = noise.robust(noise.isotropic(1, sigma), "huber", 2.0)
        return gtsam.PriorFactorVector(key, np.array([float(stats.mean[2])]), model)

    def _add_gauge(self, graph, e: int) -> None:
        """Fix the model frame to the shape itself: the neck where it is, the left hip on its line
        from the neck, the right shoulder in its plane with that line. Any shape can be moved to
        meet these 3 + 2 + 1 constraints, so they fix the gauge without shaping the body; and the
        pose covariance is then the camera's relative to the diver's body, as it should be."""
        L = self._landmarks
        u = (L[LEFT_HIP] - L[NECK]) / np.linalg.norm(L[LEFT_HIP] - L[NECK])
        n = cross(u, L[RIGHT_SHOULDER] - L[NECK])
        n /= np.linalg.norm(n)
        tight, loose = GAUGE_SIGMA_M**2, 1e6
        graph.add(gtsam.PriorFactorPoint3(keys.landmark(e, NECK), L[NECK], noise.isotropic(3, GAUGE_SIGMA_M)))
        line = tight * (np.eye(3) - np.outer(u, u)) + loose * np.outer(u, u)
        graph.add(gtsam.PriorFactorPoint3(keys.landmark(e, LEFT_HIP), L[LEFT_HIP], noise.covariance(line)))
        plane = tight * np.outer(n, n) + loose * (np.eye(3) - np.outer(n, n))
        graph.add(gtsam.PriorFactorPoint3(keys.landmark(e, RIGHT_SHOULDER), L[RIGHT_SHOULDER], noise.covariance(plane)))

    def _motion_factor(self, a: tuple[int, float], b: tuple[int, float], X: gtsam.Pose3,
                       before: tuple[int, float] | None = None, lin=None, motions=(None, None)):  # fmt: skip
        """The motion prior from frame ``a`` to frame ``b`` (``(i, t_s)`` each): a random walk;
        for constant velocity, a bounded relative velocity over the first interval of a track
        (``before`` None), else the second difference over ``before, a, b`` linearised at the
        poses ``lin``. The diver's body-axis noise is mapped into the camera pose's tangent at
        ``X`` (``camL2model``). ``motions``: the camera's own motion (``(cam2prevcam,
        covariance)`` or None) over the interval before ``a`` and over ``a`` to ``b``; where
        known, it is taken out of the relative motion, so the prior is on the diver's motion
        alone, and its covariance is added."""
        cfg = self.config
        (ia, ta), (ib, tb) = a, b
        dt = tb - ta
        D2 = motions[1]
        if cfg.motion_model == "random_walk" or before is None:
            if cfg.motion_model == "random_walk":
                root = np.sqrt(dt)
                sigmas = cfg.body_rot_sigma_rad_per_sqrt_s * root, cfg.body_trans_sigma_m_per_sqrt_s * root
            else:
                sigmas = cfg.init_rot_speed_rad_per_s * dt, cfg.init_trans_speed_m_per_s * dt
            extra = None if D2 is None else D2[1]
            model = noise.pose_random_walk(*sigmas, X.inverse().AdjointMap(), extra)
            measured = gtsam.Pose3() if D2 is None else D2[0]
            return gtsam.BetweenFactorPose3(keys.pose(ia), keys.pose(ib), measured, model)
        i0, t0 = before
        dts = (ta - t0, dt)
        D1 = motions[0]
        extras = [(None if D is None else D[1]) for D in (D1, D2)]
        if D1 is not None and D2 is not None:  # the diver's own motion
            accel = cfg.diver_rot_accel_rad_per_s2, cfg.diver_trans_accel_m_per_s2
        else:  # the relative motion, the camera's included
            accel = cfg.body_rot_accel_rad_per_s2, cfg.body_trans_accel_m_per_s2
        W = noise.twist_change_whitener(*accel, X.AdjointMap(), *dts, *extras)
        poses_of = tuple(None if D is None else D[0] for D in (D1, D2))
        return factors.second_difference_factor((keys.pose(i0), keys.pose(ia), keys.pose(ib)), lin, dts, W,
                                                poses_of)  # fmt: skip

    def _slow_diver_factor(self, ia: int, ib: int, dt: float, X: gtsam.Pose3, motion) -> gtsam.NonlinearFactor:
        """With the camera's motion known, the diver's own motion over one interval is small:
        ``x(ib) ~ x(ia) * cam2prevcam``, spread by the diver's speed over ``dt`` (body axes, mapped
        into the camera pose's tangent at ``X``) and the motion's own covariance."""
        cfg = self.config
        model = noise.pose_random_walk(cfg.diver_rate_rad_per_s * dt, cfg.diver_speed_m_per_s * dt,
                                       X.inverse().AdjointMap(), motion[1])  # fmt: skip
        return gtsam.BetweenFactorPose3(keys.pose(ia), keys.pose(ib), motion[0], model)

    def _init_motion(self, poses: list[tuple[int, float]], chain: list[gtsam.Pose3], motions: list
                     ) -> gtsam.NonlinearFactorGraph:  # fmt: skip
        """The motion factors of the initialisation window, every frame starting at the
        candidate pose (moved by the camera's motion where known) and the diver at rest (a
        linearised prior must be made per candidate: they differ
        by up to 180 degrees). The first interval bounds the relative velocity; without the
        constant-velocity prior inside the window, each frame's depth would be nearly free and
        noisy disparities would inflate the body scale from the start (docs/tracker.md)."""
        g = gtsam.NonlinearFactorGraph()
        for n in range(1, len(poses)):
            before = poses[n - 2] if n >= 2 else None
            lin = (chain[max(n - 2, 0)], chain[n - 1], chain[n])
            pair = (motions[n - 1] if n >= 2 else None, motions[n])
            g.add(self._motion_factor(poses[n - 1], poses[n], chain[n - 1], before, lin, pair))
            if motions[n] is not None:
                dt = poses[n][1] - poses[n - 1][1]
                g.add(self._slow_diver_factor(poses[n - 1][0], poses[n][0], dt, chain[n - 1], motions[n]))
        return g

    def _add_motion(self, graph, values, i: int, t_s: float) -> None:
        """Motion prior linking frame i to the previous frame(s); the new pose goes into
        ``values`` at its prediction."""
        X_i = self._predicted_pose(t_s)
        lin = None
        if self._prev is not None and self.config.motion_model == "constant_velocity":
            lin = (self._pose_before, self._pose, X_i)
        graph.add(self._motion_factor((self._last_i, self._last_t), (i, t_s), self._pose, self._prev, lin,
                                      (self._motion_last, self._motion)))  # fmt: skip
        if self._motion is not None:
            graph.add(self._slow_diver_factor(self._last_i, i, t_s - self._last_t, self._pose, self._motion))
        self._prev = (self._last_i, self._last_t)
        values.insert(keys.pose(i), X_i)

    @staticmethod
    def _relative_velocity(X0: gtsam.Pose3, X1: gtsam.Pose3, dt: float, motion) -> np.ndarray:
        """The diver's twist seen from the camera over an interval (rotation first, per second),
        the camera's own motion taken out where known."""
        Y = X0.between(X1)
        if motion is not None:
            Y = Y.compose(motion[0].inverse())
        return gtsam.Pose3.Logmap(Y) / dt

    def _predicted_pose(self, t_s: float) -> gtsam.Pose3:
        """``camL2model`` at ``t_s`` under constant velocity from the latest estimate (kept for
        the frame: association and the new pose's initial value use the same)."""
        if self._prediction is None or self._prediction[0] != (t_s, self._last_i):
            X = self._pose.compose(gtsam.Pose3.Expmap(self._velocity * (t_s - self._last_t)))
            if self._motion is not None:
                X = X.compose(self._motion[0])
            self._prediction = ((t_s, self._last_i), X)
        return self._prediction[1]

    def _sigma_rect(self, likelihood: float) -> float:
        cfg = self.config
        return cfg.sigma_px * self._geo.px_scale / max(likelihood, cfg.pcutoff) ** cfg.likelihood_power

    def _noise_model(self, kind: str, likelihood: float) -> gtsam.noiseModel.Base:
        """The robust ``"stereo"`` or ``"mono"`` pixel noise for a likelihood, kept per likelihood
        rounded to 0.001 (sigma within 0.1 %): three wrapper calls fewer per factor."""
        key = (kind, round(likelihood, 3))
        model = self._noise_models.get(key)
        if model is None:
            sigma = self._sigma_rect(key[1])
            base = noise.stereo_px(sigma) if kind == "stereo" else noise.mono_px(sigma)
            model = self._noise_models[key] = noise.robust(base, self.config.robust_kernel, self.config.robust_k)
        return model

    def _add_measurements(self, graph, i: int, pts, left: np.ndarray, right: np.ndarray) -> int:
        geo, x = self._geo, keys.pose(i)
        n_stereo = n_mono = 0
        uvL, uvR = pts.uv_rect_left.tolist(), pts.uv_rect_right.tolist()
        likL, likR = left[:, 2].tolist(), right[:, 2].tolist()
        valid, left_ok, right_ok = pts.valid.tolist(), pts.left_ok.tolist(), pts.right_ok.tolist()
        for k in range(N_KEYPOINTS):
            lm = self._key(k, i)
            if valid[k]:
                (uL, vL), (uR, vR) = uvL[k], uvR[k]
                z = gtsam.StereoPoint2(uL, uR, 0.5 * (vL + vR))
                model = self._noise_model("stereo", min(likL[k], likR[k]))
                graph.add(gtsam.GenericStereoFactor3D(z, model, x, lm, geo.K_stereo, geo.rectL_in_camL))
                n_stereo += 1
                continue
            for ok, uv, lik, sensor in ((left_ok[k], uvL[k], likL[k], geo.rectL_in_camL),
                                        (right_ok[k], uvR[k], likR[k], geo.rectR_in_camL)):  # fmt: skip
                if ok:
                    model = self._noise_model("mono", lik)
                    graph.add(gtsam.GenericProjectionFactorCal3_S2(np.array(uv), model, x, lm, geo.K_mono, sensor))
                    n_mono += 1
        self.stats["stereo_factors"] += n_stereo
        self.stats["mono_factors"] += n_mono
        return n_stereo + n_mono

    # ---- data association -------------------------------------------------------------------

    def _predicted_px(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Raw pixels of the current shape at the pose predicted for ``t_s``, in both views."""
        P_cam = transform_points(self._predicted_pose(t_s).inverse().matrix(), self._landmarks)
        P_right = P_cam @ self.rig.R.T + self.rig.T
        return self.rig.left.project(P_cam), self.rig.right.project(P_right)

    def _associate(self, t_s: float, left: np.ndarray, right: np.ndarray, flags: list[str]):
        """Undo left/right label swaps and drop detections far from the prediction."""
        cfg = self.config
        gate = (cfg.gate_rad + cfg.gate_growth_rad_per_s * (t_s - self._last_measured_t)) * self._f_raw_px
        out = []
        for view, det, pred in zip(_VIEWS, (left, right), self._predicted_px(t_s), strict=True):
            det = det.copy()
            usable = detected_mask(det, cfg.pcutoff)
            # D[j, k]: detection j to prediction k, pixels
            D = np.hypot(det[:, None, 0] - pred[None, :, 0], det[:, None, 1] - pred[None, :, 1])
            for pair_name, (a, b) in _PAIRS.items():
                if usable[a] and usable[b] and D[a, b] + D[b, a] < cfg.swap_ratio * (D[a, a] + D[b, b]):
                    det[[a, b]] = det[[b, a]]
                    D[[a, b]] = D[[b, a]]
                    flags.append(f"swap:{view}:{pair_name}")
                    self.stats["swaps"] += 1
            far = usable & (np.diagonal(D) > gate)
            if far.any():
                for k in np.flatnonzero(far):
                    flags.append(f"outlier:{view}:{KEYPOINTS[k]}")
                    self.stats["outliers"] += 1
                det[far] = np.nan
            out.append(det)
        return out[0], out[1]

    # ---- estimate out -----------------------------------------------------------------------

    def _read_back(self, i: int, t_s: float) -> None:
        sm = self._smoother
        self._pose = sm.pose3(keys.pose(i))
        if self.config.motion_model == "constant_velocity" and self._last_i not in (None, i):
            # the twist of the last interval; that pose is also the next motion factor's first
            self._pose_before = sm.pose3(keys.pose(self._last_i))
            self._velocity = self._relative_velocity(self._pose_before, self._pose, t_s - self._last_t, self._motion)
        self._landmarks = np.array([sm.point3(self._key(k, i)) for k in range(N_KEYPOINTS)])
        if self.config.keep_history:
            self._history_values.insert_or_assign(keys.pose(i), self._pose)
            for k in range(N_KEYPOINTS):
                self._history_values.insert_or_assign(self._key(k, i), self._landmarks[k])

    def _record_history(self, t_s, i, status, flags) -> None:
        if self.config.keep_history:
            self._history_frames.append((t_s, i, self._epoch, status, flags, self._history_graph.size()))

    def _estimate(
        self, t_s: float, status: str, i: int, flags: tuple[str, ...], camL2model=None, landmarks=None
    ) -> Estimate:
        """The outputs at pose ``i``; from the smoother's latest values unless both are given."""
        cfg = self.config
        causal = camL2model is None
        camL2model = self._pose.matrix() if causal else camL2model
        landmarks = self._landmarks if causal else landmarks
        body2model = body_frame(landmarks)
        R, origin = body2model[:3, :3], body2model[:3, 3]
        shape_body = (landmarks - origin) @ R  # R^T (L - origin), row-wise
        model2cam = invert_transform(camL2model)
        body2cam = model2cam @ body2model
        P_cam = landmarks @ model2cam[:3, :3].T + model2cam[:3, 3]
        covariance = None
        if causal and cfg.covariance:
            C = self._smoother.marginal_covariance(keys.pose(i))
            Ad = pose_adjoint(invert_transform(body2cam))
            covariance = Ad @ C @ Ad.T
        sp = setpoint(shape_body, self.rig.left, cfg.standoff_m, cfg.anchor)
        return Estimate(
            t_s=t_s,
            status=status,
            body2cam=body2cam,
            shape_body=shape_body,
            setpoint_px=sp.px,
            setpoint_norm=sp.norm,
            setpoint_depth_m=sp.depth_m,
            features_px=self.rig.left.project(P_cam),
            depth_m=P_cam[:, 2],
            covariance=covariance,
            flags=flags,
        )

    def ibvs(self, estimate: Estimate) -> IBVSCommand:
        """IBVS error, interaction matrix and camera twist for an estimate, with the configured law.

        While ``estimate.orientation_ambiguous``, the target is the body at its current
        orientation brought to the standoff (:func:`~f2f_track.setpoint.held_setpoint`): the
        robot approaches and centres, and turns toward the face-to-face pose only once the turn
        is known (turning the mirror way would take the diver out of view). With
        ``ibvs_damp_sigma_rad`` the whole twist is scaled by :func:`ibvs_damping` of the
        estimate's covariance: an uncertain orientation moves the robot slowly."""
        cfg = self.config
        held = None
        if estimate.orientation_ambiguous:
            held = held_setpoint(estimate.shape_body, estimate.body2cam[:3, :3], self.rig.left, cfg.standoff_m,
                                 cfg.anchor)  # fmt: skip
        cmd = ibvs_command(estimate, self.rig.left, cfg.ibvs_gain, cfg.ibvs_interaction, cfg.ibvs_dof, held)
        scale = ibvs_damping(estimate.covariance, cfg.ibvs_damp_sigma_rad)
        return cmd if scale == 1.0 else cmd._replace(twist=cmd.twist * scale)

    # ---- offline ----------------------------------------------------------------------------

    def smooth(self, max_iterations: int = 50, relative_tol: float = 1e-3, until_t_s: float | None = None
               ) -> list[Estimate]:  # fmt: skip
        """Re-solve the whole log seen so far in one batch (Levenberg-Marquardt) and return one
        estimate per frame that had one causally, with the batch solution's values.

        Needs ``keep_history=True``. Statuses and flags are those of the causal pass. Starting
        from the causal estimates, Levenberg-Marquardt stops when an iteration lowers the error by
        less than ``relative_tol`` (0.1 %: about 5 iterations; GTSAM's default 1e-5 takes twice
        as many for a change in the setpoints far below a pixel).

        ``until_t_s``: re-solve only what had arrived by then (the frames up to that time, from
        the factors the tracker had when it estimated the last of them): the best estimate of
        those frames the model allows without later frames, which bounds what any causal
        estimator could reach (``f2f-track bench accuracy --causal-bound``). Its start values
        are the causal estimates, the current shape epoch's as last updated.
        """
        if not self.config.keep_history:
            raise ValueError("smooth() needs Tracker(..., keep_history=True)")
        params = gtsam.LevenbergMarquardtParams()
        params.setMaxIterations(max_iterations)
        params.setRelativeErrorTol(relative_tol)
        graph, start, frames = self._history_graph, self._history_values, self._history_frames
        if until_t_s is not None:
            frames = [f for f in frames if f[0] <= until_t_s]
            n = max((f[5] for f in frames if f[1] is not None), default=0)
            graph = gtsam.NonlinearFactorGraph()
            for k in range(n):
                graph.add(self._history_graph.at(k))
            start = _values_of(graph, self._history_values)
        values = gtsam.LevenbergMarquardtOptimizer(graph, start, params).optimize() if graph.size() else start
        out = []
        for t_s, i, epoch, status, flags, _ in frames:
            if i is None:
                continue
            lms = np.array(
                [
                    values.atPoint3(keys.head(i) if k == NOSE_BRIDGE else keys.landmark(epoch, k))
                    for k in range(N_KEYPOINTS)
                ]
            )
            out.append(self._estimate(t_s, status, i, flags, values.atPose3(keys.pose(i)).matrix(), lms))
        return out


def ibvs_damping(covariance, sigma_ref_rad: float) -> float:
    """``min(1, (sigma_ref / sigma_max)^2)``: the factor on the twist for an orientation whose
    largest standard deviation (rotation block of ``covariance``, rotation first) is
    ``sigma_max``; 1 without a covariance or with ``sigma_ref_rad`` 0 (no damping)."""
    if covariance is None or sigma_ref_rad <= 0:
        return 1.0
    var = float(np.linalg.eigvalsh(np.asarray(covariance)[:3, :3]).max())
    return 1.0 if var <= sigma_ref_rad**2 else sigma_ref_rad**2 / var


def pose_adjoint(T: np.ndarray) -> np.ndarray:
    """GTSAM's ``Pose3(T).AdjointMap()`` (6, 6; rotation first) from a 4x4 transform, in numpy:
    ``[[R, 0], [[t]x R, R]]``."""
    R, t = T[:3, :3], T[:3, 3]
    skew = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = R
    out[3:, :3] = skew @ R
    return out


def _values_of(graph: gtsam.NonlinearFactorGraph, values: gtsam.Values) -> gtsam.Values:
    """The entries of ``values`` that ``graph`` involves."""
    out = gtsam.Values()
    for key in graph.keyVector():
        kind = chr(gtsam.Symbol(key).chr())
        if kind == "x":
            out.insert(key, values.atPose3(key))
        elif kind == "s":
            out.insert(key, values.atVector(key))
        else:
            out.insert(key, values.atPoint3(key))
    return out
