"""Renderer-neutral sheet layouts: the one description of every sheet and chart.

Every sheet the tool writes (Cover, Input, run sheets, the figure sheets) is first
built as a :class:`SheetSpec` by a pure function (``addin.sheets.toolbook``, ``addin.sheets.runsheet``,
``addin.sheets.figures``), then drawn by a renderer:

* ``addin.sheets.render_openpyxl`` writes a spec into an openpyxl workbook (headless, CI);
* ``addin.excel.render`` (xlwings) draws the same spec into live Excel.

A spec holds only plain data, so any renderer can draw it without knowing the domain:

* cell references are A1 strings without sheet or ``$`` (``"B7"``, ``"B40:B90"``);
* cell values are ``str``, ``int``, ``float``, ``bool`` or ``None`` (blank). A spec never
  holds formulas: a string that starts with ``=`` is text and a renderer must write it
  as text (openpyxl: data_type ``"s"``; Excel: a leading apostrophe);
* column widths are Excel character widths, row heights points;
* ``Block.style`` is one name of :data:`STYLES`; how a style looks is up to the renderer.

Conventions a renderer must follow:

* every chart is an XY scatter chart drawn with straight lines and no markers, one line
  per :class:`SeriesSpec` (dashed when ``SeriesSpec.dashed``); x values from ``x_ref``,
  y values from ``y_ref``, both on ``SeriesSpec.sheet``; the legend entry is
  ``SeriesSpec.name``; the legend is shown (below the plot) when ``ChartSpec.show_legend``;
* each axis (:class:`AxisSpec`) has its title (with the unit, e.g. ``"Camber [deg]"``),
  and, when given, exact limits, major unit and label number format; a value axis
  without limits is scaled by the application. Vertical and horizontal major gridlines
  are drawn. The x axis sits at the bottom of the plot; the y axis crosses the x axis
  at ``ChartSpec.design_x`` (the design position, drawn as a dark line) when given,
  else at the left edge; axis labels stay at the bottom and left edges;
* a chart covers the cells from ``ChartSpec.anchor`` (its top-left cell) up to the
  top-left corner of ``ChartSpec.end`` and moves and sizes with them;
* ``SheetSpec.row_heights`` are points; ``header`` and ``wrap`` cells wrap their text;
* ``SheetSpec.freeze``: the top-left cell of the scrolling pane (rows above and columns
  left of it stay in view);
* ``SheetSpec.print_areas`` print landscape, each area on its own page(s), the whole
  sheet scaled to ``SheetSpec.fit_pages`` (pages wide, pages tall) per area;
* ``SheetSpec.validations``: data validation of cells (:class:`Validation`);
* ``SheetSpec.colour_scales``: conditional formatting of cells by a three-colour scale
  (:class:`ColourScale`), drawn by the application from the cell values;
* ``SheetSpec.print_title_columns``: columns (``"A:D"``) repeated at the left of every
  printed page that does not hold them already;
* ``ButtonSpec`` describes a form button of the Excel tool workbook (label, anchor, a
  pixel offset right of the anchor's left edge, and the headless command it stands for,
  see ``addin.commands``); a headless renderer leaves buttons out, since a file without
  VBA cannot run them.
"""

from __future__ import annotations

import re
from dataclasses import field

from engine.records import record

Value = str | int | float | bool | None

#: Cell styles a :class:`Block` may ask for.
#: ``title``: sheet title (large, bold); ``heading``: section heading (bold);
#: ``header``: table header row (bold, shaded, bottom border, wrapped); ``body``: plain;
#: ``key``: machine key row of a data table (small, grey) - read back by the tool, so
#: users should leave it alone; ``warning``: text that must stand out (bold, red);
#: ``input``: a cell the user edits (Excel's built-in "Input" style); ``wrap``: plain
#: text wrapped in its cell; ``note``: explanation (italic, grey, indented by one
#: level); ``good``: a passed
#: check (bold, green).
STYLES = ("title", "heading", "header", "body", "key", "warning", "input", "wrap", "note", "good")
#: Styles whose text wraps inside the cell.
WRAPPED = ("header", "wrap")


