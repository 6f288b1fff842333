"""DeepLabCut keypoint outputs (``analyze_videos`` CSV or H5, one per camera) into a :class:`Log`.

A DeepLabCut CSV has three header rows, ``scorer`` / ``bodyparts`` / ``coords`` (a fourth,
``individuals``, after ``scorer`` in multi-animal projects), then one row per video frame: the
frame index, then ``x, y, likelihood`` per bodypart (``x, y`` only in labelled data; empty cells
are missing). The H5 holds the same table as a pandas DataFrame under ``df_with_missing``,
read with h5py and no code run from the file (``pip install f2f_track[h5]``;
:mod:`f2f_track.io.pandas_hdf5`). docs/log_format.md has the formats.

Pixels are those of the analysed video: raw (distorted) pixels of that camera, as the log wants.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from f2f_track.errors import KeypointError, LogFormatError
from f2f_track.geometry.rig import StereoRig
from f2f_track.io.log import Log
from f2f_track.io.outputs import atomic_path
from f2f_track.io.pandas_hdf5 import read_pandas_hdf5
from f2f_track.io.safe_yaml import load_yaml
from f2f_track.keypoints import KEYPOINTS, BodypartMap

__all__ = ["DLCTable", "read_dlc", "read_dlc_csv", "read_dlc_csv_individuals", "read_dlc_h5",
           "read_dlc_h5_individuals", "csv_rows",
           "write_dlc_csv", "read_timestamps", "parse_bodypart_map", "import_dlc_pair"]  # fmt: skip


@dataclass(frozen=True)
class DLCTable:
    """One camera's DeepLabCut output.

    ``bodyparts`` the names in column order; ``frames`` (N,) the frame indices (labelled data,
    indexed by image path: 0, 1, 2, ... in row order); ``xyl`` (N, P, 3) ``(x_px, y_px,
    likelihood)``, NaN where missing (likelihood 1 where the file has none); ``images`` the image
    path of each row of labelled data (``CollectedData_*.csv``), else None.
    """

    source: str
    scorer: str
    bodyparts: tuple[str, ...]
    frames: np.ndarray
    xyl: np.ndarray
    images: tuple[str, ...] | None = None


def _float(cell: str, where: str) -> float:
    if cell.strip() == "":
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise LogFormatError(f"{where}: {cell!r} is not a number") from None


def _columns(header: dict[str, list[str]], path: Path, individual: str | None) -> tuple[list[int], tuple[str, ...]]:
    """Column indices of (x, y[, likelihood]) per bodypart, and the bodypart names."""
    parts, coords = header["bodyparts"][1:], header["coords"][1:]
    for r, (name, row) in enumerate(header.items(), start=1):
        if len(row) != len(coords) + 1:
            raise LogFormatError(f"{path}: line {r}: the {name} header row has {len(row)} cells, "
                                 f"the coords row {len(coords) + 1}")  # fmt: skip
    unknown = sorted(set(coords) - {"x", "y", "likelihood"})
    if unknown:
        raise LogFormatError(f"{path}: line {len(header)}: coords {unknown}, expected only x, y, likelihood")
    inds = header.get("individuals", [None] * (len(parts) + 1))[1:]
    names: list[str] = []
    starts: list[int] = []
    for c, (part, coord) in enumerate(zip(parts, coords, strict=True)):
        if individual is not None and inds[c] != individual:
            continue
        if coord == "x":
            names.append(part)
            starts.append(c + 1)
    if not names:
        who = f" for individual {individual!r}" if individual else ""
        raise LogFormatError(f"{path}: no x, y columns{who} in the coords header row")
    width = 3 if "likelihood" in coords else 2
    for name, c in zip(names, starts, strict=True):
        want = ["x", "y", "likelihood"][:width]
        if coords[c - 1 : c - 1 + width] != want or parts[c - 1 : c - 1 + width] != [name] * width:
            raise LogFormatError(f"{path}: line 3: bodypart {name!r} does not have columns {want}")
    if len(set(names)) != len(names):
        raise LogFormatError(f"{path}: repeated bodyparts {names}; pass individual= for multi-animal files")
    return starts, tuple(names)


def read_dlc_csv(path, individual: str | None = None) -> DLCTable:
    """Read a DeepLabCut CSV (single- or multi-animal; ``individual`` picks one): the output of
    ``analyze_videos`` (indexed by frame) or labelled data (``CollectedData_<scorer>.csv``,
    indexed by image path in one column or, DeepLabCut >= 2.2, three).

    Raises
    ------
    LogFormatError
        Unreadable file; a header without the ``scorer``/``bodyparts``/``coords`` rows or with
        columns that are not ``x, y[, likelihood]`` triplets; a row with another number of cells
        (truncated); a non-numeric cell; a likelihood outside [0, 1]; frame indices that do not
        increase; a multi-animal file without ``individual``. The message names the file and line.
    """
    path = Path(path)
    return _table(csv_rows(path), path, individual)


def read_dlc_csv_individuals(path) -> dict[str | None, DLCTable]:
    """Every individual's table of a DeepLabCut CSV, the file read once: ``{individual: table}``
    (``{None: table}`` for a single-animal file). Same errors as :func:`read_dlc_csv`."""
    path = Path(path)
    rows = csv_rows(path)
    if len(rows) > 1 and rows[1][:1] == ["individuals"]:
        names = list(dict.fromkeys(c for c in rows[1][1:] if c))
        return {name: _table(rows, path, name) for name in names}
    return {None: _table(rows, path, None)}


def _table(rows: list[list[str]], path: Path, individual: str | None) -> DLCTable:
    """:func:`read_dlc_csv` on the file's rows."""
    order = ["scorer", "bodyparts", "coords"]
    if len(rows) > 1 and rows[1][:1] == ["individuals"]:
        order.insert(1, "individuals")
    header: dict[str, list[str]] = {}
    for r, name in enumerate(order):
        if len(rows) <= r or rows[r][:1] != [name]:
            got = repr(rows[r][0]) if len(rows) > r and rows[r] else "nothing"
            raise LogFormatError(f"{path}: line {r + 1}: expected the {name!r} header row, got {got}")
        header[name] = rows[r]
    if "individuals" in header and individual is None:
        names = sorted(set(header["individuals"][1:]) - {""})
        raise LogFormatError(f"{path}: a multi-animal file: give the individual to import (one of {names})")
    # index columns: one (frame, or image path), or three (labelled data of DeepLabCut >= 2.2)
    n_index = next((i for i, c in enumerate(header["coords"]) if c in ("x", "y")), 1)
    ncells = len(header["coords"])
    header = {k: [v[0], *v[n_index:]] for k, v in header.items()}
    starts, names = _columns(header, path, individual)
    width = 3 if "likelihood" in header["coords"] else 2
    frames, data, images = [], [], []
    for n, row in enumerate(rows[len(order) :], start=len(order) + 1):
        if not row:
            continue
        if len(row) != ncells:
            raise LogFormatError(f"{path}: line {n}: {len(row)} cells, expected {ncells} (truncated?)")
        index = [c for c in row[:n_index] if c]
        if n_index > 1 or (index and not _is_number(index[0])):  # labelled data: an image path
            if not index:
                raise LogFormatError(f"{path}: line {n}: no image path in the index column(s)")
            images.append("/".join(index))
            frames.append(float(len(frames)))
        else:
            frame = _float(row[0], f"{path}: line {n}, column 1 (frame index)")
            if frames and not frame > frames[-1]:
                raise LogFormatError(f"{path}: line {n}: frame index {row[0]} does not increase")
            frames.append(frame)
        vals = np.ones((len(names), 3))
        for p, c in enumerate(starts):
            for k in range(width):
                col = c + n_index - 1 + k
                vals[p, k] = _float(row[col], f"{path}: line {n}, column {col + 1} ({names[p]})")
        lik = vals[:, 2]
        if ((lik < 0) | (lik > 1)).any():
            raise LogFormatError(f"{path}: line {n}: likelihood outside [0, 1]")
        vals[np.isnan(vals[:, :2]).any(axis=1)] = np.nan
        data.append(vals)
    if not data:
        raise LogFormatError(f"{path}: no frames after the header")
    if images and len(images) != len(data):
        raise LogFormatError(f"{path}: some rows are indexed by image path and some by frame")
    return DLCTable(str(path), header["scorer"][1] if len(header["scorer"]) > 1 else "", names,
                    np.array(frames), np.array(data), tuple(images) or None)  # fmt: skip


