"""Scenarios from real human motion capture: a BVH take's torso keypoints placed as a diver.

The six keypoints come from the skeleton by role, not by name (the CMU releases call the
upper-arm root ``LeftArm`` or ``LeftShoulder``): a shoulder is the parent of the elbow joint
(the upper-arm root, not the clavicle), a hip the parent of the knee, the neck the lowest neck joint
that is not a branch point of the arms (CMU's "lowerneck" is at the thorax, where the clavicles
start), the nose bridge a point fixed in the head joint's frame. :class:`JointMap`
names joints or offsets explicitly where a skeleton needs it.

Frames: BVH is Y up; the take is turned so that its mean body frame
(:func:`f2f_track.geometry.body.body_frame`) matches a canonical pose (:mod:`f2f_track.sim.poses`) at a
distance along the optical axis, about the take's own centroid, and the root's walking
translation is kept only in part (``translation_keep``): the articulation stays, the walk does
not carry the diver out of view.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from f2f_track.errors import MotionCaptureError
from f2f_track.geometry.body import body_frame
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.bvh import Motion, forward_kinematics, guess_metres_per_unit, read_bvh
from f2f_track.keypoints import KEYPOINTS
from f2f_track.sim.detector import DetectorModel
from f2f_track.sim.poses import canonical_body2cam
from f2f_track.sim.scenarios import Scenario, ScenarioSpec, _timestamps, scenario_from_points

__all__ = ["JointMap", "resolve_joints", "take_keypoints", "place_take", "mocap_scenario", "TakeKeypoints"]

_ELBOWS = ("ForeArm", "Elbow", "LowArm", "Forearm")
_KNEES = ("Leg", "Knee", "LowLeg", "Shin")
#: BVH (Y up, the subject facing +Z at rest) to our axes (y down): half a turn about x.
_BVH2WORLD = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class JointMap:
    """Which joints are the keypoints; None: found by role (see the module).

    ``nose_offset_m``: the nose bridge in the head joint's frame, metres (BVH axes: y up, z the
    way the face looks at rest); ``translation_keep``: the fraction of the root's translation
    kept when the take is placed.
    """

    head: str | None = None
    neck: str | None = None
    left_shoulder: str | None = None
    right_shoulder: str | None = None
    left_hip: str | None = None
    right_hip: str | None = None
    nose_offset_m: tuple[float, float, float] = (0.0, 0.06, 0.09)
    metres_per_unit: float | None = None
    translation_keep: float = 0.2


def _by_suffix(motion: Motion, side: str, suffixes: tuple[str, ...]) -> int | None:
    names = {j.name: i for i, j in enumerate(motion.joints)}
    for suffix in suffixes:
        for name in (f"{side}{suffix}", f"{side[0]}{suffix}"):
            if name in names:
                return names[name]
    return None


def resolve_joints(motion: Motion, jmap: JointMap = JointMap()) -> dict[str, int]:
    """Joint index per role: ``head``, ``neck``, the shoulders and the hips; MotionCaptureError
    naming the role and the joints there are when one cannot be found (or a named one is missing)."""
    out = {}
    for side in ("Left", "Right"):
        for role, children in ((f"{side.lower()}_shoulder", _ELBOWS), (f"{side.lower()}_hip", _KNEES)):
            named = getattr(jmap, role)
            if named is not None:
                out[role] = motion.index(named)
                continue
            child = _by_suffix(motion, side, children)
            if child is None or motion.joints[child].parent < 0:
                raise MotionCaptureError(f"{motion.source}: no joint for {role} (looked for the parent of "
                                         f"{side}{'/'.join(children)}); name it in the joint map")  # fmt: skip
            out[role] = motion.joints[child].parent
    out["head"] = motion.index(jmap.head or "Head")
    if jmap.neck is not None:
        out["neck"] = motion.index(jmap.neck)
    else:
        out["neck"] = _neck(motion, out)
    return out


def _ancestors(motion: Motion, k: int) -> list[int]:
    out = []
    while k >= 0:
        out.append(k)
        k = motion.joints[k].parent
    return out


def _neck(motion: Motion, roles: dict[str, int]) -> int:
    """The lowest joint on the way from where the arms branch off to the head that is not at the
    branch point itself, a neck-named one first (CMU's "lowerneck" sits at the thorax, at the
    clavicles' root; ACCAD's "Neck" near C7)."""
    left = _ancestors(motion, roles["left_shoulder"])
    branch = next(k for k in _ancestors(motion, roles["right_shoulder"]) if k in left)
    chain = _ancestors(motion, motion.joints[roles["head"]].parent)
    if branch not in chain:
        return chain[0]
    above = list(reversed(chain[: chain.index(branch)]))  # from just above the branch up to the head's parent
    moved, candidates = 0.0, []
    for k in above:
        moved += float(np.linalg.norm(motion.joints[k].offset))
        if moved > 1e-9:
            candidates.append(k)
    named = [k for k in candidates if "neck" in motion.joints[k].name.lower()]
    return (named or candidates or [chain[0]])[0]


@dataclass(frozen=True)
class TakeKeypoints:
    """A take's six keypoints ``P`` (F, 6, 3) in metres, our axes (y down), at ``t_s`` (F,)."""

    t_s: np.ndarray
    P: np.ndarray
    source: str


