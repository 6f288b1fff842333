"""Model cards and model files: a card's fields checked, a model file checked against its card's
sha256 before onnxruntime opens it (a file changed on disk is refused at load, not mid-stream).

onnxruntime is imported when a session is opened, not with the package.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path

from f2f_track.errors import DetectorError

__all__ = ["card_path", "sha256_file", "is_sha256", "card_fields", "check_fraction", "check_cast", "checked_session",
           "region_card"]  # fmt: skip


def card_path(model_path) -> Path:
    """The card of ``models/x.onnx`` is ``models/x.card.yaml``."""
    p = Path(model_path)
    return p.with_name(p.stem + ".card.yaml")


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def is_sha256(digest) -> bool:
    return isinstance(digest, str) and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)


def card_fields(cls, d: dict, files: Sequence[str], source: str) -> dict:
    """A card's mapping without its ``kind``, checked against the dataclass ``cls``: no unknown
    field, and each of ``files`` an ``.onnx`` file name beside the card with its ``<file>_sha256``."""
    d = {k: v for k, v in d.items() if k != "kind"}
    unknown = sorted(set(d) - {f.name for f in fields(cls)})
    if unknown:
        raise DetectorError(f"{source}: unknown card fields {unknown}")
    missing = [n for f in files for n in (f, f"{f}_sha256") if n not in d]
    if missing:
        raise DetectorError(f"{source}: missing card field(s) {missing}")
    for name in files:
        v = d[name]
        if not isinstance(v, str) or Path(v).name != v or not v.endswith(".onnx"):
            raise DetectorError(f"{source}: card field {name!r} = {v!r}, expected an .onnx file name beside the card")
        if not is_sha256(d[f"{name}_sha256"]):
            raise DetectorError(f"{source}: card field '{name}_sha256' = {d[f'{name}_sha256']!r}, expected 64 hex "
                                "digits")  # fmt: skip
    return d


def check_fraction(value, name: str, source: str, above_zero: bool = False) -> None:
    """A card's number in [0, 1] (``above_zero``: in (0, 1], as a likelihood cut-off must be: the
    tracker weights a detection by its likelihood)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= 1.0 or \
            (above_zero and value == 0):  # fmt: skip
        raise DetectorError(f"{source}: card field {name!r} = {value!r}, expected a number in "
                            f"{'(0, 1]' if above_zero else '[0, 1]'}")  # fmt: skip


def check_cast(value, source: str) -> None:
    """A card's ``white_balance_above_cast``: 0 (never) or a colour-cast ratio above 1."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not (value == 0 or 1.0 < value < 100.0):
        raise DetectorError(f"{source}: card field 'white_balance_above_cast' = {value!r}, expected 0 or a ratio "
                            "above 1")  # fmt: skip


def region_card(cls, d: dict, files: Sequence[str], fractions: Sequence[str], source: str):
    """A card of a region detector (``cls``, a dataclass): its fields (:func:`card_fields`), each
    of ``fractions`` in [0, 1] (``pcutoff`` above 0) and its ``white_balance_above_cast``."""
    d = card_fields(cls, d, files, source)
    for name in fractions:
        check_fraction(d.get(name, getattr(cls, name)), name, source, above_zero=name == "pcutoff")
    check_cast(d.get("white_balance_above_cast", 0.0), source)
    return cls(**d)


def checked_session(path: Path, digest: str, source: str, providers: Sequence[str] = ("CPUExecutionProvider",),
                    threads: int = 2):  # fmt: skip
    """An onnxruntime session of ``path`` once its sha256 is the card's ``digest``."""
    import onnxruntime as ort

    if not path.is_file():
        raise DetectorError(f"{source}: the model file {path} is missing")
    got = sha256_file(path)
    if got != digest:
        raise DetectorError(f"{path}: sha256 {got} is not the card's {digest}: not the model the card describes")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = threads
    try:
        return ort.InferenceSession(str(path), opts, providers=list(providers))
    except Exception as exc:  # onnxruntime's own exception types
        raise DetectorError(f"{path}: onnxruntime cannot load it ({exc})") from None
