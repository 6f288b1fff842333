"""BVH: parsing, forward kinematics, units, and malformed files named by line.

Assumptions: BVH rotations in degrees, applied in the listed channel order (intrinsic: the
matrix product in that order); Y up; a child at parent + R_parent @ OFFSET; the root's position
from its channels alone.
"""

import numpy as np
import pytest

from f2f_track.errors import MotionCaptureError
from f2f_track.io.bvh import guess_metres_per_unit, parse_bvh, read_bvh

# a stick figure in cm, facing +Z: hips at 100 cm; frame 1 turns the root 90 deg about Y,
# frame 2 bends the left elbow
TINY = """HIERARCHY
ROOT Hips
{
\tOFFSET 5.0 99.0 3.0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 25 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tJOINT Neck
\t\t{
\t\t\tOFFSET 0 25 0
\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\tJOINT Head
\t\t\t{
\t\t\t\tOFFSET 0 10 0
\t\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\t\tEnd Site
\t\t\t\t{
\t\t\t\t\tOFFSET 0 10 0
\t\t\t\t}
\t\t\t}
\t\t}
\t\tJOINT LeftShoulder
\t\t{
\t\t\tOFFSET 3 20 0
\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\tJOINT LeftArm
\t\t\t{
\t\t\t\tOFFSET 15 0 0
\t\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\t\tJOINT LeftForeArm
\t\t\t\t{
\t\t\t\t\tOFFSET 28 0 0
\t\t\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\t\t\tEnd Site
\t\t\t\t\t{
\t\t\t\t\t\tOFFSET 25 0 0
\t\t\t\t\t}
\t\t\t\t}
\t\t\t}
\t\t}
\t\tJOINT RightShoulder
\t\t{
\t\t\tOFFSET -3 20 0
\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\tJOINT RightArm
\t\t\t{
\t\t\t\tOFFSET -15 0 0
\t\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\t\tJOINT RightForeArm
\t\t\t\t{
\t\t\t\t\tOFFSET -28 0 0
\t\t\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\t\t\tEnd Site
\t\t\t\t\t{
\t\t\t\t\t\tOFFSET -25 0 0
\t\t\t\t\t}
\t\t\t\t}
\t\t\t}
\t\t}
\t}
\tJOINT LeftUpLeg
\t{
\t\tOFFSET 9 -5 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tJOINT LeftLeg
\t\t{
\t\t\tOFFSET 0 -42 0
\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\tJOINT LeftFoot
\t\t\t{
\t\t\t\tOFFSET 0 -41 0
\t\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\t\tEnd Site
\t\t\t\t{
\t\t\t\t\tOFFSET 0 0 10
\t\t\t\t}
\t\t\t}
\t\t}
\t}
\tJOINT RightUpLeg
\t{
\t\tOFFSET -9 -5 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tJOINT RightLeg
\t\t{
\t\t\tOFFSET 0 -42 0
\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0 -41 0
\t\t\t}
\t\t}
\t}
}
MOTION
Frames:\t3
Frame Time:\t0.0333333
"""
N_CHANNELS = 6 + 3 * 14


def _rows(*edits):
    rows = np.zeros((3, N_CHANNELS))
    rows[:, :3] = [5.0, 99.0, 3.0]
    rows[1, 5] = 90.0  # root Yrotation (the sixth channel)
    rows[2, 6 + 3 * 5] = 90.0  # LeftForeArm Zrotation
    for r, c, v in edits:
        rows[r, c] = v
    return "\n".join(" ".join(f"{x:g}" for x in row) for row in rows) + "\n"


def test_structure_and_forward_kinematics():
    m = parse_bvh(TINY + _rows())
    assert m.n_frames == 3 and m.frame_time_s == pytest.approx(0.0333333)
    assert [j.name for j in m.joints][:4] == ["Hips", "Spine", "Neck", "Head"]
    P = m.positions()
    neck, arm, fore = m.index("Neck"), m.index("LeftArm"), m.index("LeftForeArm")
    np.testing.assert_allclose(P[0, 0], [5.0, 99.0, 3.0])  # the root's channels, not OFFSET + channels
    np.testing.assert_allclose(P[0, neck], [5.0, 149.0, 3.0])
    np.testing.assert_allclose(P[0, arm], [5.0 + 18.0, 99.0 + 45.0, 3.0])
    # frame 1: 90 degrees about Y takes +X (the left arm) to -Z
    np.testing.assert_allclose(P[1, arm], [5.0, 144.0, 3.0 - 18.0], atol=1e-9)
    # frame 2: the elbow bent 90 degrees about Z: the forearm's end goes up, the elbow stays
    np.testing.assert_allclose(P[2, fore], P[0, fore])


def test_units_from_the_legs():
    m = parse_bvh(TINY + _rows())
    assert guess_metres_per_unit(m, "LeftUpLeg", "LeftLeg", "LeftFoot") == 0.01  # 83 cm of leg


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (TINY + _rows()[: _rows().rfind("\n", 0, -1) + 1], r"'Frames: 3' but 2 rows"),  # truncated motion
        (
            TINY.replace(
                "CHANNELS 3 Zrotation Xrotation Yrotation\n\t\tJOINT Neck",
                "CHANNELS 3 Zrotation Xrotation\n\t\tJOINT Neck",
            )
            + _rows(),
            r"line 9: CHANNELS says 3 but lists 2",
        ),
        (
            TINY.replace(
                "Zrotation Xrotation Yrotation\n\t\tJOINT Neck", "Zrotation Xrotation Wrotation\n\t\tJOINT Neck"
            )
            + _rows(),
            r"line 9: unknown channel 'Wrotation'",
        ),
        (TINY + _rows().replace("99 ", "99 1 ", 1), r"frame 0 needs 48 numbers, got 49"),
        (TINY + _rows().replace("99", "nan", 1), r"frame 0: not finite"),
        (TINY.replace("Frame Time:\t0.0333333", "Frame Time:\tfast") + _rows(), r"Frame Time"),
        (TINY.replace("HIERARCHY", "HIERARCHIES"), r"line 1: expected HIERARCHY"),
        (TINY.replace("OFFSET 0 25 0", "OFFSET 0 25", 1) + _rows(), r"line 8: OFFSET needs 3 numbers"),
    ],
)
def test_malformed_files_name_the_line(text, match):
    with pytest.raises(MotionCaptureError, match=match):
        parse_bvh(text, "take.bvh")


def test_an_unreadable_file_is_named(tmp_path):
    with pytest.raises(MotionCaptureError, match="nosuch.bvh"):
        read_bvh(tmp_path / "nosuch.bvh")
    bad = tmp_path / "bad.bvh"
    bad.write_bytes(b"\xff\xfe HIERARCHY")
    with pytest.raises(MotionCaptureError, match="bad.bvh"):
        read_bvh(bad)
