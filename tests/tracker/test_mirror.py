"""The mirror test: the mirror turn keeps the image and reverses the depths; the evidence backs
the true turn over its mirror; the bounded ratio.

Assumptions: left optical frame x right, y down, z forward; body frame of docs/conventions.md;
a template in the body frame (the ANSUR II mean shape).
"""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.geometry.stereo import triangulate
from f2f_track.metrics import rotation_error_deg
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam
from f2f_track.tracker.mirror import (
    MirrorTest,
    MirrorThresholds,
    facing_deviation_rad,
    mirror_evidence,
    mirror_rotation,
    template_from_shape,
)

SHAPE = mean_shape()


def _turned(pose: str, axis: int, deg: float, distance_m: float = 3.5) -> np.ndarray:
    T = canonical_body2cam(pose, distance_m)
    T[:3, :3] = axis_rotation(axis, np.radians(deg)) @ T[:3, :3]
    return T


@pytest.mark.parametrize(("axis", "deg"), [(1, 35.0), (1, -20.0), (0, 25.0)])
def test_the_mirror_of_a_turn_is_the_opposite_turn(axis, deg):
    T = _turned("upright_facing", axis, deg)
    R_mirror = mirror_rotation(T[:3, :3], T[:3, 3])
    assert np.linalg.det(R_mirror) == pytest.approx(1.0)
    assert rotation_error_deg(R_mirror, _turned("upright_facing", axis, -deg)[:3, :3]) < 1e-6
    facing = canonical_body2cam("upright_facing", 3.5)
    np.testing.assert_allclose(mirror_rotation(facing[:3, :3], facing[:3, 3]), facing[:3, :3], atol=1e-12)


def test_points_in_the_chest_plane_keep_their_image_and_swap_their_depths():
    T = _turned("upright_facing", 1, 35.0)
    c = T[:3, 3]
    lateral = np.array([0.2, 0.0, 0.0])  # a point on the shoulder line, body frame
    P, P_m = c + T[:3, :3] @ lateral, c + mirror_rotation(T[:3, :3], c) @ lateral
    assert P[0] == pytest.approx(P_m[0]) and P[1] == pytest.approx(P_m[1])
    assert P[2] - c[2] == pytest.approx(-(P_m[2] - c[2]))


def _evidence(rig, T_truth, T_estimate, sigma_px, seed, frames=15, body=SHAPE, template=SHAPE, refit=0):
    rng = np.random.default_rng(seed)
    P = T_truth[:3, 3] + body @ T_truth[:3, :3].T
    left, right = project_stereo(rig, P)
    total = 0.0
    for _ in range(frames):
        ln, rn = left.copy(), right.copy()
        ln[:, :2] += rng.normal(0, sigma_px, (6, 2))
        rn[:, :2] += rng.normal(0, sigma_px, (6, 2))
        pts = triangulate(rig, ln, rn)
        sigma = np.full(6, sigma_px * rig.rectification.f_px / rig.left.K[0, 0])
        total += mirror_evidence(T_estimate, template, rig.rectification, pts.uv_rect_left, pts.uv_rect_right, sigma,
                                 np.full(6, 0.02), refit)  # fmt: skip
    return total


@pytest.mark.parametrize("refit", [0, 3])
@pytest.mark.parametrize("seed", [0, 1])
def test_a_second_of_10px_detections_backs_the_true_turn(paper_rig, seed, refit):
    T = _turned("upright_facing", 1, 35.0)
    T_mirror = T.copy()
    T_mirror[:3, :3] = mirror_rotation(T[:3, :3], T[:3, 3])
    assert _evidence(paper_rig, T, T, 10.0, seed, refit=refit) > 6.0
    assert _evidence(paper_rig, T, T_mirror, 10.0, seed, refit=refit) < -6.0


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize(("pose", "axis", "deg"), [("upright_facing", 1, 35.0), ("prone_facing", 0, 20.0)])
def test_fitted_hypotheses_score_an_estimate_a_little_off_in_the_true_turn_as_the_true_turn(paper_rig, seed, pose,
                                                                                          axis, deg):  # fmt: skip
    """The estimate is fitted to the data and its mirror is not: each fitted to the frame first
    (a generalised likelihood ratio), an estimate 4 + 4 degrees and 12 cm off the truth, in the
    true turn, scores at least 70 % of what the truth itself scores; unfitted, it scored 20 % of
    it (prone) or backed the mirror (-88 against +353 over 15 frames at 2 px, turned 35 degrees)."""
    T = _turned(pose, axis, deg, 2.5)
    off = T.copy()
    off[:3, :3] = axis_rotation(2, np.radians(4.0)) @ axis_rotation(axis, np.radians(4.0)) @ T[:3, :3]
    off[:3, 3] += [0.05, -0.04, 0.1]
    exact = _evidence(paper_rig, T, T, 2.0, seed, refit=3)
    assert exact > 100.0
    assert _evidence(paper_rig, T, off, 2.0, seed, refit=3) > 0.7 * exact


