"""The image setpoint s*: the body turned to face the camera at the standoff, each keypoint at
its own depth, its anchor on the optical axis.

Assumptions: left optical frame x right, y down, z forward; raw pixels (docs/conventions.md).
"""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.body import (
    FACING_ROTATION,
    facing_body2cam,  # fmt: skip
)
from f2f_track.ibvs.setpoint import setpoint


def test_the_setpoint_keeps_each_keypoints_own_depth(paper_rig):
    shape = mean_shape()
    sp = setpoint(shape, paper_rig.left, 2.0)
    np.testing.assert_array_equal(sp.depth_m, sp.P_cam[:, 2])
    assert sp.depth_m.mean() == pytest.approx(2.0)  # the centroid at the standoff
    # facing the camera, the chest's normal (body +z) points back along the optical axis
    np.testing.assert_allclose(sp.depth_m - 2.0, -(shape[:, 2] - shape[:, 2].mean()), atol=1e-12)
    assert np.ptp(sp.depth_m) > 0.05


@pytest.mark.parametrize("anchor", ["centroid", "nose_bridge"])
def test_setpoint_places_anchor_on_axis(paper_rig, anchor):
    shape = mean_shape()
    sp = setpoint(shape, paper_rig.left, 2.0, anchor)
    on_axis = sp.P_cam.mean(axis=0) if anchor == "centroid" else sp.P_cam[0]
    np.testing.assert_allclose(on_axis, [0, 0, 2.0], atol=1e-12)
    np.testing.assert_allclose(sp.body2cam[:3, :3], FACING_ROTATION)
    # the body keeps its own scale: pairwise distances are the shape's
    d = lambda P: np.linalg.norm(P[:, None] - P[None], axis=2)  # noqa: E731
    np.testing.assert_allclose(d(sp.P_cam), d(shape), atol=1e-12)
    np.testing.assert_allclose(sp.norm, sp.P_cam[:, :2] / sp.P_cam[:, 2:], atol=1e-15)
    np.testing.assert_allclose(paper_rig.left.undistort(sp.px), sp.norm, atol=1e-12)
    # left shoulder appears on the image's right when the diver faces the camera
    assert sp.px[2, 0] > sp.px[3, 0] and sp.px[0, 1] < sp.px[4, 1]


@pytest.mark.parametrize("standoff_m", [0.0, -1.0, np.nan, 0.05])
def test_setpoint_rejects_bad_standoff(standoff_m):
    with pytest.raises(ValueError, match="standoff_m"):
        facing_body2cam(mean_shape(), standoff_m)


@pytest.mark.parametrize("anchor", ["centroid", "nose_bridge"])
def test_the_held_setpoint_keeps_the_turn_and_puts_the_anchor_where_the_facing_one_does(paper_rig, anchor):
    from f2f_track.geometry.se3 import so3_exp
    from f2f_track.ibvs.setpoint import held_setpoint
    from f2f_track.keypoints import NOSE_BRIDGE

    shape = mean_shape()
    R = so3_exp([0.1, 0.6, -0.05]) @ FACING_ROTATION  # turned 35 degrees from facing
    held = held_setpoint(shape, R, paper_rig.left, 2.0, anchor)
    anchor_point = held.P_cam.mean(axis=0) if anchor == "centroid" else held.P_cam[NOSE_BRIDGE]
    np.testing.assert_allclose(anchor_point, [0.0, 0.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(held.body2cam[:3, :3], R, atol=1e-12)
    np.testing.assert_allclose(held.P_cam, shape @ R.T + held.body2cam[:3, 3], atol=1e-12)
    facing = held_setpoint(shape, FACING_ROTATION, paper_rig.left, 2.0, anchor)  # held facing = the setpoint
    np.testing.assert_allclose(facing.px, setpoint(shape, paper_rig.left, 2.0, anchor).px, atol=1e-9)


def test_the_held_setpoint_is_a_rigid_pose_and_holds_close_standoffs(paper_rig):
    """The held body2cam is 4x4 with a last row (0, 0, 0, 1); a standoff under a metre that keeps
    the body in front of the camera is accepted; one that puts a keypoint behind it is refused."""
    from f2f_track import GeometryError
    from f2f_track.anthropometry import mean_shape
    from f2f_track.geometry.body import body_frame, invert_transform, transform_points
    from f2f_track.geometry.se3 import so3_exp
    from f2f_track.ibvs.setpoint import held_setpoint

    S = mean_shape()
    S = transform_points(invert_transform(body_frame(S)), S)
    R = so3_exp([1.4, 0.1, 0.05])  # pitched 80 degrees: the torso along the optical axis
    sp = held_setpoint(S, R, paper_rig.left, 0.6)
    assert sp.body2cam.shape == (4, 4)
    np.testing.assert_array_equal(sp.body2cam[3], [0, 0, 0, 1])
    np.testing.assert_allclose(sp.body2cam[:3, :3], R, atol=0)
    assert (sp.depth_m < 1.0).any() and (sp.depth_m > 0).all()
    with pytest.raises(GeometryError, match="behind the camera"):
        held_setpoint(S, R, paper_rig.left, 0.3)  # the facing body would fit at 0.3 m
