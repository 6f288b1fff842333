"""BioVision Hierarchy (BVH) motion capture: the skeleton, its channels, forward kinematics.

A BVH file has a ``HIERARCHY`` (``ROOT``/``JOINT`` blocks with an ``OFFSET`` from the parent,
``CHANNELS`` and children; ``End Site`` leaves) and a ``MOTION`` section (``Frames:``,
``Frame Time:``, one row of channel values per frame). Rotations are in degrees; a joint's local
rotation is the product of its rotation channels in the order listed (``Zrotation Yrotation
Xrotation``: ``Rz @ Ry @ Rx``); a child sits at ``parent + R_parent @ OFFSET``. The root's
position comes from its position channels alone: some exporters also write the first frame's
position into the root's OFFSET (ACCAD), which adding would count twice.

Units are whatever the file used (CMU: 0.05644 m per unit; ACCAD: cm): :func:`guess_metres_per_unit`
tells them from the legs. Coordinates are BVH's own, Y up; :mod:`f2f_track.sim.mocap` turns them
into ours. Nothing in a file is executed; malformed files raise :class:`MotionCaptureError` naming
the line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from f2f_track.errors import MotionCaptureError

__all__ = ["Joint", "Motion", "read_bvh", "parse_bvh", "guess_metres_per_unit", "MAX_BVH_BYTES"]

#: A larger file is refused before it is read (the largest CMU takes are about 10 MB).
MAX_BVH_BYTES = 200 * 2**20
_ROTATIONS = {"Xrotation": 0, "Yrotation": 1, "Zrotation": 2}
_POSITIONS = {"Xposition": 0, "Yposition": 1, "Zposition": 2}


@dataclass
class Joint:
    """One joint: its name, parent index (-1 for the root), offset from the parent (3,), channel
    names, and the column of its first channel in a motion row."""

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...] = ()
    column: int = 0
    children: list[int] = field(default_factory=list)


@dataclass(frozen=True)
class Motion:
    """A parsed take: ``joints`` in file order (parents before children), ``frame_time_s``, and
    ``values`` (N, channels) in the file's units and degrees."""

    joints: tuple[Joint, ...]
    frame_time_s: float
    values: np.ndarray
    source: str = "<string>"

    def index(self, name: str) -> int:
        """The index of the joint called ``name``; MotionCaptureError naming it if there is none."""
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise MotionCaptureError(f"{self.source}: no joint {name!r} (joints: {', '.join(j.name for j in self.joints)})")

    @property
    def n_frames(self) -> int:
        return int(self.values.shape[0])

    def positions(self, frames=None) -> np.ndarray:
        """Joint positions (F, J, 3) of the given frame indices (all by default) by forward
        kinematics, in the file's units and axes."""
        rows = self.values if frames is None else self.values[np.asarray(frames)]
        return forward_kinematics(self.joints, rows)[0]


def _rotation(axis: int, deg: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) about coordinate axis ``axis`` by ``deg`` degrees (F,)."""
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[..., axis, axis] = 1.0
    R[..., i, i] = R[..., j, j] = c
    R[..., i, j], R[..., j, i] = -s, s
    return R


def forward_kinematics(joints, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (F, J, 3) and global rotations (F, J, 3, 3) of every joint for motion rows
    (F, channels)."""
    rows = np.atleast_2d(np.asarray(rows, dtype=np.float64))
    F = rows.shape[0]
    P = np.zeros((F, len(joints), 3))
    R = np.zeros((F, len(joints), 3, 3))
    for k, joint in enumerate(joints):
        local = np.broadcast_to(np.eye(3), (F, 3, 3)).copy()
        position = None
        for c, name in enumerate(joint.channels):
            value = rows[:, joint.column + c]
            if name in _ROTATIONS:
                local = local @ _rotation(_ROTATIONS[name], value)
            else:
                position = np.zeros((F, 3)) if position is None else position
                position[:, _POSITIONS[name]] = value
        if joint.parent < 0:
            P[:, k] = position if position is not None else joint.offset
            R[:, k] = local
        else:
            P[:, k] = P[:, joint.parent] + np.einsum("fij,j->fi", R[:, joint.parent], joint.offset)
            if position is not None:  # a non-root joint with position channels moves by them
                P[:, k] += np.einsum("fij,fj->fi", R[:, joint.parent], position)
            R[:, k] = R[:, joint.parent] @ local
    return P, R


def _numbers(tokens: list[str], n: int, what: str, where: str) -> np.ndarray:
    if len(tokens) != n:
        raise MotionCaptureError(f"{where}: {what} needs {n} numbers, got {len(tokens)}")
    try:
        values = np.array([float(t) for t in tokens])
    except ValueError:
        raise MotionCaptureError(f"{where}: {what}: not a number in {' '.join(tokens)!r}") from None
    if not np.isfinite(values).all():
        raise MotionCaptureError(f"{where}: {what}: not finite ({' '.join(tokens)})")
    return values


