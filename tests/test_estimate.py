"""The Estimate record."""

import numpy as np
import pytest

from f2f_track import COVARIANCE_ORDER, STATUSES, Estimate


def _estimate(**kw):
    z = np.zeros((6, 2))
    args = dict(t_s=1, status="tracking", body2cam=np.eye(4), shape_body=np.zeros((6, 3)), setpoint_px=z,
                setpoint_norm=z, setpoint_depth_m=np.ones(6), features_px=z, depth_m=np.ones(6))  # fmt: skip
    return Estimate(**(args | kw))


def test_status_must_be_known():
    assert STATUSES == ("initializing", "tracking", "coasting", "lost")
    with pytest.raises(ValueError, match="status must be one of"):
        _estimate(status="ok")


def test_arrays_are_copied_and_read_only():
    src = np.eye(4)
    est = _estimate(body2cam=src, covariance=np.eye(6))
    src[0, 0] = 5.0
    assert est.body2cam[0, 0] == 1.0 and isinstance(est.t_s, float)
    with pytest.raises(ValueError, match="read-only"):
        est.covariance[0, 0] = 2.0


def test_covariance_order_is_rotation_first():
    assert COVARIANCE_ORDER[:3] == ("rot_x", "rot_y", "rot_z") and COVARIANCE_ORDER[3:] == ("t_x", "t_y", "t_z")
