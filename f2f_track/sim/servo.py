"""Closed-loop simulation: a vehicle carrying the stereo rig, driven by a method's IBVS twist.

Each frame: the diver's true keypoints (world frame) are seen through the rig at the vehicle's
pose, the detector error model turns them into detections, the method estimates, its IBVS twist
(left optical frame) becomes a vehicle command, and the vehicle moves until the next frame.
The command computed at frame k is applied after frame k+1 arrives (one frame of delay). A
perfect-perception reference computes its twist from the true keypoints and shape.

Frames (docs/conventions.md): the world frame is the left optical frame at the start (x right,
y down, z forward; gravity along +y); the vehicle frame is FRD (x forward, y right, z down);
``cam2vehicle`` maps left-camera coordinates into the vehicle frame. Twists are
``(vx, vy, vz, wx, wy, wz)`` (m/s, rad/s), the frame's velocity in its own axes.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from f2f_track.errors import F2FError
from f2f_track.estimate import Estimate
from f2f_track.geometry.body import FACING_ROTATION, body_frame, invert_transform, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.se3 import exp_twist, log_twist, twist_to_vehicle
from f2f_track.ibvs import ibvs_command
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.metrics import rotation_error_deg
from f2f_track.motion import relative_error_motion
from f2f_track.sim.detector import DetectorModel, self_occlusion
from f2f_track.sim.frames import project_stereo
from f2f_track.sim.poses import CANONICAL_POSES, axis_rotation, canonical_body2cam
from f2f_track.sim.scenarios import articulate, sample_shape

__all__ = [
    "SERVO_METHODS",
    "DIVER_MOTIONS",
    "Vehicle",
    "DiverMotion",
    "ServoSpec",
    "ServoRun",
    "ServoSummary",
    "run_servo",
    "summarize_servo",
    "CAM2VEHICLE_FORWARD",
]

log = logging.getLogger(__name__)

#: The controller's sources: the three estimators and the perfect-perception reference.
SERVO_METHODS = ("perfect", "tracker", "kalman", "per-frame")
#: A forward-looking camera 0.3 m ahead of the vehicle origin: optical z = vehicle x (forward),
#: optical x = vehicle y (right), optical y = vehicle z (down).
CAM2VEHICLE_FORWARD = np.array([[0.0, 0.0, 1.0, 0.3], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
FACE_DISTANCE_M = 0.3
FACE_ANGLE_DEG = 20.0


@dataclass(frozen=True)
class Vehicle:
    """The robot: where the camera sits, what it can actuate, how fast it can move.

    Attributes
    ----------
    cam2vehicle : ndarray (4, 4)
        Left-camera coordinates into the vehicle frame (FRD).
    dof : tuple of 6 bool
        Actuated vehicle axes (vx, vy, vz, wx, wy, wz); the others are held at zero.
    max_speed_m_per_s, max_rate_rad_per_s : float
        Limits on the norm of the linear and of the angular velocity: the command is scaled by one
        factor until both hold, so that its direction is kept.
    max_accel_m_per_s2, max_ang_accel_rad_per_s2 : float
        Limits on the change of each velocity component per second.
    velocity_noise_m_per_s, velocity_noise_rad_per_s : float
        Per-axis Gaussian error of the achieved velocity, each frame.
    current_m_per_s : tuple of 3 float
        A water current: world-frame drift of the vehicle.
    """

    cam2vehicle: np.ndarray = field(default_factory=lambda: CAM2VEHICLE_FORWARD.copy())
    dof: tuple[bool, ...] = (True,) * 6
    max_speed_m_per_s: float = 0.5
    max_rate_rad_per_s: float = 0.5
    max_accel_m_per_s2: float = 1.0
    max_ang_accel_rad_per_s2: float = 1.0
    velocity_noise_m_per_s: float = 0.0
    velocity_noise_rad_per_s: float = 0.0
    current_m_per_s: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        T = np.asarray(self.cam2vehicle, dtype=np.float64)
        if T.shape != (4, 4) or not np.isfinite(T).all() or not np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3),
                                                                              atol=1e-6):  # fmt: skip
            raise ValueError("cam2vehicle must be a finite 4x4 rigid transform")
        if len(self.dof) != 6:
            raise ValueError(f"dof must be 6 booleans, got {self.dof!r}")
        for name in ("max_speed_m_per_s", "max_rate_rad_per_s", "max_accel_m_per_s2", "max_ang_accel_rad_per_s2"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value}")

    def command(self, twist_cam) -> np.ndarray:
        """The vehicle twist for a camera twist: mapped into the vehicle frame, unactuated axes
        zeroed, speed-limited."""
        v = twist_to_vehicle(np.asarray(twist_cam, dtype=np.float64), np.asarray(self.cam2vehicle))
        v[~np.asarray(self.dof, dtype=bool)] = 0.0
        # one factor for both limits: scaling the linear and the angular part apart would turn
        # the camera more (or less) than the control law asked for what it translates
        speed, rate = float(np.linalg.norm(v[:3])), float(np.linalg.norm(v[3:]))
        scale = min(1.0, self.max_speed_m_per_s / max(speed, 1e-12), self.max_rate_rad_per_s / max(rate, 1e-12))
        return v * scale

    def accelerate(self, velocity, target, dt_s: float) -> np.ndarray:
        """The velocity after ``dt_s`` of bounded acceleration toward ``target``."""
        step = np.r_[np.full(3, self.max_accel_m_per_s2), np.full(3, self.max_ang_accel_rad_per_s2)] * dt_s
        return velocity + np.clip(target - velocity, -step, step)


@dataclass(frozen=True)
class DiverMotion:
    """The diver's own motion in the world: a yaw profile (radians about the world's vertical
    axis through its centroid, a function of time), a drift velocity (m/s, world frame), a gentle
    sway (metres) and the torso's articulation (head nod and turn, shoulder twist)."""

    yaw: Callable[[float], float] = lambda t: 0.0
    drift_m_per_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    sway_m: float = 0.05
    nod_rad: float = 0.15
    twist_rad: float = 0.05


