"""The headless renderer: draw a :class:`addin.sheets.spec.SheetSpec` with openpyxl.

Follows the conventions of ``addin.sheets.spec``: cell styles (``input`` is Excel's
built-in "Input" cell style), number formats, notes, column widths and row heights,
frozen panes, print areas (landscape, fitted to pages, print title columns), data
validation, colour scales (conditional formatting), and native
XY scatter charts (``openpyxl.chart.ScatterChart``): lines without markers, two-cell
anchored so they move and size with their cells, axes with the spec's limits, major
units and label formats, gridlines both ways, the y axis drawn as a dark line at the
design position, the x axis at the bottom and the axis labels at the low edges.

openpyxl does not keep charts faithfully when it loads a file (depending on the version
it drops them or reads back an approximation), so ``restore_charts`` replaces every chart
of the tool's run and figure sheets with charts rebuilt from the sheets' own tables
(``addin.sheets.charts``). Sheets without a "Charts" heading keep whatever openpyxl read.
"""

from __future__ import annotations

from functools import cache

from openpyxl.chart import ScatterChart, Series
from openpyxl.chart.axis import ChartLines
from openpyxl.chart.data_source import NumFmt
from openpyxl.chart.shapes import GraphicalProperties
from openpyxl.chart.text import RichText, Text
from openpyxl.chart.title import Title
from openpyxl.cell.cell import Cell
from openpyxl.comments import Comment
from openpyxl.drawing.line import LineProperties
from openpyxl.drawing.spreadsheet_drawing import AnchorMarker, TwoCellAnchor
from openpyxl.drawing.text import CharacterProperties, Paragraph, ParagraphProperties, RegularTextRun
from openpyxl.formatting.rule import ColorScaleRule
from openpyxl.styles import Alignment, Border, Font, PatternFill, Side
from openpyxl.styles.cell_style import StyleArray
from openpyxl.workbook import Workbook
from openpyxl.worksheet.datavalidation import DataValidation
from openpyxl.worksheet.worksheet import Worksheet

from addin.sheets.charts import charts_for_grid
from addin.sheets.layout import format_at, format_ranges
from addin.sheets.spec import (WRAPPED, AxisSpec, Block, ChartSpec, ColourScale, SheetSpec, Validation,
                               parse_cell)
from addin.sheets.tables import CHARTS_MARKER, find_marker
from addin.templateio.template import sheet_grid

_FONTS = {
    "title": Font(bold=True, size=14),
    "heading": Font(bold=True, size=11),
    "header": Font(bold=True),
    "key": Font(size=8, color="808080"),
    "warning": Font(bold=True, color="C00000"),
    "note": Font(italic=True, color="595959"),
    "good": Font(bold=True, color="006100"),
}
_HEADER_FILL = PatternFill("solid", fgColor="D9E1F2")
_HEADER_BORDER = Border(bottom=Side(style="thin"))
_WRAP = Alignment(wrap_text=True)
_INDENT = Alignment(indent=1)
_AXIS_LINE = "404040"
_GRID_LINE = "D9D9D9"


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
    ws.sheet_format.defaultRowHeight = 15
    ws.sheet_format.customHeight = True
    # only the cells written get a number format: formatting a range's blank cells would
    # create (and save) thousands of empty cells on a run sheet
    write_blocks(ws, spec.blocks, format_ranges(spec))
    for ref, text in spec.notes.items():
        note = Comment(text, "suskin")
        note.width, note.height = 320, 110
        ws[ref].comment = note
    for letter, width in spec.column_widths.items():
        ws.column_dimensions[letter].width = width
    for row, height in spec.row_heights.items():
        ws.row_dimensions[row].height = height
    if spec.freeze:
        ws.freeze_panes = spec.freeze
    for rule in spec.validations:
        ws.add_data_validation(_validation(rule))
    for scale in spec.colour_scales:
        ws.conditional_formatting.add(scale.ref, _colour_scale(scale))
    _page_setup(ws, spec)
    render_charts(ws, spec.charts)
    return ws


def _style(c, style: str, fmt: str | None) -> None:
    """Give cell ``c`` the look of block style ``style`` and the number format ``fmt``."""
    if style == "input":
        c.style = "Input"
    if style in _FONTS:
        c.font = _FONTS[style]
    if style == "header":
        c.fill, c.border = _HEADER_FILL, _HEADER_BORDER
    if style in WRAPPED:
        c.alignment = _WRAP
    elif style == "note":
        c.alignment = _INDENT
    if fmt is not None:
        c.number_format = fmt


