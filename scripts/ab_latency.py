"""Two versions of the tracker in one process, frame by frame on the same frames: the update
latency of each, the order alternating every frame, so that a machine whose speed drifts
between runs cannot favour either.

Usage::

    python scripts/ab_latency.py BEFORE_CHECKOUT AFTER_CHECKOUT [--duration-s 300] [--rig FILE]

Each checkout's ``f2f_track`` is copied into a temporary folder under its own name (every
``f2f_track`` in its source renamed), and both are imported side by side. Prints each version's
median and 99th percentile (frames after the first 100, or the first quarter of a shorter dive)
and their ratio, and in how many frames the two gave the same setpoint.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _importable_copy(checkout: Path, name: str, folder: Path):
    """``checkout/f2f_track`` as the package ``name`` under ``folder``."""
    dst = folder / name
    shutil.copytree(checkout / "f2f_track", dst, ignore=shutil.ignore_patterns("__pycache__"))
    for f in dst.rglob("*.py"):
        f.write_text(re.sub(r"\bf2f_track\b", name, f.read_text()))
    return importlib.import_module(name)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--duration-s", type=float, default=300.0, help="length of the generated dive, seconds")
    ap.add_argument("--rig", type=Path, default=None, help="calibration file (default: the after checkout's paper rig)")
    args = ap.parse_args(argv)
    rig_path = args.rig or args.after / "calib" / "paper_640x480.yaml"
    with tempfile.TemporaryDirectory() as tmp:
        sys.path.insert(0, tmp)
        versions = {k: _importable_copy(p, f"f2f_{k}", Path(tmp)) for k, p in (("before", args.before),
                                                                               ("after", args.after))}  # fmt: skip
        scenarios = importlib.import_module("f2f_after.sim.scenarios")
        detector = importlib.import_module("f2f_after.sim.detector").DetectorModel(sigma_px=10.0)
        rigs = {k: v.load_rig(rig_path) for k, v in versions.items()}
        spec = dataclasses.replace(scenarios.SCENARIOS["station_keeping"], duration_s=args.duration_s, rate_hz=15.0)
        sc = scenarios.make_scenario(spec, rigs["after"], detector, seed=0)
        sigma = detector.sigma_at(rigs["after"].size[0])
        trackers = {k: v.Tracker(rigs[k], sigma_px=sigma) for k, v in versions.items()}
        latency = {k: [] for k in trackers}
        same = 0
        for j in range(sc.t_s.size):
            out = {}
            for k in ("before", "after") if j % 2 == 0 else ("after", "before"):
                t0 = time.perf_counter()
                out[k] = trackers[k].update(sc.t_s[j], sc.left[j], sc.right[j])
                latency[k].append(time.perf_counter() - t0)
            a, b = out["before"], out["after"]
            same += (a is None and b is None) or (a is not None and b is not None
                                                  and np.array_equal(a.setpoint_px, b.setpoint_px))  # fmt: skip
    warm = min(100, sc.t_s.size // 4)  # after the initialisation
    ms = {k: np.array(v[warm:]) * 1e3 for k, v in latency.items()}
    for k, v in ms.items():
        print(f"{k:7} update() median {np.median(v):.3f} ms  p99 {np.percentile(v, 99):.3f} ms")
    print(f"after / before: median {np.median(ms['after']) / np.median(ms['before']):.3f}, p99 "
          f"{np.percentile(ms['after'], 99) / np.percentile(ms['before'], 99):.3f}; the same setpoint in {same} of "
          f"{sc.t_s.size} frames")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
