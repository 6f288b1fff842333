"""The tracker's loop: a frame in, one smoother update, an estimate out.

:meth:`Tracker.update` reads top to bottom as the data flows: the frame through the gate, the
track's lifecycle (:mod:`.lifecycle`), then for a track: predict (:meth:`.Track.predict`),
associate (:mod:`.association`), add the frame's factors (:mod:`.builders`), solve
(:meth:`.Track.solve`), read out (:mod:`.readout`) and test the turn against its mirror
(:mod:`.mirror`). Frames and orders: docs/conventions.md; the model: docs/model.md.
"""

from __future__ import annotations

import dataclasses
import logging
from collections import Counter

import numpy as np

from f2f_track.anthropometry import mean_shape, ratio_priors
from f2f_track.errors import GeometryError, KeypointError
from f2f_track.estimate import Estimate
from f2f_track.gate import Frame, FrameGate
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.stereo import StereoPoints, triangulate_checked
from f2f_track.graph import keys
from f2f_track.ibvs.law import IBVSCommand
from f2f_track.motion import CameraMotion, MotionLimits
from f2f_track.tracker.association import associate_views, count_outside_image
from f2f_track.tracker.camera_motion import CameraMotionInput
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.control import tracker_ibvs
from f2f_track.tracker.geometry import PixelNoise, RectifiedGeometry
from f2f_track.tracker.history import History
from f2f_track.tracker.init import Started, start_track
from f2f_track.tracker.lifecycle import Acquisition, Transition, flip_ready, flip_window, is_lost, measured_status
from f2f_track.tracker.state import CameraStep, FrameRef, KeptFrame, KeyCounter, ShapeMemory, TrackModel
from f2f_track.tracker.track import Track

__all__ = ["Tracker"]