def _turning_yaw(t: float) -> float:
    """20 deg/s through 90 deg and back, starting at 5 s."""
    return float(np.radians(np.interp(t, [0.0, 5.0, 9.5, 14.0, 18.5], [0.0, 0.0, 90.0, 90.0, 0.0])))


#: The diver motions of ``f2f-track servo``.
DIVER_MOTIONS: dict[str, DiverMotion] = {
    "hover": DiverMotion(),
    "turning": DiverMotion(yaw=_turning_yaw),
    "drifting": DiverMotion(drift_m_per_s=(0.1, 0.0, 0.0)),
}


@dataclass(frozen=True)
class ServoSpec:
    """One closed-loop run: the diver's pose and motion, where the robot starts, the loop's rate,
    the detector, the controller's settings.

    ``bearing_rad`` turns the diver about the vertical through its centroid at the start, so the
    robot, looking at the diver, sees it ``bearing_rad`` off its canonical pose (35 degrees: the
    robot is off to the diver's side). ``camera_motion``: what the tracker is told of the camera's
    motion between frames, ``"none"``, ``"odometry"`` (the true motion with
    ``odometry_noise_frac`` relative error per axis) or ``"commanded"`` (the speed-limited command
    integrated over the interval, blind to the acceleration limits, velocity noise and current).
    """

    pose: str = "upright_facing"
    motion: str = "hover"
    distance_m: float = 3.5
    bearing_rad: float = np.radians(35.0)
    duration_s: float = 40.0
    rate_hz: float = 15.0
    standoff_m: float = 2.0
    detector: DetectorModel = field(default_factory=DetectorModel)
    vehicle: Vehicle = field(default_factory=Vehicle)
    ibvs_gain: float = 0.5
    camera_motion: str = "none"
    odometry_noise_frac: float = 0.05
    hold_statuses: tuple[str, ...] = ("initializing", "lost")

    def __post_init__(self):
        if self.pose not in CANONICAL_POSES:
            raise ValueError(f"unknown pose {self.pose!r}; expected one of {tuple(CANONICAL_POSES)}")
        if self.motion not in DIVER_MOTIONS:
            raise ValueError(f"unknown diver motion {self.motion!r}; expected one of {tuple(DIVER_MOTIONS)}")
        if self.camera_motion not in ("none", "odometry", "commanded"):
            raise ValueError(f"camera_motion must be 'none', 'odometry' or 'commanded', got {self.camera_motion!r}")
        for name in ("distance_m", "duration_s", "rate_hz", "standoff_m", "ibvs_gain"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value}")


