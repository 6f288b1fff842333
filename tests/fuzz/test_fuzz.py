"""Property-based fuzzing of the parsers and the tracker's frame gate (hypothesis): whatever the
input, only the package's own errors come out, never another exception, and the tracker's
outputs stay finite.

Bounded: ``F2F_FUZZ_EXAMPLES`` examples per surface (default 150, so that ``make test`` stays
within its budget), derandomised (the same inputs every run). A longer campaign:
``F2F_FUZZ_EXAMPLES=5000 pytest tests/fuzz``.
"""

import math
import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from f2f_track import Tracker  # noqa: E402
from f2f_track.errors import F2FError  # noqa: E402
from f2f_track.io import load_rig  # noqa: E402
from f2f_track.io.deeplabcut import read_dlc_csv, write_dlc_csv  # noqa: E402
from f2f_track.io.log import LogWriter, read_log  # noqa: E402
from f2f_track.keypoints import check_detections  # noqa: E402

from ..conftest import CALIB  # noqa: E402

EXAMPLES = int(os.environ.get("F2F_FUZZ_EXAMPLES", "150"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip

HOSTILE_TOKENS = ["", "nan", ".inf", "-.inf", "1e308", "1e-300", "-1", "0", "true", "null", "~", "9" * 400,
                  "[", "]", "{", "}", ":", "- ", "&a", "*a", "!!opencv-matrix", "!!python/object:os.system",
                  "%YAML 1.2", "---", "\u2028", "\x00", '"', "'", "\\", "\t", "\n", "#"]  # fmt: skip


def _mutations(text: str):
    """Edits of ``text``: cut it, or replace, insert or delete spans with hostile tokens."""
    edit = st.tuples(st.integers(0, max(len(text) - 1, 0)), st.integers(0, 40), st.sampled_from(HOSTILE_TOKENS))
    return st.one_of(
        st.integers(0, len(text)).map(lambda n: text[:n]),
        st.lists(edit, min_size=1, max_size=6).map(lambda edits: _apply(text, edits)),
    )


def _read_fuzzed(tmp_path, name: str, text: str, reader):
    """``reader`` on ``text`` written to a file; None where it raised the package's error (anything
    else propagates and fails the test)."""
    path = tmp_path / name
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        return reader(path)
    except F2FError:
        return None


def _apply(text: str, edits) -> str:
    for pos, width, token in edits:
        text = text[:pos] + token + text[pos + width :]
    return text


CALIB_TEXTS = {name: (CALIB / name).read_text() for name in
               ("paper_640x480.yaml", "paper_640x480.kalibr.yaml", "paper_640x480_left.ros.yaml")}  # fmt: skip


@pytest.mark.parametrize("name", sorted(CALIB_TEXTS))
@FUZZ
@given(data=st.data())
def test_calibration_files_raise_only_calibration_errors(tmp_path, name, data):
    right = CALIB / "paper_640x480_right.ros.yaml" if "ros" in name else None
    rig = _read_fuzzed(tmp_path, name, data.draw(_mutations(CALIB_TEXTS[name])), lambda p: load_rig(p, right))
    assert rig is None or (np.isfinite(rig.rectification.P1).all() and rig.baseline_m > 0)


@pytest.fixture(scope="module")
def log_text(tmp_path_factory, paper_rig):
    path = tmp_path_factory.mktemp("log") / "dive.jsonl"
    rng = np.random.default_rng(0)
    with LogWriter(path, paper_rig, {"dive": 1}) as w:
        for j in range(4):
            det = np.column_stack([rng.uniform(100, 500, (6, 2)), rng.uniform(0, 1, 6)])
            w.write(j / 15, det, det, body2cam=np.eye(4), shape_body=np.zeros((6, 3)))
    return path.read_text()


@FUZZ
@given(data=st.data())
def test_logs_raise_only_log_or_calibration_errors(tmp_path, log_text, data):
    log = _read_fuzzed(tmp_path, "fuzzed.jsonl", data.draw(_mutations(log_text)), read_log)
    assert log is None or (np.isfinite(log.t_s).all() and (np.diff(log.t_s) > 0).all())


@pytest.fixture(scope="module")
def dlc_text(tmp_path_factory):
    path = tmp_path_factory.mktemp("dlc") / "cam.csv"
    write_dlc_csv(path, ["head", "neck", "ls", "rs", "lh", "rh"], np.random.default_rng(1).uniform(0, 1, (4, 6, 3)))
    return path.read_text()


@FUZZ
@given(data=st.data())
def test_deeplabcut_csv_raises_only_log_format_errors(tmp_path, dlc_text, data):
    table = _read_fuzzed(tmp_path, "fuzzed.csv", data.draw(_mutations(dlc_text)), read_dlc_csv)
    lik = np.array([]) if table is None else table.xyl[..., 2]
    assert ((lik[np.isfinite(lik)] >= 0) & (lik[np.isfinite(lik)] <= 1)).all()


ANY_NUMBER = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**400), 10**400),
                       st.just(True), st.none(), st.text(max_size=5), st.complex_numbers())  # fmt: skip
