"""The rig as the factor graph sees it (the rectified views' poses and calibration) and the
pixel noise models.

Assumptions: conventions of docs/conventions.md (left optical frame, rectified pixels for the
factors, likelihood-weighted pixel noise sigma / likelihood**power).
"""

import numpy as np
import pytest

from f2f_track.tracker.config import NoiseConfig
from f2f_track.tracker.geometry import PixelNoise


def test_a_detections_sigma_grows_with_the_square_root_of_one_over_its_likelihood():
    pn = PixelNoise(NoiseConfig(sigma_px=2.0, likelihood_power=0.5, pcutoff=0.05), px_scale=1.5)
    assert pn.sigma_rect(1.0) == pytest.approx(3.0)
    assert pn.sigma_rect(0.25) == pytest.approx(6.0)  # 1/sqrt(0.25) = 2, not 1/0.25 = 4
    assert pn.sigma_rect(0.01) == pytest.approx(3.0 / np.sqrt(0.05))  # held at the cut-off


def test_the_rectified_views_poses_project_a_point_where_the_rig_rectifies_its_pixels(strong_rig):
    """Through ``K_mono`` from ``rectL_in_camL`` and ``rectR_in_camL``, a point in the left optical
    frame lands on the rectified pixels the rig gives its raw projections (a rig with a rectifying
    rotation of about 6 degrees, so neither pose is the identity)."""
    import gtsam

    from f2f_track.geometry.stereo import triangulate
    from f2f_track.sim.frames import project_stereo
    from f2f_track.tracker.geometry import RectifiedGeometry

    geo = RectifiedGeometry(strong_rig)
    P = np.array([[0.1, -0.2, 2.5], [-0.3, 0.1, 3.0], [0.0, 0.0, 2.0], [0.2, 0.3, 2.2], [-0.1, -0.1, 2.8],
                  [0.05, 0.25, 3.5]])  # fmt: skip
    pts = triangulate(strong_rig, *project_stereo(strong_rig, P))
    for sensor, uv in ((geo.rectL_in_camL, pts.uv_rect_left), (geo.rectR_in_camL, pts.uv_rect_right)):
        cam = gtsam.PinholeCameraCal3_S2(sensor, geo.K_mono)
        np.testing.assert_allclose([cam.project(p) for p in P], uv, atol=1e-6)
    assert not geo.rectL_in_camL.equals(gtsam.Pose3(), 1e-3)
    assert geo.f_raw_px == strong_rig.left.K[0, 0] and geo.px_scale == pytest.approx(
        geo.f_rect_px / np.mean([strong_rig.left.K[0, 0], strong_rig.right.K[0, 0]]))


def test_a_models_noise_is_kept_per_likelihood_and_kind():
    pn = PixelNoise(NoiseConfig(sigma_px=2.0, robust_kernel="none"), px_scale=1.0)
    assert pn.model("stereo", 0.9) is pn.model("stereo", 0.9001)  # one model per likelihood to 0.001
    assert pn.model("stereo", 0.9).dim() == 3 and pn.model("mono", 0.9).dim() == 2
    np.testing.assert_allclose(pn.model("mono", 0.25).sigmas(), 4.0)


def test_values_of_takes_what_a_graph_involves_by_the_keys_type():
    import gtsam

    from f2f_track.graph import keys, noise
    from f2f_track.tracker.geometry import values_of

    graph = gtsam.NonlinearFactorGraph()
    graph.add(gtsam.PriorFactorPose3(keys.pose(0), gtsam.Pose3(), noise.isotropic(6, 1.0)))
    graph.add(gtsam.PriorFactorPoint3(keys.head(0), np.zeros(3), noise.isotropic(3, 1.0)))
    graph.add(gtsam.PriorFactorVector(keys.scale(0), np.array([0.5]), noise.isotropic(1, 1.0)))
    values = gtsam.Values()
    values.insert(keys.pose(0), gtsam.Pose3())
    values.insert(keys.head(0), np.ones(3))
    values.insert(keys.scale(0), np.array([0.5]))
    values.insert(keys.pose(1), gtsam.Pose3())  # not in the graph
    out = values_of(graph, values)
    assert set(out.keys()) == {keys.pose(0), keys.head(0), keys.scale(0)}
    np.testing.assert_array_equal(out.atPoint3(keys.head(0)), np.ones(3))
