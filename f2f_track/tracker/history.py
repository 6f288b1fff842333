"""Every factor and estimate of a log, for the offline batch solution (``Tracker.smooth``)."""

from __future__ import annotations

from typing import NamedTuple

import gtsam

from f2f_track.tracker.geometry import values_of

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
    """The factors and latest values of every frame; grows with the log."""

    def __init__(self):
        self.graph = gtsam.NonlinearFactorGraph()
        self.values = gtsam.Values()
        self.frames: list[FrameRecord] = []

    def add(self, graph: gtsam.NonlinearFactorGraph, values: gtsam.Values) -> None:
        self.graph.push_back(graph)
        self.values.insert(values)

    def record(self, t_s: float, i: int | None, epoch: int, status: str, flags: tuple[str, ...]) -> None:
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