def test_the_bounded_ratio_turns_within_a_bound_and_says_ambiguous_only_when_it_matters():
    test = MirrorTest(MirrorThresholds(tau_s=3.0, ambiguous_below=3.0, flip_below=-6.0, bound=20.0))
    for k in range(100):
        test.add(k * 0.1, 5.0)
    assert test.log_ratio == 20.0
    T = _turned("upright_facing", 1, 35.0)
    assert not test.ambiguous(T)
    for k in range(100, 106):
        test.add(k * 0.1, -5.0)
    assert test.mirrored  # 26 against after 20 for: turned within six frames
    test = MirrorTest()
    assert test.ambiguous(T) and not test.ambiguous(canonical_body2cam("upright_facing", 3.5))
    assert facing_deviation_rad(T) == pytest.approx(np.radians(35.0))


def test_the_ratio_is_held_to_what_the_images_can_show_near_facing():
    """Near facing the two turns part little: the ratio is held within bound * (dev / 30 deg)^2,
    so an estimate passing there does not carry the confidence it had far from facing."""
    s = MirrorThresholds(bound=20.0, full_bound_deviation_rad=np.radians(30.0))
    test = MirrorTest(s)
    test.add(0.0, 50.0, np.radians(60.0))
    assert test.log_ratio == 20.0
    test.add(0.0, 0.0, np.radians(15.0))
    assert test.log_ratio == pytest.approx(5.0)
    test.add(0.0, -50.0, np.radians(10.0))
    assert test.log_ratio == pytest.approx(-20.0 / 9.0)
    test.add(0.0, -50.0)  # no deviation given: the whole bound
    assert test.log_ratio == -20.0
    flat = MirrorTest(MirrorThresholds(full_bound_deviation_rad=0.0))
    flat.add(0.0, 50.0, np.radians(1.0))
    assert flat.log_ratio == 20.0


def _real_proportions() -> np.ndarray:
    """A body unlike the survey's mean: hip joints 0.17 m apart, the neck joint 0.1 m above the
    shoulders (what motion-capture skeletons give)."""
    S = SHAPE.copy()
    S[4:, 0] *= 0.17 / (S[5, 0] - S[4, 0])
    S[1, 1] -= 0.1
    return S


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize(("pose", "axis", "deg"), [("upright_facing", 1, 35.0), ("upright_away", 0, 20.0),
                                                   ("prone_facing", 0, 20.0)])  # fmt: skip
def test_the_estimates_own_proportions_with_anatomical_depths_back_the_true_turn_of_a_real_body(paper_rig, seed, pose,
                                                                                          axis, deg):  # fmt: skip
    body = _real_proportions()
    template = template_from_shape(body, SHAPE)
    np.testing.assert_allclose(template[1:, :2], body[1:, :2])  # the body's own chest-plane geometry
    np.testing.assert_allclose(template[:, 2] - template[1, 2], SHAPE[:, 2] - SHAPE[1, 2])  # depths: anatomy
    assert template[0, 1] == body[0, 1] and template[0, 0] == pytest.approx(body[1, 0] + SHAPE[0, 0] - SHAPE[1, 0])
    T = _turned(pose, axis, deg, 2.5)
    T_mirror = T.copy()
    T_mirror[:3, :3] = mirror_rotation(T[:3, :3], T[:3, 3])
    assert _evidence(paper_rig, T, T, 2.0, seed, body=body, template=template) > 6.0
    assert _evidence(paper_rig, T, T_mirror, 2.0, seed, body=body, template=template) < -6.0
