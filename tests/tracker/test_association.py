"""Association: swaps undone, far detections dropped, nothing else touched.

Assumptions: detections (6, 3) (u_px, v_px, likelihood) in KEYPOINTS order; predictions (6, 2).
"""

import numpy as np

from f2f_track.keypoints import LEFT_HIP, LEFT_SHOULDER, NECK, RIGHT_HIP, RIGHT_SHOULDER
from f2f_track.tracker.association import associate

PRED = np.array([[320, 100], [320, 150], [280, 160], [360, 160], [295, 300], [345, 300]], dtype=float)


def _det(pred=PRED, lik=0.9):
    return np.column_stack([pred, np.full(6, lik)])


def test_a_swapped_pair_is_swapped_back_and_flagged():
    det = _det()
    det[[LEFT_SHOULDER, RIGHT_SHOULDER]] = det[[RIGHT_SHOULDER, LEFT_SHOULDER]]
    a = associate("left", det, PRED, 60.0, 0.5, 0.05)
    np.testing.assert_array_equal(a.detections[:, :2], PRED)
    assert a.flags == ("swap:left:shoulders",) and a.swaps == 1 and a.outliers == 0
    assert det[LEFT_SHOULDER, 0] == 360  # the input is not modified


def test_a_far_detection_is_dropped_and_a_near_one_kept():
    det = _det()
    det[NECK, 0] += 80.0  # beyond a 60 px gate
    det[LEFT_HIP, 1] += 30.0  # inside it
    a = associate("right", det, PRED, 60.0, 0.5, 0.05)
    assert np.isnan(a.detections[NECK]).all() and a.flags == ("outlier:right:neck",) and a.outliers == 1
    assert a.detections[LEFT_HIP, 1] == PRED[LEFT_HIP, 1] + 30.0


def test_a_swap_that_costs_more_is_not_taken_and_undetected_ones_are_left_alone():
    det = _det()
    det[LEFT_HIP, 0] += 40.0  # toward the right hip, but the given assignment is still cheaper
    det[RIGHT_HIP, 2] = 0.01  # below the cut-off: not a candidate for a swap or a drop
    det[RIGHT_HIP, 0] = 5000.0
    a = associate("left", det, PRED, 60.0, 0.5, 0.05)
    assert a.swaps == 0 and a.outliers == 0
    assert a.detections[RIGHT_HIP, 0] == 5000.0
