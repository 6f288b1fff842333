"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""


import pytest

from f2f_track.app.cli import main
from f2f_track.io.log import read_log
from f2f_track.keypoints import KEYPOINTS


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
def test_import_dlc_of_multi_animal_labelled_data_keeps_images_and_writes_no_rig(tmp_path, capsys, suffix):
    parts = list(KEYPOINTS)
    for view, dx in (("left", 0.0), ("right", -20.0)):
        cols = [(w, p, c) for w in ("d1", "d2") for p in parts for c in ("x", "y")]
        rows = [["scorer", "", "", *["me"] * len(cols)], ["individuals", "", "", *[w for w, _, _ in cols]],
                ["bodyparts", "", "", *[p for _, p, _ in cols]], ["coords", "", "", *[c for _, _, c in cols]]]
        for j in range(3):
            vals = [f"{100 + 10 * k + dx + j:.1f}" if c == "x" else f"{200 + 30 * k:.1f}"
                    for w in ("d1", "d2") for k, _ in enumerate(parts) for c in ("x", "y")]  # fmt: skip
            rows.append(["labeled-data", f"dive_{view}", f"img{j:04d}.png", *vals])
        (tmp_path / f"{view}.csv").write_text("\n".join(",".join(r) for r in rows) + "\n")
        if suffix == ".h5":
            pytest.importorskip("tables")
            from tests.dlc_h5 import csv_to_h5

            csv_to_h5(tmp_path / f"{view}.csv", tmp_path / f"{view}.h5")
    out = tmp_path / "log.jsonl"
    argv = ["import-dlc", str(tmp_path / f"left{suffix}"), str(tmp_path / f"right{suffix}"), "--out", str(out),
            "--rate-hz", "5"]  # fmt: skip
    assert main(argv) == 1 and "give the individual" in capsys.readouterr().err
    assert main([*argv, "--individual", "d2"]) in (0, None)
    log = read_log(out)
    assert len(log) == 3 and log.rig is None and log.images[2] == ("labeled-data/dive_left/img0002.png",
                                                                   "labeled-data/dive_right/img0002.png")
    assert log.left[1, 0, :2].tolist() == [101.0, 200.0] and log.right[1, 0, 0] == pytest.approx(81.0)
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["import-dlc", "--help"])
    assert "default: none: the log carries no rig" in " ".join(capsys.readouterr().out.split())
