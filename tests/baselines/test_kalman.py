"""The filterpy baseline: statuses, accuracy against the per-frame method, bad frames."""

import numpy as np
import pytest

from f2f_track import per_frame_setpoint
from f2f_track.anthropometry import mean_shape
from f2f_track.baselines.kalman import KalmanBaseline, KalmanConfig
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.metrics import summed_setpoint_error_px
from f2f_track.sim.frames import add_pixel_noise, project_stereo, sway_sequence
from f2f_track.sim.poses import canonical_body2cam


@pytest.fixture(scope="module")
def sequence():
    return sway_sequence(mean_shape(), canonical_body2cam("upright_facing", 2.5), 12.0, 15.0)


def _run(rig, seq, sigma_px, rng, drop=lambda t: False):
    kb = KalmanBaseline(rig, sigma_px=sigma_px)
    out = []
    for t, P in zip(seq.t_s, seq.P_cam, strict=True):
        left, right = (add_pixel_noise(d, rng, sigma_px) for d in project_stereo(rig, P))
        if drop(t):
            left[:] = np.nan
        out.append((kb.update(t, left, right), per_frame_setpoint(rig, left, right)))
    return kb, out


def test_filtering_beats_per_frame(paper_rig, sequence, rng):
    truth = setpoint(mean_shape(), paper_rig.left, 2.0).px
    _, out = _run(paper_rig, sequence, 2.0, rng)
    kf = [summed_setpoint_error_px(k.setpoint_px, truth) for (k, _), t in zip(out, sequence.t_s, strict=True) if t > 1]
    pf = [summed_setpoint_error_px(p.setpoint_px, truth) for (_, p), t in zip(out, sequence.t_s, strict=True) if t > 1]
    assert np.median(kf) < 0.5 * np.median(pf)
    assert all(k.status == "tracking" for k, _ in out)


def test_noise_free_tracks_the_truth(paper_rig, sequence, rng):
    truth = setpoint(mean_shape(), paper_rig.left, 2.0).px
    _, out = _run(paper_rig, sequence, 0.0, rng)
    errs = [summed_setpoint_error_px(k.setpoint_px, truth) for k, _ in out]
    assert max(errs) < 2.0  # the constant-velocity model lags a little behind the sway


def test_coasting_then_lost_then_restart(paper_rig, sequence, rng):
    kb, out = _run(paper_rig, sequence, 1.0, rng, drop=lambda t: 3.0 <= t < 6.0)
    status = {round(t, 3): (k.status if k is not None else None) for (k, _), t in zip(out, sequence.t_s, strict=True)}
    t = sequence.t_s
    assert status[round(t[t >= 3.0][0], 3)] == "coasting"
    assert "lost" in [status[round(x, 3)] for x in t[(t > 4.5) & (t < 6.0)]]
    assert status[round(t[t >= 6.0][0], 3)] == "tracking"
    assert status[round(t[-1], 3)] == "tracking"


def test_bad_frames_are_rejected_and_counted(paper_rig):
    kb = KalmanBaseline(paper_rig)
    left, right = project_stereo(paper_rig, setpoint(mean_shape(), paper_rig.left, 2.5).P_cam)
    assert kb.update(0.0, left, right) is not None
    bad = left.copy()
    bad[0, 0] = np.inf
    assert kb.update(0.1, bad, right) is None
    assert kb.update(0.0, left, right) is None  # repeats the last accepted timestamp
    est = kb.update(0.2, left, right)
    assert est is not None and est.status == "tracking" and np.isfinite(est.setpoint_px).all()
    assert kb.gate.rejected == {"bad detections": 1, "timestamp too close": 1}


def test_config_overrides_and_validation(paper_rig):
    assert KalmanBaseline(paper_rig, standoff_m=1.5).config.standoff_m == 1.5
    with pytest.raises(ValueError, match="standoff_m"):
        KalmanBaseline(paper_rig, standoff_m=0.0)
    with pytest.raises(TypeError):
        KalmanBaseline(paper_rig, standoff=2.0)


def test_huge_and_odd_timestamps_are_rejected_not_raised(paper_rig):
    kf = KalmanBaseline(paper_rig)
    good = np.column_stack([np.full((6, 2), 300.0), np.ones(6)])
    for t in (1e308, 10**400, float("nan"), "x"):
        assert kf.update(t, good, good) is None
    assert sum(kf.gate.rejected.values()) == 4


