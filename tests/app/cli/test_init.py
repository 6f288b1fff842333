"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""


import pytest

from f2f_track.app.cli import main


def test_package_error_is_one_line(capsys, tmp_path):
    assert main(["table1", "--rig", str(tmp_path / "missing.yaml")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("f2f-track: error: file ") and "missing.yaml" in err and "\n" not in err


def test_unknown_command_exits_2():
    with pytest.raises(SystemExit) as info:
        main(["fly"])
    assert info.value.code == 2


BAD_ARGS = [
    (["simulate", "nosuch", "--out", "{tmp}/o"], 2),
    (["simulate", "--rate-hz", "0", "--out", "{tmp}/o"], 2),
    (["simulate", "--rate-hz", "nan", "--out", "{tmp}/o"], 2),
    (["simulate", "--duration-s", "-1", "--out", "{tmp}/o"], 2),
    (["simulate", "--seed", "-1", "--out", "{tmp}/o"], 2),
    (["simulate", "--bvh", "x.bvh", "--pose", "nosuch", "--out", "{tmp}/o"], 2),
    (["simulate", "--bvh", "{tmp}/none.bvh", "--out", "{tmp}/o"], 1),
    (["simulate", "station_keeping", "--out", "{tmp}/afile"], 1),
    (["table1", "--frames", "0"], 2),
    (["table1", "--sigma-px", "nan"], 2),
    (["replay", "examples/data/side_on_10px.jsonl", "--standoff-m", "nan"], 2),
    (["replay", "examples/data/side_on_10px.jsonl", "--sigma-px", "0"], 2),
    (["replay", "{tmp}/none.jsonl"], 1),
    (["replay", "--out"], 2),
    (["bench", "tracker", "--duration-s", "0"], 2),
    (["bench", "tracker", "--rate-hz", "0"], 2),
    (["bench", "accuracy", "--sigma-px", "-1"], 2),
    (["bench", "accuracy", "--poses", "nosuch"], 2),
    (["bench", "servo", "--sigma-px", "0"], 2),
    (["bench", "servo", "--poses", "nosuch"], 2),
    (["servo", "--duration-s", "0"], 2),
    (["servo", "--bearing-deg", "inf"], 2),
    (["servo", "--pose", "nosuch"], 2),
    (["demo", "--images", "--duration-s", "0"], 2),
    (["import-dlc", "a.csv", "b.csv", "--out", "{tmp}"], 1),
    (["track", "--left", "{tmp}/nope", "--right", "{tmp}/nope", "--out", "{tmp}/t"], 1),
    (["nosuchcommand"], 2),
    (["replay", "{tmp}", "--workers", "0"], 2),
    (["replay", "{tmp}", "--workers", "two"], 2),
    (["replay", "{tmp}", "--scheduler", "serial"], 1),  # a folder without logs
    (["replay", "{tmp}/*.nomatch", "--scheduler", "serial"], 1),
    (["replay", "{tmp}", "--scheduler", "serial", "--reference", "{tmp}/afile"], 1),
    (["bench", "accuracy", "--workers", "-1"], 2),
    (["bench", "servo", "--workers", "0"], 2),
]


@pytest.mark.parametrize(("argv", "code"), BAD_ARGS, ids=[" ".join(a) for a, _ in BAD_ARGS])
def test_every_bad_argument_is_one_line_and_an_exit_code(tmp_path, capsys, argv, code):
    (tmp_path / "afile").write_text("x")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    try:
        got = main(argv)
    except SystemExit as exc:
        got = exc.code
    err = capsys.readouterr().err
    assert got == code, err
    assert err.startswith("f2f-track: error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_version_is_the_packages(capsys):
    from f2f_track import __version__

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"f2f-track {__version__}"
