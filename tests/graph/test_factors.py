"""Custom factors: Jacobians against numerical derivatives, and the factors inside GTSAM.

Reference: central differences on the manifold (Pose3.retract, vector addition), as in gtsam's
own numericalDerivative.
"""

import gtsam
import numpy as np
import pytest

from f2f_track.graph import factors, noise
from f2f_track.graph.keys import landmark, pose, scale

H = 1e-6


def _numerical(fun, args, index):
    """d fun(*args) / d args[index] by central differences (Pose3: right retraction)."""
    x = args[index]
    dim = 6 if isinstance(x, gtsam.Pose3) else np.size(x)
    cols = []
    for j in range(dim):
        d = np.zeros(dim)
        d[j] = H
        plus, minus = list(args), list(args)
        if isinstance(x, gtsam.Pose3):
            plus[index], minus[index] = x.retract(d), x.retract(-d)
        else:
            plus[index], minus[index] = np.asarray(x) + d, np.asarray(x) - d
        cols.append((fun(*plus)[0] - fun(*minus)[0]) / (2 * H))
    return np.column_stack(cols)


def test_ratio_jacobians(rng):
    Li, Lj, s = rng.normal(size=3), rng.normal(size=3), np.array([0.52])
    fun = lambda a, b, c: factors.ratio_error(a, b, c[0], 0.77, 0.05)  # noqa: E731
    _, *J = fun(Li, Lj, s)
    for n in range(3):
        np.testing.assert_allclose(J[n], _numerical(fun, (Li, Lj, s), n), atol=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_second_difference_jacobians(seed):
    rng = np.random.default_rng(seed)
    args = tuple(gtsam.Pose3.Expmap(rng.normal(size=6)) for _ in range(3))
    fun = lambda x0, x1, x2: factors.second_difference_error(x0, x1, x2, 0.07, 0.09)  # noqa: E731
    _, *J = fun(*args)
    for n in range(3):
        np.testing.assert_allclose(J[n], _numerical(fun, args, n), atol=1e-7)


def test_second_difference_is_zero_on_a_constant_twist():
    X0, V = gtsam.Pose3.Expmap(np.array([0.1, -0.2, 0.3, 1.0, 2.0, -0.5])), np.array([0.2, 0.1, -0.3, 0.05, 0.0, 0.4])
    X1 = X0.compose(gtsam.Pose3.Expmap(V * 0.06))  # frames 60 ms then 90 ms apart: jitter, a drop
    X2 = X1.compose(gtsam.Pose3.Expmap(V * 0.09))
    r, *_ = factors.second_difference_error(X0, X1, X2, 0.06, 0.09)
    np.testing.assert_allclose(r, 0, atol=1e-12)
    r, *_ = factors.second_difference_error(X0, X1, X1.compose(gtsam.Pose3.Expmap(V * 0.12)), 0.06, 0.09)
    np.testing.assert_allclose(r, V * 0.12 / 0.09 - V, atol=1e-12)  # a faster second interval


def test_symmetry_jacobians(rng):
    P = [rng.normal(size=3) for _ in range(5)]
    fun = lambda *q: factors.symmetry_error(*q, 0.1, 0.02)  # noqa: E731
    _, J = fun(*P)
    for n in range(5):
        np.testing.assert_allclose(J[n], _numerical(fun, tuple(P), n), atol=1e-5)


def test_a_symmetric_torso_has_no_symmetry_residual_and_a_tilted_hip_line_has():
    neck, ls, rs = np.array([0, -0.14, 0.0]), np.array([-0.2, -0.12, -0.03]), np.array([0.2, -0.12, -0.03])
    lh, rh = np.array([-0.14, 0.38, -0.02]), np.array([0.14, 0.38, -0.02])
    r, _ = factors.symmetry_error(neck, ls, rs, lh, rh, 0.1, 0.02)
    np.testing.assert_allclose(r, 0.0, atol=1e-12)
    r, _ = factors.symmetry_error(neck, ls, rs, lh + [0, 0, 0.05], rh - [0, 0, 0.05], 0.1, 0.02)
    assert np.hypot(*r[:3][[0, 2]]) == pytest.approx(np.sin(np.arctan2(0.1, 0.28)) / 0.1, rel=0.05)


def test_the_linearised_symmetry_factor_is_the_exact_one_to_first_order(rng):
    keys_ = [landmark(0, k) for k in range(1, 6)]
    P = np.array([[0, -0.14, 0.0], [-0.2, -0.12, -0.03], [0.2, -0.12, -0.03], [-0.14, 0.38, -0.02],
                  [0.14, 0.38, -0.02]]) + rng.normal(0, 0.02, (5, 3))  # fmt: skip
    exact, held = factors.symmetry_factor(keys_, 0.1, 0.02), factors.symmetry_factor(keys_, 0.1, 0.02, at=P)
    values = gtsam.Values()
    for k, p in zip(keys_, P, strict=True):
        values.insert(k, p)
    assert held.error(values) == pytest.approx(exact.error(values), rel=1e-9)
    for k, p in zip(keys_, P + rng.normal(0, 0.002, (5, 3)), strict=True):  # what an epoch moves
        values.update(k, p)
    assert held.error(values) == pytest.approx(exact.error(values), rel=0.05)


def test_symmetry_gives_the_depths_the_images_cannot(rng):
    """Five torso points whose image-plane coordinates (x, y) are known to 1 mm and depths (z)
    to 0.3 m: with the symmetry factor the solved depths are left-right symmetric."""
    truth = np.array([[0, -0.14, 0.0], [-0.2, -0.12, -0.03], [0.2, -0.12, -0.03], [-0.14, 0.38, -0.02],
                      [0.14, 0.38, -0.02]])  # fmt: skip
    cov = np.diag([1e-6, 1e-6, 0.09])
    keys_ = [landmark(0, k) for k in range(1, 6)]
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
    start = truth + np.array([0, 0, 1]) * rng.normal(0, 0.1, (5, 1))
    for k, p, q in zip(keys_, truth, start, strict=True):
        graph.add(gtsam.PriorFactorPoint3(k, p + [0, 0, rng.normal(0, 0.1)], gtsam.noiseModel.Gaussian.Covariance(cov)))
        values.insert(k, q)
    free = gtsam.LevenbergMarquardtOptimizer(graph, values).optimize()
    graph.add(factors.symmetry_factor(keys_, 0.1, 0.02))
    sym = gtsam.LevenbergMarquardtOptimizer(graph, values).optimize()
    def asym(v):
        z = [v.atPoint3(k)[2] for k in keys_]
        return abs(z[1] - z[2]) + abs(z[3] - z[4])
    assert asym(sym) < 0.01 < asym(free)


def _graph_error_and_linearization(factor, values):
    graph = gtsam.NonlinearFactorGraph()
    graph.add(factor)
    return graph.error(values), graph.linearize(values)


def test_factors_inside_gtsam_agree_with_their_functions(rng):
    values = gtsam.Values()
    Li, Lj = rng.normal(size=3), rng.normal(size=3)
    values.insert(landmark(0, 2), Li)
    values.insert(landmark(0, 3), Lj)
    values.insert(scale(0), np.array([0.5]))
    f = factors.ratio_factor(landmark(0, 2), landmark(0, 3), scale(0), 0.77, 0.05)
    err, _ = _graph_error_and_linearization(f, values)
    r, *_ = factors.ratio_error(Li, Lj, 0.5, 0.77, 0.05)
    assert err == pytest.approx(0.5 * r[0] ** 2)


def test_second_difference_factor_is_the_residual_to_first_order(rng):
    """The LinearContainerFactor holds the residual linearised at the poses it was made with:
    exact there, second-order close nearby, and GTSAM re-linearises it correctly."""
    V = rng.normal(0, 0.3, 6)
    X = [gtsam.Pose3.Expmap(rng.normal(size=6))]
    for dt in (0.07, 0.06):
        X.append(X[-1].compose(gtsam.Pose3.Expmap(V * dt + rng.normal(0, 0.002, 6))))
    model = noise.twist_change(0.5, 0.3, np.eye(6), 0.07, 0.06)
    W = noise.twist_change_whitener(0.5, 0.3, np.eye(6), 0.07, 0.06)
    f = factors.second_difference_factor((pose(0), pose(1), pose(2)), tuple(X), (0.07, 0.06), W)
    whitened = lambda poses: model.whiten(factors.second_difference_error(*poses, 0.07, 0.06)[0])  # noqa: E731
    values = gtsam.Values()
    for k, x in enumerate(X):
        values.insert(pose(k), x)
    err, lin = _graph_error_and_linearization(f, values)
    assert err == pytest.approx(0.5 * float(whitened(X) @ whitened(X)), rel=1e-9)
    moved = [x.retract(rng.normal(0, 0.01, 6)) for x in X]  # 1 cm / 10 mrad: what smoothing moves
    for k, x in enumerate(moved):
        values.update(pose(k), x)
    err_moved, _ = _graph_error_and_linearization(f, values)
    exact = 0.5 * float(whitened(moved) @ whitened(moved))
    assert err_moved == pytest.approx(exact, rel=0.02)
    assert abs(err_moved - err) > 10 * abs(err_moved - exact)  # the motion is seen, to first order


def test_twist_change_whitener_is_the_noise_models(rng):
    """The closed-form whitener equals the Gaussian model's information, for a general adjoint."""
    X = gtsam.Pose3.Expmap(rng.normal(size=6))
    cov_model = noise.twist_change(0.5, 0.3, X.inverse().AdjointMap(), 0.07, 0.05)
    W = noise.twist_change_whitener(0.5, 0.3, X.AdjointMap(), 0.07, 0.05)
    info = cov_model.R().T @ cov_model.R()
    np.testing.assert_allclose(W.T @ W, info, rtol=1e-6, atol=1e-6 * np.abs(info).max())


def test_torso_scale_factor_ties_scale_to_the_torso():
    values = gtsam.Values()
    for k, p in enumerate([[0, -0.3, 0], [0, 0, 0], [-0.2, 0, 0], [0.2, 0, 0], [-0.14, 0.5, 0], [0.14, 0.5, 0]]):
        values.insert(landmark(0, k), np.array(p, float))
    values.insert(scale(0), np.array([0.4]))
    graph = gtsam.NonlinearFactorGraph()
    graph.add(factors.torso_scale_factor(landmark(0, 1), landmark(0, 4), landmark(0, 5), scale(0), 1.0, 0.01))
    graph.add(gtsam.PriorFactorPoint3(landmark(0, 1), np.zeros(3), noise.isotropic(3, 1e-6)))
    for k in (4, 5):
        graph.add(gtsam.PriorFactorPoint3(landmark(0, k), values.atPoint3(landmark(0, k)), noise.isotropic(3, 1e-6)))
    out = gtsam.LevenbergMarquardtOptimizer(graph, values).optimize()
    assert out.atVector(scale(0))[0] == pytest.approx(0.5, rel=1e-6)


@pytest.mark.parametrize("seed", [0, 1])
def test_second_difference_with_camera_motion_jacobians(seed):
    rng = np.random.default_rng(seed)
    args = tuple(gtsam.Pose3.Expmap(rng.normal(size=6)) for _ in range(3))
    D1, D2 = (gtsam.Pose3.Expmap(0.1 * rng.normal(size=6)) for _ in range(2))
    fun = lambda x0, x1, x2: factors.second_difference_error(x0, x1, x2, 0.07, 0.09, D1, D2)  # noqa: E731
    _, *J = fun(*args)
    for n in range(3):
        np.testing.assert_allclose(J[n], _numerical(fun, args, n), atol=1e-7)


def test_second_difference_is_zero_for_a_static_diver_and_a_moving_camera():
    """The camera moves by D each interval (cam2prevcam), the diver not at all: x(i) = x(i-1) D.
    Taken out, the residual is zero; left in, it is the change of the camera's twist."""
    X0 = gtsam.Pose3.Expmap(np.array([0.1, -0.2, 0.3, 1.0, 2.0, -0.5]))
    D1 = gtsam.Pose3.Expmap(np.array([0.0, 0.03, 0.0, 0.02, 0.0, 0.01]))
    D2 = gtsam.Pose3.Expmap(np.array([0.01, 0.05, 0.0, 0.03, -0.01, 0.02]))  # the camera turns faster
    X1, X2 = X0.compose(D1), X0.compose(D1).compose(D2)
    r, *_ = factors.second_difference_error(X0, X1, X2, 0.07, 0.07, D1, D2)
    np.testing.assert_allclose(r, 0, atol=1e-12)
    r, *_ = factors.second_difference_error(X0, X1, X2, 0.07, 0.07)
    assert np.linalg.norm(r) > 0.3


def test_whitener_with_motion_covariance_matches_the_summed_covariance(rng):
    Ad = gtsam.Pose3.Expmap(rng.normal(size=6)).AdjointMap()
    E1, E2 = (np.diag(rng.uniform(1e-6, 1e-4, 6)) for _ in range(2))
    W = noise.twist_change_whitener(0.5, 0.3, Ad, 0.07, 0.06, E1, E2)
    cov = (
        np.linalg.inv(Ad) @ np.diag([0.25] * 3 + [0.09] * 3) @ np.linalg.inv(Ad).T * 0.13 / 3
        + E1 / 0.07**2
        + E2 / 0.06**2
    )
    np.testing.assert_allclose(W.T @ W, np.linalg.inv(cov), rtol=1e-8)


def test_motion_whiteners_match_their_covariances(rng):
    Ad = gtsam.Pose3.Expmap(rng.normal(size=6)).AdjointMap()  # Ad(camL2model^-1)
    E1, E2 = (np.diag(rng.uniform(1e-6, 1e-4, 6)) for _ in range(2))
    W, W_slow = noise.motion_whiteners(0.25, 0.15, Ad, 0.07, 0.06, E1, E2, 0.05, 0.04)
    S = np.diag([0.25**2] * 3 + [0.15**2] * 3) * 0.13 / 3
    cov = Ad @ S @ Ad.T + E1 / 0.07**2 + E2 / 0.06**2
    slow = Ad @ np.diag([0.05**2] * 3 + [0.04**2] * 3) @ Ad.T + E2
    np.testing.assert_allclose(W.T @ W, np.linalg.inv(cov), rtol=1e-7)
    np.testing.assert_allclose(W_slow.T @ W_slow, np.linalg.inv(slow), rtol=1e-7)


def test_ratio_jacobians_at_a_bodys_distances(rng):
    """Keypoints a few decimetres apart (the torso's distances are all below a metre)."""
    Li = rng.normal(size=3)
    Lj = Li + np.array([0.12, -0.2, 0.05])
    s = np.array([0.52])
    fun = lambda a, b, c: factors.ratio_error(a, b, c[0], 0.45, 0.05)  # noqa: E731
    _, *J = fun(Li, Lj, s)
    for n in range(3):
        np.testing.assert_allclose(J[n], _numerical(fun, (Li, Lj, s), n), atol=1e-6)


def _factor_jacobians(factor, values, sizes):
    """The Jacobians of a factor's whitened error from GTSAM's linearisation, per key."""
    A, _ = factor.linearize(values).jacobian()
    return np.split(A, np.cumsum(sizes)[:-1], axis=1)


def _torso_values():
    values = gtsam.Values()
    pts = {1: [0.01, -0.3, 0.02], 4: [-0.14, 0.21, -0.03], 5: [0.15, 0.2, 0.04]}
    for k, p in pts.items():
        values.insert(landmark(0, k), np.array(p))
    values.insert(scale(0), np.array([0.47]))
    return values


def test_the_torso_scale_factor_has_the_jacobians_of_its_error():
    values = _torso_values()
    keys_ = [landmark(0, 1), landmark(0, 4), landmark(0, 5), scale(0)]
    f = factors.torso_scale_factor(*keys_, 1.05, 0.03)
    J = _factor_jacobians(f, values, [3, 3, 3, 1])

    def err(v):
        return f.unwhitenedError(v)

    for n, k in enumerate(keys_):
        dim = 1 if k == scale(0) else 3
        num = np.zeros((1, dim))
        for j in range(dim):
            plus, minus = gtsam.Values(values), gtsam.Values(values)
            d = np.zeros(dim)
            d[j] = H
            base = values.atVector(k) if dim == 1 else values.atPoint3(k)
            plus.update(k, base + d)
            minus.update(k, base - d)
            num[0, j] = (err(plus)[0] - err(minus)[0]) / (2 * H)
        np.testing.assert_allclose(J[n], num, atol=1e-6)


def test_each_factor_is_unit_noise_unless_given_a_kernel(rng):
    """The error of each factor is half its squared residual (unit noise); a ratio factor given
    a robust kernel uses it (a far residual costs less than its square)."""
    values = _torso_values()
    tk = [landmark(0, k) for k in (1, 2, 3, 4, 5)]
    for k, p in zip((2, 3), ([-0.2, -0.25, 0.0], [0.21, -0.26, 0.01]), strict=True):
        values.insert(landmark(0, k), np.array(p))
    r, _ = factors.symmetry_error(*(values.atPoint3(k) for k in tk), 0.1, 0.02)
    assert factors.symmetry_factor(tk, 0.1, 0.02).error(values) == pytest.approx(0.5 * r @ r)
    ts = factors.torso_scale_factor(landmark(0, 1), landmark(0, 4), landmark(0, 5), scale(0), 1.05, 0.03)
    assert ts.error(values) == pytest.approx(0.5 * ts.unwhitenedError(values)[0] ** 2)
    rf = factors.ratio_factor(landmark(0, 2), landmark(0, 3), scale(0), 2.0, 0.05)
    e = rf.unwhitenedError(values)[0]
    assert abs(e) > 10 and rf.error(values) == pytest.approx(0.5 * e**2)
    huber = noise.robust(noise.isotropic(1, 1.0), "huber", 1.345)
    robust = factors.ratio_factor(landmark(0, 2), landmark(0, 3), scale(0), 2.0, 0.05, huber)
    assert robust.error(values) == pytest.approx(1.345 * (abs(e) - 0.5 * 1.345), rel=1e-9)


def test_a_linearised_symmetry_factor_needs_a_point_for_each_key():
    tk = [landmark(0, k) for k in (1, 2, 3, 4, 5)]
    with pytest.raises(ValueError):
        factors.symmetry_factor(tk, 0.1, 0.02, at=np.zeros((4, 3)))


def test_the_relative_twist_takes_out_the_cameras_motion(rng):
    Xa = gtsam.Pose3.Expmap(rng.normal(size=6))
    M = gtsam.Pose3.Expmap(0.1 * rng.normal(size=6))
    D = gtsam.Pose3.Expmap(0.1 * rng.normal(size=6))
    np.testing.assert_allclose(factors.relative_twist(Xa, Xa.compose(M), None), gtsam.Pose3.Logmap(M), atol=1e-12)
    np.testing.assert_allclose(factors.relative_twist(Xa, Xa.compose(D), D), 0.0, atol=1e-12)
    np.testing.assert_allclose(factors.relative_twist(Xa, Xa.compose(M).compose(D), D), gtsam.Pose3.Logmap(M),
                               atol=1e-12)  # fmt: skip
    assert len(factors.second_difference_error(Xa, Xa, Xa, 0.1, 0.1)) == 4  # (r, J0, J1, J2)


def test_the_slow_diver_rows_are_the_second_intervals_motion_whitened(rng):
    """With ``slow_whiten`` the factor holds 12 rows: the second difference, and the second
    interval's own motion Log(X1^-1 X2 D2^-1) whitened, so its error is half the sum of both
    squared, exact at the linearisation point and to first order nearby."""
    V = rng.normal(0, 0.3, 6)
    X = [gtsam.Pose3.Expmap(rng.normal(size=6))]
    for dt in (0.07, 0.06):
        X.append(X[-1].compose(gtsam.Pose3.Expmap(V * dt + rng.normal(0, 0.002, 6))))
    D2 = gtsam.Pose3.Expmap(0.01 * rng.normal(size=6))
    W = noise.twist_change_whitener(0.5, 0.3, np.eye(6), 0.07, 0.06)
    W_slow = np.diag(1.0 / np.array([0.05] * 3 + [0.04] * 3))
    keys3 = (pose(0), pose(1), pose(2))
    f = factors.second_difference_factor(keys3, tuple(X), (0.07, 0.06), W, (None, D2), W_slow)

    def exact(poses):
        r = W @ factors.second_difference_error(*poses, 0.07, 0.06, None, D2)[0]
        m = W_slow @ factors.relative_twist(poses[1], poses[2], D2)
        return 0.5 * float(r @ r + m @ m)

    values = gtsam.Values()
    for k, x in zip(keys3, X, strict=True):
        values.insert(k, x)
    assert f.error(values) == pytest.approx(exact(X), rel=1e-9)
    assert f.linearize(values).rows() == 12
    moved = [x.retract(rng.normal(0, 0.01, 6)) for x in X]
    for k, x in zip(keys3, moved, strict=True):
        values.update(k, x)
    assert f.error(values) == pytest.approx(exact(moved), rel=0.02)
    assert abs(f.error(values) - exact(X)) > 10 * abs(f.error(values) - exact(moved))
