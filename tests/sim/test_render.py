"""The diver renderer: exact ground-truth keypoints, visibility, water, determinism.

Assumptions: canonical poses (f2f_track.sim.poses) through the 640x480 example rig; keypoint
ground truth is the rig's projection of body2cam * shape; a keypoint is visible when nothing of
the scene lies more than occlusion_tol_m in front of it at its pixel.
"""

import numpy as np
import pytest

from f2f_track.geometry.body import transform_points
from f2f_track.keypoints import LEFT_HIP, LEFT_SHOULDER, RIGHT_HIP, RIGHT_SHOULDER
from f2f_track.sim.poses import canonical_body2cam
from f2f_track.sim.render import POSES, Water, diver_parts, render_stereo
from f2f_track.sim.scenarios import BoxOccluder, sample_shape

CALM = Water(snow=0, blur_px=0.0, noise=0.0)


@pytest.fixture(scope="module")
def shape():
    return sample_shape(np.random.default_rng(11))


def test_keypoints_are_the_rigs_projection(paper_rig, shape, rng):
    T = canonical_body2cam("upright_facing", 2.2)
    r = render_stereo(paper_rig, T, shape, rng)
    P = transform_points(T, shape)
    np.testing.assert_allclose(r.uv_left, paper_rig.left.project(P), atol=1e-9)
    np.testing.assert_allclose(r.uv_right, paper_rig.right.project(P @ paper_rig.R.T + paper_rig.T), atol=1e-9)
    assert r.left.shape == (480, 640, 3) and r.left.dtype == np.uint8
    assert r.visible_left.all() and r.visible_right.all()
    for uv, depth in ((r.uv_left, r.depth_left), (r.uv_right, r.depth_right)):
        z = depth[np.round(uv[:, 1]).astype(int), np.round(uv[:, 0]).astype(int)]
        assert np.isfinite(z).all() and (np.abs(z - P[:, 2]) < 0.3).all()  # the pixels show the diver


def test_side_on_hides_the_far_shoulder_and_hip(paper_rig, shape, rng):
    # side-on: the diver's right side toward the camera
    r = render_stereo(paper_rig, canonical_body2cam("side_on", 2.5), shape, rng, pose="swimming")
    for vis in (r.visible_left, r.visible_right):
        assert not vis[LEFT_SHOULDER] and not vis[LEFT_HIP]
        assert vis[RIGHT_SHOULDER] and vis[RIGHT_HIP]


def test_a_box_in_front_hides_what_is_behind_it(paper_rig, shape, rng):
    box = BoxOccluder(depth_m=1.0, width_m=1.0, height_m=1.5, x0_m=0.0, x1_m=0.0, t0_s=0.0, t1_s=1.0)
    r = render_stereo(paper_rig, canonical_body2cam("upright_facing", 2.5), shape, rng, box=box, t_s=0.5)
    assert not r.visible_left.any() and not r.visible_right.any()
    gone = render_stereo(paper_rig, canonical_body2cam("upright_facing", 2.5), shape, rng, box=box, t_s=2.0)
    assert gone.visible_left.all()


def test_water_takes_the_red_first(paper_rig, shape):
    ratios = []
    for distance in (1.5, 4.0):
        r = render_stereo(paper_rig, canonical_body2cam("upright_facing", distance), shape, np.random.default_rng(0),
                          water=CALM)  # fmt: skip
        body = np.isfinite(r.depth_left)
        pixels = r.left[body].astype(float)
        ratios.append(pixels[:, 2].mean() / pixels[:, 0].mean())  # red / blue on the diver
    assert ratios[1] < 0.8 * ratios[0]


def test_seeded_and_every_pose_renders(paper_rig, shape):
    T = canonical_body2cam("prone_facing", 2.0)
    a = render_stereo(paper_rig, T, shape, np.random.default_rng(3), water=Water())
    b = render_stereo(paper_rig, T, shape, np.random.default_rng(3), water=Water())
    assert np.array_equal(a.left, b.left) and np.array_equal(a.right, b.right)
    for pose in POSES:
        parts = diver_parts(shape, pose)
        assert len(parts) > 15
    with pytest.raises(ValueError, match="unknown pose"):
        diver_parts(shape, "dancing")


def test_sampled_water_stays_in_range():
    rng = np.random.default_rng(1)
    for _ in range(50):
        w = Water.sample(rng)
        assert all(b > 0 for b in w.attenuation_per_m) and w.attenuation_per_m[2] > w.attenuation_per_m[0]
        assert all(0 <= c <= 255 for c in w.veiling_bgr)
