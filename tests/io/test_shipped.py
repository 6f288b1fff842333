"""Files shipped with the package, found where the package has them (the checkout's here; an
installed wheel's copies: tests/test_wheel.py)."""

import pytest

from f2f_track.io.shipped import SHIPPED_DIRS, shipped

from ..conftest import REPO


def test_each_shipped_folder_is_the_repositorys_in_a_checkout():
    for folder, source in SHIPPED_DIRS.items():
        assert shipped(folder) == REPO / source and shipped(folder).is_dir()
    assert shipped("calib", "paper_640x480.yaml").is_file() and shipped("models", "movenet_thunder.onnx").is_file()


def test_an_unknown_folder_is_refused():
    with pytest.raises(KeyError, match="no shipped folder 'data'"):
        shipped("data")
