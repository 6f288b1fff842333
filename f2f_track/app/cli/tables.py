"""The commands' tables as data, and the one formatter that prints them.

A :class:`Table` holds typed values (numbers stay numbers, so a test reads them back with
:meth:`Table.column`), its columns' format specs, and free lines between its rows (a ratio
under a group of rows). :func:`render` turns it into lines: the header, each value formatted by
its column's spec, each column after its ``gap`` (one space). A column of several numbers in one
cell (``mean +- std``) has a template spec (``"{:10.1f} +- {:9.1f}"``) and tuple values.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

__all__ = ["Column", "Table", "render", "print_table"]

#: Python's format-spec mini-language: [[fill]align][sign][z][#][0][width][grouping][.precision][type]
_SPEC = re.compile(r"^(?:.?(?P<align>[<>=^]))?(?P<sign>[-+ ]?)z?#?0?(?P<width>\d*)[,_]?(?:\.\d+)?"
                   r"(?P<type>[bcdeEfFgGnosxX%]?)$")


@dataclass(frozen=True)
class Column:
    """A column: its ``name`` (the header), the format ``spec`` of its values (``"7.1%"``,
    ``"16"``, or a template of several), the header's spec (default: the values' width and
    alignment, right for numbers, left for text; a template column's must be given), and the
    ``gap`` before it."""

    name: str
    spec: str
    head: str | None = None
    gap: str = " "

    def cell(self, value) -> str:
        return self.spec.format(*value) if "{" in self.spec else format(value, self.spec)

    def header(self) -> str:
        if self.head is not None:
            return format(self.name, self.head)
        m = _SPEC.match(self.spec)
        if m is None:
            raise ValueError(f"column {self.name!r}: {self.spec!r} is not a format spec")
        numeric = bool(m["sign"]) or m["type"] not in ("", "s", "c")
        align = m["align"] if m["align"] in ("<", ">", "^") else ">" if numeric else ""
        return format(self.name, align + m["width"])


@dataclass
class Table:
    """Rows of values under :class:`Column` s; ``title``: lines above the header."""

    columns: tuple[Column, ...]
    title: list[str] = field(default_factory=list)
    rows: list = field(default_factory=list)  # value tuples, or free lines (str)

    def add(self, *values) -> None:
        if len(values) != len(self.columns):
            raise ValueError(f"a row of {len(values)} values for {len(self.columns)} columns")
        self.rows.append(values)

    def note(self, line: str) -> None:
        """A free line after the rows so far."""
        self.rows.append(line)

    def records(self) -> list[tuple]:
        """The value rows (without the free lines)."""
        return [r for r in self.rows if not isinstance(r, str)]

    def column(self, name: str) -> list:
        """Every value row's value in column ``name``."""
        j = [c.name for c in self.columns].index(name)
        return [r[j] for r in self.records()]


def render(table: Table) -> list[str]:
    """The table's lines: title, header, rows."""
    cols = table.columns
    out = list(table.title)
    out.append("".join((c.gap if j else "") + c.header() for j, c in enumerate(cols)))
    for row in table.rows:
        out.append(row if isinstance(row, str) else
                   "".join((c.gap if j else "") + c.cell(v) for j, (v, c) in enumerate(zip(row, cols, strict=True))))
    return out


def print_table(table: Table, after: Iterable[str] = ()) -> None:
    """Print the table, then the lines ``after`` (verdicts, counts)."""
    for line in render(table):
        print(line)
    for line in after:
        print(line)
