"""Seeded scenarios with ground truth: a diver in front of a hovering robot's stereo camera.

The diver's torso is slightly non-rigid (the head nods and turns, the shoulders twist against
the hips); its motion is a station-keeping drift with sway, plus a yaw profile that makes the
scenario (facing, side-on, turning, approaching); frames come at a nominal rate with timestamp
jitter and dropped frames. Detections come from :class:`~f2f_track.sim.detector.DetectorModel`.
Ground truth is the published body frame of the true keypoints, so every method is scored
against the same definition it estimates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np

from f2f_track.anthropometry import segment_stats, shape_from_segments
from f2f_track.body import body_frame, invert_transform, transform_points
from f2f_track.keypoints import LEFT_SHOULDER, N_KEYPOINTS, NECK, NOSE_BRIDGE, RIGHT_SHOULDER
from f2f_track.rig import StereoRig
from f2f_track.setpoint import setpoint
from f2f_track.sim.detector import DetectorModel, self_occlusion
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import canonical_body2cam

__all__ = ["Scenario", "ScenarioSpec", "SCENARIOS", "make_scenario", "sample_shape"]


def _rot(axis: int, angle: float) -> np.ndarray:
    v = np.zeros(3)
    v[axis] = angle
    return cv2.Rodrigues(v)[0]


@dataclass(frozen=True)
class ScenarioSpec:
    """What a scenario does. Angles in radians, distances in metres, times in seconds."""

    pose: str = "upright_facing"
    distance_m: float = 2.5
    duration_s: float = 30.0
    rate_hz: float = 15.0
    jitter_frac: float = 0.1
    frame_drop_rate: float = 0.02
    yaw: Callable[[np.ndarray], np.ndarray] = field(default=lambda t: 0.35 * np.sin(2 * np.pi * t / 10.0))
    distance: Callable[[np.ndarray], np.ndarray] | None = None
    sway_m: float = 0.15
    nod_rad: float = 0.15
    twist_rad: float = 0.05


def _side_on_yaw(t):
    return np.interp(t, [0, 4, 7, 15, 18, 30], [0, 0, np.pi / 2, np.pi / 2, 0, 0]) + 0.05 * np.sin(t)


SCENARIOS: dict[str, ScenarioSpec] = {
    "station_keeping": ScenarioSpec(),
    "side_on": ScenarioSpec(yaw=_side_on_yaw),
    "turning": ScenarioSpec(yaw=lambda t: np.clip(t - 3.0, 0, None) * (2 * np.pi / 24.0), duration_s=30.0),
    "prone": ScenarioSpec(pose="prone_facing", distance_m=2.0, yaw=lambda t: 0.2 * np.sin(2 * np.pi * t / 12.0)),
    "approach": ScenarioSpec(distance=lambda t: np.interp(t, [0, 5, 25, 30], [3.5, 3.5, 1.5, 1.5])),
}


@dataclass(frozen=True)
class Scenario:
    """Frames of one scenario and their ground truth; arrays indexed by frame.

    ``t_s`` (N,), ``left``/``right`` (N, 6, 3) detections, ``P_cam`` (N, 6, 3) true keypoints,
    ``body2cam`` (N, 4, 4) their published body frame, ``shape_body`` (N, 6, 3) the true shape
    in it, ``visible_left``/``visible_right`` (N, 6).
    """

    name: str
    rig: StereoRig
    t_s: np.ndarray
    left: np.ndarray
    right: np.ndarray
    P_cam: np.ndarray
    body2cam: np.ndarray
    shape_body: np.ndarray
    visible_left: np.ndarray
    visible_right: np.ndarray

    def true_setpoint_px(self, standoff_m: float, anchor: str = "centroid") -> np.ndarray:
        """The setpoint (N, 6, 2) of the true shape of each frame, raw left-image pixels."""
        return np.stack([setpoint(S, self.rig.left, standoff_m, anchor).px for S in self.shape_body])


def sample_shape(rng: np.random.Generator, group: str | None = None) -> np.ndarray:
    """A body shape (6, 3) drawn from the ANSUR II statistics of a random or given group."""
    group = group or ("female" if rng.random() < 0.5 else "male")
    return shape_from_segments(segment_stats(group).sample(rng))


def _timestamps(spec: ScenarioSpec, rng: np.random.Generator) -> np.ndarray:
    period = 1.0 / spec.rate_hz
    t = np.arange(0.0, spec.duration_s, period)
    t = t + rng.uniform(-spec.jitter_frac, spec.jitter_frac, t.size) * period
    t[0] = 0.0
    keep = rng.random(t.size) >= spec.frame_drop_rate
    keep[0] = True
    return np.sort(t[keep])


def _articulate(shape: np.ndarray, t: float, spec: ScenarioSpec, phase: np.ndarray) -> np.ndarray:
    """The shape at time t: head nod and turn about the neck, shoulder twist about the body y."""
    P = shape.copy()
    head = _rot(0, spec.nod_rad * np.sin(2 * np.pi * t / 7.0 + phase[0])) @ _rot(
        1, spec.nod_rad * np.sin(2 * np.pi * t / 9.0 + phase[1])
    )
    P[NOSE_BRIDGE] = P[NECK] + head @ (shape[NOSE_BRIDGE] - shape[NECK])
    twist = _rot(1, spec.twist_rad * np.sin(2 * np.pi * t / 6.0 + phase[2]))
    centre = 0.5 * (shape[LEFT_SHOULDER] + shape[RIGHT_SHOULDER])
    for k in (LEFT_SHOULDER, RIGHT_SHOULDER):
        P[k] = centre + twist @ (shape[k] - centre)
    return P


def _pose(spec: ScenarioSpec, t: float, phase: np.ndarray) -> np.ndarray:
    distance = spec.distance(np.array(t)).item() if spec.distance is not None else spec.distance_m
    T = canonical_body2cam(spec.pose, distance)
    wobble = _rot(0, 0.05 * np.sin(2 * np.pi * t / 5.0 + phase[3])) @ _rot(
        2, 0.05 * np.sin(2 * np.pi * t / 6.5 + phase[4])
    )
    yaw = _rot(1, float(spec.yaw(np.array(t))))  # about the camera's vertical axis
    T[:3, :3] = yaw @ wobble @ T[:3, :3]
    w = 2 * np.pi / np.array([16.0, 11.0, 20.0])
    T[:3, 3] += spec.sway_m * np.array([1.0, 0.3, 0.5]) * np.sin(w * t + phase[5:8])
    return T


def make_scenario(name: str | ScenarioSpec, rig: StereoRig, detector: DetectorModel | None = None, seed: int = 0,
                  shape: np.ndarray | None = None) -> Scenario:  # fmt: skip
    """Generate a scenario (by name from :data:`SCENARIOS`, or a spec) through ``rig``."""
    spec = SCENARIOS[name] if isinstance(name, str) else name
    detector = detector or DetectorModel()
    rng = np.random.default_rng(seed)
    shape = sample_shape(rng) if shape is None else np.asarray(shape, dtype=np.float64)
    phase = rng.uniform(0, 2 * np.pi, 8)
    t_s = _timestamps(spec, rng)
    n = t_s.size
    out = {k: np.empty((n, N_KEYPOINTS, 3)) for k in ("left", "right", "P_cam", "shape_body")}
    body2cam = np.empty((n, 4, 4))
    vis_l, vis_r = np.empty((n, N_KEYPOINTS), bool), np.empty((n, N_KEYPOINTS), bool)
    width = rig.size[0]
    for j, t in enumerate(t_s):
        P = transform_points(_pose(spec, t, phase), _articulate(shape, t, spec, phase))
        T = body_frame(P)
        uv_l, uv_r = (d[:, :2] for d in project_stereo(rig, P))
        vis_l[j] = vis_r[j] = self_occlusion(T, detector)  # the baseline is small: the same occlusions
        out["left"][j] = detector.detect(uv_l, vis_l[j], rng, width)
        out["right"][j] = detector.detect(uv_r, vis_r[j], rng, width)
        out["P_cam"][j], body2cam[j] = P, T
        out["shape_body"][j] = transform_points(invert_transform(T), P)
    name = name if isinstance(name, str) else "custom"
    return Scenario(name, rig, t_s, out["left"], out["right"], out["P_cam"], body2cam, out["shape_body"], vis_l, vis_r)
