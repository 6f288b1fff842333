"""The tracker's IBVS command: hold the turn while it is ambiguous, slow down while uncertain."""

from __future__ import annotations

import numpy as np

from f2f_track.estimate import Estimate
from f2f_track.geometry.camera import Camera
from f2f_track.ibvs import IBVSCommand, ibvs_command
from f2f_track.ibvs.setpoint import held_setpoint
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

    Two commands: toward the face-to-face setpoint (the estimate's), and toward the body at its
    current orientation brought to the standoff (:func:`~f2f_track.ibvs.setpoint.held_setpoint`:
    approach and centre, no turn). The twist is ``held + alpha (face_to_face - held)``: alpha is
    0 while ``estimate.orientation_ambiguous`` (turning the mirror way would take the diver out
    of view) and :func:`ibvs_damping` of the covariance otherwise, so an uncertain orientation
    turns the robot slowly while it still keeps its distance and keeps the diver centred (a
    drifting diver is followed at the full gain). The error and interaction matrix returned are
    the face-to-face command's.
    """
    cmd = ibvs_command(estimate, camera, cfg.ibvs_gain, cfg.ibvs_interaction, cfg.ibvs_dof)
    alpha = 0.0 if estimate.orientation_ambiguous else ibvs_damping(estimate.covariance, cfg.ibvs_damp_sigma_rad)
    if alpha == 1.0:
        return cmd
    held = held_setpoint(estimate.shape_body, estimate.body2cam[:3, :3], camera, cfg.standoff_m, cfg.anchor)
    hold = ibvs_command(estimate, camera, cfg.ibvs_gain, cfg.ibvs_interaction, cfg.ibvs_dof, held).twist
    return cmd._replace(twist=hold + alpha * (cmd.twist - hold))
