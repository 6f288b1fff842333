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

import numpy as np

from f2f_track.anthropometry import segment_stats, shape_from_segments
from f2f_track.geometry.body import body_frame, invert_transform, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.keypoints import KEYPOINTS, LEFT_SHOULDER, N_KEYPOINTS, NECK, NOSE_BRIDGE, RIGHT_SHOULDER
from f2f_track.sim.detector import DetectorModel, self_occlusion
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import axis_rotation, canonical_body2cam

__all__ = ["Scenario", "ScenarioSpec", "SCENARIOS", "Hide", "BoxOccluder", "make_scenario", "sample_shape",
           "articulate", "scenario_from_points"]


@dataclass(frozen=True)
class Hide:
    """Keypoints (names of :data:`KEYPOINTS`) hidden in ``views`` from ``t0_s`` to ``t1_s``: a
    hand in front of a shoulder, a turned head. Hidden keypoints get the detector's occluded
    answer (a far-off guess with a low likelihood); with ``absent`` the detector reports nothing
    for them (NaN rows): the diver out of view or lost in turbidity."""

    keypoints: tuple[str, ...]
    t0_s: float
    t1_s: float
    views: tuple[str, ...] = ("left", "right")
    absent: bool = False

    def hidden(self, t_s: float, P_cam: np.ndarray, rig: StereoRig) -> tuple[np.ndarray, np.ndarray]:
        """Masks (6,) of keypoints hidden in the left and the right view at ``t_s``."""
        mask = np.isin(KEYPOINTS, self.keypoints) & (self.t0_s <= t_s < self.t1_s)
        return mask & ("left" in self.views), mask & ("right" in self.views)


@dataclass(frozen=True)
class BoxOccluder:
    """A flat box ``width_m x height_m`` facing the camera at ``depth_m`` (left camera frame),
    its centre sweeping along x from ``x0_m`` to ``x1_m`` between ``t0_s`` and ``t1_s`` (at
    height ``y_m``). A keypoint is hidden in a view when that camera's line of sight to it
    crosses the box, so the two views lose it at slightly different times."""

    depth_m: float = 1.2
    width_m: float = 0.25
    height_m: float = 1.5
    x0_m: float = -0.8
    x1_m: float = 0.8
    y_m: float = 0.0
    t0_s: float = 3.0
    t1_s: float = 9.0

    def hidden(self, t_s: float, P_cam: np.ndarray, rig: StereoRig) -> tuple[np.ndarray, np.ndarray]:
        if not self.t0_s <= t_s <= self.t1_s:
            return np.zeros(N_KEYPOINTS, bool), np.zeros(N_KEYPOINTS, bool)
        x_c = self.x0_m + (self.x1_m - self.x0_m) * (t_s - self.t0_s) / (self.t1_s - self.t0_s)
        out = []
        for centre in (np.zeros(3), -rig.R.T @ rig.T):  # camera centres in the left camera frame
            s = (self.depth_m - centre[2]) / (P_cam[:, 2] - centre[2])
            Q = centre + s[:, None] * (P_cam - centre)  # where each line of sight meets the box plane
            inside = (np.abs(Q[:, 0] - x_c) <= self.width_m / 2) & (np.abs(Q[:, 1] - self.y_m) <= self.height_m / 2)
            out.append(inside & (P_cam[:, 2] > self.depth_m))
        return out[0], out[1]


@dataclass(frozen=True)
class ScenarioSpec:
    """What a scenario does. Angles in radians, distances in metres, times in seconds.

    ``yaw`` turns the diver about the camera's vertical axis through its own centre;
    ``robot_yaw_rad`` is the hovering robot's yaw oscillation, which swings the whole scene about
    the camera; ``occluders`` are :class:`Hide` or :class:`BoxOccluder` (anything with a
    ``hidden(t_s, P_cam, rig)`` method).
    """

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
    robot_yaw_rad: float = 0.03
    robot_yaw_period_s: float = 8.0
    occluders: tuple = ()


def _side_on_yaw(t):
    return np.interp(t, [0, 4, 7, 15, 18, 30], [0, 0, np.pi / 2, np.pi / 2, 0, 0]) + 0.05 * np.sin(t)