def parse_bvh(text: str, source: str = "<string>") -> Motion:
    """Parse BVH text; MotionCaptureError naming the line on anything malformed."""
    lines = text.splitlines()
    joints: list[Joint] = []
    stack: list[int] = []
    pending: int | None = None  # the joint whose "{" comes next
    end_site = False
    n_channels = 0
    k = 0

    def where(i: int) -> str:
        return f"{source}, line {i + 1}"

    while k < len(lines) and not lines[k].strip():
        k += 1
    if k >= len(lines) or lines[k].strip() != "HIERARCHY":
        raise MotionCaptureError(f"{where(k)}: expected HIERARCHY")
    k += 1
    depth = 0
    while k < len(lines):
        tokens = lines[k].split()
        k += 1
        if not tokens:
            continue
        head = tokens[0]
        if head in ("ROOT", "JOINT"):
            if (head == "ROOT") != (not joints) or len(tokens) != 2:
                raise MotionCaptureError(f"{where(k - 1)}: unexpected {' '.join(tokens)!r}")
            parent = stack[-1] if stack else -1
            joints.append(Joint(tokens[1], parent, np.zeros(3)))
            if parent >= 0:
                joints[parent].children.append(len(joints) - 1)
            pending = len(joints) - 1
        elif head == "End" and tokens[1:] == ["Site"]:
            end_site = True
        elif head == "{":
            depth += 1
            if pending is not None:
                stack.append(pending)
                pending = None
            elif not end_site:
                raise MotionCaptureError(f"{where(k - 1)}: '{{' without a joint")
        elif head == "}":
            depth -= 1
            if depth < 0:
                raise MotionCaptureError(f"{where(k - 1)}: unbalanced '}}'")
            if end_site:
                end_site = False
            else:
                stack.pop()
            if depth == 0:
                break
        elif head == "OFFSET":
            offset = _numbers(tokens[1:], 3, "OFFSET", where(k - 1))
            if not end_site:
                if not stack:
                    raise MotionCaptureError(f"{where(k - 1)}: OFFSET outside a joint")
                joints[stack[-1]].offset = offset
        elif head == "CHANNELS":
            if not stack or end_site:
                raise MotionCaptureError(f"{where(k - 1)}: CHANNELS outside a joint")
            try:
                count = int(tokens[1])
            except (IndexError, ValueError):
                raise MotionCaptureError(f"{where(k - 1)}: CHANNELS needs a count") from None
            names = tuple(tokens[2:])
            if count != len(names) or not 0 < count <= 6:
                raise MotionCaptureError(f"{where(k - 1)}: CHANNELS says {count} but lists {len(names)}")
            unknown = [n for n in names if n not in _ROTATIONS and n not in _POSITIONS]
            if unknown:
                raise MotionCaptureError(f"{where(k - 1)}: unknown channel {unknown[0]!r}")
            joint = joints[stack[-1]]
            joint.channels, joint.column = names, n_channels
            n_channels += count
        else:
            raise MotionCaptureError(f"{where(k - 1)}: unexpected {head!r} in HIERARCHY")
    if depth != 0 or not joints:
        raise MotionCaptureError(f"{where(k - 1)}: HIERARCHY ends before its joints are closed")
    while k < len(lines) and not lines[k].strip():
        k += 1
    if k >= len(lines) or lines[k].strip() != "MOTION":
        raise MotionCaptureError(f"{where(k)}: expected MOTION")
    frames_m = re.fullmatch(r"Frames:\s*(\d+)", lines[k + 1].strip()) if k + 1 < len(lines) else None
    if frames_m is None:
        raise MotionCaptureError(f"{where(k + 1)}: expected 'Frames: N'")
    time_m = re.fullmatch(r"Frame Time:\s*(\S+)", lines[k + 2].strip()) if k + 2 < len(lines) else None
    try:
        frame_time = float(time_m.group(1)) if time_m else math.nan
    except ValueError:
        frame_time = math.nan
    if not (math.isfinite(frame_time) and 0 < frame_time < 10):
        raise MotionCaptureError(f"{where(k + 2)}: expected 'Frame Time: seconds' (0 to 10 s)")
    n_frames = int(frames_m.group(1))
    first = k + 3
    rows = [line for line in lines[first:] if line.strip()]
    if len(rows) != n_frames:
        raise MotionCaptureError(f"{where(first)}: 'Frames: {n_frames}' but {len(rows)} rows of motion "
                                 "(truncated or padded)")  # fmt: skip
    values = np.empty((n_frames, n_channels))
    r = 0
    for i in range(first, len(lines)):
        if not lines[i].strip():
            continue
        values[r] = _numbers(lines[i].split(), n_channels, f"frame {r}", where(i))
        r += 1
    return Motion(tuple(joints), frame_time, values, source)


def read_bvh(path) -> Motion:
    """Read a BVH file; MotionCaptureError naming the file (and line) when it cannot be used."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_BVH_BYTES:
            raise MotionCaptureError(f"{path}: {size} bytes, more than the {MAX_BVH_BYTES} a BVH take may have")
        text = path.read_text(encoding="utf-8", errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise MotionCaptureError(f"{path}: cannot read ({exc})") from None
    return parse_bvh(text, str(path))


def guess_metres_per_unit(motion: Motion, hip: str, knee: str, ankle: str) -> float:
    """Metres per file unit from the rest-pose leg (thigh + shin offsets), taken as 0.83 m for an
    adult (CMU's 14.89 units = 0.84 m; ACCAD's 80.3 cm): one of CMU units (0.0564), inches
    (0.0254), cm (0.01), mm (0.001) or m (1), whichever is nearest on a log scale."""
    legs = np.linalg.norm(motion.joints[motion.index(knee)].offset) + np.linalg.norm(
        motion.joints[motion.index(ankle)].offset)
    if not legs > 0:
        raise MotionCaptureError(f"{motion.source}: zero-length leg ({hip} -> {knee} -> {ankle})")
    guess = 0.83 / legs
    units = np.array([0.05644, 0.0254, 0.01, 0.001, 1.0])
    return float(units[np.argmin(np.abs(np.log(units / guess)))])
