"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""


import pytest

from f2f_track.app.cli import main


@pytest.mark.parametrize(
    "argv",
    [["servo", "--pose", "nosuch"], ["servo", "--duration-s", "0"], ["bench", "servo", "--poses", "nosuch"],
     ["bench", "servo", "--duration-s", "nan"]],
)  # fmt: skip
def test_bad_servo_values_are_one_line_and_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("f2f-track: error:")
