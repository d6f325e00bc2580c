"""Figure sheets ("Vertical figure", "Steering figure", "Roll figure", "Map figure"):
compare runs on overlaid charts (the Map figure: one chart per rack position, a line
per run; ``RunKind.figure_graphs``).

Layout (thesis section 3.3.6; rows 1-6 stay in view)::

    A1   title, A2 how to use it, row 3 the buttons Plot and Delete, A4 the frame of every
         number on the sheet, where the signs are and the suspension type of the plotted
         runs ("double wishbone, rear axle", or per run when they differ)
    A5   "Runs": A6 header Run | Plot | Date | Comment, one run per row from A7. Plot = 1
         means "draw this run" (blank or 0: not drawn); a long comment runs on to the right
    F6   "Charts": the graphs of the kind (``addin.sheets.kinds``), 2 across, one line
         (legend entry: run and comment) per plotted run and key
    I4   "Comparison of the plotted runs": per characteristic its value at design and
         its gain (steering: at design and at both rack ends), one column per run
         (headed by its name and comment), then the difference of each run to the first
         plotted run, the key and what + means
    then, right of it from row 4: a copy of each plotted run's per-step table (x and the
         charted characteristics), side by side; the charts read these copies, so the
         sheet stays whole when run sheets are deleted or copied.

The frame of the sheet is that of the first plotted run; the other runs are shown in it.
The print area (run list, charts, comparison) prints on one landscape page.
"""

from __future__ import annotations

from dataclasses import field

from addin.errors import WorkbookError
from addin.sheets import suspension as types
from addin.sheets.charts import FIGURE_GRID, chart_specs
from addin.sheets.kinds import (FIGURE_SHEETS, FRAME_NAMES, MISSING, ONE_PER_RUN, RUN_KINDS, WHOLE_RUN,
                                gain_format, key_in_frame, matching, quantity)
from addin.sheets.layout import fit
from addin.sheets.spec import Block, ButtonSpec, SheetSpec, Value, cell, column_letter
from addin.sheets.tables import (CHARTS_MARKER, COMPARISON_MARKER, DESIGN_MARKER, RUNS_MARKER,
                                 DataTable, Grid, KeyedTable, find_marker, read_data_tables,
                                 read_keyed_table, side_by_side)
from engine.records import record

HEAD_ROWS = 6
RUNS_ROW = 5            # "Runs" heading; header below, entries from RUNS_ROW + 2
RUN_COLUMNS = ("Run", "Plot", "Date", "Comment")
PLOT_COL = 2            # column B: the Plot flags
COMMENT_WIDTH = 40.0
CHARTS_CELL = (HEAD_ROWS, 6)     # "Charts" heading at F6
COMPARISON_ROW = 4
BUTTON_GAP_PX = 126
DIFF = "diff:"          # key prefix of a difference column


@record(frozen=True)
class RunEntry:
    """One line of a figure sheet's run list."""

    name: str
    comment: str
    plot: bool
    date: str = ""


@record
class Figure:
    """What a figure sheet holds: its run list, the data copies of the plotted runs and
    their design values (``summaries[run][row key]``, row keys as ``comparison_rows``
    gives them, in the frame of the run's copy)."""

    kind: str
    runs: list[RunEntry]
    tables: list[DataTable]
    summaries: dict[str, dict[str, Value]] = field(default_factory=dict)


def comparison_rows(kind: str, available=()) -> list[tuple[str, str, str, str]]:
    """(row key, label, unit, key) of every row of the comparison table of ``kind``; a
    summary key ending in ``*`` (a map's) stands for the matching keys of ``available``."""
    run_kind = RUN_KINDS[kind]
    available = list(dict.fromkeys(available))
    rows = []
    keys = [k for pattern in run_kind.figure_summary
            for k in (matching(pattern, available) if pattern.endswith("*") else [pattern])]
    for key in dict.fromkeys(keys):
        q = quantity(key)
        if key in WHOLE_RUN or key in ONE_PER_RUN:
            words = WHOLE_RUN[key][0] if key in WHOLE_RUN else ""
            rows.append((f"{key}@{run_kind.columns[0].key}", f"{q.label}{words}", q.unit, key))
            continue
        for column in run_kind.columns:
            if column.source == "gain" and not run_kind.gain_unit(key):
                continue
            unit = run_kind.gain_unit(key) if column.source == "gain" else q.unit
            rows.append((f"{key}@{column.key}", f"{q.label} {column.short}", unit, key))
    return rows


def summary_of(design: KeyedTable) -> dict[str, Value]:
    """A run's design values as comparison rows: row key -> value (or the reason text)."""
    return {f"{key}@{column}": value for column, by_key in design.values.items()
            for key, value in by_key.items()}


