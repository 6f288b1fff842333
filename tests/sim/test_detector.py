"""The detector error model and self-occlusion."""

import numpy as np
import pytest

from f2f_track.sim.detector import DetectorModel, self_occlusion
from f2f_track.sim.poses import canonical_body2cam

UV = np.column_stack([np.linspace(100, 500, 6), np.linspace(100, 400, 6)])


def _many(model, n=4000, visible=None, seed=0):
    rng = np.random.default_rng(seed)
    vis = np.ones(6, bool) if visible is None else visible
    return np.stack([model.detect(UV, vis, rng, 640) for _ in range(n)])


def test_gaussian_error_and_likelihoods():
    d = _many(DetectorModel(sigma_px=5.0, outlier_rate=0, swap_rate=0, dropout_rate=0))
    err = d[..., :2] - UV
    assert abs(err.std() - 5.0) < 0.1 and abs(err.mean()) < 0.1
    assert (d[..., 2] > 0.75 * np.exp(-2)).all() and (d[..., 2] <= 1).all()  # visible: above any cut-off near 0.05
    big = np.linalg.norm(err, axis=-1) > 12
    assert d[..., 2][big].mean() < d[..., 2][~big].mean()  # likelihood falls with the error


def test_rates_of_outliers_dropouts_and_swaps():
    model = DetectorModel(sigma_px=2.0, outlier_rate=0.1, swap_rate=0.2, dropout_rate=0.05)
    d = _many(model)
    assert abs((d[..., 2] < 0.05).mean() - 0.05) < 0.01
    far = np.linalg.norm(d[..., :2] - UV, axis=-1) > 30
    assert 0.1 < far.mean() < 0.2  # outliers, plus swapped pairs (30 px < their distance)
    swapped = np.linalg.norm(d[:, 2, :2] - UV[3], axis=-1) < 10
    assert 0.07 < swapped.mean() < 0.13  # half the swaps hit the shoulders


def test_occluded_keypoints_answer_far_off_with_low_likelihood():
    vis = np.ones(6, bool)
    vis[2] = False
    d = _many(DetectorModel(outlier_rate=0, swap_rate=0, dropout_rate=0), visible=vis)
    assert d[:, 2, 2].max() <= 0.15 and (d[:, 2, 2] > 0.05).mean() > 0.5
    assert np.linalg.norm(d[:, 2, :2] - UV[2], axis=-1).mean() > 30


def test_nan_pixels_stay_nan():
    uv = UV.copy()
    uv[1] = np.nan
    d = DetectorModel().detect(uv, np.ones(6, bool), np.random.default_rng(0), 640)
    assert np.isnan(d[1]).all() and not np.isnan(d[[0, 2, 3, 4, 5]]).any()


@pytest.mark.parametrize(
    ("pose", "hidden"),
    [
        ("upright_facing", []),
        ("upright_away", [0]),
        ("side_on", [2, 4]),
        ("inverted_facing", []),
        ("prone_facing", []),
        ("prone_away", []),
    ],
)
def test_self_occlusion(pose, hidden):
    vis = self_occlusion(canonical_body2cam(pose, 2.0), DetectorModel())
    assert np.flatnonzero(~vis).tolist() == hidden
