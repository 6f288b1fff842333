"""Files shipped with the package: the default models, the example rigs, the demo's logs.

In a source checkout (and an editable install) they are the repository's own ``models/``,
``calib/`` and ``examples/data/``; a wheel carries copies of them as package data under
``f2f_track/_shipped/`` (``setup.py`` copies them at build time), found with
:mod:`importlib.resources`, so that an installed ``f2f-track`` needs no checkout.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["shipped", "SHIPPED_DIRS"]

#: folder name in the package -> the repository's folder it is copied from
SHIPPED_DIRS = {"models": "models", "calib": "calib", "examples": "examples/data"}
_REPO = Path(__file__).resolve().parents[2]


def shipped(folder: str, name: str = "") -> Path:
    """The path of ``name`` in a shipped ``folder`` (``"models"``, ``"calib"``, ``"examples"``):
    the package's copy where the package has one (an installed wheel), else the repository's."""
    if folder not in SHIPPED_DIRS:
        raise KeyError(f"no shipped folder {folder!r}; one of {sorted(SHIPPED_DIRS)}")
    packaged = Path(str(resources.files("f2f_track").joinpath("_shipped", folder)))
    base = packaged if packaged.is_dir() else _REPO / SHIPPED_DIRS[folder]
    return base / name if name else base
