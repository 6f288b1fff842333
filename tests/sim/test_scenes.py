"""Random scenes for detectors: the diver where the scene says, within the distances asked.

Assumptions: the 640x480 example rig; a scene's body2cam maps body into the left camera frame.
"""

import numpy as np

from f2f_track.sim.scenes import random_scene, render_scene


def test_a_scenes_diver_is_in_view_at_the_distance_asked(paper_rig):
    rng = np.random.default_rng(11)
    w, h = paper_rig.size
    for _ in range(20):
        scene = random_scene(rng, paper_rig, distance_m=(1.5, 2.0))
        R, t = scene.body2cam[:3, :3], scene.body2cam[:3, 3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
        assert 1.5 <= t[2] <= 2.0
        u, v = paper_rig.left.project(t[None])[0]
        assert 0.1 * w < u < 0.9 * w and 0.1 * h < v < 0.9 * h


def test_a_rendered_scene_is_both_views_at_the_rigs_size(paper_rig):
    rng = np.random.default_rng(2)
    render = render_scene(random_scene(rng, paper_rig), paper_rig, rng)
    w, h = paper_rig.size
    assert render.left.shape == render.right.shape == (h, w, 3) and render.left.dtype == np.uint8
    assert render.left.std() > 1.0  # something drawn
