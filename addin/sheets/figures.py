"""Figure sheets ("Vertical figure", "Steering figure"): compare runs on overlaid charts.

Layout (thesis section 3.3.6)::

    A1   title, A2 how to use it; buttons Plot and Delete
    A4   "Runs": A5 header Run | Comment | Plot, one run per row from A6. Plot = 1 means
         "draw this run" (blank or 0: not drawn)
    E4   "Charts": the graphs of the kind, one series (legend entry) per plotted run
    AD4  "Gains" of the plotted runs side by side (vertical figure only)
    then, right of the gains, from row 4: "Plotted data", a copy of each plotted run's
         per-step table (x and the charted characteristics), side by side; the charts read
         these copies, so the sheet stays whole when run sheets are deleted or copied.
    The print area is the run list, the charts and the gains, on one landscape page.
"""

from __future__ import annotations

from dataclasses import dataclass

from addin.sheets.charts import (CHART_COLUMNS, CHARTS_PER_ROW, chart_area_rows, chart_area_widths,
                          chart_specs, graph_keys)
from addin.errors import WorkbookError
from addin.sheets.spec import Block, ButtonSpec, SheetSpec, Value, cell, column_letter
from addin.sheets.tables import (CHARTS_MARKER, DataTable, GainsTable, Grid, find_marker,
                          read_data_tables, read_gains_table)

FIGURE_SHEETS = {"vertical": "Vertical figure", "steering": "Steering figure"}
RUNS_MARKER = "Runs"
RUNS_ROW = 4            # "Runs" heading; header below, entries from RUNS_ROW + 2
CHARTS_CELL = (4, 5)    # "Charts" heading at E4
GAINS_COL = CHARTS_CELL[1] + CHARTS_PER_ROW * CHART_COLUMNS + 1


@dataclass(frozen=True)
class RunEntry:
    """One line of a figure sheet's run list."""

    name: str
    comment: str
    plot: bool


@dataclass
class Figure:
    """What a figure sheet holds: its run list, data copies and gains of plotted runs."""

    kind: str
    runs: list[RunEntry]
    tables: list[DataTable]
    gains: GainsTable | None


def figure_spec(figure: Figure) -> SheetSpec:
    """The figure sheet of ``figure`` (charts for every table in ``figure.tables``)."""
    kind, name = figure.kind, FIGURE_SHEETS[figure.kind]
    blocks = [
        Block("A1", [[name]], "title"),
        Block("A2", [["Type 1 in the Plot column of the runs to compare, then Plot "
                      "(suskin plot). Delete removes the figures."]]),
        Block(cell(RUNS_ROW, 1), [[RUNS_MARKER]], "heading"),
        Block(cell(RUNS_ROW + 1, 1), [["Run", "Comment", "Plot"]], "header"),
        Block(cell(RUNS_ROW + 2, 1),
              [[r.name, r.comment, 1 if r.plot else None] for r in figure.runs]),
        Block(cell(*CHARTS_CELL), [[CHARTS_MARKER]], "heading"),
    ]
    formats = {}
    if figure.gains is not None and figure.gains.runs:
        blocks += figure.gains.blocks(CHARTS_CELL[0], GAINS_COL)
        first, last = CHARTS_CELL[0] + 2, CHARTS_CELL[0] + 1 + len(figure.gains.rows)
        formats[f"{column_letter(GAINS_COL + 3)}{first}:"
                f"{column_letter(GAINS_COL + 2 + len(figure.gains.runs))}{last}"] = "0.0000"
    col = GAINS_COL
    if figure.gains is not None and figure.gains.runs:
        col += 3 + len(figure.gains.runs) + 1
    placed = []
    if figure.tables:
        blocks.append(Block(cell(CHARTS_CELL[0] - 1, col), [["Plotted data (copies of the run "
                                                             "sheets; the charts use these)"]],
                            "heading"))
    widths = {"A": 14, "B": 30, "C": 6, "D": 3, **chart_area_widths(CHARTS_CELL[1]),
              column_letter(GAINS_COL): 34,
              column_letter(GAINS_COL + 1): 7, column_letter(GAINS_COL + 2): 14}
    if figure.gains is not None:
        widths.update({column_letter(GAINS_COL + 3 + i): 12
                       for i in range(len(figure.gains.runs))})
    for table in figure.tables:
        blocks += table.blocks(CHARTS_CELL[0], col)
        placed.append((table, CHARTS_CELL[0], col))
        widths.update({column_letter(c): 12 for c in range(col, col + len(table.keys))})
        col += len(table.keys) + 1
    buttons = [ButtonSpec("Plot", "plot", "A3"), ButtonSpec("Delete", "delete", "B3")]
    last_row = CHARTS_CELL[0] + chart_area_rows(kind)
    last_col = CHARTS_CELL[1] + CHARTS_PER_ROW * CHART_COLUMNS - 1
    if figure.gains is not None and figure.gains.runs:
        last_col = GAINS_COL + 2 + len(figure.gains.runs)
    return SheetSpec(name, blocks, formats, {}, widths,
                     chart_specs(name, kind, placed, CHARTS_CELL), buttons,
                     print_area=f"A1:{cell(last_row, last_col)}")


def _flag(value: Value, where: str) -> bool:
    if value in (None, "", 0, "0"):
        return False
    if value in (1, "1", True):
        return True
    raise WorkbookError(f"{where}: plot flag {value!r} must be 1 (plot) or blank")


def read_figure(kind: str, grid: Grid) -> Figure:
    """The run list, data copies and gains found on a figure sheet's cells."""
    name = FIGURE_SHEETS[kind]
    runs = []
    markers = find_marker(grid, RUNS_MARKER)
    if markers:
        row, col = markers[0]
        r = row + 2
        while r <= len(grid) and len(grid[r - 1]) >= col and grid[r - 1][col - 1] not in (None, ""):
            values = grid[r - 1] + [None, None, None]
            runs.append(RunEntry(str(values[col - 1]).strip(),
                                 "" if values[col] is None else str(values[col]),
                                 _flag(values[col + 1], f"{name}!{cell(r, col + 2)}")))
            r += 1
    tables = [t for t, _, _ in read_data_tables(grid) if t.kind == kind]
    return Figure(kind, runs, tables, read_gains_table(grid))


def plotted_copy(table: DataTable) -> DataTable:
    """The part of a run's per-step table a figure sheet keeps: x and charted keys."""
    return table.subset(graph_keys(table.kind))
