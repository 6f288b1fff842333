"""Image corrections: the colour cast and when white balance applies."""

from __future__ import annotations

import numpy as np
import pytest

from f2f_track.detect.imaging import auto_white_balance, cast, gray_world


def _scene(rng) -> np.ndarray:
    return rng.integers(40, 200, size=(120, 160, 3)).astype(np.uint8)


def test_water_has_a_cast_and_gray_world_removes_it(rng):
    from f2f_track.sim.render import underwater_look

    photo = _scene(rng)
    assert cast(photo) < 1.1
    wet = underwater_look(photo, "water_3m", seed=0)
    assert cast(wet) > 1.4  # red absorbed: blue-green
    assert cast(gray_world(wet)) < 1.05


def test_gray_world_is_the_whole_image_scaled_in_float(rng):
    """The lookup table gives the very pixels of scaling every pixel in float32 and rounding
    (saturated at 255: a dark channel's gain is above 1)."""
    import cv2

    from f2f_track.detect.imaging import _means

    for shape in ((480, 640, 3), (37, 19, 3)):
        image = rng.integers(0, 256, shape, dtype=np.uint8)
        image[..., 2] //= 3  # a weak red channel: its gain about 2
        image[0, :, 2] = 250  # and a few bright red pixels that saturate
        m = _means(image)
        scaled = cv2.convertScaleAbs(image.astype(np.float32) * (m.mean() / m).astype(np.float32))
        assert np.array_equal(gray_world(image), scaled) and (scaled[..., 2] == 255).any()


def test_the_channel_means_are_over_every_pixel(rng):
    from f2f_track.detect.imaging import _means

    image = rng.integers(0, 256, (480, 640, 3), dtype=np.uint8)
    image[::2, ::2] = 0  # a subsample would miss these and see brighter means
    assert np.allclose(_means(image), image.reshape(-1, 3).mean(axis=0) + 1e-6, rtol=0, atol=1e-9)


def test_auto_white_balance_leaves_a_photo_without_a_cast_alone(rng):
    photo = _scene(rng)
    assert auto_white_balance(photo, 1.4) is photo
    tinted = (photo * np.array([1.0, 0.9, 0.5])).astype(np.uint8)  # BGR: little red
    assert cast(tinted) > 1.4
    assert cast(auto_white_balance(tinted, 1.4)) < 1.05
    assert auto_white_balance(tinted, 0.0) is tinted  # 0: never


def test_the_card_checks_its_white_balance_threshold(tmp_path):
    from f2f_track.detect import DEFAULT_MODEL, load_detector
    from f2f_track.errors import DetectorError

    card = tmp_path / "m.card.yaml"
    card.write_text(DEFAULT_MODEL.read_text().replace("white_balance_above_cast: 1.4", "white_balance_above_cast: 0.5"))
    with pytest.raises(DetectorError, match="white_balance_above_cast"):
        load_detector(card)