def csv_rows(path: Path) -> list[list[str]]:
    """All rows of a CSV file; LogFormatError naming the file if it cannot be read."""
    try:
        with Path(path).open(newline="", encoding="utf-8") as f:
            return list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise LogFormatError(f"{path}: cannot read ({exc})") from None


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def write_dlc_csv(path, bodyparts, xyl, scorer: str = "DLC_resnet50_f2f_track") -> None:
    """Write a single-animal ``analyze_videos`` CSV: ``xyl`` (N, P, 3) for ``bodyparts`` (P,),
    frame indices 0..N-1, empty cells for NaN (what DeepLabCut writes for missing values)."""
    xyl = np.asarray(xyl, dtype=np.float64)
    if xyl.ndim != 3 or xyl.shape[1:] != (len(bodyparts), 3):
        raise ValueError(f"expected xyl of shape (N, {len(bodyparts)}, 3), got {xyl.shape}")
    cell = lambda v: "" if np.isnan(v) else repr(float(v))  # noqa: E731
    with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["scorer", *[scorer] * (3 * len(bodyparts))])
        w.writerow(["bodyparts", *[p for p in bodyparts for _ in range(3)]])
        w.writerow(["coords", *["x", "y", "likelihood"] * len(bodyparts)])
        for j, rows in enumerate(xyl):
            w.writerow([j, *[cell(v) for v in rows.ravel()]])


