"""Outputs are written whole or not at all, never through a symlink, never over an input, and
replaced only with --force; an interrupted or killed run leaves the previous file as it was.
"""

import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from f2f_track import OutputError
from f2f_track.app.cli import main
from f2f_track.io.log import LogWriter, read_log
from f2f_track.io.outputs import PARTIAL_MARK, atomic_text, check_outputs
from f2f_track.io.tum import write_tum

NAN = np.full((6, 3), np.nan)


def _leftovers(folder):
    return [p.name for p in folder.iterdir() if PARTIAL_MARK in p.name]


def test_a_failed_write_keeps_the_old_file_and_leaves_nothing_else(tmp_path):
    path = tmp_path / "dive.jsonl"
    with LogWriter(path) as w:
        w.write(0.0, NAN, NAN)
    before = path.read_bytes()
    with pytest.raises(RuntimeError), LogWriter(path) as w:
        w.write(0.0, NAN, NAN)
        w.write(0.1, NAN, NAN)
        raise RuntimeError("the run failed")
    assert path.read_bytes() == before and len(read_log(path)) == 1
    assert _leftovers(tmp_path) == []
    with pytest.raises(KeyboardInterrupt), LogWriter(path) as w:  # Ctrl-C mid-run
        w.write(0.0, NAN, NAN)
        raise KeyboardInterrupt
    assert path.read_bytes() == before and _leftovers(tmp_path) == []


def test_a_log_appears_only_when_complete(tmp_path):
    path = tmp_path / "dive.jsonl"
    w = LogWriter(path)
    w.write(0.0, NAN, NAN)
    assert not path.exists()  # still being written: nothing at the final path
    w.close()
    assert len(read_log(path)) == 1


def test_never_through_a_symlink(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    link = tmp_path / "out.tum"
    link.symlink_to(target)
    for write in (lambda: write_tum(link, [0.0], np.eye(4)[None]), lambda: atomic_text(link, "x"),
                  lambda: LogWriter(link)):  # fmt: skip
        with pytest.raises(OutputError, match=r"out.tum: is a symlink"):
            write()
    assert target.read_text() == "keep me" and link.is_symlink()


def test_check_outputs_refuses_inputs_existing_files_and_folders(tmp_path):
    inp = tmp_path / "left.csv"
    inp.write_text("x")
    with pytest.raises(OutputError, match=r"left.csv: is also an input"):
        check_outputs([tmp_path / "." / "left.csv"], [inp], force=True)
    with pytest.raises(OutputError, match=r"left.csv: exists; pass --force to replace it"):
        check_outputs([inp])
    check_outputs([inp], force=True)
    with pytest.raises(OutputError, match=r"is a folder, expected a file path"):
        check_outputs([tmp_path])


def test_cli_refuses_to_replace_without_force_and_replaces_with_it(tmp_path, capsys):
    args = ["simulate", "station_keeping", "--duration-s", "1", "--out", str(tmp_path)]
    assert main(args) == 0
    log = tmp_path / "station_keeping.jsonl"
    first = log.read_bytes()
    capsys.readouterr()
    assert main([*args, "--seed", "3"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "station_keeping.jsonl: exists; pass --force" in err
    assert log.read_bytes() == first
    assert main([*args, "--seed", "3", "--force"]) == 0 and log.read_bytes() != first


def test_import_dlc_refuses_an_output_that_is_an_input(tmp_path, capsys):
    from f2f_track.io.deeplabcut import write_dlc_csv

    left, right = tmp_path / "left.csv", tmp_path / "right.csv"
    for path in (left, right):
        write_dlc_csv(path, ["a", "b", "c", "d", "e", "f"], np.ones((3, 6, 3)))
    before = left.read_bytes()
    assert main(["import-dlc", str(left), str(right), "--out", str(left), "--rate-hz", "15", "--force"]) == 1
    assert "left.csv: is also an input" in capsys.readouterr().err
    assert left.read_bytes() == before


def test_ctrl_c_is_one_line_and_exit_130(monkeypatch, capsys, tmp_path):
    import f2f_track.app.cli.simulate as simulate

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(simulate, "run", interrupted)
    assert main(["simulate", "--out", str(tmp_path)]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("f2f-track: interrupted")


_KILLED = """
import os, signal, sys
import numpy as np
from f2f_track.io.log import LogWriter
w = LogWriter(sys.argv[1])
for j in range(1000):
    w.write(j * 0.1, np.zeros((6, 3)), np.zeros((6, 3)))
    if j == 500:
        w._file.flush()
        os.kill(os.getpid(), signal.SIGKILL)
"""


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="no SIGKILL here")
def test_a_killed_run_leaves_the_previous_log_intact(tmp_path):
    path = tmp_path / "dive.jsonl"
    with LogWriter(path) as w:
        w.write(0.0, NAN, NAN)
    before = path.read_bytes()
    proc = subprocess.run([sys.executable, "-c", _KILLED, str(path)], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    assert path.read_bytes() == before and len(read_log(path)) == 1
    partial = _leftovers(tmp_path)
    assert len(partial) == 1 and partial[0].startswith(".")  # hidden, never read as the log
    os.remove(tmp_path / partial[0])
    fresh = tmp_path / "new.jsonl"
    subprocess.run([sys.executable, "-c", _KILLED, str(fresh)], capture_output=True)
    assert not fresh.exists()


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="no SIGKILL here")
def test_a_killed_simulate_keeps_the_previous_log(tmp_path):
    """The CLI run killed while it generates or writes a long log: the previous log is intact
    and nothing partial is at the final path (whenever the kill lands)."""
    import time

    assert main(["simulate", "station_keeping", "--duration-s", "2", "--out", str(tmp_path)]) == 0
    log = tmp_path / "station_keeping.jsonl"
    before = log.read_bytes()
    proc = subprocess.Popen([sys.executable, "-m", "f2f_track.app.cli", "simulate", "station_keeping", "--duration-s",
                             "4000", "--out", str(tmp_path), "--force"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip
    time.sleep(3.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert log.read_bytes() == before and len(read_log(log)) == 30


def test_a_result_bag_replaces_only_a_rosbag2_folder_and_only_with_force(tmp_path):
    from f2f_track.io.outputs import check_bag_output

    check_bag_output(tmp_path / "new")  # nothing there: fine
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    with pytest.raises(OutputError, match="exists; pass --force"):
        check_bag_output(bag)
    check_bag_output(bag, force=True)
    other = tmp_path / "photos"
    other.mkdir()
    (other / "keep.jpg").write_bytes(b"x")
    with pytest.raises(OutputError, match="not a rosbag2 folder"):
        check_bag_output(other, force=True)  # force never deletes a folder that is not a bag
    (tmp_path / "afile").write_text("x")
    with pytest.raises(OutputError, match="not a rosbag2 folder"):
        check_bag_output(tmp_path / "afile", force=True)
    with pytest.raises(OutputError, match="is also an input"):
        check_bag_output(bag, [bag], force=True)
    (tmp_path / "link").symlink_to(bag)
    with pytest.raises(OutputError):
        check_bag_output(tmp_path / "link", force=True)


def test_ctrl_c_inside_an_atomic_write_leaves_the_previous_file_and_nothing_else(tmp_path, monkeypatch):
    import pathlib

    path = tmp_path / "metrics.json"
    atomic_text(path, '{"old": 1}')
    real = pathlib.Path.write_text

    def interrupted(self, data, *args, **kwargs):
        real(self, data[: len(data) // 2], *args, **kwargs)  # half written, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(pathlib.Path, "write_text", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atomic_text(path, '{"new": 2, "padding": "' + "x" * 1000 + '"}')
    monkeypatch.undo()
    assert path.read_text() == '{"old": 1}' and _leftovers(tmp_path) == []


def test_an_image_is_written_whole_in_the_format_its_name_says(tmp_path):
    import cv2

    from f2f_track.io.outputs import atomic_image

    image = (np.arange(48 * 64 * 3) % 251).astype(np.uint8).reshape(48, 64, 3)
    atomic_image(tmp_path / "frame.png", image)
    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "frame.png")), image)
    assert (tmp_path / "frame.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(OutputError, match="could not write"):
        atomic_image(tmp_path / "frame.png", np.zeros((0, 0, 3), np.uint8))  # nothing to encode
    with pytest.raises(OutputError, match="could not write"):
        atomic_image(tmp_path / "frame.xyz", image)  # no such format
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame.png"]  # the old image, nothing else
    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "frame.png")), image)


def test_text_is_utf8_whatever_the_locale(tmp_path):
    import subprocess
    import sys

    path = tmp_path / "note.txt"
    code = ("import sys\nfrom f2f_track.io.outputs import atomic_text\n"
            "atomic_text(sys.argv[1], 'Plong\\u00e9e \\u00e0 10 m')")  # fmt: skip
    env = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "PYTHONUTF8"))}
    env |= {"LC_ALL": "C", "PYTHONCOERCECLOCALE": "0", "PYTHONUTF8": "0"}
    out = subprocess.run([sys.executable, "-c", code, str(path)], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-400:]
    assert path.read_bytes() == "Plongée à 10 m".encode()


