"""How fast real bodies move against the tracker's motion and shape priors, and against our scenarios.

For each BVH take (placed upright, facing the camera, through ``f2f_track.sim.mocap``) and each
of the project's own scenarios, from the ground truth alone:

- ``q_rot``: the body frame's angular acceleration density, rad/s^2/sqrt(Hz), under the white
  acceleration model of the tracker's constant-velocity prior (``body_rot_accel_rad_per_s2``):
  the change of mean angular velocity between consecutive frames has variance
  ``q^2 (dt1 + dt2) / 3`` per axis;
- ``nose_1s``: the nose bridge's motion relative to the neck in the body frame over one second,
  per axis, divided by sqrt(1 s) (``head_drift_m_per_sqrt_s``'s units);
- ``torso_2s``: the same for the five torso keypoints over two seconds (a shape epoch;
  ``torso_drift_m_per_sqrt_s``), their mean; ``torso_std``: their spread about their mean;
- ``head_m`` and ``head_std``: the distance from the neck to the nose bridge, its mean and its
  spread over the take (a rigid head keeps it however the head turns); ``nose_std``: the nose
  bridge's spread about its mean in the body frame, per axis, their mean.

    python scripts/motion_stats.py [BVH ...] [--rig calib/paper_640x480.yaml]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from f2f_track.geometry.body import invert_transform
from f2f_track.geometry.se3 import log_twist
from f2f_track.io import load_rig
from f2f_track.io.bvh import read_bvh
from f2f_track.keypoints import N_KEYPOINTS, NECK, NOSE_BRIDGE
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.mocap import mocap_scenario, take_keypoints
from f2f_track.sim.scenarios import SCENARIOS, make_scenario


def rot_accel_density(body2cam: np.ndarray, t_s: np.ndarray) -> float:
    """``q_rot`` (see the module) of a body-frame trajectory (N, 4, 4), mean over the axes."""
    pairs = zip(body2cam[:-1], body2cam[1:], t_s[:-1], t_s[1:], strict=True)
    twists = np.array([log_twist(invert_transform(a) @ b)[3:] / (tb - ta) for a, b, ta, tb in pairs])
    change = np.diff(twists, axis=0)
    dt = float(np.median(np.diff(t_s)))
    return float(np.sqrt(np.mean(change**2) * 3.0 / (2.0 * dt)))


def drift(points: np.ndarray, t_s: np.ndarray, lag_s: float) -> float:
    """RMS per-axis change of ``points`` (N, 3) over ``lag_s``, divided by sqrt(lag_s)."""
    lag = max(1, int(round(lag_s / float(np.median(np.diff(t_s))))))
    d = points[lag:] - points[:-lag]
    return float(np.sqrt(np.mean(d**2)) / np.sqrt(lag_s))


def stats(scenario) -> dict[str, float]:
    S = np.asarray(scenario.shape_body)  # (N, 6, 3): each frame's keypoints in its body frame
    t = scenario.t_s
    head = np.linalg.norm(S[:, NOSE_BRIDGE] - S[:, NECK], axis=1)
    return {
        "q_rot": rot_accel_density(scenario.body2cam, t),
        "nose_1s": drift(S[:, NOSE_BRIDGE] - S[:, NECK], t, 1.0),
        "torso_2s": float(np.mean([drift(S[:, k], t, 2.0) for k in range(1, N_KEYPOINTS)])),
        "torso_std": float(S[:, 1:].std(axis=0).mean()),
        "head_m": float(head.mean()),
        "head_std": float(head.std()),
        "nose_std": float(S[:, NOSE_BRIDGE].std(axis=0).mean()),
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bvh", nargs="*", type=Path, help="motion-capture takes")
    ap.add_argument("--rig", default="calib/paper_640x480.yaml")
    ap.add_argument("--duration-s", type=float, default=30.0)
    args = ap.parse_args(argv)
    rig = load_rig(args.rig)
    detector = DetectorModel(sigma_px=2.0)  # the detections are not used, only the truth
    rows = [(p.stem, stats(mocap_scenario(take_keypoints(read_bvh(p)), rig, "upright_facing", detector, 1,
                                          args.duration_s))) for p in args.bvh]  # fmt: skip
    rows += [(f"scenario {name}", stats(make_scenario(name, rig, detector, seed=1))) for name in SCENARIOS]
    print(f"{'':32s} {'q_rot':>11s} {'nose_1s':>8s} {'torso_2s':>9s} {'torso_std':>9s} {'head_m':>7s} "
          f"{'head_std':>8s} {'nose_std':>8s}")  # fmt: skip
    print(f"{'':32s} {'rad/s2/rtHz':>11s} {'m/rt(s)':>8s} {'m/rt(s)':>9s} {'m':>9s} {'m':>7s} {'m':>8s} {'m':>8s}")
    for name, s in rows:
        print(f"{name[:32]:32s} {s['q_rot']:11.2f} {s['nose_1s']:8.3f} {s['torso_2s']:9.3f} {s['torso_std']:9.3f} "
              f"{s['head_m']:7.3f} {s['head_std']:8.4f} {s['nose_std']:8.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
