"""Camera model: projection, undistortion, scaling, validation."""

import numpy as np
import pytest

from f2f_track import CalibrationError, Camera

K = [[500.0, 0, 320], [0, 502, 240], [0, 0, 1]]


@pytest.mark.parametrize(("D", "model"), [([-0.28, 0.09, 1e-3, -8e-4], "radtan"),
                                          ([-0.28, 0.09, 1e-3, -8e-4, 0.01, 0.001, 0, 0.002], "radtan"),
                                          ([0.05, -0.01, 0.002, -0.001], "equidistant")])  # fmt: skip
def test_undistort_inverts_project(D, model, rng):
    cam = Camera(K, D, (640, 480), model)
    xy = rng.uniform(-0.55, 0.55, (200, 2))
    uv = cam.project(np.column_stack([xy, np.ones(len(xy))]) * 2.0)
    np.testing.assert_allclose(cam.undistort(uv), xy, atol=1e-12)


def test_project_matches_pinhole_without_distortion():
    cam = Camera(K, [0, 0, 0, 0, 0], (640, 480))
    np.testing.assert_allclose(cam.project([[0.2, -0.1, 2.0]]), [[320 + 50, 240 - 25.1]])


def test_d_is_padded_and_trimmed():
    cam = Camera(K, [0.1, 0.01, 0, 0], (640, 480))
    assert cam.D.shape == (14,) and cam.D_short.tolist() == [0.1, 0.01, 0, 0]
    cam8 = Camera(K, [0.1, 0, 0, 0, 0, 0, 0, 0.3], (640, 480))
    assert cam8.D_short.size == 8


def test_scaled_maps_pixel_centres(rng):
    cam = Camera(K, [-0.2, 0.05, 0, 0], (640, 480))
    small = cam.scaled(0.5, (320, 240))
    P = np.column_stack([rng.uniform(-0.5, 0.5, (20, 2)), np.full(20, 2.0)])
    np.testing.assert_allclose(small.project(P), (cam.project(P) + 0.5) * 0.5 - 0.5, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"K": [[0, 0, 320], [0, 500, 240], [0, 0, 1]]}, "K"),
        ({"K": [[500, 0, 320], [0, 500, 240], [0, 1, 1]]}, "K"),
        ({"K": [[500, 0], [0, 500]]}, "K"),
        ({"K": [[500, 0, np.nan], [0, 500, 240], [0, 0, 1]]}, "K"),
        ({"D": [0.1, 0.2, 0.3]}, "D"),
        ({"D": [0.1, np.inf, 0, 0]}, "D"),
        ({"model": "kannala_brandt"}, "model"),
        ({"size": (640, 0)}, "size"),
        ({"size": (640.5, 480)}, "size"),
    ],
)
def test_invalid_camera_names_field(kwargs, field):
    args = {"K": K, "D": [0, 0, 0, 0], "size": (640, 480), "model": "radtan"} | kwargs
    with pytest.raises(CalibrationError) as info:
        Camera(**args)
    assert info.value.field == field


def test_in_image_bounds():
    cam = Camera(K, [0, 0, 0, 0], (640, 480))
    assert cam.in_image([[-0.5, 0], [639.49, 479.49], [639.5, 10], [10, -0.6]]).tolist() == [True, True, False, False]