_NUMBERS = (float, int)   # exactly these types: a bool is an int but not a number cell
_new_cell = Cell.__new__


def _number_cell(ws: Worksheet, row: int, column: int, value: float, look: StyleArray) -> Cell:
    """``Cell(ws, row, column, value, style_array=look)`` for a float or int ``value``,
    without openpyxl's per-value type dispatch (a number cell is data type "n")."""
    c = _new_cell(Cell)
    c.parent, c._style, c.row, c.column = ws, StyleArray(look), row, column
    c._value, c.data_type, c._hyperlink, c._comment = value, "n", None, None
    return c


def write_blocks(ws: Worksheet, blocks: list[Block], formats: dict | None = None) -> dict:
    """Write cell values and styles of ``blocks``; strings are always text, never formulas.

    ``formats``: column -> (first row, last row, number format) ranges (``layout.format_ranges``)
    for the cells written. A blank of an unstyled block writes no cell (nothing to show; an
    existing cell there is cleared). Returns (row, column) -> cell of the cells written.

    Every cell of one look (block style and number format) shares its style: the first is
    styled through openpyxl's cell attributes, the others are made with its style array
    (``Cell(..., style_array=...)``, as openpyxl's reader makes the cells of a loaded sheet) -
    assigning a font or format cell by cell hashes the style objects again every time.
    """
    formats = formats or {}
    written = {}
    looks = {}   # (style, number format) -> the style array of the first cell of that look
    fresh = not ws._cells
    for block in blocks:
        row0, col0 = parse_cell(block.anchor)
        style = block.style
        for dr, values in enumerate(block.rows):
            r = row0 + dr
            for dc, value in enumerate(values):
                at = (r, col0 + dc)
                if value is None and style is None:
                    if ws.max_row >= at[0] and ws.max_column >= at[1]:
                        ws.cell(*at).value = None
                    continue
                fmt = format_at(formats.get(at[1]), r)
                look = looks.get((style, fmt))
                first = fresh and at not in written
                if look is not None and first:
                    c = _number_cell(ws, r, at[1], value, look) if type(value) in _NUMBERS else \
                        Cell(ws, row=r, column=at[1], value=value, style_array=look)
                    ws._add_cell(c)
                else:
                    c = ws.cell(*at, value=value)
                    _style(c, style, fmt)
                    if first:
                        looks[(style, fmt)] = StyleArray(c._style or StyleArray())
                written[at] = c
                if isinstance(value, str) and value.startswith("="):
                    c.data_type = "s"
    return written


def _validation(rule: Validation) -> DataValidation:
    if rule.kind == "list" and rule.source:
        dv = DataValidation(type="list", formula1=rule.source_formula)
    elif rule.kind == "list":
        dv = DataValidation(type="list", formula1='"' + ",".join(rule.choices) + '"')
    elif rule.custom_formula:
        dv = DataValidation(type="custom", formula1=rule.custom_formula)
    else:
        lo, hi = rule.minimum, rule.maximum
        if lo is not None and hi is not None:
            dv = DataValidation(type=rule.kind, operator="between", formula1=f"{lo:.15g}",
                                formula2=f"{hi:.15g}")
        elif lo is not None:
            dv = DataValidation(type=rule.kind, operator="greaterThanOrEqual", formula1=f"{lo:.15g}")
        else:
            dv = DataValidation(type=rule.kind, operator="lessThanOrEqual", formula1=f"{hi:.15g}")
    dv.allow_blank = True
    dv.showErrorMessage = dv.showInputMessage = True
    dv.errorStyle = "stop"
    dv.promptTitle, dv.prompt = rule.title[:32], rule.prompt[:255]
    dv.errorTitle, dv.error = rule.title[:32], rule.error[:255]
    dv.add(rule.ref)
    return dv


def _colour_scale(scale: ColourScale) -> ColorScaleRule:
    return ColorScaleRule(start_type="num", start_value=scale.low, start_color=scale.low_colour,
                          mid_type="num", mid_value=scale.mid, mid_color=scale.mid_colour,
                          end_type="num", end_value=scale.high, end_color=scale.high_colour)


