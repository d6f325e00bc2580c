"""The charts of run and figure sheets: the graphs of each run kind (``addin.sheets.kinds``)
drawn from the per-step tables on the same sheet, and where they sit.

Charts are built only from :class:`addin.sheets.tables.DataTable` s located on the same
sheet, so a sheet's charts can always be rebuilt from its cells (``charts_for_grid``).

Axes: the travel (rack) axis runs exactly over the range the runs were asked for
(rebound..bump, -T..+T) with a round major unit and the design position 0 drawn as the
y axis; value axes fit the data (never forced to include 0); both with gridlines.

Layout: a grid of charts below the ``"Charts"`` heading cell, :attr:`ChartGrid.per_row`
across; each chart covers ``span_cols`` columns of width ``column_width`` and
``span_rows`` rows of 15 pt, and moves and sizes with those cells.
"""

from __future__ import annotations

from dataclasses import replace

from addin.sheets.kinds import RUN_KINDS, Graph, RunKind, quantity, gain_format
from addin.sheets.layout import Axis, exact_axis, fitted_axis, format_number, merge_axes
from addin.sheets.spec import AxisSpec, ChartSpec, SeriesSpec, cell, column_letter, column_range
from addin.sheets.tables import (CHARTS_MARKER, DESIGN_MARKER, RUNS_MARKER, DataTable, Grid,
                                 find_marker, read_data_tables, read_keyed_table)
from engine.records import record


