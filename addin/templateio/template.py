"""Read hardpoints from a CEVT template (or any sheet with a hardpoint table) by code.

The CEVT layout is sheet ``HP list Front MacP Current``, table ``B30:G51``: a header row,
then one row per hardpoint with B name, C code (``hp7``), D comment, E X, F Y, G Z in mm,
CEVT design axes (X rearward, Y right, Z up). Rows are found by their code, not by their
position: the code column is the column holding most ``hp<n>`` codes, the coordinate
columns are found from the header row above the first code (cells ``X``, ``Y``, ``Z``,
optionally followed by a unit such as ``X [mm]``); name and comment are the columns left
and right of the code. So inserted or moved rows, and a table moved as a whole, still read.

Which sheet (:func:`choose_sheet`): the one asked for by name; else the first of the
preferred names present (the tool passes Input's ``template_sheet`` setting); else
``HP list Front MacP Current`` (the thesis's template); else the one other known sheet
``HP list <Front|Rear> <MacP|DW> Current`` (``HP list Front DW Current``, ``HP list Rear
DW Current`` for a double wishbone); several of those: refused, naming them.

The suspension type of the table (:func:`read_table`): stated on the sheet (a
``suspension`` key, below), else the known sheet's, else the type whose required codes
the table holds (``engine.mechanisms``: each type's ``REQUIRED_CODES`` - the one list of
them); its required codes must be there. A sheet may also state the design's other
options and the vehicle's settings as rows *label | value | unit | key* (the Input
sheet's order), found by the key cell, e.g. ``Damper lower end on | knuckle | - |
damper_on`` or ``Wheelbase | 2800 | mm | wheelbase_mm``: the keys are the design JSON's
``suspension``, ``axle``, ``steered`` and the types' options, and every engine setting
(``engine.Settings``). :attr:`HardpointTable.stated` holds them as found (checked when
Read puts them on Input).
"""

from __future__ import annotations

import re
import zipfile
from collections import Counter
from dataclasses import field, fields, replace
from pathlib import Path
from xml.etree.ElementTree import ParseError

from engine.design import AXLES
from engine.errors import DesignError, finite_number, quoted
from engine.mechanisms import DEFAULT, MECHANISMS, types_with
from engine.records import record
from engine.settings import Settings

from addin.errors import WorkbookError
from addin.sheets import suspension as types
from addin.sheets.spec import Value, cell, column_letter
from addin.sheets.tables import Grid

TEMPLATE_SHEET = types.template_sheet(DEFAULT, "front")    # "HP list Front MacP Current"
#: The CEVT-style hardpoint sheets the tool knows -> (suspension type, axle).
TEMPLATE_SHEETS = {types.template_sheet(s, a): (s, a) for s in MECHANISMS for a in AXLES}
#: Keys a template sheet may state (rows label | value | unit | key): the design's type
#: and options, then every engine setting.
DESIGN_KEYS = ("suspension", "axle", "steered",
               *dict.fromkeys(n for m in MECHANISMS.values() for n in m.OPTION_NAMES))
TEMPLATE_KEYS = DESIGN_KEYS + tuple(f.name for f in fields(Settings))

_CODE_RE = re.compile(r"^\s*hp\d+\s*$", re.IGNORECASE)
_AXIS_RE = re.compile(r"^\s*([xyz])(\s*\[.*\])?\s*$", re.IGNORECASE)


def is_code(value: Value) -> bool:
    """Whether a cell holds a hardpoint code (``hp7``, blanks around it and any case)."""
    return isinstance(value, str) and bool(_CODE_RE.match(value))


def axis_columns(values: list[Value], start: int = 1) -> dict[str, int]:
    """The header cells of a row naming an axis: "X" / "Y" / "Z" -> the column of the first
    cell saying it (``X``, ``x [mm]``, ...), counted from ``start``."""
    found: dict[str, int] = {}
    for c, v in enumerate(values, start=start):
        match = _AXIS_RE.match(v) if isinstance(v, str) else None
        if match:
            found.setdefault(match.group(1).upper(), c)
    return found


