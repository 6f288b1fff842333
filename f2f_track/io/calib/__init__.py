"""Stereo calibration files, one module per format, behind one :func:`load_rig`.

``load_rig(path, right_path=None, *, image_size=None)`` detects the format from the content;
``save_rig(rig, path, fmt="opencv", right_path=None)`` writes the formats that can be written.
The formats: :mod:`.opencv` (OpenCV FileStorage), :mod:`.ros` (a camera_info pair),
:mod:`.kalibr` (camchain), :mod:`.orbslam` and :mod:`.dso` (read only); :mod:`.common` is what
they share. :data:`DEFAULT_RIG` is the rig the commands use without ``--rig``.
"""

from f2f_track.io.calib.load import DEFAULT_RIG, FORMATS, detect_format, load_rig, save_rig

__all__ = ["load_rig", "save_rig", "detect_format", "FORMATS", "DEFAULT_RIG"]
