"""From an estimate to the robot's motion: the image setpoint s* (:mod:`.setpoint`) and the
image-based visual servo on point features (:mod:`.law`).

The tracker's own command (the turn held while the orientation is ambiguous) is
:meth:`f2f_track.Tracker.ibvs`; :func:`ibvs_command` is the plain law for any estimate.
"""

from f2f_track.ibvs.law import AXES, INTERACTIONS, IBVSCommand, ibvs_command, ibvs_twist, interaction_matrix

__all__ = ["AXES", "INTERACTIONS", "IBVSCommand", "ibvs_command", "ibvs_twist", "interaction_matrix"]
