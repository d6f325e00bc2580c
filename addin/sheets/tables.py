"""Data tables written on run and figure sheets, and how they are found again in cells.

A sheet's charts are drawn from its own tables, so any renderer (or a re-opened file,
whose charts openpyxl has forgotten) can rebuild every chart from the cells alone.

Per-step results table (:class:`DataTable`), anchored at its marker cell (row r, col c)::

    r     | "Per-step results" | | | run | kind | frame | side | x from | x to | type | comment
    r+1   | key row:   travel_mm | camber_deg | ...      (machine keys, style "key")
    r+2   | label row: Wheel travel [mm] | Camber [deg] | ...   (style "header")
    r+3.. | one row per step; the table ends at the first blank cell in column c

The first key is the x quantity of the run kind (``addin.sheets.kinds``); every number
is in the table's frame (``cevt`` or ``iso``); "x from" / "x to" is the travel range
the run was asked for (the charts' x axis). ``side`` is the design wheel ("left"),
``type`` the suspension type and axle as a tag (``addin.sheets.suspension``: "MacP front",
"DW rear"; a table written before it existed has the comment in its place and is read as
a MacPherson front axle).

Keyed table (:class:`KeyedTable`: the design-value table of a run sheet, the comparison
table of a figure sheet), anchored at its marker cell::

    r     | <marker>
    r+1   | key row: #key | #label | #unit | <column key> ... | #plus
    r+2   | header:  Key | Characteristic | Unit | <column header> ... | + means
    r+3.. | row key | label | unit | value ... | sign text   (ends at the first blank row key)

The marker ``"Charts"`` is the heading above a sheet's chart grid (``addin.sheets.charts``).
"""

from __future__ import annotations

from dataclasses import field

from addin.sheets import suspension as types
from addin.sheets.kinds import RUN_KINDS, key_in_frame, quantity
from addin.sheets.spec import Block, Value, cell, column_letter
from engine.records import record

RESULTS_MARKER = "Per-step results"
RUNS_MARKER = "Runs"
DESIGN_MARKER = "Design values and signs"
COMPARISON_MARKER = "Comparison of the plotted runs"
CHARTS_MARKER = "Charts"
META_OFFSET = 3     # metadata cells of a data table start 3 columns right of its marker

Grid = list[list[Value]]


