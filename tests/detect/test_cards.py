"""Model cards and files: a card's fields checked, a model file checked against its card's sha256.

Assumptions: a card is a mapping read from YAML; checksums are sha256 in lower-case hex.
"""

import hashlib
from dataclasses import dataclass

import pytest

from f2f_track.detect.cards import (
    card_fields,
    card_path,
    check_cast,
    check_fraction,
    checked_session,
    is_sha256,
    region_card,
    sha256_file,
)
from f2f_track.errors import DetectorError


@dataclass
class _Card:
    model: str
    model_sha256: str
    pcutoff: float = 0.2


def test_a_cards_file_is_beside_its_model():
    assert card_path("models/x.onnx").as_posix() == "models/x.card.yaml"


def test_a_files_sha256_is_hashlibs(tmp_path):
    f = tmp_path / "blob.bin"
    f.write_bytes(b"x" * 3_000_000)  # more than one read block
    assert sha256_file(f) == hashlib.sha256(b"x" * 3_000_000).hexdigest() and is_sha256(sha256_file(f))
    assert not is_sha256("ABC") and not is_sha256("G" * 64) and not is_sha256(None)


def test_a_cards_fields_are_checked_by_name():
    good = {"kind": "x", "model": "m.onnx", "model_sha256": "a" * 64}
    assert card_fields(_Card, good, ("model",), "card") == {"model": "m.onnx", "model_sha256": "a" * 64}
    with pytest.raises(DetectorError, match=r"card: unknown card fields \['colour'\]"):
        card_fields(_Card, {**good, "colour": 1}, ("model",), "card")
    with pytest.raises(DetectorError, match="missing card field"):
        card_fields(_Card, {"model": "m.onnx"}, ("model",), "card")
    with pytest.raises(DetectorError, match="an .onnx file name beside the card"):
        card_fields(_Card, {**good, "model": "../m.onnx"}, ("model",), "card")
    with pytest.raises(DetectorError, match="64 hex digits"):
        card_fields(_Card, {**good, "model_sha256": "abc"}, ("model",), "card")


def test_fractions_and_casts_are_checked():
    check_fraction(0.0, "min", "card")
    check_fraction(1.0, "pcutoff", "card", above_zero=True)
    for bad, above in ((0.0, True), (1.5, False), (True, False), ("0.5", False)):
        with pytest.raises(DetectorError, match="expected a number in"):
            check_fraction(bad, "pcutoff", "card", above_zero=above)
    check_cast(0, "card")
    check_cast(1.5, "card")
    for bad in (1.0, 0.5, 200.0, True):
        with pytest.raises(DetectorError, match="white_balance_above_cast"):
            check_cast(bad, "card")


def test_a_model_file_that_is_not_the_cards_is_refused_before_onnxruntime_opens_it(tmp_path):
    f = tmp_path / "m.onnx"
    f.write_bytes(b"not a model")
    with pytest.raises(DetectorError, match="is not the card's"):
        checked_session(f, "0" * 64, "card")
    with pytest.raises(DetectorError, match="cannot load it"):
        checked_session(f, sha256_file(f), "card")
    with pytest.raises(DetectorError, match="is missing"):
        checked_session(tmp_path / "none.onnx", "0" * 64, "card")


def test_a_region_detectors_card_checks_its_fractions_and_cast():
    good = {"model": "m.onnx", "model_sha256": "a" * 64}
    assert region_card(_Card, good, ("model",), ("pcutoff",), "card") == _Card("m.onnx", "a" * 64)
    with pytest.raises(DetectorError, match="'pcutoff'"):
        region_card(_Card, {**good, "pcutoff": 0.0}, ("model",), ("pcutoff",), "card")
