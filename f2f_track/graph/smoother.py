"""A fixed-lag smoother on iSAM2 whose old variables leave in blocks, relinearising then.

GTSAM's ``IncrementalFixedLagSmoother`` marginalises whatever has aged past the lag at every
update. Marginalising needs the leaving variables to be leaves of the Bayes tree, so each such
update re-eliminates from the oldest variables to the root: in a chain of frames, the whole
window (the tracker measured 80 of 80 variables re-eliminated, every update). And iSAM2's own
relinearisation check (``relinearizeSkip``) falls on other updates, which re-eliminate most of
the window again. Here both happen on one update per block of ``block_s`` seconds: the variables
whose block ended more than ``lag_s`` ago leave (so every variable stays at least ``lag_s``), all
variables whose linear update exceeds the threshold are relinearised, and the whole window is
re-eliminated once with the leaving variables first. Updates in between only add the new frame
and re-eliminate the top of the tree it touches.

Time stamps: a variable's stamp is the time it must be kept from, and it may be renewed by
stamping it again (the tracker's current shape variables are, every frame). Stamps are held
as the start of their block, so that a block leaves at once: a variable stays ``lag_s`` to
``lag_s + 2 block_s``.
"""

from __future__ import annotations

import math

import gtsam
import numpy as np

__all__ = ["BlockFixedLagSmoother"]

_NEVER = 2**31 - 1  # iSAM2's relinearizeSkip: relinearise only when an update forces it


def _key_list(keys) -> gtsam.KeyList:
    out = gtsam.KeyList()
    for k in keys:
        out.push_back(k)
    return out


class BlockFixedLagSmoother:
    """iSAM2 over a sliding window of at least ``lag_s`` seconds, advanced in ``block_s`` steps.

    Parameters
    ----------
    lag_s : float
        Every variable stays in the window at least this long after its stamp.
    block_s : float
        Variables leave, and the window is relinearised, once per block of this many seconds.
    relinearize_threshold : float
        A variable whose linear update exceeds this (tangent-space max norm) is relinearised at
        the next block boundary.
    """

    def __init__(self, lag_s: float, block_s: float, relinearize_threshold: float):
        if not (lag_s > 0 and block_s > 0):
            raise ValueError(f"lag_s and block_s must be positive, got {lag_s}, {block_s}")
        params = gtsam.ISAM2Params()
        params.relinearizeSkip = _NEVER
        params.setRelinearizeThreshold(relinearize_threshold)
        params.findUnusedFactorSlots = True  # else every marginalised factor leaves a slot
        self.isam = gtsam.ISAM2(params)
        self.lag_s, self.block_s = float(lag_s), float(block_s)
        self.stamps: dict[int, float] = {}
        self._block: int | None = None  # index of the block of the last update
        self.last_result: gtsam.ISAM2Result | None = None
        self.marginalized = 0

    def block_start(self, t_s: float) -> float:
        """The start of the block that ``t_s`` falls in."""
        return math.floor(t_s / self.block_s) * self.block_s

    def update(self, graph: gtsam.NonlinearFactorGraph, values: gtsam.Values, stamps: dict[int, float],
               t_s: float) -> gtsam.ISAM2Result:  # fmt: skip
        """Add factors and new variables (with their stamps, and renewed stamps of old ones) at
        time ``t_s``; on the first update of a block, relinearise and let old variables leave."""
        for k, t in stamps.items():
            self.stamps[k] = self.block_start(t)  # a block leaves at once
        block = math.floor(t_s / self.block_s)
        if self._block is not None and block == self._block:
            self.last_result = self.isam.update(graph, values)
            return self.last_result
        self._block = block
        horizon = t_s - self.lag_s - self.block_s  # blocks that ended more than lag_s ago
        leaving = [k for k, t in self.stamps.items() if t < horizon]
        params = gtsam.ISAM2UpdateParams()
        params.force_relinearize = True
        if leaving:
            groups = gtsam.KeyGroupMap()
            gone = set(leaving)
            for k in self.stamps:
                groups.insert2(k, 0 if k in gone else 1)  # group 0 is eliminated first: leaves
            params.constrainedKeys = groups
            params.extraReelimKeys = _key_list(self.stamps)  # the whole window, reordered
        self.last_result = self.isam.update(graph, values, params)
        if leaving:
            self.isam.marginalizeLeaves(_key_list(leaving))
            for k in leaving:
                del self.stamps[k]
            self.marginalized += len(leaving)
        return self.last_result

    def estimate(self) -> gtsam.Values:
        """Every variable of the window at its current estimate."""
        return self.isam.calculateEstimate()

    def pose3(self, key: int) -> gtsam.Pose3:
        return self.isam.calculateEstimatePose3(key)

    def point3(self, key: int) -> np.ndarray:
        return self.isam.calculateEstimatePoint3(key)

    def marginal_covariance(self, key: int) -> np.ndarray:
        return self.isam.marginalCovariance(key)

    def __len__(self) -> int:
        """Variables in the window."""
        return len(self.stamps)
