"""(Re)initialisation: candidate poses for a window of frames, and the window solved in batch.

Linearising the first frames at one noisy triangulation would freeze its depth error into the
fixed-lag smoother's marginals; a small batch over ``init_window_s`` first avoids that. Each
candidate pose is solved; the lowest final error wins.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import gtsam
import numpy as np

from f2f_track.geometry.body import invert_transform, kabsch, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.graph import keys
from f2f_track.tracker import builders

__all__ = ["candidate_poses", "InitWindow", "solve_window"]


def candidate_poses(rig: StereoRig, buffer, template: np.ndarray) -> list[gtsam.Pose3]:
    """Candidate ``camL2model`` poses of the first buffered frame.

    Rigid alignment of the template (6, 3) to the median triangulated keypoints (each frame's
    points moved into the first frame's camera where the camera's motion is known), and PnP of
    the template on the median left-image keypoints (all solutions of IPPE and SQPnP): with noisy
    disparities a foreshortened torso (prone, head toward the camera) is otherwise easily
    initialised back to front. ``buffer``: ``(frame, triangulation, motion)`` per frame.
    """
    P, cam2first = [], np.eye(4)
    for n, (_, pts, motion) in enumerate(buffer):
        if n and motion is not None:
            cam2first = cam2first @ motion[0].matrix()
        P.append(transform_points(cam2first, pts.P_cam))
    P = np.stack(P)
    seen = (~np.isnan(P[..., 0])).any(axis=0)
    candidates = []
    if seen.sum() >= 3:
        B = np.nanmedian(P[:, seen], axis=0)
        A = template[seen]
        R = kabsch(A - A.mean(axis=0), B - B.mean(axis=0))
        candidates.append((R, B.mean(axis=0) - R @ A.mean(axis=0)))
    uv = np.stack([np.where(pts.left_ok[:, None], frame.left[:, :2], np.nan) for frame, pts, _ in buffer])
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
    """The window's factors without motion priors, its start values, and per frame ``(i, t_s)``
    and the camera's motion from the frame before (None for the first or where unknown)."""

    graph: gtsam.NonlinearFactorGraph
    values: gtsam.Values
    poses: list
    motions: list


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
            chain.append(chain[-1] if motion is None else chain[-1].compose(motion[0]))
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