SCENARIOS: dict[str, ScenarioSpec] = {
    "station_keeping": ScenarioSpec(),
    "side_on": ScenarioSpec(yaw=_side_on_yaw),
    "turning": ScenarioSpec(yaw=lambda t: np.clip(t - 3.0, 0, None) * (2 * np.pi / 24.0), duration_s=30.0),
    "prone": ScenarioSpec(pose="prone_facing", distance_m=2.0, yaw=lambda t: 0.2 * np.sin(2 * np.pi * t / 12.0)),
    "approach": ScenarioSpec(distance=lambda t: np.interp(t, [0, 5, 25, 30], [3.5, 3.5, 1.5, 1.5])),
    # a box (a fellow diver's tank, a buoy line) sweeps across the torso, then a hand covers the
    # left shoulder in the left view for 3 s
    "occluded": ScenarioSpec(
        occluders=(BoxOccluder(t0_s=4.0, t1_s=12.0), Hide(("left_shoulder",), 16.0, 19.0, ("left",)))
    ),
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
    cam2world: np.ndarray | None = None

    def camera_motions(self, sigma_rad: float = 1e-3, sigma_m: float = 1e-3) -> list:
        """Per frame the left camera's motion since the previous frame, ``(cam2prevcam,
        covariance)`` as :meth:`f2f_track.Tracker.update` takes it (None for the first), with the
        given spreads (rotation first)."""
        cov = np.diag([sigma_rad**2] * 3 + [sigma_m**2] * 3)
        out = [None]
        for j in range(1, len(self.t_s)):
            out.append((invert_transform(self.cam2world[j - 1]) @ self.cam2world[j], cov))
        return out

    def true_setpoint_px(self, standoff_m: float, anchor: str = "centroid") -> np.ndarray:
        """The setpoint (N, 6, 2) of the true shape of each frame, raw left-image pixels."""
        return np.stack([setpoint(S, self.rig.left, standoff_m, anchor).px for S in self.shape_body])

    def to_log(self, meta: dict | None = None):
        """The scenario as a :class:`~f2f_track.io.log.Log` with ground truth and its rig."""
        from f2f_track.io.log import Log

        return Log(self.t_s, self.left, self.right, rig=self.rig, body2cam=self.body2cam,
                   shape_body=self.shape_body, meta={"scenario": self.name, **(meta or {})})  # fmt: skip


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


def articulate(shape: np.ndarray, t: float, nod_rad: float, twist_rad: float, phase: np.ndarray) -> np.ndarray:
    """The shape (6, 3) at time t: head nod and turn about the neck (amplitude ``nod_rad``),
    shoulder twist about the body y (``twist_rad``); ``phase`` (>= 3,) offsets the three."""
    P = shape.copy()
    head = axis_rotation(0, nod_rad * np.sin(2 * np.pi * t / 7.0 + phase[0])) @ axis_rotation(
        1, nod_rad * np.sin(2 * np.pi * t / 9.0 + phase[1])
    )
    P[NOSE_BRIDGE] = P[NECK] + head @ (shape[NOSE_BRIDGE] - shape[NECK])
    twist = axis_rotation(1, twist_rad * np.sin(2 * np.pi * t / 6.0 + phase[2]))
    centre = 0.5 * (shape[LEFT_SHOULDER] + shape[RIGHT_SHOULDER])
    for k in (LEFT_SHOULDER, RIGHT_SHOULDER):
        P[k] = centre + twist @ (shape[k] - centre)
    return P


def _pose(spec: ScenarioSpec, t: float, phase: np.ndarray) -> np.ndarray:
    distance = spec.distance(np.array(t)).item() if spec.distance is not None else spec.distance_m
    T = canonical_body2cam(spec.pose, distance)
    wobble = axis_rotation(0, 0.05 * np.sin(2 * np.pi * t / 5.0 + phase[3])) @ axis_rotation(
        2, 0.05 * np.sin(2 * np.pi * t / 6.5 + phase[4])
    )
    yaw = axis_rotation(1, float(spec.yaw(np.array(t))))  # about the camera's vertical axis
    T[:3, :3] = yaw @ wobble @ T[:3, :3]
    w = 2 * np.pi / np.array([16.0, 11.0, 20.0])
    T[:3, 3] += spec.sway_m * np.array([1.0, 0.3, 0.5]) * np.sin(w * t + phase[5:8])
    return world2cam(spec, t, phase) @ T


def world2cam(spec: ScenarioSpec, t: float, phase: np.ndarray) -> np.ndarray:
    """The hovering robot's yaw at ``t``: world (the camera's mean pose) into the left camera."""
    robot = np.eye(4)  # the robot yaws: the scene turns about the camera
    robot[:3, :3] = axis_rotation(
        1, spec.robot_yaw_rad * np.sin(2 * np.pi * t / spec.robot_yaw_period_s + phase[0] + phase[3])
    )
    return robot


def make_scenario(name: str | ScenarioSpec, rig: StereoRig, detector: DetectorModel | None = None, seed: int = 0,
                  shape: np.ndarray | None = None) -> Scenario:  # fmt: skip
    """Generate a scenario (by name from :data:`SCENARIOS`, or a spec) through ``rig``."""
    spec = SCENARIOS[name] if isinstance(name, str) else name
    detector = detector or DetectorModel()
    rng = np.random.default_rng(seed)
    shape = sample_shape(rng) if shape is None else np.asarray(shape, dtype=np.float64)
    phase = rng.uniform(0, 2 * np.pi, 8)
    t_s = _timestamps(spec, rng)
    P_cam = [transform_points(_pose(spec, t, phase), articulate(shape, t, spec.nod_rad, spec.twist_rad, phase))
             for t in t_s]  # fmt: skip
    cam2world = np.stack([invert_transform(world2cam(spec, t, phase)) for t in t_s])
    name = name if isinstance(name, str) else "custom"
    return scenario_from_points(name, rig, t_s, np.array(P_cam), detector, rng, spec.occluders, cam2world)


def scenario_from_points(name: str, rig: StereoRig, t_s: np.ndarray, P_cam: np.ndarray, detector: DetectorModel,
                         rng: np.random.Generator, occluders=(), cam2world: np.ndarray | None = None
                         ) -> Scenario:  # fmt: skip
    """A :class:`Scenario` from true keypoints ``P_cam`` (N, 6, 3) in the left camera frame at
    times ``t_s`` (N,): each frame's self-occlusion and ``occluders``, then ``detector``'s
    detections in both views, and the ground truth (published body frame and shape)."""
    n = t_s.size
    out = {k: np.empty((n, N_KEYPOINTS, 3)) for k in ("left", "right", "shape_body")}
    body2cam = np.empty((n, 4, 4))
    vis_l, vis_r = np.empty((n, N_KEYPOINTS), bool), np.empty((n, N_KEYPOINTS), bool)
    width = rig.size[0]
    for j, t in enumerate(t_s):
        P = P_cam[j]
        T = body_frame(P)
        uv_l, uv_r = (d[:, :2] for d in project_stereo(rig, P))
        vis_l[j] = vis_r[j] = self_occlusion(T, detector)  # the baseline is small: the same occlusions
        absent_l, absent_r = np.zeros(N_KEYPOINTS, bool), np.zeros(N_KEYPOINTS, bool)
        for occluder in occluders:
            hidden_l, hidden_r = occluder.hidden(t, P, rig)
            vis_l[j] &= ~hidden_l
            vis_r[j] &= ~hidden_r
            if getattr(occluder, "absent", False):
                absent_l |= hidden_l
                absent_r |= hidden_r
        out["left"][j] = detector.detect(uv_l, vis_l[j], rng, width)
        out["right"][j] = detector.detect(uv_r, vis_r[j], rng, width)
        out["left"][j, absent_l] = np.nan
        out["right"][j, absent_r] = np.nan
        body2cam[j] = T
        out["shape_body"][j] = transform_points(invert_transform(T), P)
    return Scenario(name, rig, t_s, out["left"], out["right"], np.asarray(P_cam), body2cam, out["shape_body"], vis_l,
                    vis_r, cam2world)  # fmt: skip
