"""One initialised track: its fixed-lag smoother and what the next frame needs of it.

A :class:`Track` is made by :func:`f2f_track.tracker.init.start_track` from a window of frames
and lives until it is lost, reset or replaced by a committed mirror flip. Its methods are the
per-frame steps that change it (the prior of the next frame, the smoother's update, the
estimate with the mirror test's evidence, the memory of recent frames); :meth:`predict`,
:meth:`stamps` and :meth:`keypoint_values` only read it. All poses ``camL2model``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import gtsam
import numpy as np

from f2f_track.estimate import Estimate
from f2f_track.geometry.stereo import StereoPoints
from f2f_track.graph import keys
from f2f_track.graph.factors import relative_twist
from f2f_track.graph.smoother import BlockFixedLagSmoother
from f2f_track.keypoints import N_KEYPOINTS, NOSE_BRIDGE
from f2f_track.tracker import builders
from f2f_track.tracker.config import MotionConfig, ShapeConfig, TrackerConfig
from f2f_track.tracker.mirror import MirrorTest
from f2f_track.tracker.readout import estimate_at, mirror_score
from f2f_track.tracker.state import CameraStep, FrameRef, KeptFrame, KeyCounter, TrackModel

__all__ = ["Track", "velocity", "new_smoother"]

#: How many of the latest second-difference factors the adaptive motion prior reads.
_ADAPT_FACTORS = 30
#: The adaptive motion prior is updated every this many frames, once it has this many factors.
_ADAPT_EVERY = 15


def velocity(X0: gtsam.Pose3, X1: gtsam.Pose3, dt: float, step: CameraStep | None) -> np.ndarray:
    """The diver's twist seen from the camera over an interval (rotation first, per second),
    the camera's own motion taken out where known."""
    return relative_twist(X0, X1, None if step is None else step.cam2prevcam) / dt


def new_smoother(config: TrackerConfig) -> BlockFixedLagSmoother:
    sm = config.smoother
    return BlockFixedLagSmoother(sm.lag_s, sm.block_s, sm.relinearize_threshold)


def _scaled(cfg: MotionConfig, k: float) -> MotionConfig:
    """The motion prior with its accelerations ``k`` times the configured ones."""
    if k == 1.0:
        return cfg
    return dataclasses.replace(cfg, body_rot_accel_rad_per_s2=cfg.body_rot_accel_rad_per_s2 * k,
                               body_trans_accel_m_per_s2=cfg.body_trans_accel_m_per_s2 * k,
                               diver_rot_accel_rad_per_s2=cfg.diver_rot_accel_rad_per_s2 * k,
                               diver_trans_accel_m_per_s2=cfg.diver_trans_accel_m_per_s2 * k)  # fmt: skip


