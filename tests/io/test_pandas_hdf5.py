"""DeepLabCut .h5 without running code from the file: pandas' two layouts read by h5py, object
columns and pickled attributes with globals refused, the payloads never run.

Assumptions: pandas and PyTables write the files (as DeepLabCut does); h5py reads them.
"""

import os
import pickle

import numpy as np
import pytest

from f2f_track.errors import LogFormatError
from f2f_track.io.deeplabcut import read_dlc
from f2f_track.io.pandas_hdf5 import read_pandas_hdf5, safe_unpickle

pd = pytest.importorskip("pandas")
pytest.importorskip("tables")
h5py = pytest.importorskip("h5py")

PARTS = ["nose", "neck"]


def _frame(dtype=float):
    cols = pd.MultiIndex.from_product([["DLC_s"], PARTS, ["x", "y", "likelihood"]],
                                      names=["scorer", "bodyparts", "coords"])  # fmt: skip
    return pd.DataFrame(np.arange(18.0).reshape(3, 6) / 20.0, columns=cols, index=[0, 1, 5]).astype(dtype)


class _Payload:
    """Unpickling this creates ``marker``: what a crafted file would run."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


@pytest.mark.parametrize("fmt", ["table", "fixed"])
def test_both_layouts_read_like_pandas(tmp_path, fmt):
    df = _frame()
    path = tmp_path / f"{fmt}.h5"
    df.to_hdf(path, key="df_with_missing", format=fmt)
    fr = read_pandas_hdf5(path)
    assert fr.names == ["scorer", "bodyparts", "coords"]
    assert fr.columns == [tuple(c) for c in df.columns]
    np.testing.assert_array_equal(fr.index, [0, 1, 5])
    np.testing.assert_array_equal(fr.values, df.to_numpy())
    t = read_dlc(path)
    assert t.bodyparts == ("nose", "neck") and t.xyl.shape == (3, 2, 3)


@pytest.mark.filterwarnings("ignore::pandas.errors.PerformanceWarning")  # pandas: "will pickle object types"
def test_an_object_column_is_refused_and_its_payload_never_runs(tmp_path):
    marker = tmp_path / "ran"
    df = _frame(object)
    df.iloc[0, 0] = _Payload(marker)
    path = tmp_path / "evil.h5"
    df.to_hdf(path, key="df_with_missing", format="fixed")
    assert not marker.exists()
    with pytest.raises(LogFormatError, match=r"evil.h5: block0_values holds object values, not numbers"):
        read_dlc(path)
    assert not marker.exists()
    pd.read_hdf(path)  # what the old reader did: the payload runs
    assert marker.exists()


def test_a_pickled_attribute_with_a_global_is_refused(tmp_path):
    marker = tmp_path / "ran"
    path = tmp_path / "evil_table.h5"
    _frame().to_hdf(path, key="df_with_missing", format="table")
    with h5py.File(path, "r+") as f:
        f["df_with_missing/table"].attrs["values_block_0_kind"] = np.bytes_(pickle.dumps(_Payload(marker), 0))
    with pytest.raises(LogFormatError, match=r"evil_table.h5: df_with_missing: not a readable pandas frame "
                                             r"\(UnpicklingError: refused global"):  # fmt: skip
        read_dlc(path)
    assert not marker.exists()


def test_safe_unpickle_builds_plain_data_only():
    assert safe_unpickle(pickle.dumps([("a", "b", 1), 2.5], 0)) == [("a", "b", 1), 2.5]
    with pytest.raises(pickle.UnpicklingError, match="refused global posix.system|refused global nt.system"):
        safe_unpickle(pickle.dumps(os.system))


@pytest.mark.parametrize("content", [b"", b"not hdf5 at all", b"\x89HDF\r\n\x1a\n" + b"\0" * 40])
def test_not_hdf5_is_a_clear_error(tmp_path, content):
    path = tmp_path / "x.h5"
    path.write_bytes(content)
    with pytest.raises(LogFormatError, match=r"x.h5: not an HDF5 file"):
        read_dlc(path)


def test_no_frame_or_two_frames(tmp_path):
    path = tmp_path / "two.h5"
    _frame().to_hdf(path, key="a", format="table")
    _frame().to_hdf(path, key="b", format="table")
    with pytest.raises(LogFormatError, match=r"two.h5: expected one pandas frame, found \['a', 'b'\]"):
        read_dlc(path)
    empty = tmp_path / "empty.h5"
    h5py.File(empty, "w").close()
    with pytest.raises(LogFormatError, match=r"empty.h5: expected one pandas frame, found none"):
        read_dlc(empty)


@pytest.mark.parametrize("dataset", ["axis1_label2", "axis0_label1", "block0_items_label1"])
def test_a_multiindex_code_outside_its_level_is_refused_not_an_index_error(tmp_path, dataset):
    """Labelled data's image-path index and the column labels are level codes into string
    levels; a code past its level (a corrupt or crafted file) is the reader's error."""
    import h5py

    from f2f_track.io.pandas_hdf5 import read_pandas_hdf5

    cols = pd.MultiIndex.from_product([["me"], ["nose", "neck"], ["x", "y"]], names=["scorer", "bodyparts", "coords"])
    rows = pd.MultiIndex.from_tuples([("labeled-data", "v", "a.png"), ("labeled-data", "v", "b.png")])
    path = tmp_path / "CollectedData_me.h5"
    pd.DataFrame(np.arange(8.0).reshape(2, 4), index=rows, columns=cols).to_hdf(path, key="keypoints", mode="w")
    assert read_pandas_hdf5(path).index == ("labeled-data/v/a.png", "labeled-data/v/b.png")
    with h5py.File(path, "r+") as f:
        codes = f["keypoints"][dataset]
        codes[0] = 99
    with pytest.raises(LogFormatError, match=r"CollectedData_me.h5: keypoints: .*out-of-range level codes"):
        read_pandas_hdf5(path)