def read_dlc_h5(path, individual: str | None = None) -> DLCTable:
    """Read a DeepLabCut H5 (a pandas frame: ``df_with_missing`` of an analysed video, or the
    ``CollectedData_<scorer>.h5`` of labelled data, indexed by image path); same checks as
    :func:`read_dlc_csv`. Read with :func:`f2f_track.io.pandas_hdf5.read_pandas_hdf5`, which runs
    no code from the file (``pandas.read_hdf`` unpickles); an object column is refused."""
    path = Path(path)
    return _h5_tables(path, read_pandas_hdf5(path), [individual])[individual]


def read_dlc_h5_individuals(path) -> dict[str | None, DLCTable]:
    """Every individual's table of a DeepLabCut H5, the file read once (as
    :func:`read_dlc_csv_individuals`)."""
    path = Path(path)
    frame = read_pandas_hdf5(path)
    if "individuals" not in frame.names:
        return _h5_tables(path, frame, [None])
    who = list(dict.fromkeys(c[frame.names.index("individuals")] for c in frame.columns))
    return _h5_tables(path, frame, who)


def _h5_tables(path: Path, frame, individuals) -> dict[str | None, DLCTable]:
    levels = frame.names
    if "bodyparts" not in levels or "coords" not in levels:
        raise LogFormatError(f"{path}: columns are {levels}, expected levels scorer, bodyparts, coords")
    level = {name: [c[levels.index(name)] for c in frame.columns] for name in levels}
    header = {"scorer": ["scorer", *level.get("scorer", [""] * len(frame.columns))]}
    if "individuals" in levels:
        header["individuals"] = ["individuals", *level["individuals"]]
    header["bodyparts"] = ["bodyparts", *level["bodyparts"]]
    header["coords"] = ["coords", *level["coords"]]
    if "individuals" in header and None in individuals:
        names = sorted(set(header["individuals"][1:]) - {""})
        raise LogFormatError(f"{path}: a multi-animal file: give the individual to import (one of {names})")
    width = 3 if "likelihood" in header["coords"] else 2
    values = frame.values
    if isinstance(frame.index, tuple):  # labelled data: one image path per row
        images, frames = frame.index, np.arange(len(frame.index), dtype=np.float64)
        for row, image in enumerate(images):
            if not image.strip("/"):
                raise LogFormatError(f"{path}: row {row}: an empty image path")
    else:
        images, frames = None, frame.index
        if (np.diff(frames) <= 0).any():
            bad = int(np.flatnonzero(np.diff(frames) <= 0)[0]) + 1
            raise LogFormatError(f"{path}: row {bad}: frame index {frames[bad]} does not increase")
    out = {}
    for individual in individuals:
        starts, names = _columns(header, path, individual)
        xyl = np.ones((len(frames), len(names), 3))
        for p, c in enumerate(starts):
            xyl[:, p, :width] = values[:, c - 1 : c - 1 + width]
        if ((xyl[..., 2] < 0) | (xyl[..., 2] > 1)).any():
            bad = int(np.flatnonzero(((xyl[..., 2] < 0) | (xyl[..., 2] > 1)).any(axis=1))[0])
            raise LogFormatError(f"{path}: row {bad}: likelihood outside [0, 1]")
        xyl[np.isnan(xyl[..., :2]).any(axis=-1)] = np.nan
        out[individual] = DLCTable(str(path), header["scorer"][1], names, frames, xyl, images)
    return out


def read_dlc(path, individual: str | None = None) -> DLCTable:
    """:func:`read_dlc_csv` or :func:`read_dlc_h5` by the file's extension."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        return read_dlc_csv(path, individual)
    if suffix in (".h5", ".hdf5", ".hdf"):
        return read_dlc_h5(path, individual)
    raise LogFormatError(f"{path}: expected a DeepLabCut .csv or .h5, got {suffix or 'no extension'!r}")


def read_timestamps(path, n_frames: int) -> np.ndarray:
    """One timestamp (seconds) per line, ``#`` comments allowed, exactly ``n_frames`` of them,
    strictly increasing; a LogFormatError names the line otherwise."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise LogFormatError(f"{path}: cannot read ({exc})") from None
    t: list[float] = []
    for n, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        value = _float(text.split()[0], f"{path}: line {n}")
        if not math.isfinite(value) or (t and value <= t[-1]):
            raise LogFormatError(f"{path}: line {n}: timestamp {text} does not increase")
        t.append(value)
    if len(t) != n_frames:
        raise LogFormatError(f"{path}: {len(t)} timestamps for {n_frames} frames")
    return np.array(t)


