"""What the tracker and the applications consume of a keypoint detector: :class:`Detector`.

A detector turns BGR images (``(H, W, 3)`` uint8, OpenCV's order) into the six torso keypoints,
an array (6, 3) ``(u_px, v_px, likelihood)`` per image in raw pixels of that image, in
:data:`~f2f_track.keypoints.KEYPOINTS` order, NaN rows where it finds no person
(docs/conventions.md). The backends (:mod:`.heatmap`, :mod:`.movenet`, :mod:`.blazepose`)
satisfy it; :func:`f2f_track.detect.load_detector` returns one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Detector", "DetectorCard"]


@runtime_checkable
class DetectorCard(Protocol):
    """What every model card says that its consumers use."""

    #: The likelihood below which the model's keypoints are not used (the tracker's ``pcutoff``).
    pcutoff: float


@runtime_checkable
class Detector(Protocol):
    """A keypoint detector over images.

    Attributes
    ----------
    card : DetectorCard
        The model's card (``card.pcutoff``).
    source : str
        The file it was loaded from (logs name it).
    """

    card: DetectorCard
    source: str

    def detect(self, images: Sequence[np.ndarray]) -> list[np.ndarray]:
        """Keypoints (6, 3) of each image on its own."""
        ...

    def stereo(self, left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Keypoints (6, 3) of both views of one frame of a stream (same image size)."""
        ...

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Keypoints (6, 3) of one image."""
        ...

    def reset(self) -> None:
        """Forget what the stream so far taught it (the next frame is looked at afresh)."""
        ...