@record(frozen=True)
class ChartGrid:
    """Charts ``per_row`` across, each ``span_cols`` columns of ``column_width`` by
    ``span_rows`` rows."""

    per_row: int
    span_rows: int = 14
    span_cols: int = 1
    column_width: float = 59.0

    def anchor(self, heading_row: int, heading_col: int, index: int) -> tuple[str, str]:
        """(top-left cell, cell after the bottom-right corner) of chart ``index``."""
        row = heading_row + 1 + (index // self.per_row) * self.span_rows
        col = heading_col + (index % self.per_row) * self.span_cols
        return cell(row, col), cell(row + self.span_rows, col + self.span_cols)

    def rows(self, count: int) -> int:
        """Rows the grid of ``count`` charts occupies below its heading."""
        return -(-count // self.per_row) * self.span_rows

    def widths(self, heading_col: int) -> dict[str, float]:
        """Column widths of the grid whose heading is in column ``heading_col``."""
        last = heading_col + self.per_row * self.span_cols
        return {column_letter(c): self.column_width for c in range(heading_col, last)}


RUN_GRID = ChartGrid(per_row=3)
FIGURE_GRID = ChartGrid(per_row=2)


def graph_key(graph: Graph, key: str) -> str:
    """The key of ``graph`` that ``key`` (a table key) answers to."""
    return next((g for g in graph.keys if g == key or (g.endswith("*") and key.startswith(g[:-1]))), key)


def graph_lines(graph: Graph, keys: list[str]) -> list[tuple[str, str]]:
    """(table key, legend word) of every line ``graph`` draws from a table with ``keys``.

    A graph key ending in ``*`` stands for every table key starting with it (a map: one
    line per rack position, ``toe_deg@-41.3``), its legend word what the key's label adds
    to its quantity's ("rack -41.3 mm").
    """
    out = []
    for i, wanted in enumerate(graph.keys):
        word = graph.legend[i] if i < len(graph.legend) else wanted
        if wanted.endswith("*"):
            out += [(k, quantity(k).label.rpartition(", ")[2]) for k in keys if k.startswith(wanted[:-1])]
        elif wanted in keys:
            out.append((wanted, word))
    return out


def _run_legend(table: DataTable) -> str:
    return f"{table.run} {table.comment}".strip()


def _numbers(values) -> list[float]:
    return [float(v) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]


def axis_title(key: str, frame: str, axis_name: str = "") -> str:
    """"Camber [deg], + top outward": label (or ``axis_name``), unit and sign."""
    q = quantity(key)
    head = f"{axis_name} [{q.unit}]" if axis_name else q.heading
    short = q.short_in(frame)
    return f"{head}, + {short}" if short else head


def graph_title(graph: Graph, table: DataTable | None) -> str:
    """The chart title; a graph of the design wheel's values names the wheel."""
    if graph.wheel and table is not None and table.side:
        return f"{graph.title}, {table.side} wheel"
    return graph.title


def design_line(graph: Graph, table: DataTable, gains: dict[str, object] | None, per: str = "m") -> str:
    """Second title line of a run sheet's chart: the value at design and the gain (per m
    of travel, or ``per`` the kind's x unit)."""
    if len(graph.keys) != 1 or graph.x or graph.keys[0] not in table.keys:
        return ""
    key = graph.keys[0]
    q = quantity(key)
    value = table.at_x(key, 0.0)
    if not isinstance(value, (int, float)):
        return ""
    unit = "" if q.unit == "-" else f" {q.unit}"
    text = f"{format_number(value, q.fmt)}{unit} at design"
    gain = (gains or {}).get(key)
    if isinstance(gain, (int, float)):
        text += f", gain {format_number(gain, gain_format(gain))}{unit}/{per}"
    return text


def _x_axis(kind: RunKind, graph: Graph, tables: list[DataTable], frame: str) -> tuple[AxisSpec, float | None]:
    if graph.x:
        axis = fitted_axis([v for t in tables if graph.x in t.keys for v in t.column(graph.x)])
        return _axis_spec(axis_title(graph.x, frame), axis), None
    ranges = []
    for t in tables:
        xs = _numbers(t.column(t.keys[0]))
        lo, hi = t.x_range if t.x_range else ((min(xs), max(xs)) if xs else (None, None))
        ranges.append(exact_axis(lo, hi) if lo is not None else None)
    axis = merge_axes(ranges)
    design = 0.0 if axis is not None and axis.lo <= 0.0 <= axis.hi else None
    return _axis_spec(axis_title(kind.x_key, frame), axis), design


def _axis_spec(title: str, axis: Axis | None) -> AxisSpec:
    if axis is None:
        return AxisSpec(title)
    return AxisSpec(title, axis.lo, axis.hi, axis.major, axis.number_format)


def split_graphs(graphs: tuple[Graph, ...], tables: list[DataTable]) -> list[Graph]:
    """``graphs`` with every ``split`` graph made one graph per table key it matches (in
    the order the tables give them), titled with what the key adds ("rack -41.3 mm")."""
    out = []
    for graph in graphs:
        if not graph.split:
            out.append(graph)
            continue
        keys = list(dict.fromkeys(k for t in tables for k, _ in graph_lines(graph, t.keys)))
        out += [replace(graph, title=f"{graph.title}, {quantity(k).label.rpartition(', ')[2]}", keys=(k,),
                        split=False) for k in keys]
    return out


def chart_specs(sheet: str, kind: str, tables: list[tuple[DataTable, int, int]],
                heading: tuple[int, int], grid: ChartGrid = RUN_GRID,
                gains: dict[str, object] | None = None, always_legend: bool = False,
                graphs: tuple[Graph, ...] | None = None) -> list[ChartSpec]:
    """Charts of ``kind`` for ``tables`` (each with its marker row/col) on ``sheet``.

    One chart per graph of the kind (or of ``graphs``: a figure sheet's) that has a
    line, placed in the grid one after the other (a graph none of the tables has leaves
    no gap); each table adds one line per key of the graph (no tables: no charts).
    ``gains`` (a run sheet's): the title's second line gives the value at design and the
    gain. ``always_legend``: show the legend even for a single line (figure sheets, so a
    single plotted run is still named); else only when a chart has several lines.
    """
    run_kind = RUN_KINDS[kind]
    frame = tables[0][0].frame if tables else "iso"
    specs = []
    drawn = split_graphs(run_kind.graphs if graphs is None else graphs, [t for t, _, _ in tables])
    for graph in drawn:
        series = []
        for table, row, col in tables:
            first, last = row + 3, row + 2 + max(len(table.rows), 1)
            x_key = graph.x or table.keys[0]
            if x_key not in table.keys:
                continue
            x_ref = column_range(col + table.column_offset(x_key), first, last)
            lines = graph_lines(graph, table.keys)
            for key, word in lines:
                if len(lines) == 1 and len(graph.keys) == 1 and not graph.keys[0].endswith("*"):
                    name = _run_legend(table)
                else:       # several lines per run: the run by name (the run list gives its comment)
                    name = word
                    if len(tables) > 1 or always_legend:
                        name = f"{table.run} {name}"
                y_ref = column_range(col + table.column_offset(key), first, last)
                series.append(SeriesSpec(name, sheet, x_ref, y_ref, graph_key(graph, key) in graph.dashed))
        if not series:
            continue
        data = [t for t, _, _ in tables]
        x_axis, design_x = _x_axis(run_kind, graph, data, frame)
        y_values = [v for t in data for key, _ in graph_lines(graph, t.keys) for v in t.column(key)]
        y_axis = _axis_spec(axis_title(graph.keys[0].rstrip("*@"), frame, graph.axis),
                            fitted_axis(y_values))
        title = graph_title(graph, data[0])
        if gains is not None and len(data) == 1:
            line = design_line(graph, data[0], gains, run_kind.gain_per)
            title = f"{title}\n{line}" if line else title
        anchor, end = grid.anchor(*heading, len(specs))
        specs.append(ChartSpec(title, x_axis, y_axis, anchor, end, series,
                               show_legend=len(series) > 1 or (always_legend and bool(series)),
                               design_x=design_x))
    return specs


def charts_for_grid(sheet: str, grid: Grid) -> list[ChartSpec]:
    """Rebuild a sheet's charts from its cells: its tables and its "Charts" heading.

    Returns [] for a sheet with no tables or no chart heading (Cover, Input, a figure
    sheet with nothing flagged). Tables of different kinds never share a sheet; a
    figure sheet (one with a run list) uses the figure grid and always shows legends; a
    run sheet's titles give the value at design and the gain (its design-value table).
    """
    headings = find_marker(grid, CHARTS_MARKER)
    tables = read_data_tables(grid)
    if not headings or not tables:
        return []
    if find_marker(grid, RUNS_MARKER):
        kind = tables[0][0].kind
        return chart_specs(sheet, kind, tables, headings[0], FIGURE_GRID, always_legend=True,
                           graphs=RUN_KINDS[kind].figure)
    summary = read_keyed_table(grid, DESIGN_MARKER)
    gains = summary.values.get("gain", {}) if summary else {}
    return chart_specs(sheet, tables[0][0].kind, tables, headings[0], RUN_GRID, gains)