@record(frozen=True)
class HardpointRow:
    """One row of a hardpoint table: coordinates in mm in the table's frame."""

    name: str
    code: str
    comment: str
    xyz: tuple[float, float, float]
    row: int


@record(frozen=True)
class HardpointTable:
    """A hardpoint table found on ``sheet``: its header row, columns and rows in order."""

    sheet: str
    header_row: int
    code_col: int
    xyz_cols: tuple[int, int, int]
    rows: list[HardpointRow]
    #: the suspension type (engine.mechanisms) and, when the sheet's name says, the axle
    suspension: str = DEFAULT
    axle: str | None = None
    #: what the sheet states by key: key -> (value, "sheet!C7")
    stated: dict[str, tuple[Value, str]] = field(default_factory=dict)

    def points(self) -> dict[str, list[float]]:
        """code -> [x, y, z], in the table's frame."""
        return {r.code: list(r.xyz) for r in self.rows}


def _at(grid: Grid, row: int, col: int) -> Value:
    if 1 <= row <= len(grid) and 1 <= col <= len(grid[row - 1]):
        return grid[row - 1][col - 1]
    return None


def _text(value: Value) -> str:
    return "" if value is None else str(value).strip()


def number(value: Value, where: str) -> float:
    """A cell value as a finite float by the engine's number rule
    (``engine.errors.finite_number``); ``where`` names the cell for the error message."""
    if value is None or isinstance(value, str) and not value.strip():
        raise WorkbookError(f"{where}: the cell is empty, a number is needed")
    try:
        return finite_number(value, f"{where}:")
    except DesignError as exc:
        raise WorkbookError(str(exc)) from None


#: Longest text an Excel cell holds.
CELL_TEXT_MAX = 32767
#: Characters XML 1.0 (and so a workbook cell) cannot hold: control characters other
#: than tab, line feed and carriage return, lone surrogates, U+FFFE and U+FFFF.
_NOT_IN_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def cell_text(text: str, what: str) -> str:
    """``text`` if a workbook cell can hold it; else WorkbookError naming ``what`` and
    the first character it cannot hold (refused, not stripped: nothing is written)."""
    bad = _NOT_IN_XML.search(text)
    if bad:
        kind = "a control character" if bad.group() < " " else "not a character a workbook can store"
        raise WorkbookError(f"{what}: character U+{ord(bad.group()):04X} at position "
                            f"{bad.start() + 1} is {kind}; remove it")
    if len(text) > CELL_TEXT_MAX:
        raise WorkbookError(f"{what}: {len(text)} characters, a cell holds at most {CELL_TEXT_MAX}")
    return text


def hardpoints_from_grid(grid: Grid, sheet: str, required: tuple[str, ...] = ()) -> HardpointTable:
    """Find the hardpoint table in a sheet's cells (``grid[0][0]`` is A1) and read it.

    Raises WorkbookError naming the sheet, cell and code for a missing or duplicated
    code, a missing X/Y/Z header, or a coordinate that is empty or not a number.
    """
    codes = [(r, c) for r, values in enumerate(grid, start=1)
             for c, v in enumerate(values, start=1) if is_code(v)]
    if not codes:
        raise WorkbookError(f"{sheet}: no hardpoint codes (hp3, hp7, ...) found on the sheet")
    code_col = Counter(c for _, c in codes).most_common(1)[0][0]
    code_rows = sorted(r for r, c in codes if c == code_col)
    header_row, xyz_cols = _find_header(grid, code_rows[0], sheet)
    rows: list[HardpointRow] = []
    seen: dict[str, int] = {}
    for r in code_rows:
        code = _text(_at(grid, r, code_col)).lower()
        if code in seen:
            raise WorkbookError(f"{sheet}!{cell(r, code_col)}: hardpoint code {code} appears "
                                f"twice (also {cell(seen[code], code_col)})")
        seen[code] = r
        xyz = tuple(number(_at(grid, r, c), f"{sheet}!{cell(r, c)} ({code} {axis})")
                    for c, axis in zip(xyz_cols, "XYZ"))
        rows.append(HardpointRow(_text(_at(grid, r, code_col - 1)), code,
                                 _text(_at(grid, r, code_col + 1)), xyz, r))
    missing = [c for c in required if c not in seen]
    if missing:
        raise WorkbookError(f"{sheet}: hardpoint {', '.join(missing)} not found "
                            f"(codes are read from column {column_letter(code_col)})")
    return HardpointTable(sheet, header_row, code_col, xyz_cols, rows)