def _summary_in_frame(kind: str, values: dict[str, Value], frame: str, source: str) -> dict[str, Value]:
    """Design values of a run given in frame ``source``, in ``frame``: X/Y components turn
    sign, and the rack ends swap places when the rack axis does."""
    if frame == source:
        return values
    swap = quantity(RUN_KINDS[kind].x_key).axis in ("x", "y")
    out = {}
    for row_key, value in values.items():
        key, _, where = row_key.rpartition("@")
        if swap and where in ("min", "max"):
            where = "max" if where == "min" else "min"
        out[f"{key_in_frame(key, frame, source)}@{where}"] = quantity(key).in_frame(value, frame, source)
    return out


def _header(entry: RunEntry | None, name: str) -> str:
    comment = entry.comment if entry else ""
    return f"{name}\n{comment}" if comment else name


def comparison(figure: Figure, frame: str) -> tuple[KeyedTable, dict[tuple[str, str], str]]:
    """The comparison table of the plotted runs (in ``frame``) and its cell formats."""
    entries = {r.name: r for r in figure.runs}
    runs = [t.run for t in figure.tables]
    frames = {t.run: t.frame for t in figure.tables}
    values = {run: _summary_in_frame(figure.kind, figure.summaries.get(run, {}), frame, frames[run])
              for run in runs}
    rows = comparison_rows(figure.kind, [k.rpartition("@")[0] for run in runs for k in values[run]])
    # a row some run lists (its design has that key): with a value, or a reason it has none
    present = [r for r in rows if any(values[run].get(r[0]) not in (None, "") for run in runs)
               or r[3] in MISSING and any(r[0] in values[run] for run in runs)]
    columns = [(run, _header(entries.get(run), run)) for run in runs]
    columns += [(DIFF + run, f"{run}\nminus {runs[0]}") for run in runs[1:]]
    table_values: dict[str, dict[str, Value]] = {run: dict(values[run]) for run in runs}
    formats = {}
    for row_key, _, _, key in present:
        gain = row_key.endswith("@gain")
        fmt = quantity(key).fmt
        for run in runs:
            v = values[run].get(row_key)
            if v is None and key in MISSING and not gain and row_key in values[run]:
                table_values[run][row_key] = MISSING[key]
            formats[(row_key, run)] = gain_format(v) if gain and isinstance(v, (int, float)) else fmt
        base = values[runs[0]].get(row_key) if runs else None
        for run in runs[1:]:
            v = values[run].get(row_key)
            d = v - base if isinstance(v, (int, float)) and isinstance(base, (int, float)) else None
            table_values.setdefault(DIFF + run, {})[row_key] = d
            formats[(row_key, DIFF + run)] = gain_format(d) if gain and d else fmt
    plus = {row_key: quantity(key).plus_in(frame) for row_key, _, _, key in present}
    table = KeyedTable(COMPARISON_MARKER, ("Characteristic", "Unit"),
                       [(rk, [label, unit]) for rk, label, unit, _ in present], columns,
                       table_values, plus)
    return table, formats


def setup_line(tables: list[DataTable]) -> str:
    """"Suspension: double wishbone, rear axle." - per run when the plotted runs differ."""
    kinds = {t.setup for t in tables}
    if len(kinds) == 1:
        return f"Suspension: {types.words_of_tag(tables[0].setup)}."
    return "Suspension per run: " + "; ".join(f"{t.run} {types.words_of_tag(t.setup)}" for t in tables) + "."