@dataclass(frozen=True)
class ServoRun:
    """Per-frame arrays of one closed-loop run (N frames).

    ``cam2world`` (N, 4, 4) the left camera, ``centroid_world`` (N, 3) the diver's, ``pos_err_m``
    (N,) centroid distance to the standoff point, ``facing_err_deg`` (N,) the body frame's
    rotation from facing the camera, ``in_view`` (N,) bool, ``twist`` (N, 6) the commanded camera
    twist, ``twist_perfect`` (N, 6) the perfect-perception twist at the same camera pose,
    ``status`` (N,) the method's status ("none" without an estimate), ``nearest_m`` (N,) the
    nearest keypoint's distance to the camera, ``est_facing_err_deg`` (N,) the estimate's
    orientation error, ``stats`` the method's counters (the tracker's ``stats``).
    """

    method: str
    spec: ServoSpec
    t_s: np.ndarray
    cam2world: np.ndarray
    centroid_world: np.ndarray
    pos_err_m: np.ndarray
    facing_err_deg: np.ndarray
    in_view: np.ndarray
    twist: np.ndarray
    twist_perfect: np.ndarray
    status: np.ndarray
    nearest_m: np.ndarray
    est_facing_err_deg: np.ndarray
    rejected_motion: int = 0
    stats: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ServoSummary:
    method: str
    face_frac_second_half: float
    face_frac_all: float
    time_to_face_s: float
    min_distance_m: float
    out_of_view_frames: int
    final_pos_err_m: float
    final_facing_err_deg: float
    twist_err_lin_m_per_s: float
    twist_err_ang_rad_per_s: float
    converged: bool
    frames: int = 0


def _diver_points(shape: np.ndarray, spec: ServoSpec, motion: DiverMotion, t: float, phase: np.ndarray):
    """True keypoints (6, 3) in the world at ``t``."""
    T = canonical_body2cam(spec.pose, spec.distance_m)
    yaw = axis_rotation(1, spec.bearing_rad + motion.yaw(t))
    wobble = axis_rotation(0, 0.03 * np.sin(2 * np.pi * t / 5.0 + phase[3])) @ axis_rotation(
        2, 0.03 * np.sin(2 * np.pi * t / 6.5 + phase[4])
    )
    T[:3, :3] = yaw @ wobble @ T[:3, :3]
    w = 2 * np.pi / np.array([16.0, 11.0, 20.0])
    T[:3, 3] += motion.sway_m * np.array([1.0, 0.3, 0.5]) * np.sin(w * t + phase[5:8])
    T[:3, 3] += np.asarray(motion.drift_m_per_s) * t
    return transform_points(T, articulate(shape, t, motion.nod_rad, motion.twist_rad, phase))


def _perfect_estimate(t: float, P_cam: np.ndarray, rig: StereoRig, standoff_m: float) -> Estimate:
    body2cam = body_frame(P_cam)
    shape_body = transform_points(invert_transform(body2cam), P_cam)
    sp = setpoint(shape_body, rig.left, standoff_m)
    return Estimate(t, "tracking", body2cam, shape_body, sp.px, sp.norm, sp.depth_m, rig.left.project(P_cam),
                    P_cam[:, 2])  # fmt: skip


def _safe_twist(est: Estimate | None, rig: StereoRig, spec: ServoSpec, ibvs) -> np.ndarray:
    """The method's camera twist, or zero (hold) without a usable estimate."""
    if est is None or est.status in spec.hold_statuses:
        return np.zeros(6)
    try:
        command = ibvs(est) if ibvs is not None else ibvs_command(est, rig.left, spec.ibvs_gain)
    except (ValueError, F2FError) as exc:
        log.debug("t=%.3f s: no IBVS command (%s)", est.t_s, exc)
        return np.zeros(6)
    if command is None:  # the tracker's: none for this estimate
        return np.zeros(6)
    return command.twist if np.isfinite(command.twist).all() else np.zeros(6)


