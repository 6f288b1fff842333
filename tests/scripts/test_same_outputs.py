"""scripts/same_outputs.py: two runs of the benches are the same when only their timings differ."""

import importlib.util
import json

from ..conftest import REPO


def _module():
    spec = importlib.util.spec_from_file_location("same_outputs", REPO / "scripts" / "same_outputs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _write(folder, median_px, latency_ms, root):
    folder.mkdir()
    rows = {"rows": [{"method": "tracker", "err_median_px": median_px, "latency_median_ms": latency_ms}],
            "timing": [[{"latency_median_ms": latency_ms}]]}  # fmt: skip
    (folder / "acc.json").write_text(json.dumps(rows))
    (folder / "acc.txt").write_text(f"bench of {root}/examples\n    2 tracker   {median_px:8.1f} {latency_ms:7.2f}\n")


def test_timings_and_the_checkout_do_not_count_but_a_figure_does(tmp_path):
    same_outputs = _module()
    _write(tmp_path / "a", 4.9, 1.43, "/one")
    _write(tmp_path / "b", 4.9, 11.87, "/two")
    assert same_outputs.compare(tmp_path / "a", tmp_path / "b", ["/one", "/two"]) == []
    _write(tmp_path / "c", 5.0, 1.43, "/one")
    found = same_outputs.compare(tmp_path / "a", tmp_path / "c", ["/one"])
    assert "differs: acc.json" in found and "differs: acc.txt" in found
