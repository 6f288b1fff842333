"""The exception tree: one root, errors that name where they come from, the built-in kinds that
callers already catch."""

import pytest

import f2f_track.errors as errors
from f2f_track.errors import CalibrationError, DependencyError, DetectorError, F2FError, KeypointError


def test_every_error_the_package_raises_on_purpose_is_an_f2f_error():
    for name in errors.__all__:
        assert issubclass(getattr(errors, name), F2FError), name


def test_a_calibration_error_names_its_file_and_field():
    exc = CalibrationError("expected 3x3", source="rig.yaml", field="cam0.intrinsics")
    assert str(exc) == "file rig.yaml, field 'cam0.intrinsics': expected 3x3"
    assert (exc.source, exc.field) == ("rig.yaml", "cam0.intrinsics")
    assert str(CalibrationError("bad", field="K")) == "field 'K': bad" and str(CalibrationError("bad")) == "bad"


@pytest.mark.parametrize(("cls", "builtin"), [(KeypointError, ValueError), (DetectorError, ValueError),
                                              (DependencyError, ImportError)])  # fmt: skip
def test_errors_are_also_the_built_in_kind_callers_catch(cls, builtin):
    assert issubclass(cls, builtin)
