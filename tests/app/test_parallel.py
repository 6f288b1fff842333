"""Many logs and the bench sweeps on Dask: the same results as a serial run, in input order."""

import builtins
import json

import pytest

pytest.importorskip("distributed")

from f2f_track.app.cli import main
from f2f_track.app.parallel import run_tasks
from f2f_track.errors import DependencyError, F2FError, LogFormatError


def _square_after(x: int, delay_s: float) -> int:
    import time

    time.sleep(delay_s)  # the first task finishes last: the order must still be the inputs'
    return x * x


def _fails_on(x: int, bad: int) -> int:
    if x == bad:
        raise LogFormatError("line 3: broken")
    return x


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """Three short simulated logs in one folder."""
    out = tmp_path_factory.mktemp("logs")
    assert main(["simulate", "station_keeping", "side_on", "approach", "--duration-s", "3", "--seed", "3",
                 "--out", str(out)]) == 0  # fmt: skip
    return out


def test_tasks_come_back_in_input_order_serial_and_on_a_local_cluster():
    tasks = [(3, 1.0), (1, 0.0), (2, 0.0)]
    names = ["a", "b", "c"]
    assert run_tasks(_square_after, tasks, names, "serial") == [9, 1, 4]
    assert run_tasks(_square_after, tasks, names, None, workers=2) == [9, 1, 4]


@pytest.mark.parametrize("scheduler", ["serial", None])
def test_a_task_error_keeps_its_type_and_names_the_task(scheduler):
    with pytest.raises(LogFormatError, match=r"^run-1: line 3: broken$"):
        run_tasks(_fails_on, [(0, 1), (1, 1)], ["run-0", "run-1"], scheduler, workers=2)


def test_bad_scheduler_settings_are_errors():
    with pytest.raises(ValueError, match="workers"):
        run_tasks(_fails_on, [(0, 1)], ["x"], None, workers=0)
    with pytest.raises(F2FError, match="tcp://127.0.0.1:1: cannot connect"):
        run_tasks(_fails_on, [(0, 1), (1, 2)], ["x", "y"], "tcp://127.0.0.1:1")


def test_without_dask_a_parallel_run_says_how_to_get_it(monkeypatch):
    real_import = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name.split(".")[0] == "distributed":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    with pytest.raises(DependencyError, match=r"f2f_track\[parallel\]"):
        run_tasks(_fails_on, [(0, 1), (1, 2)], ["x", "y"], None)
    assert run_tasks(_fails_on, [(0, 1), (1, 2)], ["x", "y"], "serial") == [0, 1]


def test_replay_of_a_folder_in_parallel_equals_the_serial_run(logs, tmp_path, capsys):
    assert main(["replay", str(logs), "--scheduler", "serial", "--no-plots", "--out", str(tmp_path / "s")]) == 0
    serial_table = capsys.readouterr().out
    assert main(["replay", str(logs / "*.jsonl"), "--workers", "2", "--no-plots", "--out", str(tmp_path / "p")]) == 0
    parallel_table = capsys.readouterr().out
    s = json.loads((tmp_path / "s" / "replay.json").read_text())
    p = json.loads((tmp_path / "p" / "replay.json").read_text())
    assert [r["source"] for r in s["logs"]] == sorted(str(f) for f in logs.glob("*.jsonl"))
    assert s["logs"] == p["logs"]  # every figure but the wall-clock ones, exactly
    assert set(s["timing"]) == {r["source"] for r in s["logs"]}
    assert "latency_median_ms" in s["timing"][s["logs"][0]["source"]]["tracker"]
    for log in logs.glob("*.jsonl"):
        one = json.loads((tmp_path / "p" / log.stem / "metrics.json").read_text())
        assert one["methods"]["tracker"]["summary"]["err_median_px"] == \
            next(r for r in p["logs"] if r["source"] == str(log))["methods"]["tracker"]["summary"]["err_median_px"]
    strip = lambda t: [line.rsplit(maxsplit=1)[0] for line in t.splitlines() if "tracker" in line]  # noqa: E731
    assert strip(serial_table) == strip(parallel_table) and len(strip(serial_table)) == 6  # tracker + batch x 3


def test_many_log_errors_are_one_line(logs, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["replay", str(empty), "--scheduler", "serial"]) == 1
    assert "no logs" in capsys.readouterr().err
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for d in ("a", "b"):
        (tmp_path / d / "x.jsonl").write_text((logs / "side_on.jsonl").read_text())
    assert main(["replay", str(tmp_path / "*" / "x.jsonl"), "--scheduler", "serial"]) == 1
    assert "outputs would collide" in capsys.readouterr().err
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "good.jsonl").write_text((logs / "side_on.jsonl").read_text())
    (bad / "broken.jsonl").write_text("{not json\n")
    assert main(["replay", str(bad), "--workers", "2", "--out", str(tmp_path / "o"), "--no-plots"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "broken.jsonl" in err[0]
    assert not (tmp_path / "o" / "replay.json").exists()  # no merged result that looks complete


def _dies(x: int) -> int:
    import os

    os._exit(3)  # a worker killed mid-task (out of memory, a segfault in a native library)


def test_a_worker_that_dies_is_one_error_not_a_traceback():
    with pytest.raises(F2FError, match="Dask cluster lost a task"):
        run_tasks(_dies, [(0,), (1,)], ["a", "b"], None, workers=2)
