"""Keypoint order, detection checks and bodypart mappings."""

import numpy as np
import pytest

from f2f_track import COCO17_MAP, KEYPOINTS, BodypartMap, KeypointError
from f2f_track.keypoints import COCO17_NAMES, check_detections, detected_mask


def test_order_is_the_published_one():
    assert KEYPOINTS == ("nose_bridge", "neck", "left_shoulder", "right_shoulder", "left_hip", "right_hip")


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (np.zeros((5, 3)), r"shape \(6, 3\).*\(5, 3\)"),
        (np.zeros((6, 2)), r"\(6, 2\)"),
        ("abc", "expected numbers"),
    ],
)
def test_bad_shape_is_rejected(value, match):
    with pytest.raises(KeypointError, match=match):
        check_detections(value, "left")


def test_inf_names_its_index():
    a = np.zeros((6, 3))
    a[3, 1] = np.inf
    with pytest.raises(ValueError, match=r"right\[3, 1\] \(right_shoulder\) is inf"):
        check_detections(a, "right")


@pytest.mark.parametrize("lik", [-0.01, 1.5])
def test_likelihood_outside_unit_interval_names_its_index(lik):
    a = np.zeros((6, 3))
    a[4, 2] = lik
    with pytest.raises(ValueError, match=r"left\[4, 2\] \(left_hip\): likelihood"):
        check_detections(a, "left")


def test_check_copies_and_keeps_nan_rows():
    a = np.ones((6, 3))
    a[2] = np.nan
    out = check_detections(a)
    out[0, 0] = 99
    assert a[0, 0] == 1 and np.isnan(out[2]).all()


def test_detected_mask_applies_cutoff_and_nan():
    a = np.ones((6, 3))
    a[1, 2] = 0.04
    a[5, 0] = np.nan
    assert detected_mask(a, 0.05).tolist() == [True, False, True, True, True, False]


def test_coco_mapping_midpoints_and_min_likelihood():
    coco = np.zeros((17, 3))
    coco[:, 2] = 0.9
    coco[1] = (100, 50, 0.8)  # left eye
    coco[2] = (120, 54, 0.6)  # right eye
    coco[5] = (150, 200, 0.7)  # left shoulder
    coco[6] = (70, 210, 0.95)
    coco[11], coco[12] = (140, 400, 0.5), (80, 405, 0.4)
    out = COCO17_MAP.apply(coco)
    np.testing.assert_allclose(out[0], (110, 52, 0.6))
    np.testing.assert_allclose(out[1], (110, 205, 0.7))
    np.testing.assert_allclose(out[2:], [(150, 200, 0.7), (70, 210, 0.95), (140, 400, 0.5), (80, 405, 0.4)])


def test_coco_keypoint_missing_when_any_part_is():
    coco = np.ones((17, 3)) * 0.5
    coco[2] = np.nan
    out = COCO17_MAP.apply(coco)
    assert np.isnan(out[0]).all() and not np.isnan(out[1:]).any()


def test_unmapped_keypoints_are_not_detected():
    m = BodypartMap({"snout": "nose_bridge"}, names=["snout", "tail"])
    out = m.apply([[1, 2, 0.9], [3, 4, 0.9]])
    assert out[0].tolist() == [1, 2, 0.9] and np.isnan(out[1:]).all()


def test_mapping_errors_name_the_part():
    with pytest.raises(KeypointError, match="'elbow' is not among"):
        BodypartMap({"elbow": "neck"}, names=COCO17_NAMES)
    with pytest.raises(KeypointError, match="maps to 'tail'"):
        BodypartMap({"nose": "tail"}, names=COCO17_NAMES)
    with pytest.raises(KeypointError, match=r"expected shape \(17, 3\)"):
        COCO17_MAP.apply(np.zeros((6, 3)))


def test_a_likelihood_at_the_cutoff_is_detected_and_errors_name_the_array():
    det = np.column_stack([np.zeros((6, 2)), np.full(6, 0.05)])
    assert detected_mask(det, 0.05).all()
    bad = det.copy()
    bad[3, 2] = 1.5
    with pytest.raises(KeypointError, match=r"^detections\[3, 2\]"):
        check_detections(bad)


def test_a_part_may_feed_several_keypoints_by_list_or_tuple_and_nothing_else():
    names = ["a", "b", "c"]
    for targets in (["left_shoulder", "neck"], ("left_shoulder", "neck")):
        m = BodypartMap({"a": targets, "b": "right_shoulder"}, names=names)
        out = m.apply([[10, 20, 0.9], [30, 40, 0.8], [0, 0, 1.0]])
        assert out[KEYPOINTS.index("left_shoulder")].tolist() == [10.0, 20.0, 0.9]
        assert out[KEYPOINTS.index("neck")].tolist() == [10.0, 20.0, 0.9]
    for targets in (5, [1, 2], {"neck"}, ["neck", 3]):
        with pytest.raises(KeypointError, match="expected a keypoint name or a list"):
            BodypartMap({"a": targets}, names=names)


def test_mapped_detections_are_checked_and_named_as_mapped():
    m = BodypartMap({"a": "neck"}, names=["a"])
    with pytest.raises(KeypointError, match=r"^mapped\[1, 2\]"):
        m.apply([[1, 2, 1.5]])
    out = m.apply([[1, 2, 1]])  # integers, as some detectors give them
    assert out.dtype == np.float64 and np.isnan(out[0]).all() and out[1].tolist() == [1.0, 2.0, 1.0]
