"""The tracker's IBVS command: hold the turn while it is ambiguous, slow down while uncertain."""

from __future__ import annotations

import numpy as np

from f2f_track.camera import Camera
from f2f_track.estimate import Estimate
from f2f_track.ibvs import IBVSCommand, ibvs_command
from f2f_track.setpoint import held_setpoint
from f2f_track.tracker.config import IBVSConfig

__all__ = ["ibvs_damping", "tracker_ibvs"]


def ibvs_damping(covariance, sigma_ref_rad: float) -> float:
    """``min(1, (sigma_ref / sigma_max)^2)``: the factor on the twist for an orientation whose
    largest standard deviation (rotation block of ``covariance``, rotation first) is
    ``sigma_max``; 1 without a covariance or with ``sigma_ref_rad`` 0 (no damping)."""
    if covariance is None or sigma_ref_rad <= 0:
        return 1.0
    var = float(np.linalg.eigvalsh(np.asarray(covariance)[:3, :3]).max())
    return 1.0 if var <= sigma_ref_rad**2 else sigma_ref_rad**2 / var


def tracker_ibvs(estimate: Estimate, camera: Camera, cfg: IBVSConfig) -> IBVSCommand:
    """IBVS error, interaction matrix and camera twist of an estimate.

    While ``estimate.orientation_ambiguous`` the target is the body at its current orientation
    brought to the standoff (:func:`~f2f_track.setpoint.held_setpoint`): the robot approaches
    and centres, and turns toward the face-to-face pose only once the turn is known (turning the
    mirror way would take the diver out of view). The twist is scaled by :func:`ibvs_damping` of
    the estimate's covariance: an uncertain orientation moves the robot slowly.
    """
    held = None
    if estimate.orientation_ambiguous:
        held = held_setpoint(estimate.shape_body, estimate.body2cam[:3, :3], camera, cfg.standoff_m, cfg.anchor)
    cmd = ibvs_command(estimate, camera, cfg.ibvs_gain, cfg.ibvs_interaction, cfg.ibvs_dof, held)
    scale = ibvs_damping(estimate.covariance, cfg.ibvs_damp_sigma_rad)
    return cmd if scale == 1.0 else cmd._replace(twist=cmd.twist * scale)
