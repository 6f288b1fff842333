"""What the calibration readers share: reading, YAML, and naming the file and field of an error
the rig's own checks raise."""

import pytest

from f2f_track.errors import CalibrationError
from f2f_track.io.calib.common import field_context, parse_yaml, read_text


def test_a_rig_check_failing_inside_a_reader_names_the_files_field(tmp_path):
    source = tmp_path / "rig.yaml"
    with pytest.raises(CalibrationError, match=r"file .*rig.yaml, field 'cam0.intrinsics': focal length must be positive$"):
        with field_context(source, {"K": "cam0.intrinsics"}):
            raise CalibrationError("focal length must be positive", field="K")
    with pytest.raises(CalibrationError, match="field 'D'"):  # a field the map does not name keeps its own
        with field_context(source, {}):
            raise CalibrationError("too many coefficients", field="D")


def test_an_error_that_names_its_file_already_is_left_alone(tmp_path):
    with pytest.raises(CalibrationError, match=r"^file other.yaml, field 'x': bad$"):
        with field_context(tmp_path / "rig.yaml", {"x": "y"}):
            raise CalibrationError("bad", source="other.yaml", field="x")


def test_unreadable_files_and_invalid_yaml_are_calibration_errors(tmp_path):
    with pytest.raises(CalibrationError, match="cannot read"):
        read_text(tmp_path / "none.yaml")
    (tmp_path / "bin.yaml").write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(CalibrationError, match="cannot read"):
        read_text(tmp_path / "bin.yaml")
    with pytest.raises(CalibrationError, match="not valid YAML"):
        parse_yaml(tmp_path / "x.yaml", "a: [1, 2\n")
