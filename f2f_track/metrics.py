"""Error measures between estimates and ground truth."""

from __future__ import annotations

import numpy as np

__all__ = ["summed_setpoint_error_px", "rotation_error_deg"]


def summed_setpoint_error_px(setpoint_px, true_setpoint_px) -> float:
    """The paper's metric: sum over the six keypoints of the pixel distance to the true setpoint."""
    d = np.asarray(setpoint_px, dtype=np.float64) - np.asarray(true_setpoint_px, dtype=np.float64)
    return float(np.linalg.norm(d, axis=1).sum())


def rotation_error_deg(R_a, R_b) -> float:
    """Angle of ``R_a^T R_b``, degrees."""
    c = (np.trace(np.asarray(R_a).T @ np.asarray(R_b)) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
