"""What the commands share: option types that check their values, the ``--rig``, ``--force``
and parallel options, the rig they resolve to, and the JSON rows of a bench."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from f2f_track.geometry.rig import StereoRig
from f2f_track.io.calib import DEFAULT_RIG, load_rig
from f2f_track.io.outputs import atomic_text

__all__ = ["Parser", "usage_error", "positive", "finite", "count", "seed", "poses", "add_rig", "add_force",
           "add_parallel", "resolve_rig", "write_rows_json", "DEFAULT_RIG_HELP", "CAMERA_MOTIONS"]  # fmt: skip

#: What the tracker may be told of the camera's motion in the closed loop.
CAMERA_MOTIONS = ("none", "odometry", "commanded")
#: The default rig as ``--rig`` help names it.
DEFAULT_RIG_HELP = f"calib/{DEFAULT_RIG.name}"


class Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (``f2f-track: error: ...``, exit code 2), as the
    commands' own input errors (exit code 1)."""

    def error(self, message: str):
        print(f"f2f-track: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def usage_error(message: str):
    """One line on stderr and exit code 2, as argparse does for a bad option."""
    print(f"f2f-track: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _number(text: str, what: str, ok) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
    return value


def positive(text: str) -> float:
    return _number(text, "a positive finite number", lambda v: math.isfinite(v) and v > 0)


def finite(text: str) -> float:
    return _number(text, "a finite number", math.isfinite)


def _whole(text: str, smallest: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < smallest:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
    return value


def count(text: str) -> int:
    return _whole(text, 1, "a positive whole number")


def seed(text: str) -> int:
    return _whole(text, 0, "a seed (a whole number >= 0)")


def poses() -> tuple[str, ...]:
    """The canonical diver poses (:data:`f2f_track.sim.poses.CANONICAL_POSES`)."""
    from f2f_track.sim.poses import CANONICAL_POSES

    return tuple(CANONICAL_POSES)


def add_force(parser) -> None:
    parser.add_argument("--force", action="store_true", help="replace outputs that exist (else they are refused)")


def add_parallel(parser) -> None:
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="'serial' (here, one task after another), or a Dask scheduler's address "
                             "(tcp://host:8786); default: a Dask LocalCluster on this machine")  # fmt: skip
    parser.add_argument("--workers", type=count, help="LocalCluster worker processes (default: one per CPU core)")


class _RigPaths(argparse.Action):
    """``--rig FILE [RIGHT]``: one or two paths."""

    def __call__(self, parser, namespace, values, option_string=None):
        if len(values) > 2:
            parser.error(f"{option_string} takes one calibration file or a ROS pair (two), got {len(values)}")
        setattr(namespace, self.dest, values)


def add_rig(parser: argparse.ArgumentParser, default: str = DEFAULT_RIG_HELP) -> None:
    parser.add_argument("--rig", type=Path, nargs="+", action=_RigPaths, metavar="FILE",
                        help=f"calibration file (OpenCV, Kalibr, ORB-SLAM, a DSO folder), or the left and right "
                             f"camera_info of a ROS pair (default: {default})")  # fmt: skip


def resolve_rig(paths) -> StereoRig:
    """The rig of ``--rig``: one file, or a ROS camera_info pair (left, right); without one, the
    default rig (:data:`f2f_track.io.calib.DEFAULT_RIG`)."""
    return load_rig(*(paths or [DEFAULT_RIG]))


def write_rows_json(path, rows, **extra) -> None:
    """A bench's rows as ``{"rows": [...], "timing": [...]}``: the results without any wall-clock
    figure (the same for a serial and a parallel run), and the timings apart, row by row;
    ``extra``: more top-level entries (JSON-ready), e.g. a bench's verdicts."""
    if path is None:
        return
    from dataclasses import fields, is_dataclass

    from f2f_track.app.replay import TIMING_FIELDS

    def plain(v):
        if is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in fields(v) if f.name not in TIMING_FIELDS}
        if isinstance(v, tuple | list):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, float) and not math.isfinite(v):
            return None
        return v.item() if isinstance(v, np.generic) else v

    timing = [[{"method": s.method, **{k: plain(getattr(s, k)) for k in TIMING_FIELDS if hasattr(s, k)}}
               for s in getattr(r, "summaries", ())] for r in rows]  # fmt: skip
    atomic_text(path, json.dumps({"rows": [plain(r) for r in rows], "timing": timing, **plain(extra)}, indent=1))
    print(f"wrote {path}")
