"""Typed field access for plain-YAML calibration documents (ROS camera_info, Kalibr camchain).

Every failure raises CalibrationError naming the file and the dotted field path.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import yaml

from f2f_track.errors import CalibrationError
from f2f_track.geometry.camera import numbers
from f2f_track.io.calib.common import parse_yaml, read_text
from f2f_track.io.outputs import atomic_text

__all__ = ["Doc", "dump"]


class Doc:
    """A parsed YAML mapping with the file it came from."""

    def __init__(self, data, source: Path, prefix: str = ""):
        if not isinstance(data, Mapping):
            raise CalibrationError("expected a mapping of fields", source=str(source), field=prefix or None)
        self.data, self.source, self.prefix = data, source, prefix

    @classmethod
    def read(cls, path: Path) -> Doc:
        return cls(parse_yaml(path, read_text(path)), path)

    def path(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, message: str) -> CalibrationError:
        return CalibrationError(message, source=str(self.source), field=self.path(key))

    def get(self, key: str):
        if key not in self.data or self.data[key] is None:
            raise self.error(key, "missing")
        return self.data[key]

    def sub(self, key: str) -> Doc:
        return Doc(self.get(key), self.source, self.path(key))

    def string(self, key: str) -> str:
        value = self.get(key)
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {value!r}")
        return value

    def array(self, key: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
        """A list (or nested lists) of numbers, reshaped to ``shape`` when given."""
        value = self.get(key)
        try:
            a = numbers(value)
        except (TypeError, ValueError) as exc:
            raise self.error(key, f"expected numbers, got {value!r:.80} ({exc})") from None
        if shape is not None:
            if a.size != int(np.prod(shape)):
                raise self.error(key, f"expected {int(np.prod(shape))} numbers (shape {shape}), got shape {a.shape}")
            a = a.reshape(shape)
        if not np.isfinite(a).all():
            raise self.error(key, f"contains non-finite values: {a.tolist()}")
        return a

    def ros_matrix(self, key: str, shape: tuple[int, int]) -> np.ndarray:
        """A ROS ``{rows, cols, data}`` matrix of the given shape."""
        node = self.sub(key)
        rows, cols, data = node.get("rows"), node.get("cols"), node.array("data")
        if (rows, cols) != shape or data.size != rows * cols:
            raise self.error(
                key, f"expected {shape[0]}x{shape[1]}, got rows={rows}, cols={cols} with {data.size} values"
            )
        return data.reshape(shape)


def dump(data, path: Path) -> None:
    """Write plain YAML; floats keep full precision (PyYAML writes repr)."""
    try:
        atomic_text(path, yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
    except OSError as exc:
        raise CalibrationError(f"cannot write: {exc}", source=str(path)) from None
