"""pandas DataFrames in HDF5 (``DataFrame.to_hdf``), read without running code from the file.

``pandas.read_hdf`` unpickles: a ``format="fixed"`` frame with an object column stores it as a
pickle, and PyTables unpickles attributes it finds pickled; a crafted file then runs its code on
read. This reader opens the file with h5py (raw HDF5: no unpickling anywhere) and understands the
two layouts pandas writes:

- ``format="table"`` (DeepLabCut's): a compound dataset ``<key>/table`` with an ``index`` field
  and one ``values_block_<n>`` field per dtype; the column labels are in the attribute
  ``values_block_<n>_kind``, a protocol-0 pickle of a list of tuples of strings, decoded by an
  unpickler that refuses every global (so it can build lists, tuples, strings and numbers and
  nothing else, see the ``pickle`` module's "Restricting Globals");
- ``format="fixed"``: ``<key>/axis0_level<i>``/``axis0_label<i>`` (the column labels, plain
  string and integer arrays), ``<key>/axis1`` (the index) and ``<key>/block<n>_values`` with
  their ``block<n>_items_*``.

Only numeric values are read: an object block (a pickle in the file) is refused with the reason.
"""

from __future__ import annotations

import io
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from f2f_track.errors import LogFormatError

__all__ = ["Frame", "read_pandas_hdf5", "safe_unpickle"]

#: A pickled attribute larger than this is not a list of column labels.
_MAX_PICKLE_BYTES = 16 * 1024 * 1024


class _NoGlobals(pickle.Unpickler):
    def find_class(self, module, name):
        raise pickle.UnpicklingError(f"refused global {module}.{name}")


def safe_unpickle(data: bytes):
    """Builtin containers, strings and numbers from a pickle; any global (a class, a function:
    how a pickle runs code) raises ``pickle.UnpicklingError``."""
    if len(data) > _MAX_PICKLE_BYTES:
        raise pickle.UnpicklingError(f"{len(data)} bytes")
    return _NoGlobals(io.BytesIO(data)).load()


@dataclass(frozen=True)
class Frame:
    """A DataFrame's content: ``columns`` per column a tuple of its labels (one per level),
    ``names`` the column levels' names, ``index`` (N,) float64 or, for an index of strings (an
    image path, or a MultiIndex of its parts: DeepLabCut's labelled data), a tuple of strings
    with the levels joined by ``/``; ``values`` (N, C) float64."""

    columns: list[tuple[str, ...]]
    names: list[str]
    index: np.ndarray | tuple[str, ...]
    values: np.ndarray


def read_pandas_hdf5(path, key: str | None = None) -> Frame:
    """The frame stored under ``key`` (the file's only one if None).

    Raises
    ------
    LogFormatError
        Not HDF5, not a pandas frame, an object (pickled) block, or labels that do not decode.
    """
    path = Path(path)
    try:
        import h5py
    except ImportError:
        raise LogFormatError(f"{path}: reading DeepLabCut .h5 needs h5py (pip install 'f2f_track[h5]'); "
                             "or export CSV from DeepLabCut") from None  # fmt: skip
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise LogFormatError(f"{path}: not an HDF5 file ({exc})") from None
    with f:
        groups = [k for k, v in f.items() if isinstance(v, h5py.Group) and "pandas_type" in v.attrs]
        if key is None:
            if len(groups) != 1:
                raise LogFormatError(f"{path}: expected one pandas frame, found {groups or 'none'}")
            key = groups[0]
        if key not in groups:
            raise LogFormatError(f"{path}: no pandas frame {key!r} (found {groups})")
        g = f[key]
        kind = _text(g.attrs["pandas_type"])
        try:
            if kind == "frame_table":
                return _table(g, path)
            if kind == "frame":
                return _fixed(g, path)
        except (KeyError, ValueError, TypeError, pickle.UnpicklingError, EOFError) as exc:
            raise LogFormatError(f"{path}: {key}: not a readable pandas frame ({type(exc).__name__}: {exc})") from None
        raise LogFormatError(f"{path}: {key}: pandas_type {kind!r}, expected 'frame' or 'frame_table'")


def _text(v) -> str:
    return v.decode("utf-8") if isinstance(v, bytes | np.bytes_) else str(v)


