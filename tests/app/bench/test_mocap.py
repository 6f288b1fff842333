"""The data-only bound of the motion-capture bench: what the data alone allow."""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.app.bench import data_only_shape
from f2f_track.geometry.body import transform_points
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam


def _frames(rig, shape, n=20):
    rng = np.random.default_rng(3)
    T, L, R = [], [], []
    for j in range(n):
        body2cam = canonical_body2cam("upright_facing", 2.5)
        body2cam[:3, :3] = axis_rotation(1, 0.3 * np.sin(j / 3.0)) @ body2cam[:3, :3]
        body2cam[:3, 3] += rng.normal(0.0, 0.05, 3)
        left, right = project_stereo(rig, transform_points(body2cam, shape))
        T.append(body2cam)
        L.append(left)
        R.append(right)
    return np.array(T), np.array(L), np.array(R)


def test_noise_free_data_give_the_true_shape(paper_rig):
    shape = mean_shape()
    T, left, right = _frames(paper_rig, shape)
    np.testing.assert_allclose(data_only_shape(paper_rig, left, right, T), shape, atol=1e-6)


def test_a_keypoint_never_seen_stays_unknown(paper_rig):
    shape = mean_shape()
    T, left, right = _frames(paper_rig, shape)
    left[:, 2] = np.nan  # the left shoulder hidden in every frame
    got = data_only_shape(paper_rig, left, right, T)
    assert np.isnan(got[2]).all() and np.isfinite(np.delete(got, 2, axis=0)).all()


def _row(sigma, trk, floor, data, per_frame, shape, availability=1.0, median=None, data_shape=None):
    from f2f_track.app.bench import MocapRow
    from f2f_track.app.evaluation import Summary

    def summary(method, err):
        return Summary(method, 100, availability if method == "tracker" else 1.0, err, 0.0, err, 0.0, 0.0, 0.0, 0.0)

    def dims(values):
        return {} if values is None else dict(zip(("shoulder_width", "hip_width", "torso_length",
                                                   "neck_to_nose_bridge"), values, strict=True))  # fmt: skip

    return MocapRow("take", "upright_facing", sigma, (summary("tracker", trk), summary("kalman", 99.0),
                                                      summary("per-frame", per_frame)), floor, dims(shape), data,
                    shape_median_rel_err=dims(median), data_shape_rel_err=dims(data_shape))  # fmt: skip


def test_the_mocap_verdicts_count_each_figure():
    from f2f_track.app.bench import mocap_verdicts

    rows = [
        _row(2.0, 15.0, 10.0, 9.0, 160.0, (0.04, -0.04, 0.0, 0.9)),  # on the floor; the head is not scored
        _row(2.0, 16.0, 10.0, 30.0, 100.0, (0.06, 0.0, 0.0, 0.0), availability=0.98),  # on the bound only
        _row(2.0, 50.0, 10.0, 20.0, 400.0, (np.nan, 0.0, 0.0, 0.0)),  # neither; no shape is not within
        _row(10.0, 20.0, 10.0, 50.0, 199.0, (0.09, 0.09, -0.09, 0.5)),  # 2x at 10 px, 10 %; pf just short
    ]
    two, ten = mocap_verdicts(rows)
    assert (two["sigma_px"], two["runs"], ten["runs"]) == (2.0, 3, 1)
    assert (two["within_floor"], two["data_within_floor"], two["within_bound"]) == (1, 1, 2)
    assert (two["per_frame_10x"], two["shape_within"], two["available_99"]) == (1, 1, 2)
    assert two["median_trk_over_floor"] == pytest.approx(1.6)
    assert two["median_per_frame_over_trk"] == pytest.approx(8.0)  # of 160 / 15, 100 / 16, 400 / 50
    assert (ten["within_floor"], ten["within_bound"], ten["per_frame_10x"], ten["shape_within"]) == (1, 1, 0, 1)


def test_a_turning_head_is_scored_against_its_own_length_not_its_mean_shapes():
    from f2f_track.app.bench import take_dimensions
    from f2f_track.geometry.se3 import so3_exp

    base = mean_shape()
    frames = []
    for a in np.linspace(-0.6, 0.6, 41):  # the head nods about the neck
        S = base.copy()
        S[0] = base[1] + so3_exp(np.array([a, 0.0, 0.0])) @ (base[0] - base[1])
        frames.append(S)
    frames = np.array(frames)
    got = take_dimensions(frames)
    length = np.linalg.norm(base[0] - base[1])
    assert got[3] == pytest.approx(length)
    assert np.linalg.norm(frames.mean(axis=0)[0] - base[1]) < 0.97 * length  # what the mean shape would give
    np.testing.assert_allclose(got[:3], take_dimensions(base[None])[:3])


def test_the_learned_shape_is_also_scored_as_its_median_where_the_data_show_it():
    from f2f_track.app.bench import mocap_verdicts

    rows = [  # last estimate off by articulation, the median right; the data right on all three
        _row(2.0, 1.0, 1.0, 1.0, 9.0, (0.08, 0.0, 0.0, 0.0), median=(0.01, 0.0, 0.0, 0.0), data_shape=(0.0,) * 4),
        # hips a depth (side-on): the data miss them, and so does the median; the rest within
        _row(2.0, 1.0, 1.0, 1.0, 9.0, (0.0, 0.3, 0.0, 0.0), median=(0.02, 0.3, 0.0, 0.0),
             data_shape=(0.0, 0.6, 0.0, 0.0)),
        # the data right, the median not: a miss everywhere
        _row(2.0, 1.0, 1.0, 1.0, 9.0, (0.0, 0.0, 0.0, 0.0), median=(0.0, 0.0, 0.07, 0.0), data_shape=(0.0,) * 4),
    ]  # fmt: skip
    (v,) = mocap_verdicts(rows)
    assert (v["shape_within"], v["shape_median_within"]) == (1, 1)
    assert (v["data_shape_within"], v["shape_median_within_shown"]) == (2, 2)
