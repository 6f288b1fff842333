"""Motion capture to diver scenarios: joints by role, units, the T-pose frame, placement.

Assumptions: BVH Y up, the subject facing +Z at rest; our frames y down (docs/conventions.md);
keypoints in KEYPOINTS order.
"""


import numpy as np
import pytest

from f2f_track.errors import MotionCaptureError
from f2f_track.geometry.body import body_frame
from f2f_track.io.bvh import parse_bvh, read_bvh
from f2f_track.metrics import rotation_error_deg
from f2f_track.sim.mocap import JointMap, mocap_scenario, place_take, resolve_joints, take_keypoints
from f2f_track.sim.poses import CANONICAL_POSES

from ..conftest import SHARED_DATA
from ..io.test_bvh import TINY, _rows

MOCAP = SHARED_DATA / "mocap"


def test_joints_by_role_and_the_nose_in_the_head_frame():
    m = parse_bvh(TINY + _rows())
    roles = {k: m.joints[v].name for k, v in resolve_joints(m).items()}
    assert roles == {"left_shoulder": "LeftArm", "right_shoulder": "RightArm", "left_hip": "LeftUpLeg",
                     "right_hip": "RightUpLeg", "head": "Head", "neck": "Neck"}  # fmt: skip
    take = take_keypoints(m)
    P = take.P[0]  # frame 0, metres, y down: the neck 1.49 m up
    np.testing.assert_allclose(P[1], [0.05, -1.49, -0.03], atol=1e-9)
    np.testing.assert_allclose(P[0] - P[1] + [0, 0.10, 0], [0.0, -0.06, -0.09], atol=1e-9)  # nose 6 up, 9 forward
    with pytest.raises(MotionCaptureError, match="no joint 'Chin'"):
        resolve_joints(m, JointMap(head="Chin"))


STILL = ((1, 5, 0.0), (2, 6 + 3 * 5, 0.0))  # frames 1 and 2 as frame 0: a diver holding still


def test_a_synthetic_t_pose_frame_is_skipped():
    m = parse_bvh(TINY + _rows((0, 1, 180.0), *STILL))  # frame 0 0.8 m higher: 29 leg lengths a second
    take = take_keypoints(m)
    assert take.P.shape[0] == 2 and take.t_s[0] == 0.0
    assert take_keypoints(parse_bvh(TINY + _rows(*STILL))).P.shape[0] == 3


@pytest.mark.parametrize("pose", ["upright_facing", "upright_away", "prone_facing", "side_on"])
def test_placement_gives_the_pose_at_the_distance(pose):
    take = take_keypoints(parse_bvh(TINY + _rows(*STILL)))
    placed = place_take(take, pose, 2.5)
    T = body_frame(placed[0])
    assert rotation_error_deg(T[:3, :3], CANONICAL_POSES[pose]) < 1e-6  # a still take: frame 0 is its mean
    np.testing.assert_allclose(placed[0].mean(axis=0), [0.0, 0.0, 2.5], atol=1e-9)


@pytest.mark.skipif(not MOCAP.is_dir(), reason="../shared/data/mocap is not present")
def test_the_five_real_takes():
    expect = {  # file: (shoulder joint, neck joint, frames after the T-pose)
        "cmu_01_14": ("LeftArm", "Neck1", 2338),
        "cmu_14_14": ("LeftShoulder", "Neck", 4653),
        "accad_Female1_A04_Look": ("LeftArm", "Neck", 639),
        "accad_Female1_A11_CrawlForward": ("LeftArm", "Neck", 601),
        "accad_Female1_D4_RandomStuff": ("LeftArm", "Neck", 603),
    }
    for name, (shoulder, neck, frames) in expect.items():
        m = read_bvh(MOCAP / f"{name}.bvh")
        roles = resolve_joints(m)
        assert (m.joints[roles["left_shoulder"]].name, m.joints[roles["neck"]].name) == (shoulder, neck), name
        take = take_keypoints(m)
        assert take.P.shape[0] == frames, name
        sw = np.median(np.linalg.norm(take.P[:, 2] - take.P[:, 3], axis=1))
        assert 0.3 < sw < 0.45, name  # metres: the units were found
    a04 = take_keypoints(read_bvh(MOCAP / "accad_Female1_A04_Look.bvh"))
    hips_height = -0.5 * (a04.P[0, 4, 1] + a04.P[0, 5, 1])
    assert 0.85 < hips_height < 1.05  # the root OFFSET is not added to the root's channels (it would read 2 m)


@pytest.mark.skipif(not MOCAP.is_dir(), reason="../shared/data/mocap is not present")
def test_a_mocap_scenario_has_truth_and_detections(paper_rig):
    sc = mocap_scenario(MOCAP / "accad_Female1_A11_CrawlForward.bvh", paper_rig, "prone_facing", seed=1, duration_s=5.0)
    assert sc.name == "accad_Female1_A11_CrawlForward:prone_facing"
    assert sc.left.shape == (sc.t_s.size, 6, 3) and np.isfinite(sc.body2cam).all()
    assert np.isfinite(sc.left[:, :, 0]).mean() > 0.9
