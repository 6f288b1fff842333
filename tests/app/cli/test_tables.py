"""Tables as data and their one formatter: each value under its column's spec, the header aligned
as the values are, free lines between rows, values read back by column.
"""

import pytest

from f2f_track.app.cli.tables import Column, Table, render


def test_a_table_prints_each_value_under_its_columns_spec_and_headers_align_as_the_values():
    table = Table((Column("name", "8"), Column("avail", "7.1%"), Column("err", "+6.1%"), Column("n", "3d"),
                   Column("mean +- std", "{:5.1f} +- {:4.1f}", head=">13"), Column("note", "", gap="  ")),
                  ["a title"])  # fmt: skip
    table.add("tracker", 0.5, -0.125, 7, (1.25, 0.5), "ok")
    table.note("  a free line")
    table.add("per-frame", 1.0, 0.2, 12, (10.0, 2.0), "")
    assert render(table) == [
        "a title",
        "name       avail    err   n   mean +- std  note",
        "tracker    50.0% -12.5%   7   1.2 +-  0.5  ok",
        "  a free line",
        "per-frame  100.0% +20.0%  12  10.0 +-  2.0  ",  # a value wider than its column pushes the row on
    ]


def test_the_values_are_read_back_by_column():
    table = Table((Column("method", "10"), Column("median", "8.1f")))
    table.add("tracker", 4.9)
    table.note("ratios")
    table.add("kalman", 57.6)
    assert table.column("median") == [4.9, 57.6] and table.records() == [("tracker", 4.9), ("kalman", 57.6)]


def test_a_row_of_the_wrong_length_and_a_bad_spec_are_refused():
    table = Table((Column("a", "5d"), Column("b", "5d")))
    with pytest.raises(ValueError, match="a row of 1 values for 2 columns"):
        table.add(1)
    with pytest.raises(ValueError, match="is not a format spec"):
        Column("x", "5q").header()