def test_discarding_twice_or_after_the_file_went_is_quiet(tmp_path):
    from f2f_track.io.outputs import AtomicTarget

    target = AtomicTarget(tmp_path / "x.txt")
    target.tmp.write_text("partial")
    target.discard()
    target.discard()  # nothing left to remove: not an error
    assert not any(tmp_path.iterdir())


def test_an_output_hard_linked_to_an_input_is_the_input(tmp_path):
    inp = tmp_path / "dive.jsonl"
    inp.write_text("{}\n")
    link = tmp_path / "other_name.jsonl"
    os.link(inp, link)
    with pytest.raises(OutputError, match="is also an input"):
        check_outputs([link], [inp], force=True)
    with pytest.raises(OutputError, match="is also an input"):
        check_outputs([tmp_path / "sub" / ".." / "dive.jsonl"], [inp], force=True)


def test_outputs_beside_missing_or_other_inputs_are_fine_and_none_is_skipped(tmp_path):
    out, inp = tmp_path / "out.jsonl", tmp_path / "in.jsonl"
    out.write_text("old\n")
    inp.write_text("{}\n")
    check_outputs([out], [tmp_path / "missing.jsonl", inp, None], force=True)  # an existing output, forced
    check_outputs([tmp_path / "new.jsonl"], [inp])
    with pytest.raises(OutputError, match="exists; pass --force"):
        check_outputs([None, out], [inp])  # a None output is skipped, the next still checked


def test_files_already_in_an_output_folder_need_force(tmp_path):
    from f2f_track.io.outputs import check_output_folder

    (tmp_path / "table.csv").write_text("a\n")
    with pytest.raises(OutputError, match="exists; pass --force"):
        check_output_folder(tmp_path, ["table.csv"])
    check_output_folder(tmp_path, ["table.csv"], force=True)
    check_output_folder(tmp_path, ["new.csv"])
