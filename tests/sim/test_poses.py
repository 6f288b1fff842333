"""The canonical diver poses: rotations, each with its head and chest where its name says.

Assumptions: left optical frame x right, y down, z forward; body y toward the hips, z out of the chest.
"""

import numpy as np
import pytest

from f2f_track.sim.poses import CANONICAL_POSES, axis_rotation, canonical_body2cam


@pytest.mark.parametrize("name", list(CANONICAL_POSES))
def test_each_pose_is_a_rotation_whose_chest_faces_as_named(name):
    R = CANONICAL_POSES[name]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    chest_to_camera = -R[:, 2] @ np.array([0.0, 0.0, 1.0])  # > 0: the chest faces the camera
    hips_away = R[:, 1] @ np.array([0.0, 0.0, 1.0])  # > 0: the hips further than the head
    if name.startswith(("upright", "inverted")):
        assert chest_to_camera == pytest.approx(1.0 if "facing" in name else -1.0)
        assert R[1, 1] == pytest.approx(1.0 if name.startswith("upright") else -1.0)  # body y: image down or up
    elif name.startswith("prone_"):
        assert R[1, 2] == pytest.approx(1.0 if name != "prone_oblique" else np.sqrt(0.5))  # chest down
        assert hips_away > 0.5 if name != "prone_away" else hips_away < -0.5  # head toward the camera or not
    else:
        assert R[0, 2] == pytest.approx(1.0)  # side on: the chest toward +x_cam


def test_a_pose_is_placed_on_the_optical_axis_and_unknown_ones_are_refused():
    T = canonical_body2cam("upright_facing", 3.0)
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.0, 3.0])
    with pytest.raises(ValueError, match="unknown pose 'sideways'"):
        canonical_body2cam("sideways", 2.0)


def test_an_axis_rotation_turns_by_the_right_hand_rule():
    np.testing.assert_allclose(axis_rotation(2, np.pi / 2) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(axis_rotation(0, np.pi / 2) @ [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], atol=1e-12)
