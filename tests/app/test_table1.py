"""The paper's Table I protocol: every row at every distance, each cell its own diver and noise.

Assumptions: the 640x480 example rig; a cell's figures are over the frames where each method gave
an estimate (summed setpoint error, px).
"""

import dataclasses

import numpy as np

from f2f_track.app.table1 import DISTANCES_M, PAPER_POSES, Table1Cell, run_table1


def test_every_row_at_every_distance_and_the_ratio_is_per_frame_over_tracker(paper_rig):
    cells = run_table1(paper_rig, sigma_px=2.0, frames=12)
    assert [(c.pose, c.distance_m) for c in cells] == [(p, d) for p in PAPER_POSES for d in DISTANCES_M]
    for c in cells:
        assert c.frames == 12 and 0 <= c.per_frame_frames <= 12 and 0 <= c.tracker_frames <= 12
        if c.per_frame_frames and c.tracker_frames:
            assert c.ratio == c.per_frame_mean_px / c.tracker_mean_px
    again = run_table1(paper_rig, sigma_px=2.0, frames=12)  # seeded: the same cells again
    np.testing.assert_equal([dataclasses.astuple(c) for c in again], [dataclasses.astuple(c) for c in cells])


def test_a_cell_without_estimates_has_no_mean_rather_than_a_zero():
    cell = Table1Cell("x", 1.0, 10, float("nan"), float("nan"), 0, 5.0, 1.0, 10)
    assert np.isnan(cell.ratio)