def figure_spec(figure: Figure) -> SheetSpec:
    """The figure sheet of ``figure`` (charts for every table in ``figure.tables``)."""
    kind, name = figure.kind, FIGURE_SHEETS[figure.kind]
    frame = figure.tables[0].frame if figure.tables else ""
    tables = [t.in_frame(frame) for t in figure.tables]
    shown = Figure(kind, figure.runs, tables, figure.summaries)
    where = (f"Frame of every number on this sheet: {frame} ({FRAME_NAMES.get(frame, frame)}), "
             "mm and deg. What + means: column '+ means' of the comparison and the axis titles. "
             + setup_line(tables) if frame else "Nothing plotted yet.")
    blocks = [
        Block("A1", [[name]], "title", fit=False),
        Block("A2", [["Type 1 in the Plot column of the runs to compare, then Plot "
                      "(suskin plot). Delete removes the figures."]], fit=False),
        Block("A4", [[where]], "note", fit=False),
        Block(cell(RUNS_ROW, 1), [[RUNS_MARKER]], "heading", fit=False),
        Block(cell(RUNS_ROW + 1, 1), [list(RUN_COLUMNS)], "header"),
        Block(cell(RUNS_ROW + 2, 1), [[r.name] for r in figure.runs]),
        Block(cell(RUNS_ROW + 2, PLOT_COL), [[1 if r.plot else None] for r in figure.runs], "input"),
        Block(cell(RUNS_ROW + 2, PLOT_COL + 1), [[r.date] for r in figure.runs]),
        Block(cell(RUNS_ROW + 2, PLOT_COL + 2), [[r.comment] for r in figure.runs], fit=False),
        Block(cell(*CHARTS_CELL), [[CHARTS_MARKER]], "heading", fit=False),
    ]
    grid_end_col = CHARTS_CELL[1] + FIGURE_GRID.per_row
    col = grid_end_col + 1
    formats: dict[str, str] = {}
    last_col = grid_end_col - 1
    if tables:
        table, cell_fmts = comparison(shown, frame)
        blocks += table.blocks(COMPARISON_ROW, col)
        for i, (row_key, _) in enumerate(table.rows):
            for column_key, _ in table.columns:
                formats[cell(COMPARISON_ROW + 3 + i, table.value_col(col, column_key))] = \
                    cell_fmts[(row_key, column_key)]
        last_col = col + table.width - 1
        col = last_col + 2
        blocks.append(Block(cell(1, col), [["Plotted data (copies of the run sheets; the charts "
                                            "use these)"]], "heading", fit=False))
    copies, placed, copy_formats = side_by_side(tables, COMPARISON_ROW, col)
    blocks += copies
    formats.update(copy_formats)
    charts = chart_specs(name, kind, placed, CHARTS_CELL, FIGURE_GRID, always_legend=True,
                         graphs=RUN_KINDS[kind].figure)
    last_row = max(CHARTS_CELL[0] + FIGURE_GRID.rows(len(charts)), RUNS_ROW + 2 + len(figure.runs),
                   COMPARISON_ROW + 3 + (len(table.rows) if tables else 0))
    widths = {**FIGURE_GRID.widths(CHARTS_CELL[1]), column_letter(PLOT_COL + 2): COMMENT_WIDTH,
              column_letter(CHARTS_CELL[1] - 1): 2.0, column_letter(grid_end_col): 2.0}
    buttons = [ButtonSpec("Plot", "plot", "A3"), ButtonSpec("Delete", "delete", "A3", BUTTON_GAP_PX)]
    spec = SheetSpec(name, blocks, formats, {}, widths, charts, buttons,
                     print_areas=[f"A1:{cell(last_row, last_col)}"], row_heights={3: 27.0},
                     freeze=cell(HEAD_ROWS + 1, 1))
    return fit(spec)


def _flag(value: Value, where: str) -> bool:
    if value in (None, "", 0, "0"):
        return False
    if value in (1, "1", True):
        return True
    raise WorkbookError(f"{where}: plot flag {value!r} must be 1 (plot) or blank")


def read_figure(kind: str, grid: Grid) -> Figure:
    """The run list, data copies and design values found on a figure sheet's cells."""
    name = FIGURE_SHEETS[kind]
    runs = []
    markers = find_marker(grid, RUNS_MARKER)
    if markers:
        row, col = markers[0]
        r = row + 2
        while r <= len(grid) and len(grid[r - 1]) >= col and grid[r - 1][col - 1] not in (None, ""):
            name_, flag, date, comment = (list(grid[r - 1]) + [None] * 4)[col - 1:col + 3]
            runs.append(RunEntry(str(name_).strip(), "" if comment is None else str(comment),
                                 _flag(flag, f"{name}!{cell(r, col + 1)}"),
                                 "" if date is None else str(date)))
            r += 1
    tables = [t for t, _, _ in read_data_tables(grid) if t.kind == kind]
    found = read_keyed_table(grid, COMPARISON_MARKER)
    summaries = {}
    if found is not None:
        summaries = {run: dict(values) for run, values in found.values.items()
                     if not run.startswith(DIFF)}
    return Figure(kind, runs, tables, summaries)


def run_summary(grid: Grid) -> dict[str, Value] | None:
    """A run sheet's design values as comparison rows, or None when it has none."""
    design = read_keyed_table(grid, DESIGN_MARKER)
    return summary_of(design) if design is not None else None


def plotted_copy(table: DataTable) -> DataTable:
    """The part of a run's per-step table a figure sheet keeps: x and the keys its charts draw."""
    kind = RUN_KINDS[table.kind]
    return table.subset(kind.graph_keys(table.keys, kind.figure))
