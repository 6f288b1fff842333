"""How every output file is written: whole or not at all, never through a symlink.

- :func:`atomic_path` / :func:`atomic_text`: the content goes to a temporary file beside the
  target (``.<name>.partial-<pid>``, hidden, same directory so the rename is atomic), flushed to
  disk and renamed over the target only when complete. A run that fails or is interrupted
  removes its temporary file and leaves the previous file as it was; a run killed outright
  (SIGKILL, power) leaves at most the hidden ``.partial`` file, never a partial file at the
  final path.
- A target that is a symlink is refused (``OutputError``): renaming over it would replace the
  link, writing into it would change the file it points to; neither is what was asked.
- :func:`check_outputs` is what a command calls before it starts: no output may be one of its
  inputs, and an existing output is replaced only with ``force`` (the CLI's ``--force``).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Iterator
from pathlib import Path

from f2f_track.errors import OutputError

__all__ = [
    "AtomicTarget",
    "atomic_path",
    "atomic_text",
    "atomic_image",
    "check_outputs",
    "check_output_folder",
    "PARTIAL_MARK",
    "CommitOnSuccess",
]

PARTIAL_MARK = ".partial-"


class CommitOnSuccess:
    """A streaming writer as a context manager: :meth:`close` (commit) when the block ends
    normally, :meth:`abort` (discard) when it raises. Subclasses define both."""

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def _refuse_link(path: Path) -> None:
    if path.is_symlink():
        raise OutputError(f"{path}: is a symlink; not writing through it (give the real path)")


class AtomicTarget:
    """A temporary file ``tmp`` beside ``path``: :meth:`commit` renames it onto ``path`` (after
    flushing it to disk), :meth:`discard` removes it. For writers that stream (a log), where a
    context manager does not fit; :func:`atomic_path` is the usual way."""

    def __init__(self, path, suffix: str = ""):
        self.path = Path(path)
        _refuse_link(self.path)
        if self.path.is_dir():
            raise OutputError(f"{self.path}: is a folder, expected a file path")
        if not self.path.parent.is_dir():
            raise OutputError(f"{self.path}: folder {self.path.parent} does not exist")
        name = f".{self.path.name}{PARTIAL_MARK}{os.getpid()}{suffix or self.path.suffix}"
        self.tmp = self.path.with_name(name)

    def commit(self) -> None:
        if not self.tmp.exists():
            raise OutputError(f"{self.path}: nothing was written")
        with open(self.tmp, "rb+") as f:  # what was written reaches the disk before the rename
            os.fsync(f.fileno())
        _refuse_link(self.path)
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        with contextlib.suppress(OSError):
            self.tmp.unlink()


@contextlib.contextmanager
def atomic_path(path, suffix: str = "") -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (by any writer: OpenCV, matplotlib, a file
    object); renamed onto ``path`` when the block ends normally, removed otherwise. ``suffix``:
    the extension the writer needs to see (OpenCV and matplotlib pick the format from it)."""
    target = AtomicTarget(path, suffix)
    try:
        yield target.tmp
        target.commit()
    except BaseException:
        target.discard()
        raise


def atomic_text(path, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` whole or not at all (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding=encoding)


def atomic_image(path, image) -> None:
    """Write an image with OpenCV (format by the extension), whole or not at all; OutputError
    where OpenCV cannot (an unknown extension, an empty image)."""
    import cv2

    with atomic_path(path) as tmp:
        try:
            written = cv2.imwrite(str(tmp), image)
        except cv2.error as exc:
            why = str(exc).strip().splitlines()[-1]
            raise OutputError(f"{path}: OpenCV could not write this image ({why})") from None
        if not written:
            raise OutputError(f"{path}: OpenCV could not write this image")


def _same(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def _refuse_input(out: Path, inputs: list[Path]) -> None:
    for inp in inputs:
        if _same(out, inp) or out.resolve() == inp.resolve():
            raise OutputError(f"{out}: is also an input; write the output elsewhere")


def check_outputs(outputs: Iterable, inputs: Iterable = (), force: bool = False) -> None:
    """Refuse, before any work, outputs that are symlinks, folders where a file is expected, one
    of ``inputs`` (the same file, however named), or existing files without ``force``.

    ``outputs``: file paths; a path ending in ``/`` (as a string) or an existing folder stands
    for a folder of outputs: it may exist, but files in it are checked by the command itself.
    """
    ins = [Path(p) for p in inputs if p is not None]
    for out in outputs:
        if out is None:
            continue
        out = Path(out)
        _refuse_link(out)
        _refuse_input(out, ins)
        if out.is_dir():
            raise OutputError(f"{out}: is a folder, expected a file path")
        if out.exists() and not force:
            raise OutputError(f"{out}: exists; pass --force to replace it")


def check_bag_output(path, inputs: Iterable = (), force: bool = False) -> None:
    """:func:`check_outputs` for a rosbag2 folder to be written: an existing one is replaced only
    with ``force`` and only when it is a rosbag2 (``metadata.yaml`` in it), never another folder
    or a file."""
    path = Path(path)
    _refuse_link(path)
    _refuse_input(path, [Path(p) for p in inputs if p is not None])
    if path.exists():
        if not path.is_dir() or not (path / "metadata.yaml").is_file():
            raise OutputError(f"{path}: exists and is not a rosbag2 folder (no metadata.yaml); not replacing it")
        if not force:
            raise OutputError(f"{path}: exists; pass --force to replace it")


def check_output_folder(folder, names: Iterable[str], inputs: Iterable = (), force: bool = False) -> None:
    """:func:`check_outputs` for the files ``names`` a command writes into ``folder`` (which may
    exist; it must not be a file or a symlink)."""
    folder = Path(folder)
    _refuse_link(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: is a file, expected a folder")
    check_outputs([folder / n for n in names], inputs, force)
