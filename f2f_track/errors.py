"""The package's exception tree.

Every error f2f_track raises on purpose is an :class:`F2FError`. The CLI turns these into one
line and exit code 1; anything else keeps its traceback.
"""

from __future__ import annotations

__all__ = ["F2FError", "CalibrationError", "KeypointError", "GeometryError", "LogFormatError", "DetectorError",
           "ImageError", "MotionCaptureError", "OutputError", "DependencyError"]  # fmt: skip


class F2FError(Exception):
    """Base class of all errors raised by f2f_track."""


class CalibrationError(F2FError):
    """A calibration file or rig parameter is missing, malformed or physically impossible.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    source : str, optional
        The file (or other origin) the calibration came from.
    field : str, optional
        The field inside that source, e.g. ``"cam1.T_cn_cnm1"``.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        where = ", ".join(p for p in (source and f"file {source}", field and f"field {field!r}") if p)
        super().__init__(f"{where}: {message}" if where else message)


class KeypointError(F2FError, ValueError):
    """A keypoint array has the wrong shape or impossible values; the message names the index."""


class GeometryError(F2FError, ValueError):
    """An estimated body cannot be placed as asked (e.g. a shape so large that keypoints would be
    behind the camera at the standoff); the estimate is dropped, the stream goes on."""


class LogFormatError(F2FError):
    """A log or DeepLabCut file is malformed; the message names the line or frame."""


class DetectorError(F2FError, ValueError):
    """A keypoint model, its card or an image given to it is unusable; the message names the
    file and the card field or tensor."""


class ImageError(F2FError):
    """An image or video cannot be read, or does not fit the rig; the message names the file."""


class MotionCaptureError(F2FError, ValueError):
    """A motion-capture take (BVH) or its joint map is malformed; the message names the file and
    the line or joint."""


class OutputError(F2FError):
    """An output cannot be written as asked: it exists (and ``--force`` was not given), it is a
    symlink, a folder, or one of the inputs; the message names the path."""


class DependencyError(F2FError, ImportError):
    """An optional dependency a feature needs is not installed; the message says which extra
    installs it."""
