"""COCO keypoint labels and the detector scores computed from them."""

from __future__ import annotations

import numpy as np
import pytest

from f2f_track.app.detector_eval import PersonResult, clear_people, score
from f2f_track.io.labels import read_coco_keypoints
from tests.coco_labels import coco_file, coco_person


def test_scores_count_correct_keypoints_swaps_and_the_likelihood_table(tmp_path):
    people = read_coco_keypoints(coco_file(tmp_path, [coco_person(), coco_person(box=(400, 50, 100, 200))]))
    exact = np.column_stack([people[0].truth_px, np.full(6, 0.95)])
    swapped = exact.copy()
    swapped[[2, 3]] = swapped[[3, 2]]  # shoulders swapped, each 40 px (0.4 torso) off
    swapped[:, 2] = 0.3
    results = [PersonResult(people[0], exact, 0.01, True), PersonResult(people[1], swapped, 0.03, True)]
    s = score(results, pcutoff=0.5)
    assert s.people == 2 and s.keypoints == 12
    assert s.pck == pytest.approx(6 / 12)  # the second person's keypoints are all below the cut-off
    assert s.detected_rate == pytest.approx(0.5)
    assert s.swap_pairs == 2 and s.swap_rate == 0.0  # pairs count only where both are reported
    s = score(results, pcutoff=0.1)
    assert s.swap_pairs == 4 and s.swap_rate == pytest.approx(0.25)
    assert s.pck == pytest.approx(10 / 12) and s.ms_per_crop == pytest.approx(20.0)
    rows = {row[0]: row for row in s.likelihood_table}
    assert rows[0.2][2] == 6 and rows[0.2][3] == pytest.approx(4 / 6)
    assert rows[0.9][2] == 6 and rows[0.9][3] == 1.0


def test_swaps_of_pairs_too_close_to_tell_apart_are_counted_on_their_own(tmp_path):
    wide, side_on = coco_person(lsx=130.0, rsx=70.0), coco_person(lsx=104.0, rsx=96.0, box=(400, 50, 100, 200))
    people = read_coco_keypoints(coco_file(tmp_path, [wide, side_on]))  # shoulders 0.6 and 0.08 torso apart
    results = []
    for p in people:
        d = np.column_stack([p.truth_px, np.full(6, 0.9)])
        d[[2, 3]] = d[[3, 2]]  # both persons' shoulders swapped, hips right
        results.append(PersonResult(p, d, 0.01, True))
    s = score(results, pcutoff=0.5)
    assert s.swap_pairs == 4 and s.swap_rate == pytest.approx(2 / 4)
    # apart (> 0.4 torso): the wide shoulders only (hips are 0.3 torso apart, side-on shoulders 0.08)
    assert s.swap_pairs_apart == 1 and s.swap_rate_apart == 1.0


def test_a_person_covered_by_another_is_not_clear(tmp_path):
    people = read_coco_keypoints(coco_file(tmp_path, [coco_person(), coco_person(box=(60, 50, 100, 200)),
                                                  coco_person(box=(400, 50, 100, 200))]))  # fmt: skip
    assert clear_people(people) == [False, False, True]
