"""MoveNet, the default model for real images: the card's checks, regions of interest, the
search of a whole image, streams, and real photos."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from f2f_track.detect import load_detector


def test_bench_detector_scores_a_users_deeplabcut_labels(tmp_path, capsys, people_dev):
    import json

    from f2f_track.app.cli import main

    people = [p for p in people_dev if "ochuman" in str(p.image)]
    img = max(sorted({p.image for p in people}), key=lambda im: sum(p.image == im for p in people))
    proj = tmp_path / "proj" / "labeled-data" / "dive"
    proj.mkdir(parents=True)
    shutil.copy(img, proj / img.name)
    parts = ["nose_bridge", "neck", "left_shoulder", "right_shoulder", "left_hip", "right_hip"]
    same = [p for p in people if p.image == img]
    who = [f"diver{n}" for n in range(len(same))]
    rows = [["scorer", "", "", *["me"] * (12 * len(same))],
            ["individuals", "", "", *[w for w in who for _ in range(12)]],
            ["bodyparts", "", "", *[b for _ in who for b in parts for _ in range(2)]],
            ["coords", "", "", *["x", "y"] * (6 * len(same))],
            ["labeled-data", "dive", img.name, *["" if np.isnan(v) else f"{v:.2f}" for p in same
                                                 for v in p.truth_px.ravel()]]]  # fmt: skip
    csv = proj / "CollectedData_me.csv"
    csv.write_text("\n".join(",".join(r) for r in rows) + "\n")
    out = tmp_path / "score.json"
    identity = ",".join(f"{b}={b}" for b in parts)
    assert main(["bench", "detector", "--labels", str(csv), "--bodyparts", identity, "--json", str(out)]) in (0, None)
    (row,) = json.loads(out.read_text())
    assert "movenet_thunder" in capsys.readouterr().out
    from f2f_track.app.detector_eval import detect_people, score
    from f2f_track.io.labels import read_labels

    mine = read_labels(csv, mapping={b: (b,) for b in parts})
    assert len(mine) == len(same) >= 2
    for a, b in zip(mine, same, strict=True):  # the same people as the COCO file says
        assert np.allclose(a.truth_px, b.truth_px, equal_nan=True, atol=0.01)
    default = load_detector()
    direct = score(detect_people(default, mine), default.card.pcutoff)
    assert row["people"] == len(same) and row["pck"] == pytest.approx(direct.pck) and row["pck"] > 0