log = logging.getLogger("f2f_track.tracker")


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
    before the first initialisation; otherwise an Estimate with status ``initializing``,
    ``tracking``, ``coasting`` or ``lost`` (:mod:`f2f_track.tracker.lifecycle`). Counters of what
    was noticed are in ``stats``; the current track is ``track`` (None while acquiring); the shape
    learned so far, kept across a lost track, is ``memory.learned``.
    """

    def __init__(self, rig: StereoRig, standoff_m: float | None = None, config: TrackerConfig | None = None,
                 **overrides):  # fmt: skip
        if standoff_m is not None:
            overrides["standoff_m"] = standoff_m
        self.rig = rig
        self.config = cfg = (config or TrackerConfig()).with_overrides(**overrides)
        geo = RectifiedGeometry(rig)
        self._model = TrackModel(cfg, rig, geo, PixelNoise(cfg.noise, geo.px_scale),
                                 ratio_priors(cfg.shape.anthropometry_group), mean_shape(cfg.shape.anthropometry_group))
        self._max_epipolar_px = cfg.gating.max_epipolar_rad * rig.rectification.f_px
        self._camera_motion = CameraMotionInput(MotionLimits(cfg.motion.max_camera_speed_m_per_s,
                                                             cfg.motion.max_camera_rate_rad_per_s))  # fmt: skip
        self.gate = FrameGate(cfg.lifecycle.min_frame_interval_s, cfg.lifecycle.max_time_jump_s)
        self.stats: Counter[str] = Counter()
        self.memory = ShapeMemory()
        self.history = History(keep=cfg.smoother.keep_history)
        self._keys = KeyCounter()
        self._state: Acquisition | Track = Acquisition()

    @property
    def track(self) -> Track | None:
        """The current track; None while acquiring one."""
        return self._state if isinstance(self._state, Track) else None

    def reset(self) -> None:
        """Forget the track and the learned shape (gate counts and history are kept)."""
        self.memory = ShapeMemory()
        self._state = Acquisition()
        self.gate.reset()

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
        used = self._camera_motion.add(t_s, camera_motion)
        if used is not None:
            self.stats["camera_motion_used" if used else "camera_motion_rejected"] += 1
        frame = self.gate.check(t_s, left, right)
        if frame is None:
            return None
        motion = self._camera_motion.take()
        if frame.restart:  # the clock jumped (FrameGate): nothing of the track's timing holds
            self.stats[Transition.CLOCK_RESTART.value] += 1
            self._state, motion = Acquisition(), None
        try:
            return self._step(frame, motion)
        except (RuntimeError, KeypointError, GeometryError) as exc:  # a numerical failure must not stop the loop
            self.stats[Transition.SOLVER_FAILURE.value] += 1
            log.warning("t=%.3f s: update failed (%s); re-initialising at the next frame", frame.t_s, exc)
            self._state = Acquisition()
            return None

    def _step(self, frame: Frame, motion: CameraMotion | None) -> Estimate | None:
        """The pipeline of one gated frame: lifecycle, predict, associate, factors, solve, read out."""
        cfg, t = self.config, frame.t_s
        track = self.track
        if track is not None and is_lost(t, track.last_measured_t, cfg.lifecycle):
            self.stats[Transition.LOST.value] += 1
            log.info("t=%.3f s: track lost after %.2f s without measurements", t, t - track.last_measured_t)
            self._state, track = Acquisition(), None
        outside = count_outside_image(self.rig, t, frame.left, frame.right)
        if outside:
            self.stats["outside_image"] += outside
        if track is None:
            return self._acquire(frame, self._triangulate(frame.left, frame.right), motion)
        step = CameraStep.of(motion)
        X_pred = track.predict(t, step)
        views = associate_views(cfg, self.rig, self._model.geo.f_raw_px, t - track.last_measured_t, X_pred,
                                track.landmarks, frame.left, frame.right)  # fmt: skip
        self.stats["swaps"] += views.swaps
        self.stats["outliers"] += views.outliers
        pts = self._triangulate(views.left, views.right)
        i = self._keys.next_frame()
        graph, values, n_stereo, n_mono = track.frame_graph(self._model, self._keys, i, t, X_pred, step, pts,
                                                            views.left, views.right)  # fmt: skip
        self.stats["stereo_factors"] += n_stereo
        self.stats["mono_factors"] += n_mono
        track.solve(graph, values, track.stamps([FrameRef(i, t)], t), i, t, step, cfg.motion)
        if self.history.keep:
            self.history.add(graph, values, [(keys.pose(i), track.pose), *track.keypoint_values(i)])
        if n_stereo + n_mono:
            track.last_measured_t = t
        status = measured_status(t, n_stereo + n_mono, track.init_t, cfg.lifecycle)
        estimate = self._publish(t, status, i, views.flags, (views.left, views.right, pts))
        track.remember(KeptFrame(frame, pts, step), pts.valid.sum() >= cfg.lifecycle.min_init_points,
                       cfg.lifecycle.init_window_s)  # fmt: skip
        if track.mirror.mirrored and flip_ready(track.recent, frame):
            return self._flip(frame, estimate)
        return estimate

    def _triangulate(self, left: np.ndarray, right: np.ndarray) -> StereoPoints:
        return triangulate_checked(self.rig, left, right, self.config.noise.pcutoff, self._max_epipolar_px)

    def _acquire(self, frame: Frame, pts: StereoPoints, motion: CameraMotion | None) -> Estimate | None:
        """Keep frames until ``init_window_s`` is covered, then start a track from them; till
        then, the last estimate held as ``lost``."""
        cfg, acquisition = self.config.lifecycle, self._state
        acquisition.add(frame, pts, motion, cfg)
        if not acquisition.ready(frame.t_s, cfg):
            self.history.record(frame.t_s, None, -1, "initializing", ())
            last = self.memory.last_estimate
            return None if last is None else dataclasses.replace(last, t_s=frame.t_s, status="lost",
                                                                 covariance=None, flags=())  # fmt: skip
        learned = self.memory.learned  # a lost track is re-acquired with the shape it learned
        template = self._model.survey_shape if learned is None else learned
        started = start_track(self._model, self._keys, acquisition.frames, template, learned is not None)
        if acquisition.frames[-1].frame is not frame:  # the current frame was not kept: its motion is lost
            self._camera_motion.forget()
        self._begin(started)
        return self._publish(frame.t_s, "initializing", started.frames[-1].i, ())

    def _begin(self, started: Started) -> None:
        """Take a started track as the tracker's."""
        track, last = started.track, started.frames[-1]
        self._state = track
        self.stats["stereo_factors"] += started.n_stereo
        self.stats["mono_factors"] += started.n_mono
        self.history.add(started.graph, started.values, [(keys.pose(last.i), track.pose),
                                                         *track.keypoint_values(last.i)])  # fmt: skip
        for f in started.frames[:-1]:
            self.history.record(f.t_s, f.i, track.epoch, "initializing", ())
        self.stats[Transition.INITIALIZED.value] += 1
        log.info("t=%.3f s: initialised from %d frames", last.t_s, len(started.frames))

    def _flip(self, frame: Frame, rejected: Estimate) -> Estimate:
        """The images back the mirror of the estimated turn: a candidate track from the recent
        frames and the template, not in the rejected turn, is committed; or discarded where those
        frames fit the rejected turn better (the evidence was the body's own proportions, not the
        turn), the track going on with its evidence cleared. Without two recent frames, the track
        is dropped (docs/model.md, "The mirror test")."""
        track = self._state
        if len(track.recent) < 2:
            self.stats[Transition.MIRROR_FLIP.value] += 1
            self._state, self.memory.learned = Acquisition(), None
            return rejected
        log_ratio = track.mirror.log_ratio
        try:
            candidate = start_track(self._model, self._keys, flip_window(track.recent), self._model.survey_shape, False,
                                    rejected.body2cam[:3, :3])
        except (RuntimeError, KeypointError, GeometryError):
            self.memory.learned = None  # no candidate, and the shape was learned in the rejected turn
            raise
        if not candidate.best:
            track.mirror.log_ratio = 0.0
            self.stats[Transition.MIRROR_FLIP_REFUSED.value] += 1
            log.info("t=%.3f s: the images back the mirrored turn (%.1f), the frames this one; kept", frame.t_s,
                     log_ratio)  # fmt: skip
            return rejected
        self._begin(candidate)
        self.stats[Transition.MIRROR_FLIP.value] += 1
        log.info("t=%.3f s: the images back the mirrored turn (%.1f); re-initialised", frame.t_s, log_ratio)
        return self._publish(frame.t_s, "initializing", candidate.frames[-1].i, ())

    def _publish(self, t_s: float, status: str, i: int, flags: tuple[str, ...], seen=None) -> Estimate:
        """The track's estimate at frame i, scored by the mirror test (``seen``: the frame's
        ``(left, right, triangulation)``, or None) and flagged while its turn is ambiguous;
        remembered as the last estimate and learned shape."""
        track = self._state
        estimate = track.read_out(self._model, t_s, status, i, flags, seen)
        self.memory.last_estimate, self.memory.learned = estimate, estimate.shape_body
        self.history.record(t_s, i, track.epoch, status, flags)
        return estimate

    def ibvs(self, estimate: Estimate | None) -> IBVSCommand | None:
        """The IBVS command of an estimate to act on, with the configured law
        (:func:`~f2f_track.tracker.control.tracker_ibvs`: the turn held while ambiguous, the twist
        damped while the orientation is uncertain); None for no estimate, a ``lost`` one (held,
        not current), or where the step is undefined (a keypoint at or behind the camera)."""
        if estimate is None or estimate.status == "lost":
            return None
        try:
            return tracker_ibvs(estimate, self.rig.left, self.config.ibvs)
        except ValueError:
            return None

    def smooth(self, max_iterations: int = 50, relative_tol: float = 1e-3, until_t_s: float | None = None
               ) -> list[Estimate]:  # fmt: skip
        """Re-solve the whole log seen so far in one batch and return one estimate per frame that
        had one causally (:meth:`History.smooth <f2f_track.tracker.history.History.smooth>`);
        ``until_t_s``: only what had arrived by then. Needs ``keep_history=True``."""
        if not self.config.smoother.keep_history:
            raise ValueError("smooth() needs Tracker(..., keep_history=True)")
        return self.history.smooth(self.config, self.rig.left, max_iterations, relative_tol, until_t_s)
