"""What every calibration reader shares: reading the file, parsing YAML safely, and naming the
file and field in a validation error. The readers (``calib_*``) import this, never the dispatcher
(:mod:`f2f_track.io.calib`), so the dispatcher can import them without a cycle."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from pathlib import Path

import yaml

from f2f_track.errors import CalibrationError
from f2f_track.io.safe_yaml import load_yaml

__all__ = ["field_context", "parse_yaml", "read_text"]


def read_text(path: Path) -> str:
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationError(f"cannot read: {exc}", source=str(path)) from None


def parse_yaml(path: Path, text: str):
    try:
        return load_yaml(text)
    except yaml.YAMLError as exc:
        raise CalibrationError(f"not valid YAML: {exc}", source=str(path)) from None


@contextlib.contextmanager
def field_context(source: Path, fieldmap: Mapping[str, str]) -> Iterator[None]:
    """Re-raise a CalibrationError from rig/camera validation with the file and its field name."""
    try:
        yield
    except CalibrationError as exc:
        if exc.source is not None:
            raise
        field = fieldmap.get(exc.field or "", exc.field)
        message = str(exc).split(": ", 1)[1] if exc.field else str(exc)
        raise CalibrationError(message, source=str(source), field=field) from None
