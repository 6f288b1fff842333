"""A keypoint detector on rendered dives: its detections as a log with the dive's ground truth.

:func:`detect_dive` renders every frame of a simulated dive (:func:`f2f_track.sim.scenes.scenario_frames`),
runs the detector on both views and returns a :class:`~f2f_track.io.log.Log` carrying the dive's
true body frames and shapes, so :func:`f2f_track.app.replay.replay` scores the tracker, the Kalman
baseline and the per-frame method on what the detector actually found.
"""

from __future__ import annotations

import time

import numpy as np

from f2f_track.io.log import Log
from f2f_track.sim.scenarios import Scenario
from f2f_track.sim.scenes import scenario_frames

__all__ = ["detect_dive"]


def detect_dive(detector, scenario: Scenario, seed: int = 0, frame_callback=None
                ) -> tuple[Log, np.ndarray, np.ndarray]:  # fmt: skip
    """Detections of every rendered frame, as a log with ground truth; the seconds each stereo
    detection took (N,); and the detector's pixel error on every keypoint visible in the renders
    (M,), both views. ``frame_callback(j, frame, left, right)`` sees every frame (for overlays)."""
    left, right, seconds, errors = [], [], [], []
    for j, (frame, render) in enumerate(scenario_frames(scenario, seed=seed, with_render=True)):
        t0 = time.perf_counter()
        kl, kr = detector.stereo(frame.left, frame.right)
        seconds.append(time.perf_counter() - t0)
        left.append(kl)
        right.append(kr)
        for kp, uv, vis in ((kl, render.uv_left, render.visible_left), (kr, render.uv_right, render.visible_right)):
            errors += list(np.linalg.norm(kp[vis, :2] - uv[vis], axis=1))
        if frame_callback is not None:
            frame_callback(j, frame, kl, kr)
    log = Log(scenario.t_s.copy(), np.array(left), np.array(right), rig=scenario.rig, body2cam=scenario.body2cam,
              shape_body=scenario.shape_body, meta={"scenario": scenario.name, "detector": detector.source,
                                                    "render_seed": seed})  # fmt: skip
    return log, np.array(seconds), np.array(errors)