@dataclass
class Track:
    """The state of one track (see the module).

    Attributes
    ----------
    smoother : BlockFixedLagSmoother
    mirror : MirrorTest
        The evidence of the estimated turn over its mirror.
    pose : gtsam.Pose3
        ``camL2model`` of the last frame.
    landmarks : ndarray (6, 3)
        The current epoch's torso keypoints and the last frame's nose bridge, model frame, m.
    epoch, epoch_t : int, float
        The current shape epoch and when it began (s).
    init_t, last_measured_t : float
        When the track was initialised, and its last frame with measurements (s).
    last, prev : FrameRef, FrameRef or None
        The last frame, and the one before it (constant velocity only).
    pose_before : gtsam.Pose3 or None
        ``prev``'s pose as estimated with ``last``: the next second difference's first pose.
    velocity : ndarray (6,)
        The diver's twist seen from the camera over the last interval, rotation first, /s.
    motion_last : CameraStep or None
        The camera's motion over the last interval.
    accel_scale : float
        The motion prior's accelerations, times the configured ones (``adapt_accel_max``).
    motion_factors : list
        The latest second-difference factors (read by the adaptive motion prior).
    recent : list of KeptFrame
        The last ``init_window_s`` of usable frames: a mirror flip re-initialises from them.
    mirror_frames : int
        Frames estimated so far (the mirror test scores every ``mirror.every``-th).
    """

    smoother: BlockFixedLagSmoother
    mirror: MirrorTest
    pose: gtsam.Pose3
    landmarks: np.ndarray
    epoch: int
    epoch_t: float
    init_t: float
    last_measured_t: float
    last: FrameRef
    prev: FrameRef | None = None
    pose_before: gtsam.Pose3 | None = None
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(6))
    motion_last: CameraStep | None = None
    accel_scale: float = 1.0
    motion_factors: list = field(default_factory=list)
    recent: list[KeptFrame] = field(default_factory=list)
    mirror_frames: int = 0

    # ---- reads ------------------------------------------------------------------------------

    def predict(self, t_s: float, step: CameraStep | None) -> gtsam.Pose3:
        """``camL2model`` at ``t_s`` under constant velocity from the last estimate, moved by the
        camera's motion where known."""
        X = self.pose.compose(gtsam.Pose3.Expmap(self.velocity * (t_s - self.last.t_s)))
        return X if step is None else X.compose(step.cam2prevcam)

    def stamps(self, poses: list[FrameRef], t_s: float) -> dict[int, float]:
        """Smoother time stamps: a frame's variables carry its time; the current torso epoch is
        renewed every frame."""
        stamps = {}
        for i, t in poses:
            stamps[keys.pose(i)] = stamps[keys.head(i)] = t
        for k in range(1, N_KEYPOINTS):
            stamps[keys.landmark(self.epoch, k)] = t_s
        return stamps

    def keypoint_values(self, i: int) -> list[tuple[int, np.ndarray]]:
        """``(key, value)`` of frame i's six keypoints at the current estimate."""
        return [(builders.keypoint_key(k, i, self.epoch), self.landmarks[k]) for k in range(N_KEYPOINTS)]

    # ---- the next frame's prior -------------------------------------------------------------

    def frame_graph(self, model: TrackModel, key_counter: KeyCounter, i: int, t_s: float, X_pred: gtsam.Pose3,
                    step: CameraStep | None, pts: StereoPoints, left: np.ndarray, right: np.ndarray
                    ) -> tuple[gtsam.NonlinearFactorGraph, gtsam.Values, int, int]:  # fmt: skip
        """Frame i's variables at their prediction, the factors that tie them to the track (the
        motion prior, the head's walk and, when an epoch is due, the torso's next epoch), and the
        frame's measurements (``pts`` of the detections ``left``, ``right``): ``(graph, values,
        number of stereo factors, number of monocular factors)``."""
        cfg = model.config
        graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
        for f in self._motion_factors(cfg.motion, i, t_s, X_pred, step):
            graph.add(f)
        self.prev = self.last
        values.insert(keys.pose(i), X_pred)
        values.insert(keys.head(i), self.landmarks[NOSE_BRIDGE])
        graph.add(builders.head_factor(cfg.shape, self.last, i, t_s))
        if t_s - self.epoch_t >= cfg.shape.shape_epoch_s:
            self._next_epoch(cfg.shape, key_counter.next_epoch(), graph, values, t_s)
        factors, n_stereo, n_mono = builders.measurement_factors(model.geo, model.pixel_noise, i, self.epoch, pts, left,
                                                                 right)  # fmt: skip
        for f in factors:
            graph.add(f)
        return graph, values, n_stereo, n_mono

    def _motion_factors(self, cfg: MotionConfig, i: int, t_s: float, X_i: gtsam.Pose3, step: CameraStep | None
                        ) -> list:  # fmt: skip
        """The motion prior linking frame i to the previous frame(s)."""
        lin = None
        if self.prev is not None and cfg.motion_model == "constant_velocity":
            lin = (self.pose_before, self.pose, X_i)
        scaled = _scaled(cfg, self.accel_scale)
        f = builders.motion_factor(scaled, self.last, FrameRef(i, t_s), self.pose, self.prev, lin,
                                   (self.motion_last, step))  # fmt: skip
        if lin is not None and cfg.adapt_accel_max > 1.0:
            self.motion_factors = (self.motion_factors + [f])[-_ADAPT_FACTORS:]
        if step is not None and lin is None:  # else the second difference carries it
            return [f, builders.slow_diver_factor(scaled, self.last.i, i, t_s - self.last.t_s, self.pose, step)]
        return [f]

    def _next_epoch(self, cfg: ShapeConfig, epoch: int, graph, values, t_s: float) -> None:
        """Torso variables of a new epoch, a random walk from the previous one."""
        prev, self.epoch = self.epoch, epoch
        for k in range(1, N_KEYPOINTS):
            values.insert(keys.landmark(epoch, k), self.landmarks[k])
        for f in builders.epoch_link_factors(cfg, prev, epoch, t_s - self.epoch_t, self.landmarks):
            graph.add(f)
        self.epoch_t = t_s

    # ---- the smoother -----------------------------------------------------------------------

    def solve(self, graph, values, stamps: dict[int, float], i: int, t_s: float, step: CameraStep | None,
              motion: MotionConfig) -> None:  # fmt: skip
        """One smoother update with frame i's factors; read its pose, keypoints and velocity."""
        sm = self.smoother
        sm.update(graph, values, stamps, t_s)
        self.pose = sm.pose3(keys.pose(i))
        if motion.motion_model == "constant_velocity" and self.last.i != i:
            # the twist of the last interval; that pose is also the next motion factor's first
            self.pose_before = sm.pose3(keys.pose(self.last.i))
            self.velocity = velocity(self.pose_before, self.pose, t_s - self.last.t_s, step)
        self.landmarks = np.array([sm.point3(builders.keypoint_key(k, i, self.epoch)) for k in range(N_KEYPOINTS)])
        self.last = FrameRef(i, t_s)
        self.motion_last = step
        if motion.adapt_accel_max > 1.0 and len(self.motion_factors) >= _ADAPT_EVERY and i % _ADAPT_EVERY == 0:
            self._adapt_motion_prior(motion)

    def _adapt_motion_prior(self, cfg: MotionConfig) -> None:
        """``adapt_accel_max``: the motion prior's scale, halfway toward ``adapt_accel_gain``
        times what the latest second-difference factors show (a new track starts at 1)."""
        est = self.smoother.estimate()
        chi = []
        for f in self.motion_factors:
            try:
                chi.append(2.0 * f.error(est) / f.dim())
            except RuntimeError:  # a pose marginalised already
                pass
        shown = float(np.sqrt(np.mean(chi))) if len(chi) >= 10 else float("nan")
        if np.isfinite(shown):
            target = cfg.adapt_accel_gain * self.accel_scale * shown
            self.accel_scale = float(np.clip(0.5 * self.accel_scale + 0.5 * target, 1.0, cfg.adapt_accel_max))

    # ---- the estimate ------------------------------------------------------------------------

    def read_out(self, model: TrackModel, t_s: float, status: str, i: int, flags: tuple[str, ...], seen=None
                 ) -> Estimate:  # fmt: skip
        """The estimate at frame i (its covariance where configured), and the mirror test
        advanced by this frame: scored every ``mirror.every``-th frame on ``seen`` (the frame's
        ``(left, right, triangulation)``; None: not scored), the estimate flagged
        ``orientation_ambiguous`` while the evidence is weak."""
        cfg = model.config
        C = self.smoother.marginal_covariance(keys.pose(i)) if cfg.smoother.covariance else None
        estimate = estimate_at(cfg, model.rig.left, t_s, status, flags, self.pose.matrix(),
                               self.pose.inverse().matrix(), self.landmarks, C)  # fmt: skip
        self.mirror_frames += 1
        if seen is not None and self.mirror_frames % cfg.mirror.every == 0:
            self.mirror.add(t_s, *mirror_score(cfg, model.rig.rectification, model.geo.px_scale, model.survey_shape,
                                               estimate, *seen))  # fmt: skip
        if not self.mirror.ambiguous(estimate.body2cam):
            return estimate
        return dataclasses.replace(estimate, orientation_ambiguous=True,
                                   flags=estimate.flags + ("ambiguous:orientation",))  # fmt: skip

    # ---- recent frames ----------------------------------------------------------------------

    def remember(self, kept: KeptFrame, usable: bool, window_s: float) -> None:
        """Keep the last ``window_s`` of usable frames, for a re-initialisation at once."""
        if usable:
            self.recent.append(kept)
        while self.recent and kept.frame.t_s - self.recent[0].frame.t_s > window_s:
            self.recent.pop(0)
