"""Tracker settings: grouped, every field checked at construction, flat names still taken."""

import math

import pytest

from f2f_track import Tracker, TrackerConfig
from f2f_track.tracker import IBVSConfig, NoiseConfig


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"anchor": "belly"}, "anchor"),
        ({"pcutoff": 0.0}, "pcutoff"),
        ({"pcutoff": 1.5}, "pcutoff"),
        ({"ibvs_dof": (True,) * 5}, "ibvs_dof"),
        ({"ibvs_dof": (1, 1, 1, 1, 1, 1)}, "ibvs_dof"),
        ({"ibvs_dof": (False,) * 6}, "ibvs_dof"),
        ({"sigma_px": math.nan}, "sigma_px"),
        ({"sigma_px": True}, "sigma_px"),
        ({"anthropometry_group": "children"}, "anthropometry_group"),
        ({"swap_ratio": 2.0}, "swap_ratio"),
        ({"mirror_flip_below": 5.0}, "flip_below"),
        ({"mirror_every": 0}, "every"),
        ({"mirror_every": True}, "every"),
        ({"mirror_refit_iterations": -1}, "refit_iterations"),
        ({"mirror_refit_iterations": True}, "refit_iterations"),
        ({"mirror_refit_iterations": 2.5}, "refit_iterations"),
        ({"mirror_refit_sigma_rad": 0.0}, "refit_sigma_rad"),
        ({"mirror_full_bound_deviation_rad": -0.1}, "full_bound_deviation_rad"),
        ({"init_iterations": 0}, "init_iterations"),
        ({"ibvs_interaction": "average"}, "ibvs_interaction"),
        ({"ratio_kernel": "student"}, "ratio_kernel"),
        ({"symmetry_sigma_rad": -0.1}, "symmetry_sigma_rad"),
        ({"symmetry_sigma_m": 0.0}, "symmetry_sigma"),
    ],
)
def test_bad_settings_are_errors_at_construction(overrides, match):
    with pytest.raises(ValueError, match=match):
        TrackerConfig.create(**overrides)


def test_flat_names_reach_their_groups(paper_rig):
    cfg = TrackerConfig.create(sigma_px=2.0, lag_s=1.0, mirror_tau_s=5.0, standoff_m=1.5)
    assert cfg.noise.sigma_px == 2.0 and cfg.smoother.lag_s == 1.0 and cfg.mirror.tau_s == 5.0
    assert cfg.ibvs.standoff_m == 1.5 and cfg.motion == TrackerConfig().motion
    tracker = Tracker(paper_rig, standoff_m=2.5, config=cfg, pcutoff=0.1)
    assert tracker.config.ibvs.standoff_m == 2.5 and tracker.config.noise.pcutoff == 0.1
    assert tracker.config.noise.sigma_px == 2.0  # the given config's, not the default
    assert "sigma_px" in TrackerConfig.fields() and "mirror_tau_s" in TrackerConfig.fields()
    with pytest.raises(TypeError, match="sigma"):
        Tracker(paper_rig, sigma=2.0)


def test_groups_are_checked_alone_and_typed():
    with pytest.raises(ValueError, match="robust_kernel"):
        NoiseConfig(robust_kernel="tukey")
    assert IBVSConfig(ibvs_dof=[True] * 6).ibvs_dof == (True,) * 6
    with pytest.raises(TypeError, match="noise"):
        TrackerConfig(noise=IBVSConfig())