@record
class DataTable:
    """One run's per-step table: ``keys[0]`` is the x key, rows hold one step each.

    ``frame``: frame of every number in it; ``side``: the design wheel ("left"/"right");
    ``x_range``: the travel range the run was asked for (lo, hi); ``setup``: the
    suspension type and axle as a tag ("DW rear"), "" when unknown.
    """

    run: str
    kind: str
    comment: str
    keys: list[str]
    labels: list[str]
    rows: list[list[Value]]
    frame: str = "iso"
    side: str = ""
    x_range: tuple[float, float] | None = None
    setup: str = ""

    @property
    def axle(self) -> str:
        """"front" or "rear" (a table without a type tag: front)."""
        found = types.parse_tag(self.setup)
        return found[1] if found else "front"

    def __post_init__(self) -> None:
        if self.kind not in RUN_KINDS:
            raise ValueError(f"kind must be one of {tuple(RUN_KINDS)}, got {self.kind!r}")
        if len(self.keys) != len(self.labels):
            raise ValueError("a data table needs one label per key")

    @property
    def label_of(self) -> dict[str, str]:
        return dict(zip(self.keys, self.labels))

    @property
    def width(self) -> int:
        """Columns the table's blocks take: its keys, or its metadata row when wider."""
        return max(len(self.keys), META_OFFSET + 8)

    def column_offset(self, key: str) -> int:
        """0-based column of ``key`` counted from the marker column."""
        return self.keys.index(key)

    def column(self, key: str) -> list[Value]:
        i = self.keys.index(key)
        return [row[i] if i < len(row) else None for row in self.rows]

    def subset(self, keys: list[str]) -> DataTable:
        """The same run with only ``keys`` (x key always first), e.g. for a figure copy."""
        wanted = [self.keys[0]] + [k for k in keys if k in self.keys and k != self.keys[0]]
        idx = [self.keys.index(k) for k in wanted]
        return DataTable(self.run, self.kind, self.comment, wanted,
                         [self.labels[i] for i in idx],
                         [[row[i] if i < len(row) else None for i in idx] for row in self.rows],
                         self.frame, self.side, self.x_range, self.setup)

    def at_x(self, key: str, x: float) -> Value:
        """The value of ``key`` in the step at x (None when no step is there)."""
        xs, values = self.column(self.keys[0]), self.column(key)
        for xv, v in zip(xs, values):
            if isinstance(xv, (int, float)) and abs(xv - x) <= 1e-9:
                return v
        return None

    def in_frame(self, frame: str) -> DataTable:
        """The same table in ``frame`` (X and Y components turn sign, and so do the rack
        positions of a map's keys), rows in increasing x."""
        if frame == self.frame:
            return self
        quantities = [quantity(k) for k in self.keys]
        rows = [[q.in_frame(v, frame, self.frame) for q, v in zip(quantities, row)] for row in self.rows]
        rows.sort(key=lambda r: (r[0] is None, r[0] if isinstance(r[0], (int, float)) else 0))
        x_range = self.x_range
        if x_range is not None:
            ends = [quantity(self.keys[0]).in_frame(v, frame, self.frame) for v in x_range]
            x_range = (min(ends), max(ends))
        keys = [key_in_frame(k, frame, self.frame) for k in self.keys]   # rack positions of a map
        labels = [quantity(k).heading if k != old else label for k, old, label in zip(keys, self.keys, self.labels)]
        return DataTable(self.run, self.kind, self.comment, keys, labels, rows, frame, self.side, x_range,
                         self.setup)

    def blocks(self, row: int, col: int) -> list[Block]:
        """The table as spec blocks with its marker cell at (row, col)."""
        lo, hi = self.x_range if self.x_range else (None, None)
        return [
            Block(cell(row, col), [[RESULTS_MARKER]], "heading", fit=False),
            Block(cell(row, col + META_OFFSET),
                  [[self.run, self.kind, self.frame, self.side, lo, hi, self.setup or None]], "key"),
            Block(cell(row, col + META_OFFSET + 7), [[self.comment]], "body", fit=False),
            Block(cell(row + 1, col), [list(self.keys)], "key"),
            Block(cell(row + 2, col), [list(self.labels)], "header"),
            Block(cell(row + 3, col), [list(r) for r in self.rows]),
        ]


def side_by_side(tables: list[DataTable], row: int, col: int
                 ) -> tuple[list[Block], list[tuple[DataTable, int, int]], dict[str, str]]:
    """Per-step tables side by side, the first's marker at (row, col), one blank column
    between them: their blocks, (table, row, col) of each (what the charts read) and the
    number format of each of their columns."""
    blocks, placed, formats = [], [], {}
    for table in tables:
        blocks += table.blocks(row, col)
        placed.append((table, row, col))
        body0, body1 = row + 3, row + 2 + max(len(table.rows), 1)
        for i, key in enumerate(table.keys):
            letter = column_letter(col + i)
            formats[f"{letter}{body0}:{letter}{body1}"] = quantity(key).fmt
        col += table.width + 1
    return blocks, placed, formats


@record
class KeyedTable:
    """A table of values by row key and column key, with label columns and a sign column.

    ``label_headers``: headers of the label columns (the first is the label, e.g.
    "Characteristic"); ``rows``: (row key, label cells); ``columns``: (column key,
    header); ``values[column key][row key]``; ``plus[row key]``: the sign text.
    """

    marker: str
    label_headers: tuple[str, ...]
    rows: list[tuple[str, list[Value]]]
    columns: list[tuple[str, str]]
    values: dict[str, dict[str, Value]]
    plus: dict[str, str] = field(default_factory=dict)
    plus_header: str = "+ means"

    @property
    def width(self) -> int:
        return 1 + len(self.label_headers) + len(self.columns) + 1

    def value_col(self, col: int, column_key: str) -> int:
        """Sheet column of the values of ``column_key`` when the marker is in ``col``."""
        return col + 1 + len(self.label_headers) + [k for k, _ in self.columns].index(column_key)

    def blocks(self, row: int, col: int, cells: dict[tuple[str, str], Value] | None = None) -> list[Block]:
        """The table as blocks with its marker at (row, col); ``cells`` overrides the
        shown value of (row key, column key) (e.g. the reason a value is missing)."""
        cells = cells or {}
        n = len(self.label_headers)
        keys = ["#key"] + [f"#{h.lower()}" for h in self.label_headers] + [k for k, _ in self.columns]
        values = [[cells.get((rk, ck), self.values.get(ck, {}).get(rk)) for ck, _ in self.columns]
                  for rk, _ in self.rows]
        first = row + 3
        return [
            Block(cell(row, col), [[self.marker]], "heading", fit=False),
            Block(cell(row + 1, col), [keys + ["#plus"]], "key"),
            Block(cell(row + 2, col), [["Key"] + list(self.label_headers) + [h for _, h in self.columns]
                                       + [self.plus_header]], "header"),
            Block(cell(first, col), [[rk] for rk, _ in self.rows], "key"),
            Block(cell(first, col + 1), [list(labels) for _, labels in self.rows]),
            Block(cell(first, col + 1 + n), values),
            Block(cell(first, col + 1 + n + len(self.columns)),
                  [[self.plus.get(rk, "")] for rk, _ in self.rows], "note"),
        ]