@record(frozen=True)
class Block:
    """A rectangle of cell values whose top-left cell is ``anchor``.

    ``rows`` is a list of rows, each a list of values; rows may differ in length.
    ``fit``: its cells set the widths of their columns (``addin.sheets.layout.fit``);
    False for text that may run on over empty cells to its right (titles, notes).
    """

    anchor: str
    rows: list[list[Value]]
    style: str = "body"
    fit: bool = True

    def __post_init__(self) -> None:
        if self.style not in STYLES:
            raise ValueError(f"unknown block style {self.style!r}; expected one of {STYLES}")
        parse_cell(self.anchor)

    @property
    def wraps(self) -> bool:
        return self.style in WRAPPED


@record(frozen=True)
class SeriesSpec:
    """One line of a chart: y over x, both ranges on ``sheet`` (A1 ranges, one column)."""

    name: str
    sheet: str
    x_ref: str
    y_ref: str
    dashed: bool = False

    @property
    def x_formula(self) -> str:
        """Absolute reference with sheet, as Excel writes it: ``'Sheet'!$B$40:$B$90``."""
        return absolute_ref(self.sheet, self.x_ref)

    @property
    def y_formula(self) -> str:
        """Absolute reference with sheet for the y values."""
        return absolute_ref(self.sheet, self.y_ref)


@record(frozen=True)
class AxisSpec:
    """A chart axis: title (with unit); limits, major unit and label format, or None
    for the application's own scaling."""

    title: str
    lo: float | None = None
    hi: float | None = None
    major: float | None = None
    number_format: str = "General"


@record(frozen=True)
class ChartSpec:
    """A native XY scatter chart over the cells ``anchor`` .. (top-left of) ``end``."""

    title: str
    x: AxisSpec
    y: AxisSpec
    anchor: str
    end: str
    series: list[SeriesSpec]
    show_legend: bool = True
    design_x: float | None = None


@record(frozen=True)
class ButtonSpec:
    """A form button of the Excel tool workbook running the headless command ``command``;
    its left edge is ``dx_px`` pixels right of the left edge of the cell ``anchor``."""

    label: str
    command: str
    anchor: str
    dx_px: int = 0


@record(frozen=True)
class Validation:
    """Data validation of the cells ``ref``: ``kind`` "list" (one of ``choices``, or of
    the values in the cells ``source``, an A1 range on the same sheet), "decimal" or
    "whole" (between ``minimum`` and ``maximum``, either may be None; an end excluded
    where ``minimum_open`` / ``maximum_open``); ``prompt`` is shown when the cell is
    selected, ``error`` when a value is refused."""

    ref: str
    kind: str
    choices: tuple[str, ...] = ()
    minimum: float | None = None
    maximum: float | None = None
    title: str = ""
    prompt: str = ""
    error: str = ""
    source: str = ""
    minimum_open: bool = False
    maximum_open: bool = False

    def __post_init__(self) -> None:
        if self.kind not in ("list", "decimal", "whole"):
            raise ValueError(f"unknown validation kind {self.kind!r}")
        if self.kind == "list" and not (self.choices or self.source):
            raise ValueError("a list validation needs choices or a source range")

    @property
    def custom_formula(self) -> str | None:
        """The rule as an Excel formula on the first cell of ``ref`` when an excluded end
        makes it one the decimal / whole operators cannot state
        (``AND(ISNUMBER(B24),B24>0,B24<=15)``), else None."""
        if not (self.minimum_open and self.minimum is not None or self.maximum_open and self.maximum is not None):
            return None
        at = self.ref.split(":")[0].replace("$", "")
        terms = [f"ISNUMBER({at})"] + ([f"INT({at})={at}"] if self.kind == "whole" else [])
        for end, low, open_ in ((self.minimum, True, self.minimum_open), (self.maximum, False, self.maximum_open)):
            if end is not None:
                terms.append(f"{at}{'>' if low else '<'}{'' if open_ else '='}{end:.15g}")
        return f"AND({','.join(terms)})"

    @property
    def source_formula(self) -> str:
        """The source range as an absolute reference without sheet: ``$H$8:$H$60``."""
        return ":".join(f"${column_letter(c)}${r}" for r, c in map(parse_cell, self.source.split(":")))