def take_keypoints(motion: Motion, jmap: JointMap = JointMap()) -> TakeKeypoints:
    """The keypoints of every frame, a synthetic T-pose first frame skipped (a jump of more than
    20 leg lengths per second to the next frame)."""
    roles = resolve_joints(motion, jmap)
    if jmap.metres_per_unit is not None:
        unit = float(jmap.metres_per_unit)
    else:
        knee = _by_suffix(motion, "Left", _KNEES)
        if knee is None or not motion.joints[knee].children:
            raise MotionCaptureError(f"{motion.source}: no left knee and ankle to guess the units from; give "
                                     "metres_per_unit in the joint map")  # fmt: skip
        ankle = motion.joints[knee].children[0]
        unit = guess_metres_per_unit(motion, motion.joints[roles["left_hip"]].name, motion.joints[knee].name,
                                     motion.joints[ankle].name)  # fmt: skip
    P_joint, R_joint = forward_kinematics(motion.joints, motion.values)
    P_joint = P_joint * unit
    order = {"nose_bridge": None, "neck": "neck", "left_shoulder": "left_shoulder",
             "right_shoulder": "right_shoulder", "left_hip": "left_hip", "right_hip": "right_hip"}  # fmt: skip
    P = np.empty((motion.n_frames, len(KEYPOINTS), 3))
    for k, name in enumerate(KEYPOINTS):
        role = order[name]
        if role is None:
            h = roles["head"]
            P[:, k] = P_joint[:, h] + np.einsum("fij,j->fi", R_joint[:, h], np.asarray(jmap.nose_offset_m))
        else:
            P[:, k] = P_joint[:, roles[role]]
    t_s = np.arange(motion.n_frames) * motion.frame_time_s
    if motion.n_frames > 2:
        leg = 0.83
        jump = np.abs(P_joint[1] - P_joint[0]).max() / motion.frame_time_s / leg
        usual = np.abs(P_joint[2] - P_joint[1]).max() / motion.frame_time_s / leg
        if jump > 20.0 and jump > 10 * max(usual, 1e-9):
            P, t_s = P[1:], t_s[1:] - t_s[1]
    return TakeKeypoints(t_s, P @ _BVH2WORLD.T, motion.source)


def _project_so3(M: np.ndarray) -> np.ndarray:
    """The rotation nearest M (3, 3) in the Frobenius norm: the chordal mean of rotations whose
    element-wise mean is M."""
    U, _, Vt = np.linalg.svd(M)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def place_take(take: TakeKeypoints, pose: str, distance_m: float, translation_keep: float = 0.2) -> np.ndarray:
    """The take's keypoints (F, 6, 3) in the left camera frame: turned about its centroid so its
    mean body frame is the canonical ``pose``'s, the centroid at ``distance_m`` on the optical
    axis at the first frame, its translation since then scaled by ``translation_keep``."""
    target = canonical_body2cam(pose, distance_m)
    frames = np.stack([body_frame(P) for P in take.P])
    R_mean = _project_so3(frames[:, :3, :3].mean(axis=0))
    turn = target[:3, :3] @ R_mean.T
    c = take.P.mean(axis=1)  # (F, 3)
    local = take.P - c[:, None, :]
    drift = translation_keep * (c - c[0])
    return local @ turn.T + (drift @ turn.T + target[:3, 3])[:, None, :]


def _resample(t_take: np.ndarray, P: np.ndarray, t_s: np.ndarray) -> np.ndarray:
    """Positions at ``t_s``, the take played back and forth if it is shorter (no jump)."""
    T = t_take[-1]
    phase = np.mod(t_s, 2 * T) if T > 0 else np.zeros_like(t_s)
    u = np.where(phase <= T, phase, 2 * T - phase)
    out = np.empty((t_s.size,) + P.shape[1:])
    flat = P.reshape(P.shape[0], -1)
    for j in range(flat.shape[1]):
        out.reshape(t_s.size, -1)[:, j] = np.interp(u, t_take, flat[:, j])
    return out


def mocap_scenario(take, rig: StereoRig, pose: str = "upright_facing", detector: DetectorModel | None = None,
                   seed: int = 0, duration_s: float = 30.0, rate_hz: float = 15.0, distance_m: float = 2.5,
                   jmap: JointMap = JointMap()) -> Scenario:  # fmt: skip
    """A scenario whose diver is a motion-capture take (a path, a :class:`~f2f_track.io.bvh.Motion`
    or :class:`TakeKeypoints`) placed in ``pose``; frame times with the scenarios' jitter and
    drops; detections from ``detector``."""
    if not isinstance(take, TakeKeypoints):
        take = take_keypoints(take if isinstance(take, Motion) else read_bvh(take), jmap)
    if take.t_s.size < 2:
        raise MotionCaptureError(f"{take.source}: fewer than two frames of motion")
    rng = np.random.default_rng(seed)
    t_s = _timestamps(ScenarioSpec(duration_s=duration_s, rate_hz=rate_hz), rng)
    placed = place_take(take, pose, distance_m, jmap.translation_keep)
    P_cam = _resample(take.t_s, placed, t_s)
    name = f"{take.source.rsplit('/', 1)[-1].removesuffix('.bvh')}:{pose}"
    return scenario_from_points(name, rig, t_s, P_cam, detector or DetectorModel(), rng)