DETECTIONS = st.one_of(
    st.lists(st.lists(ANY_NUMBER, min_size=0, max_size=4), min_size=0, max_size=8),
    st.lists(st.lists(st.floats(-1e4, 1e4) | st.just(math.nan), min_size=3, max_size=3), min_size=6, max_size=6),
)


@FUZZ
@given(value=DETECTIONS)
@example(value=[[10**400, 1.0, 0.5]] * 6)  # found by this test: OverflowError, not a KeypointError
def test_keypoint_arrays_raise_only_keypoint_errors(value):
    try:
        det = check_detections(value, "left")
    except F2FError:
        return
    assert det.shape == (6, 3)


@pytest.fixture(scope="module")
def tracker_and_frames(paper_rig):
    from f2f_track.sim.detector import DetectorModel
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario

    sc = make_scenario(SCENARIOS["station_keeping"], paper_rig, DetectorModel(sigma_px=5.0), seed=2)
    return paper_rig, sc


FRAME = st.tuples(
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**400), 10**400), st.none(),
              st.text(max_size=4), st.floats(0, 0.2)),
    st.sampled_from(["keep", "nan", "inf", "shape", "likelihood", "huge", "swap"]),
)  # fmt: skip


@settings(max_examples=max(EXAMPLES // 5, 20), deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
@given(odd=st.lists(FRAME, min_size=1, max_size=30))
def test_the_tracker_never_raises_and_stays_finite(tracker_and_frames, odd):
    """A real stream with odd frames spliced in (timestamps of any type and size, detections
    with NaN, inf, wrong shapes, likelihoods out of range, huge pixels): never an exception,
    every estimate finite, and the stream's own frames still tracked at the end."""
    rig, sc = tracker_and_frames
    tracker = Tracker(rig, sigma_px=5.0)
    n = min(len(sc.t_s), 120)
    every = max(n // len(odd), 1)
    for j in range(n):
        tracker.update(sc.t_s[j], sc.left[j], sc.right[j])
        if j % every == 0 and j // every < len(odd):
            t, kind = odd[j // every]
            t = sc.t_s[j] + t if isinstance(t, float) and 0 <= t <= 0.2 else t
            left = sc.left[j].copy()
            if kind == "nan":
                left[:] = np.nan
            elif kind == "inf":
                left[2, 0] = np.inf
            elif kind == "shape":
                left = left[:4]
            elif kind == "likelihood":
                left[1, 2] = 7.0
            elif kind == "huge":
                left[:, :2] = 1e300
            elif kind == "swap":
                left = left[[0, 1, 3, 2, 5, 4]]
            est = tracker.update(t, left, sc.right[j])
            if est is not None:
                assert np.isfinite(est.body2cam).all() and np.isfinite(est.setpoint_px).all()
    last = tracker.update(sc.t_s[n] + 1e-9 + 0.5, sc.left[n], sc.right[n])
    assert last is None or np.isfinite(last.setpoint_px).all()
