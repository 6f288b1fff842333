"""Readers and writers, one module per file format.

The calibration entry points are here: ``load_rig(path, right_path=None, *, image_size=None)``
(the format detected from the content) and ``save_rig(rig, path, fmt="opencv", right_path=None)``.
"""

from f2f_track.io.calib import load_rig, save_rig

__all__ = ["load_rig", "save_rig"]
