"""Did a change leave every bench figure as it was? Compare two folders of bench outputs.

Usage::

    python scripts/same_outputs.py BEFORE AFTER [--root PATH ...]

Each folder holds what the benches wrote (``--json`` files, anything else in JSON, and the
printed tables as ``*.txt``). JSON files are compared exactly after dropping their timing
fields (latencies, frames per second, the ``timing`` lists; and ``source``, a path). Printed
tables are compared line by line with what varies between runs masked: numbers with two
decimals (the latency columns; the other two-decimal figures are also in the JSON), the
``frames/s`` column of the replay table, and the ``--root`` paths each run was made from. Exit
code 0 when everything is the same, 1 otherwise (each difference printed).
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys
from pathlib import Path

TIMING = {"latency_ms", "source", "latency_median_ms", "latency_p99_ms", "frames_per_s", "timing",
          "latency_ms_median", "latency_ms_p99", "wall_s", "seconds"}  # fmt: skip
_TWO_DECIMALS = re.compile(r" *-?\d+\.\d\d(?!\d)")
_REPLAY_ROW = re.compile(r"^(tracker|kalman|per-frame)")


def without_timing(value):
    """A JSON value without its timing fields, at any depth."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def masked(line: str, roots: list[str]) -> str:
    """A printed line with what varies between runs replaced by placeholders."""
    line = _TWO_DECIMALS.sub(" #.##", line)
    for root in roots:
        line = line.replace(root, "ROOT")
    if _REPLAY_ROW.match(line) and len(line.split()) in (12, 13):  # replay: frames/s is a timing
        head, _, last = line.rsplit(None, 2)
        line = f"{head} FPS {last}"
    return line


def compare(before: Path, after: Path, roots: list[str]) -> list[str]:
    """Every difference between the two folders, as lines to print (none: the same)."""
    out = []
    for a in sorted(before.rglob("*.json")):
        b = after / a.relative_to(before)
        if not b.is_file():
            out.append(f"missing: {b}")
        elif without_timing(json.loads(a.read_text())) != without_timing(json.loads(b.read_text())):
            out.append(f"differs: {a.relative_to(before)}")
    for a in sorted(before.glob("*.txt")):
        b = after / a.name
        if not b.is_file():
            out.append(f"missing: {b}")
            continue
        lines = [[masked(s, roots) for s in f.read_text().splitlines() if not s.startswith("wrote ")] for f in (a, b)]
        diff = list(difflib.unified_diff(*lines, str(a), str(b), lineterm="", n=0))
        if diff:
            out.append(f"differs: {a.name}")
            out += [f"    {s}" for s in diff]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--root", action="append", default=[], help="a checkout the outputs name (masked)")
    args = ap.parse_args(argv)
    differences = compare(args.before, args.after, args.root)
    for line in differences:
        print(line)
    n = len(list(args.before.rglob("*.json"))) + len(list(args.before.glob("*.txt")))
    print(f"{n} outputs compared: " + ("the same" if not differences else "differences above"))
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
