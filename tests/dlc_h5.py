"""Test helper: a DeepLabCut CSV (as the tests write them) written again as the H5 DeepLabCut
writes, with pandas (``DataFrame.to_hdf``, fixed format: DeepLabCut's labelled data)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

HEADERS = ("scorer", "individuals", "bodyparts", "coords")


def csv_to_h5(csv_path: Path, h5_path: Path, key: str = "keypoints") -> Path:
    import pandas as pd

    rows = list(csv.reader(csv_path.read_text().splitlines()))
    n_header = sum(1 for r in rows if r and r[0] in HEADERS)
    header, body = rows[:n_header], rows[n_header:]
    n_index = next(i for i, c in enumerate(header[-1]) if c in ("x", "y"))
    columns = pd.MultiIndex.from_arrays([r[n_index:] for r in header], names=[r[0] for r in header])
    if n_index == 1:
        index = pd.Index([r[0] for r in body])
    else:
        index = pd.MultiIndex.from_tuples([tuple(r[:n_index]) for r in body])
    values = np.array([[float(c) if c else np.nan for c in r[n_index:]] for r in body])
    pd.DataFrame(values, index=index, columns=columns).to_hdf(h5_path, key=key, mode="w")
    return h5_path
