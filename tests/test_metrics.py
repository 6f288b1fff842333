"""Error measures."""

import cv2
import numpy as np
import pytest

from f2f_track.metrics import rotation_error_deg, summed_setpoint_error_px


def test_summed_setpoint_error_is_a_sum_of_distances():
    a = np.zeros((6, 2))
    b = np.zeros((6, 2))
    b[0] = (3, 4)
    b[5] = (-6, 8)
    assert summed_setpoint_error_px(a, b) == pytest.approx(15.0)
    assert summed_setpoint_error_px(b, a) == pytest.approx(15.0)


def test_rotation_error_is_the_angle():
    R = cv2.Rodrigues(np.array([0.0, 0.0, np.radians(30.0)]))[0]
    assert rotation_error_deg(np.eye(3), R) == pytest.approx(30.0)
    assert rotation_error_deg(R, R) == pytest.approx(0.0, abs=1e-6)
