"""The package as a user installs it: from its wheel, run from another folder, no checkout.

The wheel is built here (no build isolation, no download) and installed on its own into a
folder; its dependencies come from the test environment. Everything the commands need by
default (the example rig, the demo's logs, the default model) must come from the wheel.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, dict]:
    tmp = tmp_path_factory.mktemp("wheel")
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w",
                            str(tmp / "dist"), str(REPO)], capture_output=True, text=True, cwd=tmp)  # fmt: skip
    if build.returncode != 0:
        pytest.fail(f"building the wheel failed:\n{build.stderr[-3000:]}")
    (wheel,) = (tmp / "dist").glob("f2f_track-*.whl")
    site = tmp / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site), str(wheel)],
                   check=True, capture_output=True, cwd=tmp)  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(site)}
    return tmp, env


def _run(tmp: Path, env: dict, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=tmp, env=env, timeout=300)


def test_the_installed_package_is_the_wheels_with_its_shipped_files(installed):
    tmp, env = installed
    code = ("import json, f2f_track; from f2f_track.detect import DEFAULT_MODEL, RENDER_MODEL; "
            "from f2f_track.app.demo import DEMO_LOGS; from f2f_track.io.calib import DEFAULT_RIG; "
            "print(json.dumps([f2f_track.__file__, str(DEFAULT_MODEL), str(RENDER_MODEL), str(DEFAULT_RIG), "
            "*map(str, DEMO_LOGS)]))")  # fmt: skip
    out = _run(tmp, env, "-c", code)
    assert out.returncode == 0, out.stderr
    paths = [Path(p) for p in json.loads(out.stdout)]
    for p in paths:
        assert (tmp / "site") in p.parents, p  # not the checkout's
        assert p.is_file(), p


def test_the_demo_and_the_default_model_run_from_the_wheel(installed):
    tmp, env = installed
    demo = _run(tmp, env, "-m", "f2f_track.app.cli", "demo", "--out", str(tmp / "demo_out"), "--method", "tracker")
    assert demo.returncode == 0, demo.stderr[-2000:]
    assert (tmp / "demo_out" / "side_on_10px" / "metrics.json").is_file()
    table = _run(tmp, env, "-m", "f2f_track.app.cli", "table1")
    assert table.returncode == 0 and "per-frame" in table.stdout, table.stderr[-2000:]
    load = _run(tmp, env, "-c", "from f2f_track.detect import load_detector; print(load_detector().source)")
    assert load.returncode == 0 and "movenet_thunder.card.yaml" in load.stdout, load.stderr[-2000:]
