"""Data tables written on run and figure sheets, and how they are found again in cells.

A sheet's charts are drawn from its own tables, so any renderer (or a re-opened file,
whose charts openpyxl has forgotten) can rebuild every chart from the cells alone.

Per-step results table (:class:`DataTable`), anchored at its marker cell (row r, col c)::

    r     | "Per-step results" | <run name> | <kind> | <comment>
    r+1   | key row:   travel_mm | camber_deg | ...      (machine keys, style "key")
    r+2   | label row: Wheel travel [mm] | Camber angle [deg] | ...   (style "header")
    r+3.. | one row per step; the table ends at the first blank cell in column c

The first key is the x quantity: ``travel_mm`` (vertical, mm, + bump) or ``rack_mm``
(steering, mm, + towards vehicle left). Units are those of ``engine.CHARACTERISTICS``.

Gains table (:class:`GainsTable`), anchored at its marker cell::

    r     | "Gains"
    r+1   | "Gain" | "Unit" | "Key" | <run 1> | <run 2> ...
    r+2.. | label | unit | key | value | value ...   (ends at the first blank label)

The marker ``"Charts"`` is the heading above a sheet's chart grid (see ``addin.sheets.charts``).
"""

from __future__ import annotations

from dataclasses import dataclass

from addin.sheets.spec import Block, Value, cell

RESULTS_MARKER = "Per-step results"
GAINS_MARKER = "Gains"
CHARTS_MARKER = "Charts"
KINDS = ("vertical", "steering")
X_KEYS = {"vertical": "travel_mm", "steering": "rack_mm"}

Grid = list[list[Value]]


@dataclass
class DataTable:
    """One run's per-step table: ``keys[0]`` is the x key, rows hold one step each."""

    run: str
    kind: str
    comment: str
    keys: list[str]
    labels: list[str]
    rows: list[list[Value]]

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if len(self.keys) != len(self.labels):
            raise ValueError("a data table needs one label per key")

    @property
    def label_of(self) -> dict[str, str]:
        return dict(zip(self.keys, self.labels))

    def column_offset(self, key: str) -> int:
        """0-based column of ``key`` counted from the marker column."""
        return self.keys.index(key)

    def subset(self, keys: list[str]) -> DataTable:
        """The same run with only ``keys`` (x key always first), e.g. for a figure copy."""
        wanted = [self.keys[0]] + [k for k in keys if k in self.keys and k != self.keys[0]]
        idx = [self.keys.index(k) for k in wanted]
        return DataTable(self.run, self.kind, self.comment, wanted,
                         [self.labels[i] for i in idx],
                         [[row[i] if i < len(row) else None for i in idx] for row in self.rows])

    def blocks(self, row: int, col: int) -> list[Block]:
        """The table as spec blocks with its marker cell at (row, col)."""
        return [
            Block(cell(row, col), [[RESULTS_MARKER, self.run, self.kind, self.comment]], "heading"),
            Block(cell(row + 1, col), [list(self.keys)], "key"),
            Block(cell(row + 2, col), [list(self.labels)], "header"),
            Block(cell(row + 3, col), [list(r) for r in self.rows]),
        ]


@dataclass
class GainsTable:
    """Gains of one or more runs: ``values[run][key]``; ``rows`` keep (key, label, unit)."""

    runs: list[str]
    rows: list[tuple[str, str, str]]
    values: dict[str, dict[str, Value]]

    def blocks(self, row: int, col: int) -> list[Block]:
        """The table as spec blocks with its marker cell at (row, col)."""
        body = [[label, unit, key] + [self.values[run].get(key) for run in self.runs]
                for key, label, unit in self.rows]
        return [
            Block(cell(row, col), [[GAINS_MARKER]], "heading"),
            Block(cell(row + 1, col), [["Gain", "Unit", "Key"] + list(self.runs)], "header"),
            Block(cell(row + 2, col), body),
        ]


def _at(grid: Grid, row: int, col: int) -> Value:
    """Value at 1-based (row, col), None outside the grid."""
    if row - 1 < len(grid) and col - 1 < len(grid[row - 1]):
        return grid[row - 1][col - 1]
    return None


def find_marker(grid: Grid, marker: str) -> list[tuple[int, int]]:
    """1-based (row, col) of every cell whose value is exactly ``marker``."""
    return [(r, c) for r, values in enumerate(grid, start=1)
            for c, value in enumerate(values, start=1) if value == marker]


def _text(value: Value) -> str:
    return "" if value is None else str(value)


def read_data_tables(grid: Grid) -> list[tuple[DataTable, int, int]]:
    """Every per-step table in ``grid`` with its marker (row, col), in reading order."""
    found = []
    for row, col in find_marker(grid, RESULTS_MARKER):
        kind = _text(_at(grid, row, col + 2))
        if kind not in KINDS:
            continue
        keys = []
        while _at(grid, row + 1, col + len(keys)) not in (None, ""):
            keys.append(str(_at(grid, row + 1, col + len(keys))))
        labels = [_text(_at(grid, row + 2, col + i)) for i in range(len(keys))]
        rows = []
        r = row + 3
        while _at(grid, r, col) is not None:
            rows.append([_at(grid, r, col + i) for i in range(len(keys))])
            r += 1
        table = DataTable(_text(_at(grid, row, col + 1)), kind, _text(_at(grid, row, col + 3)),
                          keys, labels, rows)
        found.append((table, row, col))
    return found


def read_gains_table(grid: Grid) -> GainsTable | None:
    """The first gains table in ``grid``, or None when the sheet has none."""
    markers = find_marker(grid, GAINS_MARKER)
    if not markers:
        return None
    row, col = markers[0]
    runs = []
    while _at(grid, row + 1, col + 3 + len(runs)) not in (None, ""):
        runs.append(str(_at(grid, row + 1, col + 3 + len(runs))))
    rows, values = [], {run: {} for run in runs}
    r = row + 2
    while _at(grid, r, col) not in (None, ""):
        key = _text(_at(grid, r, col + 2))
        rows.append((key, _text(_at(grid, r, col)), _text(_at(grid, r, col + 1))))
        for i, run in enumerate(runs):
            values[run][key] = _at(grid, r, col + 3 + i)
        r += 1
    return GainsTable(runs, rows, values)
