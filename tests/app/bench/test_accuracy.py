"""One cell of the accuracy bench: every method on a scenario, the tracker's batch beside it.

Assumptions: the 640x480 example rig; the default detector model at 2 px; seed 1.
"""

import numpy as np

from f2f_track.app.bench import accuracy_row
from f2f_track.baselines.methods import METHODS


def test_a_cell_has_every_methods_summary_and_the_tracker_beats_the_per_frame_method(paper_rig):
    row = accuracy_row(paper_rig, "station_keeping", 2.0, seed=1)
    assert [s.method for s in row.summaries] == list(METHODS) and row.scenario == "station_keeping"
    tracker, per_frame = row.summaries[0], row.summaries[-1]
    assert tracker.availability == 1.0 and 10 * tracker.err_median_px < per_frame.err_median_px
    assert np.isfinite(row.batch_median_px) and row.batch_median_px < 2 * tracker.err_median_px