def _find_header(grid: Grid, first_code_row: int, sheet: str) -> tuple[int, tuple[int, int, int]]:
    """The nearest row above the first code with X, Y and Z header cells."""
    for r in range(first_code_row - 1, 0, -1):
        found = axis_columns(grid[r - 1])
        if len(found) == 3:
            return r, (found["X"], found["Y"], found["Z"])
    raise WorkbookError(f"{sheet}: no header row with X, Y and Z above the first hardpoint "
                        f"code (row {first_code_row})")


def sheet_grid(ws) -> Grid:
    """All values of an openpyxl worksheet from A1 to its last used row and column, as a
    list of rows (what ``ws.iter_rows(min_row=1, min_col=1, values_only=True)`` gives,
    without that making an empty cell object for every blank position it passes; a
    read-only sheet, which streams its rows, is read that way)."""
    if not hasattr(ws, "_cells"):
        return [list(r) for r in ws.iter_rows(min_row=1, min_col=1, values_only=True)]
    width = ws.max_column   # each is a pass over the cells: once
    grid = [[None] * width for _ in range(ws.max_row)]
    for (row, column), cell in ws._cells.items():
        grid[row - 1][column - 1] = cell.value
    return grid


def not_readable(path: Path, exc: BaseException, sheet: str | None = None) -> WorkbookError:
    """The one error for a file openpyxl cannot read, whatever broke inside it:
    ``"<path>: not a readable workbook: <what>"`` (damaged XML, a missing part, a cell
    value that is not what its type says, a shared-string index past the table, ...)."""
    if isinstance(exc, zipfile.BadZipFile):
        what = f"not a zip package ({exc})"
    elif isinstance(exc, KeyError):
        what = f"a part is missing ({exc.args[0] if exc.args else exc})"
    elif isinstance(exc, ParseError):
        what = f"damaged XML ({exc})"
    elif type(exc).__name__ == "InvalidFileException":
        what = str(exc)
    else:
        what = f"damaged content ({type(exc).__name__}: {exc})"
    what = " ".join(what.split())
    if len(what) > 160:
        what = what[:160] + "..."
    where = f" in sheet '{sheet}'" if sheet else ""
    return WorkbookError(f"{path}: not a readable workbook: {what}{where}")


def open_workbook_values(path: Path, source=None):
    """An openpyxl workbook of cached values (formulas give their last result).

    ``source``: a file object to read instead of ``path`` (``path`` then only names it).
    """
    import openpyxl

    path = Path(path)
    if source is None and not path.is_file():
        raise WorkbookError(f"{path}: file not found")
    try:
        return openpyxl.load_workbook(path if source is None else source,
                                      data_only=True, read_only=True)
    except OSError as exc:
        raise WorkbookError(f"{path}: cannot open the file ({exc.strerror or exc})") from None
    except Exception as exc:  # openpyxl raises whatever the damaged part makes it raise
        raise not_readable(path, exc) from None


def find_sheet_name(names: list[str], wanted: str, path: Path) -> str:
    """The sheet called ``wanted``, ignoring case and blanks around either name (so read
    and export find the same sheet)."""
    for name in names:
        if name.strip().casefold() == wanted.strip().casefold():
            return name
    raise WorkbookError(f"{path}: sheet '{wanted}' not found (sheets: "
                        f"{', '.join(repr(n) if n != n.strip() else n for n in names)})")


