"""The data-only bound of the motion-capture bench: what the data alone allow."""

import numpy as np
import pytest

from f2f_track.anthropometry import mean_shape
from f2f_track.app.bench import data_only_shape
from f2f_track.body import transform_points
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


def _metrics(status, dt=0.1):
    from f2f_track.app.evaluation import FrameMetrics

    n = len(status)
    nan = np.full(n, np.nan)
    return FrameMetrics("tracker", 100.0 + dt * np.arange(n), nan, nan, nan, np.array(status, dtype=object),
                        np.full(n, 1e-3))  # fmt: skip


def test_unavailable_seconds_per_status_after_the_first_second():
    from f2f_track.app.evaluation import summarize, unavailable_s

    status = ["initializing"] * 10 + ["tracking"] * 5 + ["lost"] * 3 + ["initializing"] * 2 + ["coasting"] * 4
    m = _metrics(status)
    got = unavailable_s(m)
    assert got.keys() == {"lost", "initializing"}  # the first second's initialisation left out, coasting available
    np.testing.assert_allclose([got["lost"], got["initializing"]], [0.3, 0.2])
    s = summarize(m)
    assert s.availability == pytest.approx(1.0 - 5 / s.frames)  # the same frames as the availability


def test_the_mocap_report_names_why_a_run_was_unavailable(capsys):
    from f2f_track.app.bench import MocapRow
    from f2f_track.app.cli import _print_unavailable
    from f2f_track.app.evaluation import summarize

    low = summarize(_metrics(["tracking"] * 15 + ["lost"] * 3 + ["initializing"] * 2))
    full = summarize(_metrics(["tracking"] * 20))
    rows = [MocapRow("take_a", "side_on", 2.0, (low,), 1.0, {}, 1.0, {"lost": 0.3, "initializing": 0.2},
                     {"initializations": 2, "lost": 1, "mirror_flips": 0, "mirror_flips_refused": 0}),
            MocapRow("take_b", "side_on", 2.0, (full,), 1.0, {}, 1.0, {}, {"initializations": 1})]  # fmt: skip
    _print_unavailable(rows)
    out = capsys.readouterr().out
    assert "in 1 of 2 runs" in out
    assert "take_a" in out and "lost 0.3 s, initializing 0.2 s" in out and "2 init, 1 lost, 0/0 flips" in out
    assert "take_b" not in out
