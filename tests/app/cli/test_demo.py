"""The command line: demo, replay (logs and DeepLabCut pairs), simulate, table1, one-line errors.

Assumptions: logs written by `f2f-track simulate` carry their rig and ground truth; the shipped
demo logs are in examples/data/.
"""


import numpy as np

from f2f_track.app.cli import main
from f2f_track.app.demo import DEMO_LOGS


def _rows(out: str, method: str):
    """Table rows of ``method``: its name, then the availability in percent."""
    return [r for r in map(str.split, out.splitlines()) if r[:1] == [method] and r[1].endswith("%")]


def test_demo_replays_the_shipped_logs(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert len(_rows(out, "tracker")) == len(DEMO_LOGS) == out.count("per-frame / tracker")
    for path in DEMO_LOGS:
        assert (tmp_path / path.stem / "setpoints.png").is_file()


def test_demo_images_scores_the_keypoints_found_and_counts_the_rest(tmp_path, capsys, monkeypatch):
    """Views where no person is found give NaN errors: the summary counts them, never 'nan px'."""
    import f2f_track.app.render_eval as render_eval

    real = render_eval.detect_dive

    def some_missed(*a, **kw):
        log, seconds, errors = real(*a, **kw)
        errors[:5] = np.nan
        return log, seconds, errors

    monkeypatch.setattr(render_eval, "detect_dive", some_missed)
    assert main(["demo", "--images", "--duration-s", "1", "--out", str(tmp_path), "--method", "tracker"]) in (0, None)
    line = next(x for x in capsys.readouterr().out.splitlines() if "visible in the renders" in x)
    n = int(line.split("on the ")[1].split()[0])
    assert f": {n - 5} found, mean error" in line and "nan" not in line
