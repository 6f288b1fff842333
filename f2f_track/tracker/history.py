"""Every factor and estimate of a log, and the offline batch solution over them
(``Tracker.smooth``)."""

from __future__ import annotations

from typing import NamedTuple

import gtsam
import numpy as np

from f2f_track.estimate import Estimate
from f2f_track.geometry.body import invert_transform
from f2f_track.geometry.camera import Camera
from f2f_track.graph import keys
from f2f_track.keypoints import N_KEYPOINTS
from f2f_track.tracker.builders import keypoint_key
from f2f_track.tracker.config import TrackerConfig
from f2f_track.tracker.geometry import values_of
from f2f_track.tracker.readout import estimate_at

__all__ = ["History", "FrameRecord"]


class FrameRecord(NamedTuple):
    """One frame as the causal pass saw it: its time, pose index (None while buffered for
    initialisation), shape epoch, status, flags, and how many factors the history had then."""

    t_s: float
    i: int | None
    epoch: int
    status: str
    flags: tuple[str, ...]
    n_factors: int


class History:
    """The factors and latest values of every frame; grows with the log. Disabled (``keep``
    False), it keeps nothing."""

    def __init__(self, keep: bool = True):
        self.keep = keep
        self.graph = gtsam.NonlinearFactorGraph()
        self.values = gtsam.Values()
        self.frames: list[FrameRecord] = []

    def add(self, graph: gtsam.NonlinearFactorGraph, values: gtsam.Values, latest=()) -> None:
        """A frame's (or an initialisation window's) factors and new values, then ``latest``:
        ``(key, value)`` pairs of the estimates just made, replacing their starting values."""
        if not self.keep:
            return
        self.graph.push_back(graph)
        self.values.insert(values)
        for key, value in latest:
            self.values.insert_or_assign(key, value)

    def record(self, t_s: float, i: int | None, epoch: int, status: str, flags: tuple[str, ...]) -> None:
        if self.keep:
            self.frames.append(FrameRecord(t_s, i, epoch, status, flags, self.graph.size()))

    def until(self, t_s: float | None):
        """``(graph, start values, frames)`` of the log up to ``t_s`` (None: all of it): the
        factors the tracker had when it estimated the last of those frames."""
        if t_s is None:
            return self.graph, self.values, self.frames
        frames = [f for f in self.frames if f.t_s <= t_s]
        n = max((f.n_factors for f in frames if f.i is not None), default=0)
        graph = gtsam.NonlinearFactorGraph()
        for k in range(n):
            graph.add(self.graph.at(k))
        return graph, values_of(graph, self.values), frames

    def smooth(self, cfg: TrackerConfig, camera: Camera, max_iterations: int = 50, relative_tol: float = 1e-3,
               until_t_s: float | None = None) -> list[Estimate]:  # fmt: skip
        """Re-solve the log in one batch (Levenberg-Marquardt) and return one estimate per frame
        that had one causally, with the batch solution's values; statuses and flags are those of
        the causal pass.

        Starting from the causal estimates, Levenberg-Marquardt stops when an iteration lowers the
        error by less than ``relative_tol`` (0.1 %: about 5 iterations; GTSAM's default 1e-5 takes
        twice as many for a change in the setpoints far below a pixel).

        ``until_t_s``: re-solve only what had arrived by then (the frames up to that time, from
        the factors the tracker had when it estimated the last of them): the best estimate of
        those frames the model allows without later frames, which bounds what any causal
        estimator could reach (``f2f-track bench accuracy --causal-bound``).
        """
        params = gtsam.LevenbergMarquardtParams()
        params.setMaxIterations(max_iterations)
        params.setRelativeErrorTol(relative_tol)
        graph, start, frames = self.until(until_t_s)
        values = gtsam.LevenbergMarquardtOptimizer(graph, start, params).optimize() if graph.size() else start
        out = []
        for f in frames:
            if f.i is None:
                continue
            camL2model = values.atPose3(keys.pose(f.i)).matrix()
            lms = np.array([values.atPoint3(keypoint_key(k, f.i, f.epoch)) for k in range(N_KEYPOINTS)])
            out.append(estimate_at(cfg, camera, f.t_s, f.status, f.flags, camL2model, invert_transform(camL2model),
                                   lms))  # fmt: skip
        return out