def _make(method: str, rig: StereoRig, spec: ServoSpec, keypoint_model=None, **config):
    from f2f_track.baselines.methods import make_method

    if method == "perfect":
        return None
    if method not in SERVO_METHODS:
        raise ValueError(f"method must be one of {SERVO_METHODS}, got {method!r}")
    sigma = spec.detector.sigma_at(rig.size[0])
    if method == "tracker":
        config.setdefault("ibvs_gain", spec.ibvs_gain)
        if keypoint_model is not None:  # the cut-off its card chose from real photos
            config.setdefault("pcutoff", keypoint_model.card.pcutoff)
    return make_method(method, rig, spec.standoff_m, sigma, **config)


def _odometry(true_delta: np.ndarray, commanded: np.ndarray, spec: ServoSpec, rng) -> tuple | None:
    """What the tracker is told of the camera's motion since the previous frame."""
    if spec.camera_motion == "none":
        return None
    if spec.camera_motion == "commanded":
        delta = commanded
    else:
        xi = log_twist(true_delta)
        delta = exp_twist(xi + rng.normal(0.0, 1.0, 6) * (spec.odometry_noise_frac * np.abs(xi) + 1e-4))
    return tuple(relative_error_motion(delta, spec.odometry_noise_frac))


def run_servo(method: str, rig: StereoRig, spec: ServoSpec | None = None, seed: int = 0,
              shape: np.ndarray | None = None, progress=None, keypoint_model=None, **config) -> ServoRun:  # fmt: skip
    """Close the loop with ``method`` (one of :data:`SERVO_METHODS`) as the controller's source.

    The same seed gives the same diver, articulation and detector noise sequence for every
    method (each draws its detections from its own copy of the seeded stream, and the views
    differ once the robots' paths do). ``keypoint_model`` (a
    :class:`~f2f_track.detect.KeypointDetector`): render both views of every frame
    (:func:`f2f_track.sim.render.render_stereo`) and detect on them instead of the error model.
    ``config`` goes to the tracker.
    """
    spec = spec or ServoSpec()
    rng = np.random.default_rng(seed)
    shape = sample_shape(rng) if shape is None else np.asarray(shape, dtype=np.float64)
    phase = rng.uniform(0, 2 * np.pi, 8)
    det_rng, odo_rng = np.random.default_rng([seed, 1]), np.random.default_rng([seed, 2])
    motion = DIVER_MOTIONS[spec.motion]
    model = _make(method, rig, spec, keypoint_model, **config)
    if hasattr(keypoint_model, "reset"):  # a run starts without the regions of the one before
        keypoint_model.reset()
    ibvs = getattr(model, "ibvs", None)
    veh = spec.vehicle
    cam2veh = np.asarray(veh.cam2vehicle, dtype=np.float64)
    veh2cam = invert_transform(cam2veh)
    veh2world = veh2cam.copy()  # the left camera starts at the world origin
    velocity = np.zeros(6)
    pending = np.zeros(6)  # the command waiting one frame
    n = int(round(spec.duration_s * spec.rate_hz))
    dt = 1.0 / spec.rate_hz
    out = {k: np.zeros((n,) + s) for k, s in (("cam2world", (4, 4)), ("centroid", (3,)), ("twist", (6,)),
                                             ("perfect", (6,)))}  # fmt: skip
    pos_err, face_err, nearest, est_face = (np.full(n, np.nan) for _ in range(4))
    in_view = np.zeros(n, bool)
    status = np.full(n, "none", dtype=object)
    prev_cam2world = None
    commanded_delta = np.eye(4)
    for j in range(n):
        t = j * dt
        cam2world = veh2world @ cam2veh
        P_world = _diver_points(shape, spec, motion, t, phase)
        P_cam = transform_points(invert_transform(cam2world), P_world)
        truth = _perfect_estimate(t, P_cam, rig, spec.standoff_m)
        out["cam2world"][j], out["centroid"][j] = cam2world, P_world.mean(axis=0)
        pos_err[j] = float(np.linalg.norm(truth.body2cam[:3, 3] - [0.0, 0.0, spec.standoff_m]))
        face_err[j] = rotation_error_deg(truth.body2cam[:3, :3], FACING_ROTATION)
        nearest[j] = float(np.linalg.norm(P_cam, axis=1).min())
        left, right = project_stereo(rig, P_cam)
        in_view[j] = int(np.isfinite(left[:, 0]).sum()) >= 4 and bool(np.all(P_cam[:, 2] > 0))
        perfect = _safe_twist(truth, rig, spec, None)
        out["perfect"][j] = perfect
        if model is None:
            est = truth if in_view[j] else None
        else:
            if keypoint_model is not None:  # rendered images through a keypoint network
                from f2f_track.sim.render import render_stereo

                r = render_stereo(rig, truth.body2cam, truth.shape_body, det_rng, t_s=t)
                dl, dr = keypoint_model.stereo(r.left, r.right)
            else:
                visible = self_occlusion(truth.body2cam, spec.detector)
                width = rig.size[0]
                dl = spec.detector.detect(left[:, :2], visible, det_rng, width)
                dr = spec.detector.detect(right[:, :2], visible, det_rng, width)
            kwargs = {}
            if method == "tracker" and prev_cam2world is not None:
                motion_in = _odometry(invert_transform(prev_cam2world) @ cam2world, commanded_delta, spec, odo_rng)
                if motion_in is not None:
                    kwargs["camera_motion"] = motion_in
            est = model.update(t, dl, dr, **kwargs)
        status[j] = "none" if est is None else est.status
        if est is not None:
            est_face[j] = rotation_error_deg(est.body2cam[:3, :3], truth.body2cam[:3, :3])
        twist = _safe_twist(est, rig, spec, ibvs)
        out["twist"][j] = twist
        # the vehicle acts on the previous frame's command while this one is computed
        target = veh.command(pending)
        pending = twist
        velocity = veh.accelerate(velocity, target, dt)
        achieved = velocity.copy()
        if veh.velocity_noise_m_per_s or veh.velocity_noise_rad_per_s:
            achieved += rng.normal(0.0, 1.0, 6) * np.r_[np.full(3, veh.velocity_noise_m_per_s),
                                                         np.full(3, veh.velocity_noise_rad_per_s)]  # fmt: skip
        prev_cam2world = cam2world
        veh2world = veh2world @ exp_twist(achieved, dt)
        veh2world[:3, 3] += np.asarray(veh.current_m_per_s) * dt
        # what the controller asked for over this interval (speed-limited), blind to the vehicle's
        # acceleration limits, velocity noise and the current
        commanded_delta = veh2cam @ exp_twist(target, dt) @ cam2veh
        if progress is not None:
            progress(j + 1, n)
    stats = dict(getattr(model, "stats", {})) if model is not None else {}
    return ServoRun(method, spec, np.arange(n) * dt, out["cam2world"], out["centroid"], pos_err, face_err, in_view,
                    out["twist"], out["perfect"], status, nearest, est_face, stats.get("camera_motion_rejected", 0),
                    stats)  # fmt: skip


def summarize_servo(run: ServoRun) -> ServoSummary:
    """Face-to-face fractions (< 0.3 m, < 20 deg), time to face to face, safety and twist error."""
    face = (run.pos_err_m < FACE_DISTANCE_M) & (run.facing_err_deg < FACE_ANGLE_DEG)
    half = run.t_s >= run.t_s[-1] / 2
    first = np.flatnonzero(face)
    d = run.twist - run.twist_perfect
    frac2 = float(face[half].mean())
    return ServoSummary(
        run.method, frac2, float(face.mean()), float(run.t_s[first[0]]) if first.size else float("nan"),
        float(np.nanmin(run.nearest_m)), int((~run.in_view).sum()), float(run.pos_err_m[-1]),
        float(run.facing_err_deg[-1]), float(np.sqrt(np.mean(np.sum(d[:, :3] ** 2, axis=1)))),
        float(np.sqrt(np.mean(np.sum(d[:, 3:] ** 2, axis=1)))), frac2 >= 0.9, int(run.t_s.size),
    )  # fmt: skip