def _numeric(a: np.ndarray, path: Path, what: str) -> np.ndarray:
    if a.dtype.kind not in "fiub":
        raise LogFormatError(f"{path}: {what} holds {a.dtype} values, not numbers (an object column is a pickle, "
                             "which this reader does not run)")  # fmt: skip
    return a.astype(np.float64)


def _index(a: np.ndarray, path: Path):
    """A numeric index as float64, an index of fixed-width strings as a tuple of str."""
    if a.dtype.kind in "SU":
        return tuple(_text(x) for x in a)
    return _numeric(a, path, "the index")


def _labels(obj, levels: int | None) -> list[tuple[str, ...]]:
    out = []
    for item in obj:
        t = item if isinstance(item, tuple) else (item,)
        if not all(isinstance(x, str | int | float) for x in t) or (levels is not None and len(t) != levels):
            raise ValueError(f"column label {item!r}")
        out.append(tuple(str(x) for x in t))
    return out


def _table(g, path: Path) -> Frame:
    info = safe_unpickle(bytes(g.attrs["info"]))
    names = [str(n) for n in info.get(1, {}).get("names", [])] if isinstance(info, dict) else []
    table = g["table"]
    fields = table.dtype.names or ()
    blocks = sorted(n for n in fields if n.startswith("values_block_"))
    if "index" not in fields or not blocks:
        raise ValueError(f"table fields {fields}")
    rows = table[()]
    columns, values = [], []
    for b in blocks:
        labels = _labels(safe_unpickle(bytes(table.attrs[f"{b}_kind"])), len(names) or None)
        block = _numeric(np.asarray(rows[b]), path, b).reshape(len(rows), -1)
        if block.shape[1] != len(labels):
            raise ValueError(f"{b}: {block.shape[1]} values, {len(labels)} labels")
        columns += labels
        values.append(block)
    return Frame(columns, names, _index(np.asarray(rows["index"]), path), np.hstack(values))


def _multi(g, prefix: str, n: int) -> list[tuple[str, ...]]:
    """A pandas MultiIndex of ``n`` levels stored as ``<prefix>_level<i>`` (the labels) and
    ``<prefix>_label<i>`` (each entry's code into them): one tuple of strings per entry. ValueError
    for codes that are not integers inside their level."""
    levels = [[_text(x) for x in g[f"{prefix}_level{i}"][()]] for i in range(n)]
    codes = [np.asarray(g[f"{prefix}_label{i}"][()]) for i in range(n)]
    for c, lv in zip(codes, levels, strict=True):
        if c.dtype.kind not in "iu" or c.shape != codes[0].shape or (c < 0).any() or (c >= len(lv)).any():
            raise ValueError(f"{prefix}: a MultiIndex with missing or out-of-range level codes")
    return [tuple(levels[i][c[j]] for i, c in enumerate(codes)) for j in range(codes[0].size)]


def _fixed(g, path: Path) -> Frame:
    nlevels = int(g.attrs.get("axis0_nlevels", 1))
    names = [_text(g[f"axis0_level{i}"].attrs.get("name", b"")) for i in range(nlevels)] if nlevels > 1 else []
    columns = _multi(g, "axis0", nlevels) if nlevels > 1 else [(_text(x),) for x in g["axis0"][()]]
    n_index = int(g.attrs.get("axis1_nlevels", 1))
    if n_index > 1:  # a MultiIndex of strings: the parts of an image path
        index = tuple("/".join(parts) for parts in _multi(g, "axis1", n_index))
    else:
        index = _index(g["axis1"][()], path)
    n_rows = len(index)
    order = {c: j for j, c in enumerate(columns)}
    values = np.full((n_rows, len(columns)), np.nan)
    for n in range(int(g.attrs["nblocks"])):
        block = _numeric(g[f"block{n}_values"][()], path, f"block{n}_values")
        if nlevels > 1:
            items = _multi(g, f"block{n}_items", nlevels)
        else:
            items = [(_text(x),) for x in g[f"block{n}_items"][()]]
        if block.shape != (n_rows, len(items)):
            raise ValueError(f"block{n}_values has shape {block.shape}, expected {(n_rows, len(items))}")
        for j, item in enumerate(items):
            values[:, order[item]] = block[:, j]
    return Frame(columns, names, index, values)
