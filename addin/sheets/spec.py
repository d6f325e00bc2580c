"""Renderer-neutral sheet layouts: the one description of every sheet and chart.

Every sheet the tool writes (Cover, Input, run sheets, the two figure sheets) is first
built as a :class:`SheetSpec` by a pure function (``addin.sheets.toolbook``, ``addin.sheets.runsheet``,
``addin.sheets.figures``), then drawn by a renderer:

* ``addin.sheets.render_openpyxl`` writes a spec into an openpyxl workbook (headless, CI);
* the Excel side (xlwings, another module) draws the same spec into live Excel.

A spec holds only plain data, so any renderer can draw it without knowing the domain:

* cell references are A1 strings without sheet or ``$`` (``"B7"``, ``"B40:B90"``);
* cell values are ``str``, ``int``, ``float``, ``bool`` or ``None`` (blank). A spec never
  holds formulas: a string that starts with ``=`` is text and a renderer must write it
  as text (openpyxl: data_type ``"s"``; Excel: a leading apostrophe);
* sizes of charts are centimetres; column widths are Excel character widths;
* ``Block.style`` is one name of :data:`STYLES`; how a style looks is up to the renderer.

Conventions a renderer must follow:

* every chart is an XY scatter chart drawn with straight lines and no markers, one line
  per :class:`SeriesSpec`; x values from ``x_ref``, y values from ``y_ref``, both on
  ``SeriesSpec.sheet``; the series' legend entry is ``SeriesSpec.name``;
* axis titles are ``ChartSpec.x_title`` / ``ChartSpec.y_title`` (they carry the unit,
  e.g. ``"Camber angle [deg]"``); the legend is shown when ``ChartSpec.show_legend``
  (below the plot); axes cross at the lower-left corner (negative travel must not put
  the axis into the middle), axis numbers in the General format;
* ``ChartSpec.anchor`` is the cell under the chart's top-left corner;
* ``ButtonSpec`` describes a form button of the Excel tool workbook (label, anchor and
  the headless command it stands for, see ``addin.commands``); a headless renderer
  leaves buttons out, since a file without VBA cannot run them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

Value = str | int | float | bool | None

#: Cell styles a :class:`Block` may ask for.
#: ``title``: sheet title (large, bold); ``heading``: section heading (bold);
#: ``header``: table header row (bold, shaded, bottom border); ``body``: plain;
#: ``key``: machine key row of a data table (small, grey) - read back by the tool, so
#: users should leave it alone; ``warning``: text that must stand out (bold, red).
STYLES = ("title", "heading", "header", "body", "key", "warning")


@dataclass(frozen=True)
class Block:
    """A rectangle of cell values whose top-left cell is ``anchor``.

    ``rows`` is a list of rows, each a list of values; rows may differ in length.
    """

    anchor: str
    rows: list[list[Value]]
    style: str = "body"

    def __post_init__(self) -> None:
        if self.style not in STYLES:
            raise ValueError(f"unknown block style {self.style!r}; expected one of {STYLES}")
        parse_cell(self.anchor)


@dataclass(frozen=True)
class SeriesSpec:
    """One line of a chart: y over x, both ranges on ``sheet`` (A1 ranges, one column)."""

    name: str
    sheet: str
    x_ref: str
    y_ref: str

    @property
    def x_formula(self) -> str:
        """Absolute reference with sheet, as Excel writes it: ``'Sheet'!$B$40:$B$90``."""
        return absolute_ref(self.sheet, self.x_ref)

    @property
    def y_formula(self) -> str:
        """Absolute reference with sheet for the y values."""
        return absolute_ref(self.sheet, self.y_ref)


@dataclass(frozen=True)
class ChartSpec:
    """A native XY scatter chart with titled axes (titles carry the units)."""

    title: str
    x_title: str
    y_title: str
    anchor: str
    series: list[SeriesSpec]
    width_cm: float = 13.0
    height_cm: float = 8.0
    show_legend: bool = True


@dataclass(frozen=True)
class ButtonSpec:
    """A form button of the Excel tool workbook running the headless command ``command``."""

    label: str
    command: str
    anchor: str


@dataclass
class SheetSpec:
    """Everything one sheet shows, in drawing order: blocks, formats, notes, charts.

    ``number_formats`` maps A1 ranges to Excel number formats (``"0.000"``);
    ``notes`` maps cells to the text of a cell note (comment);
    ``column_widths`` maps column letters to widths in Excel character units;
    ``print_area`` (A1 range or None) is printed fitted onto one landscape page.
    """

    name: str
    blocks: list[Block] = field(default_factory=list)
    number_formats: dict[str, str] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    column_widths: dict[str, float] = field(default_factory=dict)
    charts: list[ChartSpec] = field(default_factory=list)
    buttons: list[ButtonSpec] = field(default_factory=list)
    print_area: str | None = None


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
