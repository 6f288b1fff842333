"""Regions of interest: turned upright on a body's axis, the crop they cut and the way back to
image pixels, pair means of a network's points.

Assumptions: image pixels with centres at integers, origin at the top-left pixel; a region's
rotation turns the crop's up clockwise in the image (radians).
"""

import math

import numpy as np
import pytest

from f2f_track.detect.regions import RegionDetector, Roi, pair_means, roi_from_points, warp_crop

LANDMARK_SIZE = 256


def test_an_upright_body_gives_an_unturned_roi_and_a_crop_maps_back():
    roi = roi_from_points((300.0, 400.0), (300.0, 250.0))
    assert roi.rotation == pytest.approx(0.0) and roi.side == pytest.approx(2 * 150 * 1.25)
    lying = roi_from_points((300.0, 400.0), (450.0, 400.0))  # head to the image's right
    assert lying.rotation == pytest.approx(math.pi / 2)
    M = lying.crop_to_image(LANDMARK_SIZE)
    centre = M[:, :2] @ np.full(2, (LANDMARK_SIZE - 1) / 2) + M[:, 2]
    top = M[:, :2] @ np.array([(LANDMARK_SIZE - 1) / 2, 0.0]) + M[:, 2]
    assert np.allclose(centre, [300, 400])
    assert top[0] > 300 + 0.4 * lying.side and top[1] == pytest.approx(400)  # the crop's up is the head's way


def test_the_crop_of_a_region_is_the_images_pixels_it_maps_to():
    rng = np.random.default_rng(5)
    image = rng.integers(0, 255, (120, 160, 3), dtype=np.uint8)
    roi = Roi(80.5, 60.5, 64.0, 0.0)  # crop pixels land on image pixel centres
    crop, M = warp_crop(image, roi, 64)
    for a, b in ((0, 0), (10, 40), (63, 63)):  # crop pixel (column a, row b)
        x, y = M[:, :2] @ np.array([a, b], float) + M[:, 2]
        assert float(x).is_integer() and np.array_equal(crop[b, a], image[int(y), int(x)])
    outside, _ = warp_crop(image, Roi(0.0, 0.0, 64.0, 0.0), 64)
    assert not outside[:20, :20].any()  # black outside the image


def test_pair_means_average_two_points_at_the_lower_score():
    points = np.array([[0.0, 0.0], [10.0, 20.0], [4.0, 4.0]])
    scores = np.array([0.9, 0.3, 0.7])
    out = pair_means(points, scores, [(0, 1), (2, 2)])
    np.testing.assert_allclose(out, [[5.0, 10.0, 0.3], [4.0, 4.0, 0.7]])


def test_a_box_gives_an_upright_square_region_around_it():
    roi = RegionDetector.roi_from_box(10.0, 20.0, 50.0, 100.0, enlarge=1.5)
    assert (roi.cx, roi.cy, roi.side, roi.rotation) == (30.0, 60.0, 120.0, 0.0)
