"""TUM trajectories (what ``evo_ape tum`` reads): ``timestamp tx ty tz qx qy qz qw`` a line.

Seconds and metres, space separated, ``#`` comments allowed. We write ``body2cam``: the diver's
body frame in the left camera frame (docs/conventions.md). The quaternion order is x, y, z, w
here and only here (``quat_xyzw``). evo is GPL: call it as a tool, do not import it.
"""

from __future__ import annotations

from pathlib import Path

import gtsam
import numpy as np

from f2f_track.errors import LogFormatError
from f2f_track.io.outputs import atomic_text

__all__ = ["write_tum", "read_tum"]


def write_tum(path, t_s, body2cam, comment: str | None = None) -> None:
    """Write poses (N, 4, 4) at times (N,) as a TUM file; frames with a NaN pose are left out."""
    t_s, T = np.asarray(t_s, dtype=np.float64), np.asarray(body2cam, dtype=np.float64)
    if T.shape != (t_s.size, 4, 4):
        raise ValueError(f"expected body2cam of shape ({t_s.size}, 4, 4), got {T.shape}")
    lines = [f"# {line}" for line in (comment or "").splitlines()]
    lines.append("# timestamp tx ty tz qx qy qz qw (body2cam, seconds, metres)")
    for t, M in zip(t_s, T, strict=True):
        if not np.isfinite(M).all():
            continue
        q = gtsam.Rot3(M[:3, :3]).toQuaternion()
        quat_xyzw = (q.x(), q.y(), q.z(), q.w())
        lines.append(" ".join(f"{v:.9f}" for v in (t, *M[:3, 3], *quat_xyzw)))
    atomic_text(path, "\n".join(lines) + "\n")


def read_tum(path) -> tuple[np.ndarray, np.ndarray]:
    """Times (N,) and poses (N, 4, 4) of a TUM file; LogFormatError names a malformed line."""
    path = Path(path)
    t, poses = [], []
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            v = [float(x) for x in line.split()]
        except ValueError:
            raise LogFormatError(f"{path}: line {n}: non-numeric value") from None
        if len(v) != 8:
            raise LogFormatError(f"{path}: line {n}: {len(v)} values, expected 8")
        qx, qy, qz, qw = v[4:]
        M = np.eye(4)
        M[:3, :3] = gtsam.Rot3.Quaternion(qw, qx, qy, qz).matrix()
        M[:3, 3] = v[1:4]
        t.append(v[0])
        poses.append(M)
    return np.array(t), np.array(poses).reshape(-1, 4, 4)
