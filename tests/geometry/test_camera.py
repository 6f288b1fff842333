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


def _camera(K_=None, D=(0, 0, 0, 0), size=(640, 480), model="radtan"):
    return Camera(K if K_ is None else K_, D, size, model)


def _K(fx=500.0, fy=502.0, cx=320.0, cy=240.0, skew=0.0, k10=0.0):
    return [[fx, skew, cx], [k10, fy, cy], [0, 0, 1]]


@pytest.mark.parametrize(("K_", "message"), [
    (_K(fx=0.0), "must be positive"), (_K(fy=0.0), "must be positive"), (_K(fy=-500.0), "must be positive"),
    (_K(fx=0.5), "not a camera's"), (_K(fy=0.5), "not a camera's"),
    (_K(fx=1.0001e5), "not a camera's"), (_K(fy=1.0001e5), "not a camera's"),
    (_K(k10=0.1), "upper triangular"),
    (_K(cx=-640.01), "principal point"), (_K(cx=1280.01), "principal point"),
    (_K(cy=-480.01), "principal point"), (_K(cy=960.01), "principal point"),
])  # fmt: skip
def test_a_camera_that_is_not_one_is_refused_saying_why(K_, message):
    with pytest.raises(CalibrationError, match=message) as err:
        _camera(K_)
    assert err.value.field == "K"


@pytest.mark.parametrize("K_", [
    _K(fx=1.0, fy=1.0), _K(fx=1e5, fy=1e5), _K(cx=-640.0), _K(cx=1280.0), _K(cy=-480.0), _K(cy=960.0),
    _K(cx=-500.0, cy=-10.0), _K(cx=1200.0, cy=700.0), _K(skew=0.4),
])  # fmt: skip
def test_the_limits_of_a_camera_are_inclusive(K_):
    """Focal lengths of 1 to 1e5 px, a principal point up to an image width (height) outside the
    image on either side, skew: all accepted, and each bound is the image's own axis."""
    np.testing.assert_array_equal(_camera(K_).K, K_)


def test_image_sizes_from_one_pixel_to_the_largest(monkeypatch):
    from f2f_track.geometry.camera import MAX_IMAGE_PX

    assert _camera(_K(cx=0.0, cy=0.0), size=(1, 1)).size == (1, 1)
    assert _camera(size=(MAX_IMAGE_PX, MAX_IMAGE_PX)).size == (MAX_IMAGE_PX, MAX_IMAGE_PX)
    for size in ((0, 480), (640, 0), (MAX_IMAGE_PX + 1, 480), (640, MAX_IMAGE_PX + 1), (-640, 480)):
        with pytest.raises(CalibrationError, match="whole pixels") as err:
            _camera(size=size)
        assert err.value.field == "size"


def test_radtan_takes_no_coefficients_or_a_standard_number_of_them():
    assert not _camera(D=[]).D.any() and _camera(D=[]).D.size == 14
    for n in (1, 2, 3, 6, 7, 9, 13, 15):
        with pytest.raises(CalibrationError, match=f"got {n}") as err:
            _camera(D=[0.01] * n)
        assert err.value.field == "D"
    for n in (4, 5, 8, 12, 14):
        np.testing.assert_array_equal(_camera(D=[0.01] * n).D[:n], 0.01)


def test_a_camera_is_float_read_only_and_takes_k_flat_or_as_integers():
    cam = _camera([[500, 0, 320], [0, 500, 240], [0, 0, 1]])
    assert cam.K.dtype == cam.D.dtype == np.float64
    np.testing.assert_array_equal(_camera(np.asarray(_K()).ravel()).K, _K())
    for a in (cam.K, cam.D):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0


def test_cameras_are_equal_only_in_every_parameter():
    a = _camera()
    assert a == _camera() and a != "camera"
    for other in (_camera(_K(fx=501)), _camera(D=(0.01, 0, 0, 0)), _camera(size=(1280, 960)),
                  _camera(D=(0, 0, 0, 0), model="equidistant")):  # fmt: skip
        assert a != other and other != a


def test_integer_points_project_and_undistort_as_floats():
    cam = _camera(D=(-0.2, 0.05, 0, 0))
    uv = cam.project(np.array([[0, 0, 2], [1, 1, 4]]))
    np.testing.assert_allclose(uv, cam.project(np.array([[0.0, 0, 2], [1.0, 1, 4]])), atol=0)
    assert uv.shape == (2, 2) and cam.project(np.array([0.0, 0, 2])).shape == (1, 2)
    np.testing.assert_allclose(cam.undistort(np.array([[320, 240], [400, 300]])),
                               cam.undistort(np.array([[320.0, 240], [400.0, 300]])), atol=0)  # fmt: skip
    assert cam.undistort(np.array([320.0, 240.0])).shape == (1, 2)
    assert cam.in_image(np.array([[0, 0], [640, 0]])).tolist() == [True, False]


def test_in_image_checks_each_axis_against_its_own_bound():
    cam = _camera()
    inside = [[-0.5, 10], [10, -0.5], [639.49, 10], [10, 479.49]]
    outside = [[-0.51, 10], [-1.0, 10], [10, -0.51], [639.5, 10], [10, 479.5], [10, 480.0], [700, 10], [10, 500]]
    assert cam.in_image(inside).all() and not cam.in_image(outside).any()


def test_a_scaled_fisheye_camera_stays_fisheye():
    cam = _camera(D=(0.02, -0.01, 0.003, -0.001), model="equidistant")
    half = cam.scaled(0.5, (320, 240))
    assert half.model == "equidistant" and np.array_equal(half.D, cam.D)
