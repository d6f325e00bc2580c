"""The Excel renderer: draw a :class:`addin.sheets.spec.SheetSpec` into live Excel with xlwings.

The counterpart of ``addin.sheets.render_openpyxl`` for the open workbook, following the
conventions in ``addin.sheets.spec``: values written as they are (a text starting with
"=" gets a leading apostrophe, so it stays text), the cell styles (``input`` is Excel's
built-in "Input" style), number formats, cell notes, column widths and row heights,
frozen panes, print areas (landscape, fitted to pages, print title columns), data
validation, colour scales (conditional formatting), and native XY
scatter charts with straight lines, no markers, axis limits, major units, label
formats, gridlines, the y axis at the design position and the labels at the low
edges. What has no xlwings API goes through ``.api`` (Excel's object model, not an
xlwings PRO feature). Form buttons are not drawn here: they come with the built
workbook and stay on their sheets when a sheet is redrawn.

Nothing here can run without Excel; it is kept to drawing only, and every decision about
what to draw is made in the specs (tested headless). docs/excel_checklist.md lists what
a person checks in Excel.
"""

from __future__ import annotations

import xlwings as xw

from addin.sheets.spec import WRAPPED, AxisSpec, Block, ChartSpec, ColourScale, SheetSpec, Validation

# Excel object-model constants (XlBordersIndex, XlAxisType, XlAxisCrosses, ...)
_XL_EDGE_BOTTOM, _XL_CONTINUOUS = 9, 1
_XL_CATEGORY, _XL_VALUE, _XL_MINIMUM = 1, 2, 4
_XL_TICK_LABEL_LOW = -4134
_XL_LEGEND_BOTTOM = -4107
_XL_LANDSCAPE = 2
_MSO_LINE_DASH = 4
_AXIS_LINE_RGB = 0x404040
_XL_VALIDATE = {"whole": 1, "decimal": 2, "list": 3, "custom": 7}
_XL_BETWEEN, _XL_GREATER_EQUAL, _XL_LESS_EQUAL = 1, 7, 8
_XL_VALID_ALERT_STOP = 1
_XL_CONDITION_NUMBER = 0          # XlConditionValueTypes.xlConditionValueNumber
_FILL = {"header": "#D9E1F2"}
_INPUT_LOOK = ("#FFCC99", "#3F3F76")   # Excel's Input style, if the workbook lacks it
_FONT = {  # style -> (bold, italic, size, colour)
    "title": (True, False, 14, None),
    "heading": (True, False, 11, None),
    "header": (True, False, None, None),
    "key": (False, False, 8, "#808080"),
    "warning": (True, False, None, "#C00000"),
    "note": (False, True, None, "#595959"),
    "good": (True, False, None, "#006100"),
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
        sheet.cells.api.Validation.Delete()
        sheet.cells.api.FormatConditions.Delete()
        sheet.cells.clear()
        sheet.cells.api.UseStandardHeight = True   # row heights of the last drawing go
        sheet.cells.api.UseStandardWidth = True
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
    for row, height in spec.row_heights.items():
        sheet.range(f"{row}:{row}").row_height = height
    for rule in spec.validations:
        _validate(sheet, rule)
    for scale in spec.colour_scales:
        _colour_scale(sheet, scale)
    _page_setup(sheet, spec)
    if spec.freeze:
        _freeze(book, sheet, spec.freeze)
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
    if block.style == "input":
        try:
            target.api.Style = "Input"
        except Exception:  # a workbook without the built-in style: its look
            target.color, target.font.color = _INPUT_LOOK
    if block.style in _FONT:
        bold, italic, size, colour = _FONT[block.style]
        target.font.bold = bold
        target.font.italic = italic
        if size:
            target.font.size = size
        if colour:
            target.font.color = colour
    if block.style in _FILL:
        target.color = _FILL[block.style]
        target.api.Borders(_XL_EDGE_BOTTOM).LineStyle = _XL_CONTINUOUS
    if block.style in WRAPPED:
        target.api.WrapText = True
    elif block.style == "note":
        target.api.IndentLevel = 1


def _validate(sheet: xw.Sheet, rule: Validation) -> None:
    validation = sheet.range(rule.ref).api.Validation
    validation.Delete()
    if rule.kind == "list" and rule.source:
        validation.Add(_XL_VALIDATE["list"], _XL_VALID_ALERT_STOP, _XL_BETWEEN, "=" + rule.source_formula)
    elif rule.kind == "list":
        validation.Add(_XL_VALIDATE["list"], _XL_VALID_ALERT_STOP, _XL_BETWEEN, ",".join(rule.choices))
    elif rule.custom_formula:
        validation.Add(_XL_VALIDATE["custom"], _XL_VALID_ALERT_STOP, _XL_BETWEEN, "=" + rule.custom_formula)
    elif rule.minimum is not None and rule.maximum is not None:
        validation.Add(_XL_VALIDATE[rule.kind], _XL_VALID_ALERT_STOP, _XL_BETWEEN,
                       f"{rule.minimum:.15g}", f"{rule.maximum:.15g}")
    elif rule.minimum is not None:
        validation.Add(_XL_VALIDATE[rule.kind], _XL_VALID_ALERT_STOP, _XL_GREATER_EQUAL,
                       f"{rule.minimum:.15g}")
    else:
        validation.Add(_XL_VALIDATE[rule.kind], _XL_VALID_ALERT_STOP, _XL_LESS_EQUAL,
                       f"{rule.maximum:.15g}")
    validation.IgnoreBlank = True
    validation.InputTitle, validation.InputMessage = rule.title[:32], rule.prompt[:255]
    validation.ErrorTitle, validation.ErrorMessage = rule.title[:32], rule.error[:255]
    validation.ShowInput = validation.ShowError = True


def _bgr(rgb: str) -> int:
    """Excel's colour number (blue, green, red bytes) of an RGB hex text."""
    r, g, b = (int(rgb[i:i + 2], 16) for i in (0, 2, 4))
    return r + 256 * g + 65536 * b


def _colour_scale(sheet: xw.Sheet, scale: ColourScale) -> None:
    rule = sheet.range(scale.ref).api.FormatConditions.AddColorScale(3)
    for i, (value, colour) in enumerate(((scale.low, scale.low_colour), (scale.mid, scale.mid_colour),
                                         (scale.high, scale.high_colour)), start=1):
        criterion = rule.ColorScaleCriteria(i)
        criterion.Type = _XL_CONDITION_NUMBER
        criterion.Value = value
        criterion.FormatColor.Color = _bgr(colour)


def _page_setup(sheet: xw.Sheet, spec: SheetSpec) -> None:
    if not spec.print_areas:
        return
    setup = sheet.api.PageSetup
    setup.PrintArea = ",".join(spec.print_areas)
    if spec.print_title_columns:
        first, _, last = spec.print_title_columns.partition(":")
        setup.PrintTitleColumns = f"${first}:${last or first}"
    setup.Orientation = _XL_LANDSCAPE
    setup.Zoom = False
    setup.FitToPagesWide, setup.FitToPagesTall = spec.fit_pages
    setup.CenterHorizontally = True


def _freeze(book: xw.Book, sheet: xw.Sheet, ref: str) -> None:
    """Freeze the rows above and the columns left of ``ref`` (a window setting: the
    sheet is activated for it, then the previously active sheet again)."""
    active = book.sheets.active
    sheet.activate()
    window = book.app.api.ActiveWindow
    window.FreezePanes = False
    cell = sheet.range(ref)
    window.ScrollRow, window.ScrollColumn = 1, 1
    window.SplitRow, window.SplitColumn = cell.row - 1, cell.column - 1
    window.FreezePanes = True
    active.activate()


def _axis(xl_axis, spec: AxisSpec) -> None:
    xl_axis.HasTitle = True
    xl_axis.AxisTitle.Text = spec.title
    xl_axis.HasMajorGridlines = True
    xl_axis.TickLabelPosition = _XL_TICK_LABEL_LOW
    xl_axis.TickLabels.NumberFormat = spec.number_format
    if spec.lo is not None:
        xl_axis.MinimumScale, xl_axis.MaximumScale = spec.lo, spec.hi
        xl_axis.MajorUnit = spec.major


def _draw_chart(sheet: xw.Sheet, spec: ChartSpec) -> None:
    corner, end = sheet.range(spec.anchor), sheet.range(spec.end)
    chart = sheet.charts.add(left=corner.left, top=corner.top,
                             width=end.left - corner.left, height=end.top - corner.top)
    xl = chart.api[1]
    for series in spec.series:
        line = xl.SeriesCollection().NewSeries()
        line.Name = series.name
        line.XValues = "=" + series.x_formula
        line.Values = "=" + series.y_formula
    xl.HasTitle = True
    xl.ChartTitle.Text = spec.title
    first = len(spec.title.split("\n")[0])
    xl.ChartTitle.Characters(1, first).Font.Size = 11
    if len(spec.title) > first:
        xl.ChartTitle.Characters(first + 2, len(spec.title) - first - 1).Font.Size = 9
        xl.ChartTitle.Characters(first + 2, len(spec.title) - first - 1).Font.Bold = False
    if not spec.series:  # an empty chart has no axes to title (a figure sheet after Delete)
        return
    chart.chart_type = "xy_scatter_lines_no_markers"  # Excel sets an XY type only once series exist
    for i, series in enumerate(spec.series, start=1):
        if series.dashed:
            xl.SeriesCollection(i).Format.Line.DashStyle = _MSO_LINE_DASH
    _axis(xl.Axes(_XL_CATEGORY), spec.x)
    _axis(xl.Axes(_XL_VALUE), spec.y)
    xl.Axes(_XL_VALUE).Crosses = _XL_MINIMUM          # the x axis at the bottom
    if spec.design_x is not None:                     # the y axis at the design position
        xl.Axes(_XL_CATEGORY).CrossesAt = spec.design_x
        line = xl.Axes(_XL_VALUE).Format.Line          # ... drawn as a dark line
        line.Visible = True
        line.ForeColor.RGB = _AXIS_LINE_RGB
        line.Weight = 1.25
    else:
        xl.Axes(_XL_CATEGORY).Crosses = _XL_MINIMUM
    xl.HasLegend = spec.show_legend
    if spec.show_legend:
        xl.Legend.Position = _XL_LEGEND_BOTTOM
    chart.api[0].Placement = 1                         # xlMoveAndSize: moves and sizes with its cells