def _page_setup(ws: Worksheet, spec: SheetSpec) -> None:
    if not spec.print_areas:
        return
    ws.print_area = spec.print_areas
    if spec.print_title_columns:
        ws.print_title_cols = spec.print_title_columns
    ws.page_setup.orientation = "landscape"
    ws.page_setup.fitToWidth, ws.page_setup.fitToHeight = spec.fit_pages
    ws.sheet_properties.pageSetUpPr.fitToPage = True
    ws.print_options.horizontalCentered = True
    ws.page_margins.left = ws.page_margins.right = 0.5
    ws.page_margins.top = ws.page_margins.bottom = 0.6


def _title(text: str, size: int = 11) -> Title:
    """A chart or axis title: the first line bold at ``size`` pt, further lines 9 pt."""
    paragraphs = []
    for i, line in enumerate(text.split("\n")):
        props, paragraph = _title_style(size if i == 0 else 9, i == 0)
        paragraphs.append(Paragraph(pPr=paragraph, r=[RegularTextRun(rPr=props, t=line)]))
    return Title(tx=Text(rich=RichText(p=paragraphs)), overlay=False)


# The style parts every chart has alike are made once and shared by all of them (openpyxl
# only reads them when it writes a chart): building ~50 such objects for each of a run
# sheet's ten charts was a fifth of a click's chart time.
@cache
def _title_style(size: int, bold: bool) -> tuple[CharacterProperties, ParagraphProperties]:
    """A title line's text properties (``size`` pt) and its paragraph's."""
    props = CharacterProperties(sz=size * 100, b=bold)
    return props, ParagraphProperties(defRPr=props)


@cache
def _label_text() -> RichText:
    """The axis labels' text: 8 pt."""
    text = CharacterProperties(sz=800)
    return RichText(p=[Paragraph(pPr=ParagraphProperties(defRPr=text), endParaRPr=text)])


@cache
def _gridlines() -> ChartLines:
    return ChartLines(spPr=GraphicalProperties(ln=LineProperties(solidFill=_GRID_LINE)))


@cache
def _design_line() -> GraphicalProperties:
    """The y axis drawn at the design position: a dark 1.25 pt line."""
    return GraphicalProperties(ln=LineProperties(solidFill=_AXIS_LINE, w=15875))


def _axis(axis, spec: AxisSpec, title_size: int = 9) -> None:
    axis.title = _title(spec.title, title_size)
    axis.delete = False
    axis.numFmt = NumFmt(formatCode=spec.number_format, sourceLinked=False)
    axis.majorGridlines = _gridlines()
    axis.tickLblPos = "low"
    if spec.lo is not None:
        axis.scaling.min, axis.scaling.max = spec.lo, spec.hi
        axis.majorUnit = spec.major
    axis.txPr = _label_text()


def render_charts(ws: Worksheet, charts: list[ChartSpec]) -> None:
    """Add every chart of ``charts`` to ``ws``."""
    for spec in charts:
        chart = ScatterChart()
        chart.title = _title(spec.title)
        chart.style = 2
        _axis(chart.x_axis, spec.x)
        _axis(chart.y_axis, spec.y)
        chart.x_axis.axPos, chart.y_axis.axPos = "b", "l"
        chart.x_axis.crosses = "min"           # the x axis at the bottom of the plot
        if spec.design_x is not None:          # the y axis at the design position
            chart.y_axis.crossesAt = spec.design_x
            chart.y_axis.spPr = _design_line()
        else:
            chart.y_axis.crosses = "min"
        if not spec.show_legend:
            chart.legend = None
        else:
            chart.legend.position = "b"
        for s in spec.series:
            series = Series(s.y_formula, xvalues=s.x_formula, title=s.name)
            series.marker.symbol = "none"
            series.smooth = False
            series.graphicalProperties.line.width = 19050  # 1.5 pt in EMU
            if s.dashed:
                series.graphicalProperties.line.dashStyle = "dash"
            chart.series.append(series)
        (r0, c0), (r1, c1) = parse_cell(spec.anchor), parse_cell(spec.end)
        chart.anchor = TwoCellAnchor(editAs="twoCell", _from=AnchorMarker(col=c0 - 1, row=r0 - 1),
                                     to=AnchorMarker(col=c1 - 1, row=r1 - 1))
        ws.add_chart(chart)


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
