"""The tracker's loop: a frame in, factors built, one smoother update, an estimate out.

The parts it calls are in the modules beside it: settings (:mod:`.config`), per-track state
(:mod:`.state`), association (:mod:`.association`), factor builders (:mod:`.builders`),
initialisation (:mod:`.init`), history (:mod:`.history`) and the IBVS command
(:mod:`.control`). Frames and orders: docs/conventions.md; the model: docs/tracker.md.
"""

from __future__ import annotations

import dataclasses
import logging
from collections import Counter

import gtsam
import numpy as np

from f2f_track.anthropometry import mean_shape, ratio_priors, torso_length
from f2f_track.errors import GeometryError, KeypointError
from f2f_track.estimate import Estimate
from f2f_track.gate import Frame, FrameGate
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.stereo import triangulate_checked
from f2f_track.graph import keys
from f2f_track.graph.factors import relative_twist
from f2f_track.ibvs import IBVSCommand
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.keypoints import KEYPOINTS, N_KEYPOINTS, NOSE_BRIDGE
from f2f_track.metrics import rotation_error_deg
from f2f_track.motion import CameraMotion, MotionAccumulator, MotionLimits, check_camera_motion
from f2f_track.tracker import builders
from f2f_track.tracker.association import associate
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.control import tracker_ibvs
from f2f_track.tracker.geometry import PixelNoise, RectifiedGeometry, pose_adjoint
from f2f_track.tracker.history import History
from f2f_track.tracker.init import InitWindow, candidate_poses, solve_window
from f2f_track.tracker.mirror import facing_deviation_rad, mirror_evidence, template_from_shape
from f2f_track.tracker.state import KeyCounter, ShapeMemory, TrackState, new_track

__all__ = ["Tracker"]

log = logging.getLogger("f2f_track.tracker")
_VIEWS = ("left", "right")
#: How far the mirror test's anatomical template may be from a diver's own keypoints, metres: the
#: nose bridge's offset in front of the chest varies with the head and with how it is labelled.
_TEMPLATE_SIGMA_M = np.array([0.03, 0.02, 0.02, 0.02, 0.02, 0.02])


def _velocity(X0: gtsam.Pose3, X1: gtsam.Pose3, dt: float, motion) -> np.ndarray:
    """The diver's twist seen from the camera over an interval (rotation first, per second),
    the camera's own motion ``(Pose3, covariance)`` taken out where known."""
    return relative_twist(X0, X1, None if motion is None else motion[0]) / dt


def _as_pose(motion: CameraMotion | None):
    return None if motion is None else (gtsam.Pose3(motion.cam2prevcam), motion.covariance)


