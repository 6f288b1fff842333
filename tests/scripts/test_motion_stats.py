"""scripts/motion_stats.py: the figures docs/experiments.md quotes for real and simulated motion."""

import importlib.util

import numpy as np

from f2f_track.geometry.se3 import so3_exp

from ..conftest import REPO

_spec = importlib.util.spec_from_file_location("motion_stats", REPO / "scripts" / "motion_stats.py")
motion_stats = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(motion_stats)


def _white_acceleration_turn(q: float, rate_hz: float = 15.0, n: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    """A body frame turning under white angular acceleration of density q (rad/s^2/sqrt(Hz))."""
    rng = np.random.default_rng(3)
    dt = 1.0 / rate_hz
    w = np.zeros(3)
    R = np.eye(3)
    out = []
    for _ in range(n):
        w = w + rng.normal(0.0, q * np.sqrt(dt), 3)
        R = R @ so3_exp(w * dt)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, [0.0, 0.0, 3.0]
        out.append(T)
    return np.array(out), np.arange(n) * dt


def test_angular_acceleration_density_is_recovered():
    for q in (0.1, 1.0):
        T, t = _white_acceleration_turn(q)
        # each interval's mean rate changes by the acceleration of about one frame: variance q^2 dt,
        # the estimator's model 2 q^2 dt / 3 (the continuous-time mean rates): a known 1.22 ratio
        assert abs(motion_stats.rot_accel_density(T, t) / (q * np.sqrt(1.5)) - 1.0) < 0.1


def test_drift_of_a_random_walk_is_its_diffusion():
    rng = np.random.default_rng(4)
    t = np.arange(4000) / 15.0
    P = np.cumsum(rng.normal(0.0, 0.02 / np.sqrt(15.0), (t.size, 3)), axis=0)  # 0.02 m/sqrt(s) per axis
    assert abs(motion_stats.drift(P, t, 1.0) / 0.02 - 1.0) < 0.1
    assert motion_stats.drift(np.zeros((100, 3)), t[:100], 1.0) == 0.0


def test_a_head_that_turns_about_the_neck_keeps_its_length_and_a_stretching_one_does_not():
    from types import SimpleNamespace

    from f2f_track.anthropometry import mean_shape

    base = mean_shape()
    t = np.arange(300) / 15.0
    turning, stretching = [], []
    for tt in t:
        R = so3_exp(np.array([0.4 * np.sin(tt), 0.0, 0.0]))  # the head nods
        S = base.copy()
        S[0] = base[1] + R @ (base[0] - base[1])
        turning.append(S)
        S = base.copy()
        S[0] = base[1] + (1.0 + 0.1 * np.sin(tt)) * (base[0] - base[1])  # 10 % longer and shorter
        stretching.append(S)
    T = np.tile(np.eye(4), (t.size, 1, 1))
    length = np.linalg.norm(base[0] - base[1])
    turn = motion_stats.stats(SimpleNamespace(shape_body=np.array(turning), body2cam=T, t_s=t))
    stretch = motion_stats.stats(SimpleNamespace(shape_body=np.array(stretching), body2cam=T, t_s=t))
    assert abs(turn["head_m"] - length) < 1e-9 and turn["head_std"] < 1e-9 and turn["nose_std"] > 0.01
    assert stretch["head_std"] > 0.05 * length
