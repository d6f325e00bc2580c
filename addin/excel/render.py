"""The Excel renderer: draw a :class:`addin.sheets.spec.SheetSpec` into live Excel with xlwings.

The counterpart of ``addin.sheets.render_openpyxl`` for the open workbook, following the
conventions in ``addin.sheets.spec``: values written as they are (a text starting with
"=" gets a leading apostrophe, so it stays text), the six cell styles, number formats,
cell notes, column widths, print area, and native XY scatter charts with straight lines,
no markers, axis titles and axes crossing at the lower left. Series ranges and axis
titles have no xlwings API, so they go through ``Chart.api`` (Excel's object model, not
an xlwings PRO feature). Form buttons are not drawn here: they come with the built
workbook and stay on their sheets when a sheet is redrawn.

Nothing here can run without Excel; it is kept to drawing only, and every decision about
what to draw is made in the specs (tested headless).
"""

from __future__ import annotations

import xlwings as xw

from addin.sheets.spec import Block, ChartSpec, SheetSpec

_POINTS_PER_CM = 72 / 2.54
_XL_EDGE_BOTTOM, _XL_CONTINUOUS = 9, 1
_XL_CATEGORY, _XL_VALUE, _XL_MINIMUM = 1, 2, 4
_FILL = {"header": "#D9E1F2"}
_FONT = {  # style -> (bold, size, colour)
    "title": (True, 14, None),
    "heading": (True, 11, None),
    "header": (True, None, None),
    "key": (False, 8, "#808080"),
    "warning": (True, None, "#C00000"),
}


def render_all(book: xw.Book, specs: list[SheetSpec]) -> None:
    """Draw every spec; if drawing fails, the sheets this call added are removed again."""
    existing = {sheet.name for sheet in book.sheets}
    try:
        for spec in specs:
            render_sheet(book, spec)
    except Exception:
        for sheet in list(book.sheets):
            if sheet.name not in existing:
                sheet.delete()
        raise


def render_sheet(book: xw.Book, spec: SheetSpec) -> xw.Sheet:
    """Draw ``spec`` on the sheet of its name: cleared first if it exists, added last if not."""
    if spec.name in [sheet.name for sheet in book.sheets]:
        sheet = book.sheets[spec.name]
        for chart in list(sheet.charts):
            chart.delete()
        sheet.cells.api.ClearComments()
        sheet.cells.clear()
    else:
        sheet = book.sheets.add(spec.name, after=book.sheets[-1])
    for block in spec.blocks:
        _write_block(sheet, block)
    for ref, fmt in spec.number_formats.items():
        sheet.range(ref).number_format = fmt
    for ref, text in spec.notes.items():
        sheet.range(ref).add_note(text)
    for letter, width in spec.column_widths.items():
        sheet.range(f"{letter}:{letter}").column_width = width
    if spec.print_area:
        sheet.page_setup.print_area = spec.print_area
    for chart in spec.charts:
        _draw_chart(sheet, chart)
    return sheet


def _write_block(sheet: xw.Sheet, block: Block) -> None:
    width = max((len(row) for row in block.rows), default=0)
    if not width:
        return
    rows = [[("'" + v) if isinstance(v, str) and v.startswith("=") else v for v in row]
            + [None] * (width - len(row)) for row in block.rows]
    target = sheet.range(block.anchor).resize(len(rows), width)
    target.value = rows
    if block.style in _FONT:
        bold, size, colour = _FONT[block.style]
        target.font.bold = bold
        if size:
            target.font.size = size
        if colour:
            target.font.color = colour
    if block.style in _FILL:
        target.color = _FILL[block.style]
        target.api.Borders(_XL_EDGE_BOTTOM).LineStyle = _XL_CONTINUOUS


def _draw_chart(sheet: xw.Sheet, spec: ChartSpec) -> None:
    corner = sheet.range(spec.anchor)
    chart = sheet.charts.add(left=corner.left, top=corner.top,
                             width=spec.width_cm * _POINTS_PER_CM, height=spec.height_cm * _POINTS_PER_CM)
    xl = chart.api[1]
    for series in spec.series:
        line = xl.SeriesCollection().NewSeries()
        line.Name = series.name
        line.XValues = "=" + series.x_formula
        line.Values = "=" + series.y_formula
    xl.HasTitle = True
    xl.ChartTitle.Text = spec.title
    if not spec.series:  # an empty chart has no axes to title (a figure sheet after Delete)
        return
    chart.chart_type = "xy_scatter_lines_no_markers"  # Excel sets an XY type only once series exist
    for axis, title in ((_XL_CATEGORY, spec.x_title), (_XL_VALUE, spec.y_title)):
        xl.Axes(axis).HasTitle = True
        xl.Axes(axis).AxisTitle.Text = title
        xl.Axes(axis).Crosses = _XL_MINIMUM
    xl.HasLegend = spec.show_legend
