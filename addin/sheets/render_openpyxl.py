"""The headless renderer: draw a :class:`addin.sheets.spec.SheetSpec` with openpyxl.

Charts become native Excel XY scatter charts (``openpyxl.chart.ScatterChart``), lines
without markers, axes titled with units and crossing at the lower-left corner of the
plot so negative travel does not put the axis labels into the middle of the chart; axis
numbers in the General format (not the cells' fixed decimals).

openpyxl does not keep charts faithfully when it loads a file (depending on the version
it drops them or reads back an approximation), so ``restore_charts`` replaces every chart
of the tool's run and figure sheets with charts rebuilt from the sheets' own tables
(``addin.sheets.charts``). Sheets without a "Charts" heading keep whatever openpyxl read.
"""

from __future__ import annotations

from openpyxl.chart import ScatterChart, Series
from openpyxl.chart.data_source import NumFmt
from openpyxl.comments import Comment
from openpyxl.styles import Border, Font, PatternFill, Side
from openpyxl.utils.cell import range_boundaries
from openpyxl.workbook import Workbook
from openpyxl.worksheet.worksheet import Worksheet

from addin.sheets.charts import charts_for_grid
from addin.sheets.spec import Block, ChartSpec, SheetSpec, parse_cell
from addin.sheets.tables import CHARTS_MARKER, find_marker
from addin.templateio.template import sheet_grid

_FONTS = {
    "title": Font(bold=True, size=14),
    "heading": Font(bold=True, size=11),
    "header": Font(bold=True),
    "key": Font(size=8, color="808080"),
    "warning": Font(bold=True, color="C00000"),
}
_HEADER_FILL = PatternFill("solid", fgColor="D9E1F2")
_HEADER_BORDER = Border(bottom=Side(style="thin"))


def render_sheet(wb: Workbook, spec: SheetSpec) -> Worksheet:
    """Draw ``spec`` on a fresh sheet named ``spec.name`` (replacing one of that name
    at the same position, keeping its form buttons and VBA code name) and return it."""
    index, legacy_drawing, code_name = None, None, None
    if spec.name in wb.sheetnames:
        index = wb.sheetnames.index(spec.name)
        old = wb[spec.name]
        legacy_drawing, code_name = old.legacy_drawing, old.sheet_properties.codeName
        wb.remove(old)
    ws = wb.create_sheet(spec.name, index)
    # Form buttons of an .xlsm live in the sheet's legacy (VML) drawing, which openpyxl
    # carries through when the workbook was loaded with keep_vba, and the sheet's code
    # name ties it to its document module in the VBA project: keep both with the sheet.
    ws.legacy_drawing = legacy_drawing
    ws.sheet_properties.codeName = code_name
    written = write_blocks(ws, spec.blocks)
    for ref, fmt in spec.number_formats.items():
        # only the cells written: formatting a range's blank cells would create (and save)
        # thousands of empty cells on a run sheet
        first_col, first_row, last_col, last_row = range_boundaries(ref)
        for r in range(first_row, last_row + 1):
            for col in range(first_col, last_col + 1):
                c = written.get((r, col))
                if c is not None:
                    c.number_format = fmt
    for ref, text in spec.notes.items():
        note = Comment(text, "suskin")
        note.width, note.height = 320, 110
        ws[ref].comment = note
    for letter, width in spec.column_widths.items():
        ws.column_dimensions[letter].width = width
    if spec.print_area:
        ws.print_area = spec.print_area
        ws.page_setup.orientation = "landscape"
        ws.page_setup.fitToWidth = ws.page_setup.fitToHeight = 1
        ws.sheet_properties.pageSetUpPr.fitToPage = True
    render_charts(ws, spec.charts)
    return ws


def write_blocks(ws: Worksheet, blocks: list[Block]) -> dict:
    """Write cell values and styles of ``blocks``; strings are always text, never formulas.

    A blank of an unstyled block writes no cell (nothing to show; an existing cell there is
    cleared). Returns (row, column) -> cell of the cells written.
    """
    written = {}
    for block in blocks:
        row0, col0 = parse_cell(block.anchor)
        font = _FONTS.get(block.style)
        for dr, values in enumerate(block.rows):
            for dc, value in enumerate(values):
                at = (row0 + dr, col0 + dc)
                if value is None and block.style is None:
                    if ws.max_row >= at[0] and ws.max_column >= at[1]:
                        ws.cell(*at).value = None
                    continue
                c = written[at] = ws.cell(*at, value=value)
                if isinstance(value, str) and value.startswith("="):
                    c.data_type = "s"
                if font is not None:
                    c.font = font
                if block.style == "header":
                    c.fill, c.border = _HEADER_FILL, _HEADER_BORDER
    return written


def render_charts(ws: Worksheet, charts: list[ChartSpec]) -> None:
    """Add every chart of ``charts`` to ``ws``."""
    for spec in charts:
        chart = ScatterChart()
        chart.title = spec.title
        chart.style = 2
        chart.width, chart.height = spec.width_cm, spec.height_cm
        chart.x_axis.title = spec.x_title
        chart.y_axis.title = spec.y_title
        for axis in (chart.x_axis, chart.y_axis):
            axis.delete = False
            axis.crosses = "min"
            axis.numFmt = NumFmt(formatCode="General", sourceLinked=False)
        chart.x_axis.axPos = "b"
        chart.x_axis.majorGridlines = None
        if not spec.show_legend:
            chart.legend = None
        else:
            chart.legend.position = "b"
        for s in spec.series:
            series = Series(s.y_formula, xvalues=s.x_formula, title=s.name)
            series.marker.symbol = "none"
            series.smooth = False
            series.graphicalProperties.line.width = 19050  # 1.5 pt in EMU
            chart.series.append(series)
        ws.add_chart(chart, spec.anchor)


def restore_charts(wb: Workbook) -> int:
    """Rebuild the charts of every run and figure sheet from its tables; returns how many.

    Meant for a workbook just loaded by openpyxl. The charts openpyxl may have read back
    on those sheets are discarded first (openpyxl has no public API to remove a chart).
    """
    count = 0
    for ws in wb.worksheets:
        grid = sheet_grid(ws)
        if not find_marker(grid, CHARTS_MARKER):
            continue
        specs = charts_for_grid(ws.title, grid)
        ws._charts.clear()
        render_charts(ws, specs)
        count += len(specs)
    return count
