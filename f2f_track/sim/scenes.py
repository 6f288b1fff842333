"""Random single-frame scenes for training and testing keypoint detectors on renders.

A scene is a diver (ANSUR II body, one of the canonical orientations turned by a random yaw and
tilted a little, at 1-4 m, anywhere in the field of view and sometimes partly outside it), a limb
pose, a flutter kick, water, and now and then a box occluder. :func:`render_scene` draws it
through a rig and scales it to a detector's input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from f2f_track.geometry.rig import StereoRig
from f2f_track.sim.poses import CANONICAL_POSES, axis_rotation, canonical_body2cam
from f2f_track.sim.render import POSES, StereoRender, Water, render_stereo
from f2f_track.sim.scenarios import BoxOccluder, sample_shape

__all__ = ["Scene", "random_scene", "render_scene", "scenario_frames"]


@dataclass(frozen=True)
class Scene:
    body2cam: np.ndarray  # (4, 4) in the left camera frame
    shape_body: np.ndarray  # (6, 3)
    pose: str
    kick: float
    water: Water
    box: BoxOccluder | None


def random_scene(rng: np.random.Generator, rig: StereoRig, distance_m=(1.0, 4.0)) -> Scene:
    """A scene whose diver's centroid projects inside the left image (its limbs may not)."""
    orientation = list(CANONICAL_POSES)[int(rng.integers(len(CANONICAL_POSES)))]
    z = rng.uniform(*distance_m)
    T = canonical_body2cam(orientation, z)
    turn = (
        axis_rotation(1, rng.uniform(-np.pi, np.pi))
        @ axis_rotation(0, rng.normal(0, 0.25))
        @ axis_rotation(2, rng.normal(0, 0.25))
    )
    T[:3, :3] = turn @ T[:3, :3]
    K = rig.left.K
    w, h = rig.size
    u, v = rng.uniform(0.15 * w, 0.85 * w), rng.uniform(0.15 * h, 0.85 * h)
    T[:3, 3] = z * np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
    box = None
    if rng.random() < 0.2:
        x = T[0, 3] * 0.5
        box = BoxOccluder(depth_m=rng.uniform(0.6, 0.8) * z, width_m=rng.uniform(0.1, 0.4),
                          height_m=rng.uniform(0.3, 2.0), x0_m=x + rng.uniform(-0.4, 0.4), x1_m=x,
                          y_m=rng.uniform(-0.5, 0.5), t0_s=0.0, t1_s=1.0)  # fmt: skip
    return Scene(T, sample_shape(rng), list(POSES)[int(rng.integers(len(POSES)))], float(rng.normal(0, 0.3)),
                 Water.sample(rng), box)  # fmt: skip


def render_scene(scene: Scene, rig: StereoRig, rng: np.random.Generator) -> StereoRender:
    """Both views of ``scene`` through ``rig`` (the box, if any, at ``x0_m``)."""
    return render_stereo(rig, scene.body2cam, scene.shape_body, rng, pose=scene.pose, water=scene.water,
                         kick=scene.kick, box=scene.box, t_s=0.0)  # fmt: skip


def scenario_frames(
    scenario, water: Water | None = None, seed: int = 0, pose: str = "relaxed", with_render: bool = False
):
    """Render every frame of a :class:`~f2f_track.sim.scenarios.Scenario` (its poses and
    articulated shapes, one water for the whole dive, a slow flutter kick): an iterator of
    :class:`~f2f_track.io.images.StereoFrame` (with ``with_render``, of ``(frame, StereoRender)``
    pairs, for the rendered keypoints and their visibility). The scenario's own detections are not
    used; its ground truth stays valid for what a detector finds in these images."""
    from f2f_track.io.images import StereoFrame

    rng = np.random.default_rng(seed)
    water = water or Water.sample(rng)
    for j, t in enumerate(scenario.t_s):
        r = render_stereo(scenario.rig, scenario.body2cam[j], scenario.shape_body[j], rng, pose=pose, water=water,
                          kick=0.3 * np.sin(2 * np.pi * t / 1.5))  # fmt: skip
        frame = StereoFrame(
            float(t), r.left, r.right, (f"render:{scenario.name}:{j}:left", f"render:{scenario.name}:{j}:right")
        )
        yield (frame, r) if with_render else frame
