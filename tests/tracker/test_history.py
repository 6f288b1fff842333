"""The history of a log: factors and values as the causal pass had them, cut at a time, or none.

Assumptions: keys from f2f_track.graph.keys; a chain of poses with priors and between factors.
"""

import gtsam
import numpy as np

from f2f_track.graph import keys, noise
from f2f_track.tracker.history import History


def _frame(i: int):
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
    X = gtsam.Pose3(gtsam.Rot3(), np.array([0.0, 0.0, float(i)]))
    if i == 0:
        graph.add(gtsam.PriorFactorPose3(keys.pose(0), X, noise.isotropic(6, 0.1)))
    else:
        graph.add(gtsam.BetweenFactorPose3(keys.pose(i - 1), keys.pose(i), gtsam.Pose3(gtsam.Rot3(),
                  np.array([0.0, 0.0, 1.0])), noise.isotropic(6, 0.1)))  # fmt: skip
    values.insert(keys.pose(i), X)
    return graph, values


def test_the_latest_estimates_replace_the_starting_values():
    h = History()
    graph, values = _frame(0)
    better = gtsam.Pose3(gtsam.Rot3(), np.array([0.0, 0.0, 0.5]))
    h.add(graph, values, [(keys.pose(0), better)])
    assert h.values.atPose3(keys.pose(0)).equals(better, 1e-12) and h.graph.size() == 1


def test_until_a_time_gives_the_factors_the_last_frame_up_to_it_had():
    h = History()
    for i in range(4):
        h.add(*_frame(i))
        h.record(float(i), i, 0, "tracking", ())
    h.record(3.5, None, -1, "initializing", ())  # a frame without a pose: no factors of its own
    graph, values, frames = h.until(1.5)
    assert graph.size() == 2 and [f.t_s for f in frames] == [0.0, 1.0]
    assert set(values.keys()) == {keys.pose(0), keys.pose(1)}  # only what those factors involve
    graph, values, frames = h.until(None)
    assert graph.size() == 4 and len(frames) == 5


def test_a_history_that_is_not_kept_keeps_nothing():
    h = History(keep=False)
    h.add(*_frame(0))
    h.record(0.0, 0, 0, "tracking", ())
    assert h.graph.size() == 0 and h.values.size() == 0 and h.frames == []
