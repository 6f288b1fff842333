"""The block fixed-lag smoother: what it keeps, that marginalising is exact on a linear problem,
and that only block boundaries re-eliminate the window."""

import gtsam
import numpy as np
import pytest

from f2f_track.graph import noise
from f2f_track.graph.smoother import BlockFixedLagSmoother

RATE_HZ = 15.0
X = gtsam.symbol_shorthand.X


def _random_walk(rng, n: int):
    """A 3-D random walk observed with noise: linear-Gaussian, so marginalising is exact."""
    truth = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)
    return truth, truth + rng.normal(0, 0.2, (n, 3))


def _frame_factors(i: int, z: np.ndarray) -> gtsam.NonlinearFactorGraph:
    g = gtsam.NonlinearFactorGraph()
    g.add(gtsam.PriorFactorPoint3(X(i), z, noise.isotropic(3, 0.2)))
    if i:
        g.add(gtsam.BetweenFactorPoint3(X(i - 1), X(i), np.zeros(3), noise.isotropic(3, 0.05)))
    return g


def _run(smoother, z, on_update=None):
    for i in range(len(z)):
        values = gtsam.Values()
        values.insert(X(i), z[i])
        t = i / RATE_HZ
        smoother.update(_frame_factors(i, z[i]), values, {X(i): t}, t)
        if on_update is not None:
            on_update(i, t)


def test_keeps_every_variable_at_least_the_lag_and_at_most_two_blocks_more(rng):
    lag_s, block_s = 1.0, 0.5
    sm = BlockFixedLagSmoother(lag_s, block_s, 0.01)
    _, z = _random_walk(rng, 150)
    ages = []

    def check(i, t):
        kept = [j for j in range(i + 1) if sm.isam.valueExists(X(j))]
        assert kept == list(range(kept[0], i + 1))  # a contiguous window ending now
        assert t - kept[0] / RATE_HZ < lag_s + 2 * block_s
        for j in range(kept[0]):
            assert t - j / RATE_HZ > lag_s  # what left had been kept at least the lag
        ages.append(t - kept[0] / RATE_HZ)

    _run(sm, z, check)
    assert sm.marginalized > 100
    assert max(ages) > lag_s + block_s  # the window does grow between blocks
    assert len(sm) == len([j for j in range(150) if sm.isam.valueExists(X(j))])


def test_marginalising_is_exact_on_a_linear_problem(rng):
    """The latest estimate equals the batch solution over every factor so far."""
    sm = BlockFixedLagSmoother(0.5, 0.25, 0.01)
    _, z = _random_walk(rng, 90)
    batch_graph, batch_values = gtsam.NonlinearFactorGraph(), gtsam.Values()

    def check(i, t):
        batch_graph.push_back(_frame_factors(i, z[i]))
        batch_values.insert(X(i), z[i])
        if i % 10 == 9:
            batch = gtsam.GaussNewtonOptimizer(batch_graph, batch_values).optimize()
            np.testing.assert_allclose(sm.point3(X(i)), batch.atPoint3(X(i)), atol=1e-9)

    _run(sm, z, check)
    assert sm.marginalized > 50


def test_only_block_boundaries_re_eliminate_the_window(rng):
    sm = BlockFixedLagSmoother(1.0, 0.5, 0.01)
    _, z = _random_walk(rng, 120)
    light, leaving = [], []
    marginalized = [0]

    def check(i, t):
        n = sm.last_result.getVariablesReeliminated()
        left = sm.marginalized - marginalized[0]
        marginalized[0] = sm.marginalized
        if left:
            leaving.append((n, len(sm) + left))
        elif sm.block_start(t) == sm.block_start(t - 1 / RATE_HZ):
            light.append((n, len(sm)))

    _run(sm, z, check)
    assert max(size for _, size in light) >= 20
    assert max(n for n, _ in light[5:]) <= 4  # the new variable and the top of the tree, at any window size
    assert len(leaving) >= 5
    assert all(n == size for n, size in leaving)  # the whole window, once per block


