"""Progress of long runs on stderr: a tqdm bar on a terminal; redirected, one whole line per
stage when it ends (no carriage returns in a log file). The library only calls back
(``progress(done)``); this is where the callbacks are shown."""

from __future__ import annotations

import sys

__all__ = ["Progress"]


class Progress:
    """``bar(label, done, total=None)`` as work proceeds; a new label ends the previous one's
    line; ``end(done=None)`` ends the last at its total (callbacks come every few items, not on
    the last). Silent for stages under ``min_total`` items."""

    def __init__(self, min_total: int = 0, stream=None, unit: str = "frames"):
        self.min_total, self.stream, self.unit = min_total, stream, unit
        self._last: tuple[str, int, int | None] | None = None
        self._bar = None

    def _out(self):
        return self.stream or sys.stderr

    def _line(self, label: str, done: int, total: int | None) -> str:
        count = f"{done}" if total is None else f"[{'#' * int(30 * done / max(total, 1)):.<30}] {done}/{total}"
        return f"  {label:10} {count} {self.unit}"

    def __call__(self, label: str, done: int, total: int | None = None) -> None:
        if total is not None and total < self.min_total:
            return
        if self._last is not None and self._last[0] != label:
            self._finish(self._last)
        if self._out().isatty():
            if self._bar is None:
                from tqdm import tqdm

                self._bar = tqdm(total=total, desc=f"  {label}", unit=f" {self.unit}", file=self._out(),
                                 dynamic_ncols=True, leave=True)  # fmt: skip
            self._bar.update(done - self._bar.n)
        self._last = (label, done, total)

    def _finish(self, last) -> None:
        label, done, total = last
        final = total if total is not None else done
        if self._bar is not None:
            self._bar.update(final - self._bar.n)
            self._bar.close()
            self._bar = None
        else:
            print(self._line(label, final, total), file=self._out(), flush=True)

    def end(self, done: int | None = None) -> None:
        """Finish the line: at the total, or at ``done`` where the total was not known."""
        if self._last is not None:
            label, last, total = self._last
            self._finish((label, done if done is not None else last, total))
        self._last = None