def _at(grid: Grid, row: int, col: int) -> Value:
    """Value at 1-based (row, col), None outside the grid."""
    if 0 < row <= len(grid) and 0 < col <= len(grid[row - 1]):
        return grid[row - 1][col - 1]
    return None


def find_marker(grid: Grid, marker: str) -> list[tuple[int, int]]:
    """1-based (row, col) of every cell whose value is exactly ``marker``."""
    return [(r, c) for r, values in enumerate(grid, start=1)
            for c, value in enumerate(values, start=1) if value == marker]


def _text(value: Value) -> str:
    return "" if value is None else str(value)


def _number(value: Value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def read_data_tables(grid: Grid) -> list[tuple[DataTable, int, int]]:
    """Every per-step table in ``grid`` with its marker (row, col), in reading order."""
    found = []
    for row, col in find_marker(grid, RESULTS_MARKER):
        m = col + META_OFFSET
        kind = _text(_at(grid, row, m + 1))
        if kind not in RUN_KINDS:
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
        lo, hi = _number(_at(grid, row, m + 4)), _number(_at(grid, row, m + 5))
        tag = _at(grid, row, m + 6)
        setup = _text(tag).strip() if types.parse_tag(tag) else ""
        old_layout = tag not in (None, "") and not setup    # the comment where the tag is now
        comment = _text(_at(grid, row, m + 6 if old_layout else m + 7))
        table = DataTable(_text(_at(grid, row, m)), kind, comment, keys, labels,
                          rows, _text(_at(grid, row, m + 2)) or "iso", _text(_at(grid, row, m + 3)),
                          (lo, hi) if lo is not None and hi is not None else None, setup)
        found.append((table, row, col))
    return found


def read_keyed_table(grid: Grid, marker: str) -> KeyedTable | None:
    """The first keyed table under ``marker`` in ``grid``, or None when there is none."""
    markers = find_marker(grid, marker)
    if not markers:
        return None
    row, col = markers[0]
    keys = []
    while _at(grid, row + 1, col + len(keys)) not in (None, ""):
        keys.append(_text(_at(grid, row + 1, col + len(keys))))
    if not keys or keys[0] != "#key" or "#plus" not in keys:
        return None
    n = 0
    while 1 + n < len(keys) and keys[1 + n].startswith("#") and keys[1 + n] != "#plus":
        n += 1
    headers = [_text(_at(grid, row + 2, col + i)) for i in range(len(keys))]
    value_keys = [(i, k) for i, k in enumerate(keys) if not k.startswith("#")]
    plus_col = col + keys.index("#plus")
    rows, values, plus = [], {k: {} for _, k in value_keys}, {}
    r = row + 3
    while _at(grid, r, col) not in (None, ""):
        rk = _text(_at(grid, r, col))
        rows.append((rk, [_at(grid, r, col + 1 + i) for i in range(n)]))
        for i, k in value_keys:
            values[k][rk] = _at(grid, r, col + i)
        plus[rk] = _text(_at(grid, r, plus_col))
        r += 1
    return KeyedTable(marker, tuple(headers[1:1 + n]), rows, [(k, headers[i]) for i, k in value_keys],
                      values, plus, headers[keys.index("#plus")])