@record(frozen=True)
class ColourScale:
    """Conditional formatting of the cells ``ref`` by a three-colour scale: a cell
    holding ``low`` is filled ``low_colour``, ``mid`` ``mid_colour``, ``high``
    ``high_colour`` (RGB hex); between them the colours blend, beyond the ends they
    stay. Cells that are blank or text are not coloured."""

    ref: str
    low: float
    mid: float
    high: float
    low_colour: str = "5B9BD5"
    mid_colour: str = "FFFFFF"
    high_colour: str = "F8696B"

    def __post_init__(self) -> None:
        if not self.low < self.mid < self.high:
            raise ValueError(f"a colour scale needs low < mid < high, got {self.low}, {self.mid}, {self.high}")


@record
class SheetSpec:
    """Everything one sheet shows, in drawing order: blocks, formats, notes, charts.

    ``number_formats`` maps A1 ranges to Excel number formats (``"0.000"``);
    ``notes`` maps cells to the text of a cell note (comment);
    ``column_widths`` maps column letters to widths in Excel character units;
    ``row_heights`` maps 1-based rows to heights in points;
    ``freeze``: top-left cell of the scrolling pane, or None;
    ``print_areas``: A1 ranges printed landscape, each on its own page(s), scaled to
    ``fit_pages`` = (pages wide, pages tall);
    ``validations``: data validation rules; ``colour_scales``: conditional formatting;
    ``print_title_columns``: columns repeated on every printed page (``"A:D"``) or None.
    """

    name: str
    blocks: list[Block] = field(default_factory=list)
    number_formats: dict[str, str] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    column_widths: dict[str, float] = field(default_factory=dict)
    charts: list[ChartSpec] = field(default_factory=list)
    buttons: list[ButtonSpec] = field(default_factory=list)
    print_areas: list[str] = field(default_factory=list)
    row_heights: dict[int, float] = field(default_factory=dict)
    freeze: str | None = None
    fit_pages: tuple[int, int] = (1, 1)
    validations: list[Validation] = field(default_factory=list)
    colour_scales: list[ColourScale] = field(default_factory=list)
    print_title_columns: str | None = None


# --- A1 helpers (1-based rows and columns) -------------------------------------------

_CELL_RE = re.compile(r"^([A-Z]{1,3})([1-9][0-9]*)$")


def column_letter(col: int) -> str:
    """1 -> "A", 27 -> "AA"."""
    if col < 1:
        raise ValueError(f"column index must be >= 1, got {col}")
    letters = ""
    while col:
        col, rem = divmod(col - 1, 26)
        letters = chr(65 + rem) + letters
    return letters


def column_index(letters: str) -> int:
    """"A" -> 1, "AA" -> 27."""
    index = 0
    for ch in letters:
        index = index * 26 + (ord(ch) - 64)
    return index


def parse_cell(ref: str) -> tuple[int, int]:
    """"B7" -> (row 7, column 2)."""
    match = _CELL_RE.match(ref)
    if not match:
        raise ValueError(f"not an A1 cell reference: {ref!r}")
    return int(match.group(2)), column_index(match.group(1))


def cell(row: int, col: int) -> str:
    """(7, 2) -> "B7"."""
    if row < 1:
        raise ValueError(f"row index must be >= 1, got {row}")
    return f"{column_letter(col)}{row}"


def column_range(col: int, first_row: int, last_row: int) -> str:
    """(2, 40, 90) -> "B40:B90"."""
    return f"{cell(first_row, col)}:{cell(last_row, col)}"


def absolute_ref(sheet: str, ref: str) -> str:
    """("13 05 01 v", "B40:B90") -> "'13 05 01 v'!$B$40:$B$90"."""
    parts = []
    for part in ref.split(":"):
        row, col = parse_cell(part)
        parts.append(f"${column_letter(col)}${row}")
    quoted = sheet.replace("'", "''")
    return f"'{quoted}'!" + ":".join(parts)
