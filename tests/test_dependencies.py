"""The dependency ranges: .ci/lowest.txt (what CI runs the suite on a second time) pins each core
dependency at the lowest release its range in pyproject.toml admits."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _ranges() -> dict[str, tuple[str, str]]:
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    out = {}
    for d in deps:
        m = re.fullmatch(r"([A-Za-z0-9_.-]+)>=([0-9.]+),<([0-9.]+)", d.replace(" ", ""))
        assert m, f"{d!r}: every core dependency has a lower and an upper bound"
        out[m.group(1).lower()] = (m.group(2), m.group(3))
    return out


def _pins() -> dict[str, str]:
    lines = (ROOT / ".ci" / "lowest.txt").read_text().splitlines()
    pins = (line.split("#")[0].strip() for line in lines)
    return {name.lower(): version for name, version in (p.split("==") for p in pins if p)}


def _release(v: str) -> tuple[int, ...]:
    return tuple(int(x) for x in v.split("."))


def test_every_core_dependency_is_pinned_at_the_bottom_of_its_range():
    ranges, pins = _ranges(), _pins()
    assert set(pins) == set(ranges)
    for name, (low, high) in ranges.items():
        pin = _release(pins[name])
        assert _release(low) <= pin < _release(high), name
        assert pin[: len(_release(low))] == _release(low), f"{name}: {pins[name]} is not the lowest {low}.x"


def test_ci_runs_the_suite_on_the_lowest_versions():
    run = (ROOT / ".ci" / "run").read_text()
    assert "make test" in run and "-c .ci/lowest.txt" in run and "pytest" in run.split("lowest.txt", 1)[1]
