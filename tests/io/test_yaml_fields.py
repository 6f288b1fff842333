"""Typed fields of plain-YAML calibration documents: every failure names the file and the dotted
field path."""

import numpy as np
import pytest

from f2f_track.errors import CalibrationError
from f2f_track.io.yaml_fields import Doc, dump


def test_fields_are_read_typed_and_nested(tmp_path):
    doc = Doc({"cam0": {"intrinsics": [1, 2, 3, 4], "name": "left",
                        "K": {"rows": 2, "cols": 2, "data": [1, 0, 0, 1]}}}, tmp_path / "c.yaml")  # fmt: skip
    cam = doc.sub("cam0")
    np.testing.assert_array_equal(cam.array("intrinsics", (2, 2)), [[1, 2], [3, 4]])
    assert cam.string("name") == "left" and cam.path("name") == "cam0.name"
    np.testing.assert_array_equal(cam.ros_matrix("K", (2, 2)), np.eye(2))


@pytest.mark.parametrize(("data", "call", "match"), [
    ({}, lambda d: d.get("x"), r"field 'x': missing"),
    ({"x": None}, lambda d: d.get("x"), r"field 'x': missing"),
    ({"x": 5}, lambda d: d.string("x"), r"field 'x': expected a string"),
    ({"x": ["a"]}, lambda d: d.array("x"), r"field 'x': expected numbers"),
    ({"x": [1, 2, 3]}, lambda d: d.array("x", (2, 2)), r"field 'x': expected 4 numbers"),
    ({"x": [1, float("nan")]}, lambda d: d.array("x"), r"field 'x': contains non-finite"),
    ({"x": {"rows": 3, "cols": 3, "data": [1] * 9}}, lambda d: d.ros_matrix("x", (3, 4)), r"field 'x': expected 3x4"),
    ({"x": 1}, lambda d: d.sub("x"), r"field 'x': expected a mapping"),
])  # fmt: skip
def test_every_bad_field_is_named_with_its_file(tmp_path, data, call, match):
    with pytest.raises(CalibrationError, match=r"file .*c.yaml, " + match):
        call(Doc(data, tmp_path / "c.yaml"))


def test_a_dumped_document_reads_back(tmp_path):
    path = tmp_path / "out.yaml"
    dump({"a": [1.5, 2.0], "b": {"c": "d"}}, path)
    doc = Doc.read(path)
    np.testing.assert_array_equal(doc.array("a"), [1.5, 2.0])
    assert doc.sub("b").string("c") == "d"


def test_a_dumped_document_keeps_its_key_order_and_writes_rows_inline(tmp_path):
    """Calibration files are read by people too: the fields in the order given (camera_name
    before the matrices), and each row of numbers on one line."""
    path = tmp_path / "out.yaml"
    dump({"zeta": 1, "alpha": {"rows": 2, "data": [1.0, 0.5, 0.25]}}, path)
    text = path.read_text()
    assert text.index("zeta") < text.index("alpha") < text.index("rows") < text.index("data")
    assert "data: [1.0, 0.5, 0.25]" in text


def test_malformed_yaml_is_named_with_its_file(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("a: [1, 2\nb: :\n")
    with pytest.raises(CalibrationError) as err:
        Doc.read(path)
    assert err.value.source == str(path) and "not valid YAML" in str(err.value)
