"""(Re)initialisation: candidate poses for a window of frames, the window solved in batch, and
the track it starts (:func:`start_track`).

Linearising the first frames at one noisy triangulation would freeze its depth error into the
fixed-lag smoother's marginals; a small batch over ``init_window_s`` first avoids that. Each
candidate pose is solved; the lowest final error wins.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import gtsam
import numpy as np

from f2f_track.anthropometry import torso_length
from f2f_track.geometry.body import body_frame, invert_transform, kabsch, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.graph import keys
from f2f_track.keypoints import N_KEYPOINTS, NOSE_BRIDGE
from f2f_track.metrics import rotation_error_deg
from f2f_track.tracker import builders
from f2f_track.tracker.mirror import MirrorTest
from f2f_track.tracker.state import CameraStep, FrameRef, KeptFrame, KeyCounter, TrackModel
from f2f_track.tracker.track import Track, new_smoother, velocity

__all__ = ["candidate_poses", "InitWindow", "solve_window", "Started", "start_track"]

#: A mirror flip takes a solution whose body frame is more than this from the rejected turn.
FLIP_MIN_DEG = 30.0


def candidate_poses(rig: StereoRig, buffer: list[KeptFrame], template: np.ndarray) -> list[gtsam.Pose3]:
    """Candidate ``camL2model`` poses of the first buffered frame.

    Rigid alignment of the template (6, 3) to the median triangulated keypoints (each frame's
    points moved into the first frame's camera where the camera's motion is known), and PnP of
    the template on the median left-image keypoints (all solutions of IPPE and SQPnP): with noisy
    disparities a foreshortened torso (prone, head toward the camera) is otherwise easily
    initialised back to front.
    """
    P, cam2first = [], np.eye(4)
    for n, kept in enumerate(buffer):
        if n and kept.motion is not None:
            cam2first = cam2first @ kept.motion.cam2prevcam.matrix()
        P.append(transform_points(cam2first, kept.points.P_cam))
    P = np.stack(P)
    seen = (~np.isnan(P[..., 0])).any(axis=0)
    candidates = []
    if seen.sum() >= 3:
        B = np.nanmedian(P[:, seen], axis=0)
        A = template[seen]
        R = kabsch(A - A.mean(axis=0), B - B.mean(axis=0))
        candidates.append((R, B.mean(axis=0) - R @ A.mean(axis=0)))
    uv = np.stack([np.where(kept.points.left_ok[:, None], kept.frame.left[:, :2], np.nan) for kept in buffer])
    left_seen = (~np.isnan(uv[..., 0])).sum(axis=0) > len(buffer) // 2
    if left_seen.sum() >= 4:
        xy = rig.left.undistort(np.nanmedian(uv[:, left_seen], axis=0))
        obj = np.ascontiguousarray(template[left_seen])
        for flag in (cv2.SOLVEPNP_IPPE, cv2.SOLVEPNP_SQPNP):
            try:
                _, rvecs, tvecs, _ = cv2.solvePnPGeneric(obj, np.ascontiguousarray(xy), np.eye(3), None, flags=flag)
            except cv2.error:
                continue
            candidates += [(cv2.Rodrigues(r)[0], t.ravel()) for r, t in zip(rvecs, tvecs, strict=True)]
    poses = []
    for R, t in candidates:
        body2cam = np.eye(4)
        body2cam[:3, :3], body2cam[:3, 3] = R, t
        if (transform_points(body2cam, template)[:, 2] > 0).all():
            poses.append(gtsam.Pose3(invert_transform(body2cam)))
    return poses


class InitWindow(NamedTuple):
    """The window's factors without motion priors, its start values, and per frame its
    reference and the camera's motion from the frame before (None for the first or where
    unknown)."""

    graph: gtsam.NonlinearFactorGraph
    values: gtsam.Values
    poses: list[FrameRef]
    motions: list[CameraStep | None]


def solve_window(window: InitWindow, candidates: list[gtsam.Pose3], motion_cfg, iterations: int, accept=None):
    """Solve the window from each candidate (Levenberg-Marquardt, at most ``iterations``);
    returns ``(graph, values, best)`` of the lowest final error, the motion priors included, among
    the solutions ``accept(values)`` takes (all if it takes none, or if None); ``best``: it took
    one, and no solution it refused fits better."""
    params = gtsam.LevenbergMarquardtParams()
    params.setMaxIterations(iterations)
    solutions = []
    for pose in candidates:
        start = gtsam.Values(window.values)
        chain = [pose]
        for motion in window.motions[1:]:  # the diver at rest, the camera moving as it is told
            chain.append(chain[-1] if motion is None else chain[-1].compose(motion.cam2prevcam))
        for (i, _), X in zip(window.poses, chain, strict=True):
            start.update(keys.pose(i), X)
        full = gtsam.NonlinearFactorGraph(window.graph)
        full.push_back(builders.init_motion_graph(motion_cfg, window.poses, chain, window.motions))
        result = gtsam.LevenbergMarquardtOptimizer(full, start, params).optimize()
        solutions.append((full.error(result), full, result))
    solutions.sort(key=lambda s: s[0])
    accepted = [s for s in solutions if accept is None or accept(s[2])]
    taken = accepted or solutions
    return taken[0][1], taken[0][2], bool(accepted) and accepted[0] is solutions[0]


class Started(NamedTuple):
    """A track solved from a window, not yet taken by the tracker: the ``track``, the window's
    ``graph`` and ``values`` (for the history), its ``frames``, whether a solution not refused
    was the best (``best``), and the measurement factors it holds (stereo, monocular)."""

    track: Track
    graph: gtsam.NonlinearFactorGraph
    values: gtsam.Values
    frames: list[FrameRef]
    best: bool
    n_stereo: int
    n_mono: int


def start_track(model: TrackModel, key_counter: KeyCounter, window: list[KeptFrame], template: np.ndarray,
                learned: bool, avoid_R_body2cam: np.ndarray | None = None) -> Started:  # fmt: skip
    """Batch-solve a window of frames from the template's candidate poses and start a track at
    the best solution: the window's first torso epoch with the body's priors (``learned``: the
    template is the shape a previous track learned, held more tightly and without the torso
    length's prior), each frame's measurements, the motion prior within the window.

    With ``avoid_R_body2cam`` (a mirror flip), the best solution whose body frame at the last
    frame is more than :data:`FLIP_MIN_DEG` from it, where there is one (``best`` says whether it
    also fitted best).

    Raises
    ------
    RuntimeError
        No candidate pose (too few keypoints in the window), or the solver failed.
    """
    cfg = model.config
    candidates = candidate_poses(model.rig, window, template)
    if not candidates:
        raise RuntimeError("no initial pose: too few keypoints in the buffered frames")
    landmarks = template.copy()
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
    prior_sigma_m = cfg.shape.learned_shape_sigma_m if learned else cfg.shape.shape_prior_sigma_m
    frames: list[FrameRef] = []
    motions: list[CameraStep | None] = []
    epoch, epoch_t, n_stereo, n_mono = -1, window[0].frame.t_s, 0, 0
    for kept in window:
        i, t_s = key_counter.next_frame(), kept.frame.t_s
        motions.append(kept.motion if frames else None)
        values.insert(keys.pose(i), candidates[0])
        values.insert(keys.head(i), landmarks[NOSE_BRIDGE])
        if frames:
            graph.add(builders.head_factor(cfg.shape, frames[-1], i, t_s))
        else:  # the track's first torso variables, anchored by priors, with the body's priors
            epoch = key_counter.next_epoch()
            for k in range(1, N_KEYPOINTS):
                values.insert(keys.landmark(epoch, k), landmarks[k])
            values.insert(keys.scale(epoch), np.array([torso_length(template)]))
            for f in builders.body_priors(cfg.shape, model.ratios, landmarks, epoch, i, prior_sigma_m, not learned):
                graph.add(f)
        out, ns, nm = builders.measurement_factors(model.geo, model.pixel_noise, i, epoch, kept.points,
                                                   kept.frame.left, kept.frame.right)  # fmt: skip
        for f in out:
            graph.add(f)
        n_stereo, n_mono = n_stereo + ns, n_mono + nm
        frames.append(FrameRef(i, t_s))
    accept = None
    if avoid_R_body2cam is not None:
        last = frames[-1].i

        def accept(v: gtsam.Values) -> bool:
            L = np.array([v.atPoint3(builders.keypoint_key(k, last, epoch)) for k in range(N_KEYPOINTS)])
            R = v.atPose3(keys.pose(last)).inverse().matrix()[:3, :3] @ body_frame(L)[:3, :3]
            return rotation_error_deg(R, avoid_R_body2cam) > FLIP_MIN_DEG

    graph, values, best = solve_window(InitWindow(graph, values, frames, motions), candidates, cfg.motion,
                                       cfg.lifecycle.init_iterations, accept)  # fmt: skip
    cv = cfg.motion.motion_model == "constant_velocity"
    t_last = frames[-1].t_s
    track = Track(new_smoother(cfg), MirrorTest(cfg.mirror), candidates[0], landmarks, epoch, epoch_t, t_last, t_last,
                  frames[-1], prev=frames[-2] if cv else None)  # fmt: skip
    stamps = track.stamps(frames, t_last)
    stamps[keys.scale(epoch)] = epoch_t
    track.solve(graph, values, stamps, frames[-1].i, t_last, motions[-1], cfg.motion)
    if track.prev is not None:  # the window's last interval: the first motion factor's and prediction's
        track.pose_before = track.smoother.pose3(keys.pose(track.prev.i))
        track.velocity = velocity(track.pose_before, track.pose, t_last - track.prev.t_s, motions[-1])
    return Started(track, graph, values, frames, best, n_stereo, n_mono)
