"""Mutation testing of the core with mutmut (``make mutants``; docs/mutation.md).

Usage::

    python scripts/mutants.py [--max-children 2] [--survivors]

1. mutmut's first pass records which tests call each mutated function (``[tool.mutmut]`` in
   pyproject.toml names the modules and the test folders).
2. Each function keeps only the tests of its own module: the mirrored test file
   (``f2f_track/tracker/track.py`` -> ``tests/tracker/test_track.py``) and the few test files
   named in :data:`ALSO` for its folder or module, of those that call it. A mutant in a helper
   deep under the tracker is then judged by the tests written for that part, not by every
   scenario that happens to pass through it.
3. mutmut runs every mutant against its function's tests, stopping at the first that fails.
   Results are kept in ``mutants/``: a rerun re-tests the functions whose code changed (mutmut)
   and those whose tests changed (a test added, removed or edited: this script resets their
   mutants' verdicts, which mutmut would keep).

Prints the score per module and in all (killed / (killed + survived + no tests + timeouts)), and
writes it to ``mutants/score.json``; ``--survivors`` lists each survivor with its diff.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MUTMUT = [sys.executable, "-m", "mutmut"]
#: Test files that judge a module besides its mirrored one, by folder or module (prefixes).
ALSO = {
    "f2f_track/geometry/": ["tests/geometry/"],
    "f2f_track/ibvs/": ["tests/ibvs/", "tests/tracker/test_control.py"],
    "f2f_track/graph/": ["tests/graph/"],
    "f2f_track/tracker/": ["tests/tracker/"],
    "f2f_track/io/calib/": ["tests/io/calib/"],
    "f2f_track/io/yaml_fields.py": ["tests/io/calib/"],
    "f2f_track/io/log.py": ["tests/io/test_outputs.py", "tests/fuzz/"],
    "f2f_track/io/outputs.py": ["tests/io/test_log.py"],
    "f2f_track/gate.py": ["tests/fuzz/"],
    "f2f_track/keypoints.py": ["tests/fuzz/"],
    "f2f_track/motion.py": ["tests/tracker/test_camera_motion.py"],
}


def module_of(mangled: str) -> str:
    """``f2f_track.tracker.track.xǁTrackǁpredict`` -> ``f2f_track/tracker/track.py``."""
    parts = mangled.split(".")
    for n in range(len(parts), 0, -1):
        path = ROOT.joinpath(*parts[:n]).with_suffix(".py")
        if path.is_file():
            return str(path.relative_to(ROOT))
    raise ValueError(f"no module for {mangled}")


def allowed(module: str) -> list[str]:
    """The test files and folders (prefixes) that judge ``module``."""
    rel = Path(module).relative_to("f2f_track")
    own = str(Path("tests") / rel.parent / f"test_{rel.name}")
    return [own] + [t for prefix, tests in ALSO.items() if module.startswith(prefix) for t in tests]


def select_tests(stats: dict) -> tuple[int, int]:
    """Keep each function's own tests in mutmut's stats; ``(tests before, after)`` in all."""
    before = after = 0
    for name, tests in stats["tests_by_mangled_function_name"].items():
        keep = allowed(module_of(name))
        mine = sorted(t for t in tests if any(t.split("::")[0].startswith(k) for k in keep))
        before, after = before + len(tests), after + len(mine)
        stats["tests_by_mangled_function_name"][name] = mine
    return before, after


def test_digests(stats: dict) -> dict[str, dict[str, str]]:
    """Per function, a digest of each of its tests' source (a test's own function body)."""
    bodies: dict[str, dict[str, str]] = {}
    for f in sorted({t.split("::")[0] for ts in stats["tests_by_mangled_function_name"].values() for t in ts}):
        path, bodies[f] = ROOT / f, {}
        if path.is_file():
            text = path.read_text()
            for node in ast.walk(ast.parse(text)):
                if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    seg = ast.get_source_segment(text, node) or ""
                    bodies[f][node.name] = hashlib.sha256(seg.encode()).hexdigest()[:16]
    out = {}
    for name, tests in stats["tests_by_mangled_function_name"].items():
        out[name] = {t: bodies[t.split("::")[0]].get(t.split("::")[-1].split("[")[0], "") for t in tests}
    return out


def reset_changed(old: dict, new: dict) -> tuple[int, int]:
    """Re-test what a change of tests can change (mutmut keeps a verdict while the function's own
    code is unchanged): a function that gained tests has its survivors re-tested; one that lost or
    changed a test, all its mutants. Returns how many of each."""
    gained, changed = set(), set()
    for name, tests in new.items():
        before = old.get(name, {})
        if any(tests.get(t) != h for t, h in before.items()):
            changed.add(name)
        elif tests.keys() - before.keys():
            gained.add(name)
    from mutmut.stats import status_by_exit_code

    n_gained = reset(lambda key, code: key.split("__mutmut_")[0] in gained and status_by_exit_code[code] != "killed")
    return n_gained, reset(lambda key, code: key.split("__mutmut_")[0] in changed)


def reset_unkilled() -> int:
    from mutmut.stats import status_by_exit_code

    return reset(lambda key, code: status_by_exit_code[code] != "killed")


def reset(should) -> int:
    count = 0
    for meta in (ROOT / "mutants").rglob("*.meta"):
        data = json.loads(meta.read_text())
        codes = data.get("exit_code_by_key", {})
        hit = [k for k, v in codes.items() if v is not None and should(k, v)]
        for k in hit:
            codes[k] = None
        if hit:
            meta.write_text(json.dumps(data, indent=4))
            count += len(hit)
    return count


def prepare() -> None:
    """mutmut's stats pass on the full, unfiltered record (kept in stats-all.json: mutmut adds
    only new tests to its record, so a filtered one would lose the rest), then the filter."""
    mutants = ROOT / "mutants"
    stats_path, raw_path, digests_path = (mutants / n for n in ("mutmut-stats.json", "stats-all.json",
                                                                "tests-digest.json"))  # fmt: skip
    if raw_path.exists():
        shutil.copyfile(raw_path, stats_path)
    with open(mutants / "run.log", "w") as f:  # the filter matches no mutant, so mutmut stops there
        subprocess.run([*MUTMUT, "run", "no-such-mutant"], cwd=ROOT, stdout=f, stderr=subprocess.STDOUT)
    shutil.copyfile(stats_path, raw_path)
    stats = json.loads(stats_path.read_text())
    before, after = select_tests(stats)
    stats_path.write_text(json.dumps(stats, indent=4))
    print(f"tests per function: {before} calls recorded, {after} kept (each function's own module's tests)")
    digests = test_digests(stats)
    if digests_path.exists():
        n_gained, n_changed = reset_changed(json.loads(digests_path.read_text()), digests)
        print(f"re-tested for new tests: {n_gained} survivors; for changed or removed tests: {n_changed} mutants")
    else:  # results from before the digests were kept: what was not killed is tried again
        n = reset_unkilled()
        print(f"mutants not killed, re-tested: {n}")
    digests_path.write_text(json.dumps(digests, indent=1))


def results() -> dict[str, str]:
    """Every mutant's status from mutmut's metadata (mutmut's own reading of its exit codes)."""
    from mutmut.stats import status_by_exit_code

    out = {}
    for meta in (ROOT / "mutants").rglob("*.meta"):
        for name, code in json.loads(meta.read_text()).get("exit_code_by_key", {}).items():
            out[name] = status_by_exit_code[code]
    return out


def score(status: dict[str, str]) -> dict:
    by_module: dict[str, Counter] = {}
    for name, s in status.items():
        by_module.setdefault(module_of(name.split("__mutmut_")[0]), Counter())[s] += 1
    total = sum(by_module.values(), Counter())

    def ratio(c: Counter) -> float:
        judged = c["killed"] + c["survived"] + c["no tests"] + c["timeout"]
        return c["killed"] / judged if judged else float("nan")

    return {"total": dict(total), "score": ratio(total),
            "modules": {m: {**dict(c), "score": ratio(c)} for m, c in sorted(by_module.items())}}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-children", type=int, default=2, help="mutants run at once (one per core)")
    ap.add_argument("--survivors", action="store_true", help="list the survivors with their diffs")
    args = ap.parse_args(argv)
    os.chdir(ROOT)  # mutmut reads its settings from the working folder's pyproject.toml
    log = ROOT / "mutants" / "run.log"
    t0 = time.perf_counter()
    if not args.survivors:
        (ROOT / "mutants").mkdir(exist_ok=True)
        prepare()
        with open(log, "a") as f:
            code = subprocess.run([*MUTMUT, "run", "--max-children", str(args.max_children)], cwd=ROOT, stdout=f,
                                  stderr=subprocess.STDOUT).returncode  # fmt: skip
        if code not in (0, 1):
            print(f"mutmut failed (exit {code}); its output: {log}")
            return code
    status = results()
    summary = score(status)
    summary["wall_s"] = round(time.perf_counter() - t0, 1)
    (ROOT / "mutants" / "score.json").write_text(json.dumps(summary, indent=1))
    for module, c in summary["modules"].items():
        print(f"{module:42} killed {c.get('killed', 0):5d}  survived {c.get('survived', 0):4d}  no tests "
              f"{c.get('no tests', 0):3d}  timeout {c.get('timeout', 0):3d}  score {c['score']:6.1%}")  # fmt: skip
    t = summary["total"]
    print(f"all: {sum(t.values())} mutants, killed {t.get('killed', 0)}, survived {t.get('survived', 0)}, no tests "
          f"{t.get('no tests', 0)}, timeout {t.get('timeout', 0)}: score {summary['score']:.1%}; "
          f"{summary['wall_s']:.0f} s")  # fmt: skip
    if args.survivors:
        for name in sorted(n for n, s in status.items() if s in ("survived", "no tests")):
            diff = subprocess.run([*MUTMUT, "show", name], cwd=ROOT, capture_output=True, text=True).stdout
            lines = [s for s in diff.splitlines() if s[:1] in "+-" and not s.startswith(("+++", "---"))]
            print(f"\n{name} ({status[name]})\n" + "\n".join(f"    {s[:160]}" for s in lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