class Tracker:
    """Causal diver tracker: one stereo frame in, one :class:`~f2f_track.Estimate` out.

    Parameters
    ----------
    rig : StereoRig
    standoff_m : float, optional
        Desired standoff (also settable through ``config`` or the overrides).
    config : TrackerConfig, optional
    **overrides
        Settings by their names (:meth:`TrackerConfig.with_overrides`), e.g. ``sigma_px=2.0``.

    Notes
    -----
    :meth:`update` returns None for a frame the gate rejects (counted in ``gate.rejected``) and
    before the first frame with ``min_init_points`` triangulated keypoints; otherwise an Estimate
    with status ``initializing`` (just (re)initialised), ``tracking`` (measurements used this
    frame), ``coasting`` (none: prediction) or ``lost`` (none for ``lost_after_s``: the last
    estimate, held). A lost track is re-initialised at the next frame that allows it, keeping the
    learned shape (``memory``). Counters of what was noticed are in ``stats``; the current track's
    state is ``track`` (a :class:`~f2f_track.tracker.state.TrackState`).
    """

    def __init__(self, rig: StereoRig, standoff_m: float | None = None, config: TrackerConfig | None = None,
                 **overrides):  # fmt: skip
        if standoff_m is not None:
            overrides["standoff_m"] = standoff_m
        self.rig = rig
        self.config = (config or TrackerConfig()).with_overrides(**overrides)
        cfg = self.config
        self._geo = RectifiedGeometry(rig)
        self._noise = PixelNoise(cfg.noise, self._geo.px_scale)
        self._max_epipolar_px = cfg.gating.max_epipolar_rad * rig.rectification.f_px
        self._ratios = ratio_priors(cfg.shape.anthropometry_group)
        self._template = mean_shape(cfg.shape.anthropometry_group)
        self._template_torso_m = torso_length(self._template)
        self._motion_limits = MotionLimits(cfg.motion.max_camera_speed_m_per_s, cfg.motion.max_camera_rate_rad_per_s)
        lc = self.config.lifecycle
        self.gate = FrameGate(lc.min_frame_interval_s, lc.max_time_jump_s)
        self.stats: Counter[str] = Counter()
        self.memory = ShapeMemory()
        self.history = History()
        self._keys = KeyCounter()
        self._odometry = MotionAccumulator()
        self._last_call_t: float | None = None
        self.track: TrackState = new_track(cfg)

    @property
    def learned_shape(self) -> np.ndarray | None:
        """The body shape (6, 3), body frame, learned so far (kept across a lost track)."""
        return self.memory.learned

    # ---- state ------------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget the track and the learned shape (gate counts and history are kept)."""
        self.memory = ShapeMemory()
        self.track = new_track(self.config)
        self.gate.reset()

    def _new_track(self, keep_shape: bool = True) -> None:
        """Drop the track; the next usable frames re-initialise (with the learned shape if kept)."""
        self.track = new_track(self.config)
        if not keep_shape:
            self.memory.learned = None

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
        motion = self._odometry.take()
        if frame.restart:  # the clock jumped (FrameGate): nothing of the track's timing holds
            self.stats["clock_restarts"] += 1
            self._new_track()
            motion = None
        try:
            return self._update(frame, motion)
        except (RuntimeError, KeypointError, GeometryError) as exc:  # a numerical failure must not stop the loop
            self.stats["solver_failures"] += 1
            log.warning("t=%.3f s: update failed (%s); re-initialising at the next frame", frame.t_s, exc)
            self._new_track()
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

    def _update(self, frame: Frame, motion: CameraMotion | None) -> Estimate | None:
        cfg, tr = self.config, self.track
        if tr.initialized and frame.t_s - tr.last_measured_t >= cfg.lifecycle.lost_after_s:
            self._lose(frame.t_s)
            tr = self.track
        flags: list[str] = []
        left, right = frame.left, frame.right
        self._count_outside(frame.t_s, left, right)
        D = _as_pose(motion)
        if tr.initialized:
            left, right = self._associate(frame.t_s, left, right, D, flags)
        pts = triangulate_checked(self.rig, left, right, cfg.noise.pcutoff, self._max_epipolar_px)
        if not tr.initialized:
            return self._buffer_for_init(frame, pts, motion)
        graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
        i = self._keys.next_frame()
        self._add_motion(graph, values, i, frame.t_s, D)
        values.insert(keys.head(i), tr.landmarks[NOSE_BRIDGE])
        graph.add(builders.head_factor(cfg.shape, tr.last, i, frame.t_s))
        if frame.t_s - tr.epoch_t >= cfg.shape.shape_epoch_s:
            self._next_epoch(graph, values, frame.t_s)
        n_meas = self._add_measurements(graph, i, pts, left, right)
        self._commit(graph, values, self._stamps([(i, frame.t_s)], frame.t_s), i, frame.t_s, D)
        if n_meas:
            tr.last_measured_t = frame.t_s
        estimate = self._finish(frame.t_s, self._status(frame.t_s, n_meas), i, tuple(flags), (left, right, pts))
        self._remember(frame, pts, D)
        if tr.mirror.mirrored and self._can_flip(frame):
            return self._flip(frame, estimate)
        return estimate

    def _can_flip(self, frame: Frame) -> bool:
        """A flip is solved on the kept frames ending with this one (:meth:`_flip`); where this
        frame is not kept (too few keypoints) but others are, it waits for the next that is, so
        that the mirrored turn is compared with the estimated one rather than taken blind."""
        recent = self.track.recent
        return len(recent) < 2 or recent[-1][0] is frame

    def _remember(self, frame: Frame, pts, D) -> None:
        """Keep the last ``init_window_s`` of frames, for a re-initialisation at once."""
        recent = self.track.recent
        if pts.valid.sum() >= self.config.lifecycle.min_init_points:
            recent.append((frame, pts, D))
        while recent and frame.t_s - recent[0][0].t_s > self.config.lifecycle.init_window_s:
            recent.pop(0)

    def _count_outside(self, t_s: float, left: np.ndarray, right: np.ndarray) -> None:
        """Detections outside the image are not used; count and log them (a detector never
        answers outside its image, so they point at a mismatched rig or a corrupt log)."""
        for view, det, cam in (("left", left, self.rig.left), ("right", right, self.rig.right)):
            outside = ~(cam.in_image(det[:, :2]) | np.isnan(det[:, :2]).any(axis=1))
            if outside.any():
                self.stats["outside_image"] += int(outside.sum())
                log.info("t=%.3f s: %s view: %s outside the image, not used", t_s, view,
                         ", ".join(KEYPOINTS[k] for k in np.flatnonzero(outside)))  # fmt: skip

    # ---- association ------------------------------------------------------------------------

    def _associate(self, t_s: float, left, right, D, flags: list[str]):
        """Undo left/right label swaps and drop detections far from the prediction."""
        cfg, tr = self.config, self.track
        gate_px = (cfg.gating.gate_rad + cfg.gating.gate_growth_rad_per_s * (t_s - tr.last_measured_t)) \
            * self._geo.f_raw_px  # fmt: skip
        P_cam = transform_points(self._predicted_pose(t_s, D).inverse().matrix(), tr.landmarks)
        predicted = (self.rig.left.project(P_cam), self.rig.right.project(P_cam @ self.rig.R.T + self.rig.T))
        out = []
        for view, det, pred in zip(_VIEWS, (left, right), predicted, strict=True):
            a = associate(view, det, pred, gate_px, cfg.gating.swap_ratio, cfg.noise.pcutoff)
            flags += a.flags
            self.stats["swaps"] += a.swaps
            self.stats["outliers"] += a.outliers
            out.append(a.detections)
        return out[0], out[1]

    # ---- motion -----------------------------------------------------------------------------

    def _predicted_pose(self, t_s: float, D) -> gtsam.Pose3:
        """``camL2model`` at ``t_s`` under constant velocity from the latest estimate, moved by the
        camera's motion where known (kept for the frame: association and the new pose's initial
        value use the same)."""
        tr = self.track
        if tr.prediction is None or tr.prediction[0] != (t_s, tr.last[0]):
            X = tr.pose.compose(gtsam.Pose3.Expmap(tr.velocity * (t_s - tr.last[1])))
            if D is not None:
                X = X.compose(D[0])
            tr.prediction = ((t_s, tr.last[0]), X)
        return tr.prediction[1]

    def _add_motion(self, graph, values, i: int, t_s: float, D) -> None:
        """Motion prior linking frame i to the previous frame(s); the new pose goes into
        ``values`` at its prediction."""
        cfg, tr = self.config.motion, self.track
        X_i = self._predicted_pose(t_s, D)
        lin = None
        if tr.prev is not None and cfg.motion_model == "constant_velocity":
            lin = (tr.pose_before, tr.pose, X_i)
        if tr.accel_scale != 1.0:
            k = tr.accel_scale
            cfg = dataclasses.replace(cfg, body_rot_accel_rad_per_s2=cfg.body_rot_accel_rad_per_s2 * k,
                                      body_trans_accel_m_per_s2=cfg.body_trans_accel_m_per_s2 * k,
                                      diver_rot_accel_rad_per_s2=cfg.diver_rot_accel_rad_per_s2 * k,
                                      diver_trans_accel_m_per_s2=cfg.diver_trans_accel_m_per_s2 * k)  # fmt: skip
        f = builders.motion_factor(cfg, tr.last, (i, t_s), tr.pose, tr.prev, lin, (tr.motion_last, D))
        graph.add(f)
        if lin is not None and self.config.motion.adapt_accel_max > 1.0:
            tr.motion_factors = (tr.motion_factors + [f])[-30:]
        if D is not None and lin is None:  # else the second difference carries it
            graph.add(builders.slow_diver_factor(cfg, tr.last[0], i, t_s - tr.last[1], tr.pose, D))
        tr.prev = tr.last
        values.insert(keys.pose(i), X_i)

    # ---- shape ------------------------------------------------------------------------------

    def _next_epoch(self, graph, values, t_s: float) -> None:
        """Torso variables of a new epoch, a random walk from the previous one."""
        tr = self.track
        prev, tr.epoch = tr.epoch, self._keys.next_epoch()
        for k in range(1, N_KEYPOINTS):
            values.insert(keys.landmark(tr.epoch, k), tr.landmarks[k])
        for f in builders.epoch_link_factors(self.config.shape, prev, tr.epoch, t_s - tr.epoch_t, tr.landmarks):
            graph.add(f)
        tr.epoch_t = t_s

    def _first_epoch(self, graph, values, t_s: float, i: int, prior_sigma_m: float) -> None:
        """A track's first torso variables, anchored by priors, with the body's priors."""
        tr = self.track
        tr.epoch = self._keys.next_epoch()
        for k in range(1, N_KEYPOINTS):
            values.insert(keys.landmark(tr.epoch, k), tr.landmarks[k])
        values.insert(keys.scale(tr.epoch), np.array([tr.scale]))
        tr.stamp_scale = (keys.scale(tr.epoch), t_s)
        torso_prior = self.memory.learned is None
        for f in builders.body_priors(self.config.shape, self._ratios, tr.landmarks, tr.epoch, i, prior_sigma_m,
                                      torso_prior):  # fmt: skip
            graph.add(f)
        tr.epoch_t = t_s

    def _add_measurements(self, graph, i: int, pts, left: np.ndarray, right: np.ndarray) -> int:
        out, n_stereo, n_mono = builders.measurement_factors(self._geo, self._noise, i, self.track.epoch, pts, left,
                                                             right)  # fmt: skip
        for f in out:
            graph.add(f)
        self.stats["stereo_factors"] += n_stereo
        self.stats["mono_factors"] += n_mono
        return n_stereo + n_mono

    # ---- smoother ---------------------------------------------------------------------------

    def _stamps(self, poses: list[tuple[int, float]], t_s: float) -> dict[int, float]:
        """Smoother time stamps: a frame's variables carry its time; the current torso epoch is
        renewed every frame."""
        tr = self.track
        stamps = {}
        for i, t in poses:
            stamps[keys.pose(i)] = stamps[keys.head(i)] = t
        for k in range(1, N_KEYPOINTS):
            stamps[keys.landmark(tr.epoch, k)] = t_s
        if tr.stamp_scale is not None:
            stamps.update([tr.stamp_scale])
            tr.stamp_scale = None
        return stamps

    def _commit(self, graph, values, stamps, i: int, t_s: float, D) -> None:
        tr = self.track
        tr.smoother.update(graph, values, stamps, t_s)
        if self.config.smoother.keep_history:
            self.history.add(graph, values)
        sm = tr.smoother
        tr.pose = sm.pose3(keys.pose(i))
        if self.config.motion.motion_model == "constant_velocity" and tr.last is not None and tr.last[0] != i:
            # the twist of the last interval; that pose is also the next motion factor's first
            tr.pose_before = sm.pose3(keys.pose(tr.last[0]))
            tr.velocity = _velocity(tr.pose_before, tr.pose, t_s - tr.last[1], D)
        tr.landmarks = np.array([sm.point3(builders.keypoint_key(k, i, tr.epoch)) for k in range(N_KEYPOINTS)])
        if self.config.smoother.keep_history:
            self.history.values.insert_or_assign(keys.pose(i), tr.pose)
            for k in range(N_KEYPOINTS):
                self.history.values.insert_or_assign(builders.keypoint_key(k, i, tr.epoch), tr.landmarks[k])
        tr.last = (i, t_s)
        tr.motion_last = D
        if self.config.motion.adapt_accel_max > 1.0 and len(tr.motion_factors) >= 15 and i % 15 == 0:
            self._adapt_motion_prior()

    def _adapt_motion_prior(self) -> None:
        """``adapt_accel_max``: the motion prior's scale, halfway toward ``adapt_accel_gain``
        times what the latest second-difference factors show (per track: a new track starts at 1)."""
        cfg, tr = self.config.motion, self.track
        est = tr.smoother.estimate()
        chi = []
        for f in tr.motion_factors:
            try:
                chi.append(2.0 * f.error(est) / f.dim())
            except RuntimeError:  # a pose marginalised already
                pass
        shown = float(np.sqrt(np.mean(chi))) if len(chi) >= 10 else float("nan")
        if np.isfinite(shown):
            target = cfg.adapt_accel_gain * tr.accel_scale * shown
            tr.accel_scale = float(np.clip(0.5 * tr.accel_scale + 0.5 * target, 1.0, cfg.adapt_accel_max))

    def _record(self, t_s: float, i: int | None, status: str, flags: tuple[str, ...]) -> None:
        if self.config.smoother.keep_history:
            self.history.record(t_s, i, self.track.epoch, status, flags)

    # ---- lifecycle --------------------------------------------------------------------------

    def _status(self, t_s: float, n_meas: int) -> str:
        if not n_meas:
            return "coasting"
        return "initializing" if t_s - self.track.init_t < self.config.lifecycle.initializing_s else "tracking"

    def _lose(self, t_s: float) -> None:
        self.stats["lost"] += 1
        log.info("t=%.3f s: track lost after %.2f s without measurements", t_s, t_s - self.track.last_measured_t)
        self._new_track()

    def _flip(self, frame: Frame, rejected: Estimate) -> Estimate:
        """The images back the mirror of the estimated turn: start the track again at once, from
        the last ``init_window_s`` of frames and the template (not the shape learned in the wrong
        turn), taking a solution that is not the rejected turn. Unless those frames, solved afresh
        in the whole model, have no such solution or fit the rejected turn better: the template's
        evidence was then the body's own proportions or articulation, not the turn, and the track
        goes on with its evidence cleared (``stats["mirror_flips_refused"]``). With fewer than
        two frames kept in the last ``init_window_s``, the next frames re-initialise
        (:meth:`_can_flip` waits for a kept frame otherwise)."""
        log_ratio = self.track.mirror.log_ratio
        recent = self.track.recent
        kept, learned = self.track, self.memory.learned
        self._new_track(keep_shape=False)
        if len(recent) < 2 or recent[-1][0] is not frame:
            self.stats["mirror_flips"] += 1
            return rejected
        self.track.init_buffer = [(f, p, m if n else None) for n, (f, p, m) in enumerate(recent)]
        i, fits_best = self._initialize(frame, avoid_R_body2cam=rejected.body2cam[:3, :3])
        if not fits_best:
            self.track, self.memory.learned = kept, learned
            kept.mirror.log_ratio = 0.0
            self.stats["initializations"] -= 1  # no new track after all
            self.stats["mirror_flips_refused"] += 1
            log.info("t=%.3f s: the images back the mirrored turn (%.1f), the frames this one; kept", frame.t_s,
                     log_ratio)  # fmt: skip
            return rejected
        self.stats["mirror_flips"] += 1
        log.info("t=%.3f s: the images back the mirrored turn (%.1f); re-initialised", frame.t_s, log_ratio)
        return self._finish(frame.t_s, "initializing", i, ())

    def _last_lost(self, t_s: float) -> Estimate | None:
        last = self.memory.last_estimate
        if last is None:
            return None
        return dataclasses.replace(last, t_s=t_s, status="lost", covariance=None, flags=())

    # ---- initialisation ---------------------------------------------------------------------

    def _buffer_for_init(self, frame: Frame, pts, motion: CameraMotion | None) -> Estimate | None:
        """Collect frames until ``init_window_s`` is covered, then solve them in one batch."""
        cfg, tr = self.config.lifecycle, self.track
        tr.init_motion.add(motion)
        if pts.valid.sum() >= cfg.min_init_points:
            tr.init_buffer.append((frame, pts, _as_pose(tr.init_motion.take())))
        while tr.init_buffer and frame.t_s - tr.init_buffer[0][0].t_s > 2 * cfg.init_window_s:
            tr.init_buffer.pop(0)
        span = frame.t_s - tr.init_buffer[0][0].t_s if tr.init_buffer else 0.0
        if len(tr.init_buffer) < 2 or span < cfg.init_window_s:
            self._record(frame.t_s, None, "initializing", ())
            return self._last_lost(frame.t_s)
        i, _ = self._initialize(frame)
        return self._finish(frame.t_s, "initializing", i, ())

    def _initialize(self, current: Frame, avoid_R_body2cam: np.ndarray | None = None) -> tuple[int, bool]:
        """Batch-solve the buffered frames and seed the smoother with the best candidate's
        solution (:mod:`f2f_track.tracker.init`); with ``avoid_R_body2cam``, the best whose body
        frame at the last frame is more than 30 degrees from it, where there is one. Returns the
        last frame's index and whether such a solution was found and no avoided one fitted
        better."""
        cfg, tr = self.config, self.track
        buffer, tr.init_buffer = tr.init_buffer, []
        learned = self.memory.learned
        template = learned if learned is not None else self._template
        candidates = candidate_poses(self.rig, buffer, template)
        if not candidates:
            raise RuntimeError("no initial pose: too few keypoints in the buffered frames")
        tr.pose, tr.landmarks, tr.scale = candidates[0], template.copy(), torso_length(template)
        graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
        prior_sigma_m = cfg.shape.learned_shape_sigma_m if learned is not None else cfg.shape.shape_prior_sigma_m
        poses, motions = [], []
        for frame, pts, motion in buffer:
            i = self._keys.next_frame()
            motions.append(motion if poses else None)
            values.insert(keys.pose(i), tr.pose)
            values.insert(keys.head(i), tr.landmarks[NOSE_BRIDGE])
            if poses:
                graph.add(builders.head_factor(cfg.shape, poses[-1], i, frame.t_s))
            else:
                self._first_epoch(graph, values, frame.t_s, i, prior_sigma_m)
            self._add_measurements(graph, i, pts, frame.left, frame.right)
            poses.append((i, frame.t_s))
        window = InitWindow(graph, values, poses, motions)
        accept = None
        if avoid_R_body2cam is not None:
            last, epoch = poses[-1][0], tr.epoch

            def accept(v: gtsam.Values) -> bool:
                L = np.array([v.atPoint3(builders.keypoint_key(k, last, epoch)) for k in range(N_KEYPOINTS)])
                R = v.atPose3(keys.pose(last)).inverse().matrix()[:3, :3] @ body_frame(L)[:3, :3]
                return rotation_error_deg(R, avoid_R_body2cam) > 30.0

        graph, values, best = solve_window(window, candidates, cfg.motion, cfg.lifecycle.init_iterations, accept)
        t_last = poses[-1][1]
        tr.prev = poses[-2] if cfg.motion.motion_model == "constant_velocity" else None
        tr.last = poses[-1]
        tr.initialized = True
        tr.init_t = tr.last_measured_t = t_last
        self._commit(graph, values, self._stamps(poses, t_last), poses[-1][0], t_last, motions[-1])
        if buffer[-1][0] is not current:  # the current frame was not buffered: its motion is lost
            self._odometry.known = False
        if tr.prev is not None:  # the window's last interval: the first motion factor's and prediction's
            tr.pose_before = tr.smoother.pose3(keys.pose(tr.prev[0]))
            tr.velocity = _velocity(tr.pose_before, tr.pose, t_last - tr.prev[1], motions[-1])
        for i, t in poses[:-1]:
            self._record(t, i, "initializing", ())
        self.stats["initializations"] += 1
        log.info("t=%.3f s: initialised from %d frames (%d candidate poses)", t_last, len(buffer), len(candidates))
        return poses[-1][0], best

    # ---- estimate out -----------------------------------------------------------------------

    def _finish(self, t_s: float, status: str, i: int, flags: tuple[str, ...], seen=None) -> Estimate:
        estimate = self._mirror_check(t_s, self._estimate(t_s, status, i, flags), seen)
        self.memory.last_estimate = estimate
        self.memory.learned = estimate.shape_body
        self._record(t_s, i, status, flags)
        return estimate

    def _mirror_check(self, t_s: float, estimate: Estimate, seen) -> Estimate:
        """Score this frame's detections for the estimated turn over its mirror
        (:mod:`f2f_track.tracker.mirror`), and mark the estimate ``orientation_ambiguous`` while the
        evidence is weak. ``seen``: the frame's ``(left, right, triangulation)`` or None."""
        cfg, tr = self.config, self.track
        tr.mirror_frames += 1
        if seen is not None and tr.mirror_frames % cfg.mirror.every == 0:
            left, right, pts = seen
            torso = torso_length(estimate.shape_body)
            lik = np.nan_to_num(np.minimum(left[:, 2], right[:, 2]))
            nc = cfg.noise
            sigma = nc.sigma_px * self._geo.px_scale / np.maximum(lik, nc.pcutoff) ** nc.likelihood_power
            template = template_from_shape(estimate.shape_body, self._template * (torso / self._template_torso_m))
            m = cfg.mirror
            tr.mirror.add(t_s, mirror_evidence(estimate.body2cam, template, self.rig.rectification, pts.uv_rect_left,
                                               pts.uv_rect_right, sigma, _TEMPLATE_SIGMA_M, m.refit_iterations,
                                               m.refit_sigma_rad, m.refit_sigma_m),
                          facing_deviation_rad(estimate.body2cam))  # fmt: skip
        if not tr.mirror.ambiguous(estimate.body2cam):
            return estimate
        return dataclasses.replace(estimate, orientation_ambiguous=True,
                                   flags=estimate.flags + ("ambiguous:orientation",))  # fmt: skip

    def _estimate(self, t_s: float, status: str, i: int, flags: tuple[str, ...], camL2model=None, landmarks=None
                  ) -> Estimate:  # fmt: skip
        """The outputs at pose ``i``; from the smoother's latest values unless both are given."""
        cfg, tr = self.config, self.track
        causal = camL2model is None
        camL2model = tr.pose.matrix() if causal else camL2model
        landmarks = tr.landmarks if causal else landmarks
        body2model = body_frame(landmarks)
        R, origin = body2model[:3, :3], body2model[:3, 3]
        shape_body = (landmarks - origin) @ R  # R^T (L - origin), row-wise
        model2cam = tr.pose.inverse().matrix() if causal else invert_transform(camL2model)
        body2cam = model2cam @ body2model
        P_cam = landmarks @ model2cam[:3, :3].T + model2cam[:3, 3]
        covariance = None
        if causal and cfg.smoother.covariance:
            C = tr.smoother.marginal_covariance(keys.pose(i))
            cam2body = np.eye(4)  # inv(body2cam) = inv(body2model) camL2model
            cam2body[:3, :3], cam2body[:3, 3] = R.T, -R.T @ origin
            Ad = pose_adjoint(cam2body @ camL2model)
            covariance = Ad @ C @ Ad.T
        sp = setpoint(shape_body, self.rig.left, cfg.ibvs.standoff_m, cfg.ibvs.anchor)
        return Estimate(
            t_s=t_s, status=status, body2cam=body2cam, shape_body=shape_body, setpoint_px=sp.px,
            setpoint_norm=sp.norm, setpoint_depth_m=sp.depth_m, features_px=self.rig.left.project(P_cam),
            depth_m=P_cam[:, 2], covariance=covariance, flags=flags,
        )  # fmt: skip

    def ibvs(self, estimate: Estimate) -> IBVSCommand:
        """IBVS error, interaction matrix and camera twist for an estimate, with the configured law
        (:func:`~f2f_track.tracker.control.tracker_ibvs`: the turn held while ambiguous, the twist
        damped while the orientation is uncertain)."""
        return tracker_ibvs(estimate, self.rig.left, self.config.ibvs)

    def command(self, estimate: Estimate | None) -> IBVSCommand | None:
        """:meth:`ibvs` of an estimate to act on; None for no estimate, a ``lost`` one (held, not
        current), or where the IBVS step is undefined (a keypoint at or behind the camera)."""
        if estimate is None or estimate.status == "lost":
            return None
        try:
            return self.ibvs(estimate)
        except ValueError:
            return None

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
        estimator could reach (``f2f-track bench accuracy --causal-bound``).
        """
        if not self.config.smoother.keep_history:
            raise ValueError("smooth() needs Tracker(..., keep_history=True)")
        params = gtsam.LevenbergMarquardtParams()
        params.setMaxIterations(max_iterations)
        params.setRelativeErrorTol(relative_tol)
        graph, start, frames = self.history.until(until_t_s)
        values = gtsam.LevenbergMarquardtOptimizer(graph, start, params).optimize() if graph.size() else start
        out = []
        for f in frames:
            if f.i is None:
                continue
            lms = np.array([values.atPoint3(builders.keypoint_key(k, f.i, f.epoch)) for k in range(N_KEYPOINTS)])
            out.append(self._estimate(f.t_s, f.status, f.i, f.flags, values.atPose3(keys.pose(f.i)).matrix(), lms))
        return out
