"""Image corrections before a keypoint detector: white balance and contrast.

Water absorbs red first: a photo taken through a few metres of it is blue-green, and the mean of
its brightest channel is 1.4-2.5 times that of its darkest, where photos in air stay below about
1.3 (measured on the development photos, `f2f-track bench detector --water`). ``cast`` is that
ratio; :func:`auto_white_balance` applies the gray-world correction only above a threshold, so
that photos without a cast are left as they are.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["cast", "gray_world", "auto_white_balance", "clahe", "PREPROCESS"]


def _means(image: np.ndarray) -> np.ndarray:
    """The three channel means over every pixel (cv2.mean: 0.06 ms for 640x480 here, where numpy
    took 0.7 ms on a subsample)."""
    return np.array(cv2.mean(image)[:3]) + 1e-6


def _cast(m: np.ndarray) -> float:
    return float(m.max() / m.min())


def cast(image: np.ndarray) -> float:
    """The colour cast: the largest channel mean over the smallest."""
    return _cast(_means(image))


def _gray_world(image: np.ndarray, m: np.ndarray) -> np.ndarray:
    levels = np.arange(256, dtype=np.float32)[:, None] * (m.mean() / m).astype(np.float32)
    return cv2.LUT(image, cv2.convertScaleAbs(levels).reshape(1, 256, 3))


def gray_world(image: np.ndarray) -> np.ndarray:
    """White balance: each channel scaled so that the image's mean is grey (rounded and
    saturated to uint8). Through a per-channel lookup table: the same pixels as scaling the
    whole image in float (``tests/detect/test_imaging.py``), 0.7 ms instead of 6.5 for 640x480 here."""
    return _gray_world(image, _means(image))


def auto_white_balance(image: np.ndarray, above_cast: float) -> np.ndarray:
    """:func:`gray_world` where the image's :func:`cast` exceeds ``above_cast`` (0: never); the
    channel means are taken once for both."""
    if above_cast <= 0:
        return image
    m = _means(image)
    return _gray_world(image, m) if _cast(m) > above_cast else image


def clahe(image: np.ndarray) -> np.ndarray:
    """Contrast-limited adaptive histogram equalisation of the lightness (Lab), 8x8 tiles."""
    lab = cv2.cvtColor(image, cv2.COLOR_BGR2LAB)
    lab[..., 0] = cv2.createCLAHE(clipLimit=2.0, tileGridSize=(8, 8)).apply(lab[..., 0])
    return cv2.cvtColor(lab, cv2.COLOR_LAB2BGR)


#: ``f2f-track bench detector --preprocess``: applied to the whole image before the detector.
PREPROCESS = {"none": None, "gray_world": gray_world, "clahe": clahe,
              "gray_world+clahe": lambda im: clahe(gray_world(im))}  # fmt: skip
