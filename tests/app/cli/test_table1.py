"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""



from f2f_track.app.cli import main


def test_table1_prints_the_paper_layout(capsys):
    assert main(["table1", "--frames", "20"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [c.strip() for c in out[2].split("|")[1:]] == ["1 m", "2 m", "3 m"]
    rows = [line for line in out if line.startswith(("prone", "upright", "inverted"))]
    ratios = [line.split("|")[1:] for line in out if line.split()[:1] == ["ratio"]]
    assert len(rows) == 6 and len(ratios) == 6 and all(len(r) == 3 for r in ratios)
    tracker = [line.split("|")[1:] for line in out if line.split()[:1] == ["tracker"]]
    assert all("(n=" in cell for row in tracker for cell in row)