def parse_bodypart_map(spec) -> dict[str, str]:
    """A mapping ``{bodypart: keypoint}`` from a dict, an inline ``"a=b,c=d"`` string, or a
    YAML/JSON file of that dict. Raises LogFormatError naming what is malformed."""
    if isinstance(spec, dict):
        return {str(k): v for k, v in spec.items()}
    text = str(spec)
    path = Path(text)
    if "=" not in text and path.suffix.lower() in (".yaml", ".yml", ".json"):
        import yaml

        try:
            data = load_yaml(path.read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError) as exc:
            raise LogFormatError(f"{path}: cannot read the bodypart map ({exc})") from None
        if not isinstance(data, dict):
            raise LogFormatError(f"{path}: expected a mapping bodypart: keypoint")
        return {str(k): v for k, v in data.items()}
    out = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        part, sep, target = item.partition("=")
        if not sep or not part or not target:
            raise LogFormatError(f"bodypart map: {item!r} is not 'bodypart=keypoint'")
        out[part.strip()] = target.strip()
    return out


def _view(table: DLCTable, mapping: dict[str, str] | None) -> np.ndarray:
    if mapping is None:
        missing = [k for k in KEYPOINTS if k not in table.bodyparts]
        if missing:
            raise LogFormatError(f"{table.source}: bodyparts {list(table.bodyparts)} lack {missing}; "
                                 "give a bodypart map (bodypart=keypoint)")  # fmt: skip
        mapping = {k: k for k in KEYPOINTS}
    try:
        bmap = BodypartMap(mapping, table.bodyparts)
    except KeypointError as exc:
        raise LogFormatError(f"{table.source}: {exc}") from None
    return np.stack([bmap.apply(rows) for rows in table.xyl])


def import_dlc_pair(left_path, right_path, bodyparts=None, rate_hz: float | None = None, timestamps=None,
                    rig: StereoRig | None = None, individual: str | None = None) -> Log:  # fmt: skip
    """The left and right camera's DeepLabCut outputs as one :class:`Log`.

    Parameters
    ----------
    left_path, right_path : path
        ``.csv`` or ``.h5`` of the same stereo video pair; rows are paired by frame index (labelled
        data, indexed by image path: in row order, the image paths kept in the log).
    individual : str, optional
        The individual of a multi-animal file.
    bodyparts : dict or str, optional
        ``{bodypart: keypoint}`` (see :func:`parse_bodypart_map`); default: the files' bodyparts
        carry the :data:`KEYPOINTS` names.
    rate_hz, timestamps : float or path
        Timestamps from the frame index and a frame rate, or one per frame from a file.

    Raises
    ------
    LogFormatError
        Either file malformed (see :func:`read_dlc_csv`), a mapped bodypart missing, the two
        files' frame indices differ, neither or both of ``rate_hz`` and ``timestamps``.
    """
    if (rate_hz is None) == (timestamps is None):
        raise LogFormatError("DeepLabCut import: give exactly one of a frame rate and a timestamp file")
    tables = [read_dlc(p, individual) for p in (left_path, right_path)]
    if (tables[0].images is None) != (tables[1].images is None):
        raise LogFormatError(f"{right_path}: one file is labelled data (indexed by image path) and the other not")
    if not np.array_equal(tables[0].frames, tables[1].frames):
        raise LogFormatError(f"{right_path}: frame indices differ from {left_path}'s "
                             f"({tables[1].frames.size} vs {tables[0].frames.size} rows)")  # fmt: skip
    mapping = parse_bodypart_map(bodyparts) if bodyparts is not None else None
    left, right = (_view(tb, mapping) for tb in tables)
    if rate_hz is not None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise LogFormatError(f"DeepLabCut import: frame rate must be positive, got {rate_hz}")
        t_s = tables[0].frames / rate_hz
    else:
        t_s = read_timestamps(timestamps, tables[0].frames.size)
    meta = {"source": "deeplabcut", "left": str(left_path), "right": str(right_path), "scorer": tables[0].scorer,
            "bodyparts": mapping or {k: k for k in KEYPOINTS}}  # fmt: skip
    images = None
    if tables[0].images is not None:  # labelled data: rows paired in order, their images kept
        images = tuple(zip(tables[0].images, tables[1].images, strict=True))
        meta["labelled_data"] = True
    return Log(t_s=t_s, left=left, right=right, rig=rig, images=images, meta=meta,
               source=f"{left_path} + {right_path}")  # fmt: skip
