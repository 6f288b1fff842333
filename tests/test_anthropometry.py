"""ANSUR II statistics and body shapes built from them."""

import numpy as np
import pytest

from f2f_track.anthropometry import SEGMENTS, citation, mean_shape, segment_stats, shape_from_segments
from f2f_track.geometry.body import body_frame

from .conftest import REPO, SHARED_DATA

ANSUR = SHARED_DATA / "ansur2"


def test_groups_and_sizes():
    f, m, p = (segment_stats(g) for g in ("female", "male", "pooled"))
    assert (f.n, m.n, p.n) == (1986, 4082, 6068)
    assert m.mean[SEGMENTS.index("shoulder_width_m")] > f.mean[SEGMENTS.index("shoulder_width_m")]
    assert 0.35 < p.mean[0] < 0.45 and 0.45 < p.mean[2] < 0.6
    np.testing.assert_allclose(p.cov, p.cov.T)
    assert np.linalg.eigvalsh(p.cov).min() > 0
    assert "NATICK/TR-15/007" in citation()
    with pytest.raises(ValueError, match="group"):
        segment_stats("child")


def test_shape_has_identity_body_frame_and_its_segments(rng):
    seg = segment_stats("male").sample(rng)
    S = shape_from_segments(seg)
    np.testing.assert_allclose(body_frame(S), np.eye(4), atol=1e-12)
    assert np.linalg.norm(S[2] - S[3]) == pytest.approx(seg[0])
    assert np.linalg.norm(S[4] - S[5]) == pytest.approx(seg[1])
    assert S[2, 0] < 0 < S[3, 0]  # left shoulder on the body's -x (x points to the diver's right)
    assert S[0, 1] < S[1, 1] < S[4, 1]  # head above neck above hips (y toward the hips)
    assert S[0, 2] > S[2, 2]  # the face is in front of the shoulders


def test_committed_numbers_match_the_script(tmp_path):
    """Re-derive from the survey when it is present: the committed JSON must be what the script writes."""
    if not ANSUR.is_dir():
        pytest.skip("../shared/data/ansur2 is not present")
    import json
    import subprocess
    import sys

    out = tmp_path / "a.json"
    subprocess.run([sys.executable, str(REPO / "scripts" / "derive_anthropometry.py"), str(ANSUR), "-o", str(out)],
                   check=True, capture_output=True)  # fmt: skip
    committed = json.loads((REPO / "f2f_track" / "data" / "anthropometry.json").read_text())
    assert json.loads(out.read_text()) == committed
    assert mean_shape().shape == (6, 3)