def choose_sheet(names: list[str], path: Path, sheet: str | None = None,
                 prefer: tuple[str | None, ...] = ()) -> str:
    """The hardpoint sheet of a workbook with sheets ``names`` (rule: the module doc).

    ``sheet``: this one or an error; ``prefer``: names taken first when present (blank
    ones skipped)."""
    if sheet:
        return find_sheet_name(names, sheet, path)
    present = {n.strip().casefold(): n for n in reversed(names)}
    for wanted in (*prefer, TEMPLATE_SHEET):
        if wanted and wanted.strip().casefold() in present:
            return present[wanted.strip().casefold()]
    known = [present[k.casefold()] for k in TEMPLATE_SHEETS if k.casefold() in present]
    if len(known) == 1:
        return known[0]
    if known:
        raise WorkbookError(f"{path}: {len(known)} hardpoint sheets ({', '.join(map(repr, known))}): "
                            "say which one - suskin: --sheet NAME; tool workbook: type it into "
                            "Input's setting template_sheet")
    shown = ", ".join(repr(n) if n != n.strip() else n for n in names)
    raise WorkbookError(f"{path}: sheet '{TEMPLATE_SHEET}' not found (sheets: {shown}); the tool "
                        f"reads {', '.join(repr(k) for k in TEMPLATE_SHEETS)} or the sheet named "
                        "by --sheet or Input's template_sheet")


def stated_values(grid: Grid, sheet: str) -> dict[str, tuple[Value, str]]:
    """key -> (value, "sheet!C7") of every row *label | value | unit | key* on the sheet
    whose key is one of TEMPLATE_KEYS; a key stated twice is refused."""
    found: dict[str, tuple[Value, str]] = {}
    keys = set(TEMPLATE_KEYS)
    for r, values in enumerate(grid, start=1):
        for c, v in enumerate(values, start=1):
            if not (isinstance(v, str) and v.strip() in keys and c > 2):
                continue
            key = v.strip()
            if key in found:
                raise WorkbookError(f"{sheet}!{cell(r, c)}: key {key} appears twice "
                                    f"(value also in {found[key][1]})")
            found[key] = (_at(grid, r, c - 2), f"{sheet}!{cell(r, c - 2)}")
    return found


def _suspension_of(grid: Grid, sheet: str, stated: dict[str, tuple[Value, str]]) -> tuple[str, str | None]:
    """(suspension type, axle or None) of a sheet: stated, else the known sheet's, else the
    type whose required codes are all on the sheet (the default type when none or both)."""
    known = {k.casefold(): v for k, v in TEMPLATE_SHEETS.items()}.get(sheet.strip().casefold())
    axle = known[1] if known else None
    if "suspension" in stated:
        value, where = stated["suspension"]
        word = _text(value).lower()
        if word not in MECHANISMS:
            raise WorkbookError(f"{where} (suspension): {quoted(value)} is not one of {', '.join(MECHANISMS)}")
        return word, axle
    if known:
        return known
    fits = types_with(v.strip().lower() for row in grid for v in row if is_code(v))
    return (fits[0] if len(fits) == 1 else DEFAULT), axle


def read_table(grid: Grid, sheet: str) -> HardpointTable:
    """The hardpoint table of a template sheet with its suspension type and stated values;
    the type's required codes (``engine.mechanisms``) must be in it."""
    stated = stated_values(grid, sheet)
    suspension, axle = _suspension_of(grid, sheet, stated)
    table = hardpoints_from_grid(grid, sheet, MECHANISMS[suspension].REQUIRED_CODES)
    return replace(table, suspension=suspension, axle=axle, stated=stated)


def read_template(path: Path, sheet: str | None = None, source=None,
                  prefer: tuple[str | None, ...] = ()) -> HardpointTable:
    """The hardpoint table of a CEVT template file (coordinates in the CEVT frame).

    ``sheet``: read this sheet (else it is found by :func:`choose_sheet`, ``prefer``
    first); ``source``: a file object to read instead of ``path`` (used to check a file
    written under a temporary name).
    """
    wb = open_workbook_values(path, source)
    try:
        name = choose_sheet(wb.sheetnames, path, sheet, prefer)
        try:
            grid = sheet_grid(wb[name])
        except Exception as exc:  # read-only mode parses the sheet only now
            raise not_readable(path, exc, name) from None
        try:
            return read_table(grid, name)
        except WorkbookError as exc:
            raise WorkbookError(f"{path}: {exc}") from None
    finally:
        wb.close()