def test_rejects_non_positive_spans():
    with pytest.raises(ValueError, match="positive"):
        BlockFixedLagSmoother(0.0, 0.5, 0.01)


@pytest.mark.parametrize(("lag_s", "block_s"), [(1.0, 0.0), (1.0, -0.5), (-1.0, 0.5), (np.nan, 0.5)])
def test_rejects_a_non_positive_lag_or_block(lag_s, block_s):
    with pytest.raises(ValueError, match="positive"):
        BlockFixedLagSmoother(lag_s, block_s, 0.01)


def test_marginalised_factors_free_their_slots(rng):
    """Over a long run the smoother holds about the window's factors, not every factor ever added."""
    sm = BlockFixedLagSmoother(1.0, 0.5, 0.01)
    _, z = _random_walk(rng, 300)
    _run(sm, z)
    slots = sm.isam.getFactorsUnsafe().size()
    assert sm.marginalized > 250 and slots < 3 * 2 * len(sm)  # two factors per variable, some spare


def _turning_chain(n):
    """Poses turning along a curve, their positions seen and their relative motions known: the
    headings follow only through the rotations, nonlinear, so a start far off needs relinearising."""
    return [gtsam.Pose2(0.2 * i, 1.0 + 0.1 * np.sin(i / 5), 0.05 * i) for i in range(n)]


def test_block_boundaries_relinearise_what_moved_past_the_threshold(rng):
    """relinearizeSkip is never: only the first update of a block relinearises, and then every
    variable whose update exceeds the threshold, so a start far off converges."""
    P = gtsam.symbol_shorthand.P
    sm = BlockFixedLagSmoother(5.0, 0.5, 0.01)
    truth = _turning_chain(30)
    relinearised_at = []
    for i, x in enumerate(truth):
        g = gtsam.NonlinearFactorGraph()
        g.add(gtsam.PriorFactorPose2(P(i), x, noise.diagonal([0.01, 0.01, 10.0])))  # position seen, heading not
        if i:
            g.add(gtsam.BetweenFactorPose2(P(i - 1), P(i), truth[i - 1].between(x), noise.diagonal([0.01] * 3)))
        values = gtsam.Values()
        values.insert(P(i), gtsam.Pose2(x.x() + 0.6, x.y() - 0.5, x.theta() + 0.3))  # far off
        t = i / RATE_HZ
        new_block = i == 0 or sm.block_start(t) != sm.block_start((i - 1) / RATE_HZ)
        sm.update(g, values, {P(i): t}, t)
        if sm.last_result.getVariablesRelinearized():
            relinearised_at.append((i, bool(new_block)))
    assert relinearised_at and all(new for _, new in relinearised_at)
    est = sm.estimate()
    err = max(np.hypot(est.atPose2(P(i)).x() - x.x(), est.atPose2(P(i)).y() - x.y()) for i, x in enumerate(truth[:20]))
    assert err < 1e-3


def test_leaving_variables_are_eliminated_first_whatever_else_they_touch(rng):
    """A variable tied to every frame (as the diver's shape is) and frames that leave: with the
    leaving frames first in the ordering, they are leaves and leave without error, every block."""
    L = gtsam.symbol_shorthand.L
    sm = BlockFixedLagSmoother(0.5, 0.25, 0.01)
    truth, z = _random_walk(rng, 150)
    for i in range(len(z)):
        g = _frame_factors(i, z[i])
        values = gtsam.Values()
        values.insert(X(i), z[i])
        if i == 0:
            values.insert(L(0), np.zeros(3))
            g.add(gtsam.PriorFactorPoint3(L(0), np.zeros(3), noise.isotropic(3, 1.0)))
        g.add(gtsam.BetweenFactorPoint3(X(i), L(0), -truth[i], noise.isotropic(3, 0.5)))
        t = i / RATE_HZ
        sm.update(g, values, {X(i): t, L(0): t}, t)
    assert sm.marginalized >= 130 and L(0) in sm.stamps
