"""Which graphs a run or figure sheet shows (the thesis's graphs) and where they sit.

Charts are built only from :class:`addin.sheets.tables.DataTable` s located on the same sheet,
so a sheet's charts can always be rebuilt from its cells (``charts_for_grid``).

Layout: a grid of charts, :data:`CHARTS_PER_ROW` across, below the ``"Charts"`` heading
cell; each chart occupies :data:`CHART_COLUMNS` columns by :data:`CHART_ROWS` rows. A
sheet with charts gives the grid's columns the width :data:`CHART_COLUMN_WIDTH`
(``chart_area_widths``), so a 13 cm x 8 cm chart fits its cell: 6 columns of width 12
are 14.1 cm in Excel, 16 default-height rows (15 pt) are 8.5 cm.
"""

from __future__ import annotations

from dataclasses import dataclass

from addin.sheets.spec import ChartSpec, SeriesSpec, cell, column_letter, column_range
from addin.sheets.tables import CHARTS_MARKER, DataTable, Grid, find_marker, read_data_tables

CHARTS_PER_ROW = 3
CHART_COLUMNS = 6
CHART_COLUMN_WIDTH = 12.0
CHART_ROWS = 16


@dataclass(frozen=True)
class Graph:
    """One chart: its title and the characteristic keys drawn against the x key."""

    title: str
    keys: tuple[str, ...]
    axis: str = ""  # y-axis name when several keys share the chart (unit is appended)


#: Vertical: the ten characteristics of the thesis plus the constraint residual.
VERTICAL_GRAPHS = (
    Graph("Camber angle", ("camber_deg",)),
    Graph("Toe angle", ("toe_deg",)),
    Graph("Track width", ("track_mm",)),
    Graph("Wheel centre longitudinal displacement", ("wc_x_mm",)),
    Graph("Roll centre height", ("rch_mm",)),
    Graph("Kingpin inclination angle", ("kpi_deg",)),
    Graph("Caster angle", ("caster_deg",)),
    Graph("Scrub radius", ("scrub_mm",)),
    Graph("Caster trail", ("trail_mm",)),
    Graph("Installation ratio", ("ir",)),
    Graph("Constraint residual", ("residual_mm",)),
)

#: Steering: the thesis's steering graphs plus the constraint residual.
STEERING_GRAPHS = (
    Graph("Steer angle, inner and outer wheel", ("steer_inner_deg", "steer_outer_deg"),
          axis="Steer angle"),
    Graph("Ackermann", ("ackermann_pct",)),
    Graph("Track rod to steering arm angle", ("arm_angle_deg",)),
    Graph("Camber angle", ("camber_deg",)),
    Graph("Toe angle", ("toe_deg",)),
    Graph("Track width", ("track_mm",)),
    Graph("Wheel centre longitudinal displacement", ("wc_x_mm",)),
    Graph("Constraint residual", ("residual_mm",)),
)

GRAPHS = {"vertical": VERTICAL_GRAPHS, "steering": STEERING_GRAPHS}

#: Short legend words for graphs that draw more than one key per run.
KEY_LEGEND = {"steer_inner_deg": "inner", "steer_outer_deg": "outer"}


def graph_keys(kind: str) -> list[str]:
    """Every characteristic key the graphs of ``kind`` draw, in graph order."""
    return [key for graph in GRAPHS[kind] for key in graph.keys]


def chart_anchor(heading_row: int, heading_col: int, index: int) -> str:
    """Top-left cell of chart number ``index`` of the grid below a "Charts" heading."""
    row = heading_row + 1 + (index // CHARTS_PER_ROW) * CHART_ROWS
    col = heading_col + (index % CHARTS_PER_ROW) * CHART_COLUMNS
    return cell(row, col)


def chart_area_widths(heading_col: int) -> dict[str, float]:
    """Column widths of the chart grid whose heading is in column ``heading_col``."""
    last = heading_col + CHARTS_PER_ROW * CHART_COLUMNS
    return {column_letter(c): CHART_COLUMN_WIDTH for c in range(heading_col, last)}


def chart_area_rows(kind: str) -> int:
    """Rows the chart grid of ``kind`` occupies below its heading."""
    n = len(GRAPHS[kind])
    return -(-n // CHARTS_PER_ROW) * CHART_ROWS


def chart_specs(sheet: str, kind: str, tables: list[tuple[DataTable, int, int]],
                heading: tuple[int, int]) -> list[ChartSpec]:
    """Charts of ``kind`` for ``tables`` (each with its marker row/col) on ``sheet``.

    One chart per graph; each table adds one series per key of the graph. With a single
    table and a single key, the legend is hidden (the title says it all).
    """
    specs = []
    for index, graph in enumerate(GRAPHS[kind]):
        series = []
        y_title = ""
        x_title = ""
        for table, row, col in tables:
            first, last = row + 3, row + 2 + max(len(table.rows), 1)
            x_title = table.labels[0]
            x_ref = column_range(col, first, last)
            for key in graph.keys:
                if key not in table.keys:
                    continue
                y_ref = column_range(col + table.column_offset(key), first, last)
                if len(graph.keys) == 1:
                    y_title = table.label_of[key]
                    name = _run_legend(table)
                else:
                    y_title = f"{graph.axis} [{unit_of(table.label_of[key])}]"
                    name = KEY_LEGEND.get(key, key)
                    if len(tables) > 1:
                        name = f"{_run_legend(table)} {name}"
                series.append(SeriesSpec(name, sheet, x_ref, y_ref))
        if series:
            specs.append(ChartSpec(graph.title, x_title, y_title,
                                   chart_anchor(*heading, index), series,
                                   show_legend=len(series) > 1))
    return specs


def _run_legend(table: DataTable) -> str:
    return f"{table.run} {table.comment}".strip()


def unit_of(label: str) -> str:
    """"Camber angle [deg]" -> "deg"; "" when the label names no unit."""
    head, bracket, unit = label.rpartition("[")
    return unit.rstrip("]") if bracket else ""


def charts_for_grid(sheet: str, grid: Grid) -> list[ChartSpec]:
    """Rebuild a sheet's charts from its cells: its tables and its "Charts" heading.

    Returns [] for a sheet with no tables or no chart heading (Cover, Input, a figure
    sheet with nothing flagged). Tables of both kinds never share a sheet.
    """
    headings = find_marker(grid, CHARTS_MARKER)
    tables = read_data_tables(grid)
    if not headings or not tables:
        return []
    return chart_specs(sheet, tables[0][0].kind, tables, headings[0])