def test_the_kalman_depth_variance_is_the_stereo_formula(paper_rig):
    """Z = f B / d, so sigma_Z = Z^2 / (f B) sigma_d with sigma_d = sqrt(2) sigma_px."""
    kb = KalmanBaseline(paper_rig, KalmanConfig(sigma_px=2.0))
    rect = paper_rig.rectification
    Z = 3.0
    P = rect.R1.T @ np.array([0.0, 0.0, Z])  # on the rectified optical axis
    C = rect.R1 @ kb._measurement_cov(P) @ rect.R1.T
    sigma_z = Z**2 / (rect.f_px * rect.baseline_m) * np.sqrt(2.0) * 2.0
    assert np.sqrt(C[2, 2]) == pytest.approx(sigma_z, rel=1e-9)
    assert np.sqrt(C[0, 0]) == pytest.approx(Z * 2.0 / rect.f_px, rel=1e-9)  # lateral: Z sigma / f


def test_a_constant_velocity_target_is_coasted_at_v_dt(paper_rig):
    """For any constant velocity and frame interval: once the filters have followed the body,
    a frame without detections moves every keypoint (so the body frame) by v * dt."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from f2f_track.baselines.kalman import KalmanBaseline
    from f2f_track.geometry.body import transform_points

    speed = st.floats(-0.1, 0.1)  # the body stays in view over the run

    @settings(max_examples=25, deadline=None, derandomize=True)
    @given(st.tuples(speed, speed, speed), st.floats(1 / 30, 1 / 5))
    def check(v, dt):
        v = np.asarray(v)
        kf = KalmanBaseline(paper_rig, sigma_px=0.2)
        start = transform_points(canonical_body2cam("upright_facing", 3.0), mean_shape())
        est = None
        for j in range(30):
            est = kf.update(j * dt, *project_stereo(paper_rig, start + v * j * dt))
        nothing = np.full((6, 3), np.nan)
        for j in range(30, 33):
            before = est.body2cam[:3, 3]
            est = kf.update(j * dt, nothing, nothing)
            assert est.status == "coasting"
            np.testing.assert_allclose(est.body2cam[:3, 3] - before, v * dt, atol=2e-4 + 0.03 * np.abs(v).max() * dt)

    check()


def _body(rig, z=2.5):
    return setpoint(mean_shape(), rig.left, z).P_cam


def test_the_kalman_measurement_covariance_is_the_stereo_model_off_axis_and_close(paper_rig):
    """Rectified (x/z, y/z) have std sigma/f each and z std z^2 sqrt(2) sigma / (f B); mapped to
    X = (a z, b z, z) through its Jacobian [[z, 0, a], [0, z, b], [0, 0, 1]], for a point off the
    axis and closer than a metre."""
    kb = KalmanBaseline(paper_rig, KalmanConfig(sigma_px=3.0))
    rect = paper_rig.rectification
    f, B, s = rect.f_px, rect.baseline_m, 3.0
    for X_rect in (np.array([0.21, -0.17, 0.6]), np.array([-0.5, 0.4, 2.2])):
        a, b, z = X_rect[0] / X_rect[2], X_rect[1] / X_rect[2], X_rect[2]
        M = np.array([[z, 0, a], [0, z, b], [0, 0, 1.0]])
        C_rect = M @ np.diag([(s / f) ** 2, (s / f) ** 2, (z * z * s * np.sqrt(2) / (f * B)) ** 2]) @ M.T
        C = kb._measurement_cov(rect.R1.T @ X_rect)
        np.testing.assert_allclose(rect.R1 @ C @ rect.R1.T, C_rect, rtol=1e-9, atol=1e-15)


def test_a_new_filter_and_its_prediction_carry_the_configured_uncertainties(paper_rig):
    """A filter starts at the measurement, still, with the measurement's covariance and
    init_speed_sigma^2 on the velocity; a prediction over dt adds white-acceleration noise
    q = accel^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]] per axis."""
    kb = KalmanBaseline(paper_rig, init_speed_sigma_mps=0.7, accel_sigma_mps2=0.3)
    P = _body(paper_rig)
    kb.update(0.0, *project_stereo(paper_rig, P))
    kf = kb.filters[2]
    R = kb._measurement_cov(kf.x[:3])
    np.testing.assert_allclose(kf.P[3:, 3:], np.eye(3) * 0.49)
    np.testing.assert_allclose(kf.P[:3, :3], R, rtol=1e-6)
    dt = 0.25
    nothing = np.full((6, 3), np.nan)
    kb.update(dt, nothing, nothing)
    q = 0.09 * np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]])
    np.testing.assert_allclose(kf.P[3:, 3:], np.eye(3) * (0.49 + q[1, 1]), rtol=1e-9)
    np.testing.assert_allclose(np.diag(kf.P[:3, 3:]), 0.49 * dt + q[0, 1], rtol=1e-9)
    np.testing.assert_allclose(kf.P[:3, :3], R + np.eye(3) * (0.49 * dt**2 + q[0, 0]), rtol=1e-6)


def test_an_outlier_is_gated_and_the_other_keypoints_still_update(paper_rig):
    kb = KalmanBaseline(paper_rig, sigma_px=0.5)
    P = _body(paper_rig)
    for j in range(20):
        kb.update(j / 15, *project_stereo(paper_rig, P))
    before = np.array([kf.x[:3] for kf in kb.filters])
    moved = P + np.array([0.0, 0.0, 0.01])  # the body 1 cm farther
    moved[0] += [0.0, 0.3, 0.0]  # and the nose 30 cm off: an outlier
    est = kb.update(20 / 15, *project_stereo(paper_rig, moved))
    after = np.array([kf.x[:3] for kf in kb.filters])
    assert est.status == "tracking"
    assert np.abs(after[0] - before[0]).max() < 0.005  # the outlier was gated
    assert (after[1:, 2] - before[1:, 2] > 0.002).all()  # every other keypoint followed


def test_the_kalman_estimate_carries_every_field_of_its_points(paper_rig):
    kb = KalmanBaseline(paper_rig, standoff_m=1.5)
    P = _body(paper_rig)
    est = kb.update(0.0, *project_stereo(paper_rig, P))
    sp = setpoint(est.shape_body, paper_rig.left, 1.5)
    from f2f_track.geometry.body import body_frame, invert_transform, transform_points

    np.testing.assert_allclose(est.shape_body, transform_points(invert_transform(body_frame(P)), P), atol=1e-9)
    np.testing.assert_allclose(est.setpoint_norm, sp.norm, atol=1e-9)
    np.testing.assert_allclose(est.setpoint_depth_m, sp.depth_m, atol=1e-9)
    np.testing.assert_allclose(est.setpoint_px, sp.px, atol=1e-6)
    np.testing.assert_allclose(est.features_px, paper_rig.left.project(P), atol=1e-6)
    np.testing.assert_allclose(est.depth_m, P[:, 2], atol=1e-9)
    assert est.covariance is None


def test_the_kalman_likelihood_cutoff_is_the_configured_one(paper_rig):
    left, right = project_stereo(paper_rig, _body(paper_rig))
    left[:, 2] = 0.3
    assert KalmanBaseline(paper_rig).update(0.0, left, right) is not None
    kb = KalmanBaseline(paper_rig, pcutoff=0.5)
    assert kb.update(0.0, left, right) is None and all(kf is None for kf in kb.filters)


def test_lost_exactly_lost_after_s_without_a_measurement_then_a_fresh_start(paper_rig):
    kb = KalmanBaseline(paper_rig, lost_after_s=2.0)
    frame = project_stereo(paper_rig, _body(paper_rig))
    nothing = np.full((6, 3), np.nan)
    kb.update(0.0, *frame)
    kb.update(1.0, *frame)
    assert kb.update(2.5, nothing, nothing).status == "coasting"
    assert kb.update(3.0, nothing, nothing).status == "lost"  # 3.0 - 1.0 == 2.0: lost at the limit
    assert all(kf is None for kf in kb.filters)  # restarted
    assert kb.update(2.9, *frame) is None and kb.gate.rejected["timestamp jump"] == 1  # no running back
    assert kb.update(3.1, *frame).status == "tracking"


def test_after_a_clock_jump_the_clock_may_not_run_back(paper_rig):
    frame = project_stereo(paper_rig, _body(paper_rig))
    kb = KalmanBaseline(paper_rig)
    kb.update(0.0, *frame)
    assert kb.update(100.0, *frame) is None  # held back: a jump past max_jump_s
    assert kb.update(100.1, *frame) is not None and kb.gate.restarts == 1  # the clock really moved
    rejected = sum(kb.gate.rejected.values())
    assert kb.update(100.05, *frame) is None and sum(kb.gate.rejected.values()) == rejected + 1
