"""Read hardpoints from a CEVT template (or any sheet with a hardpoint table) by code.

The CEVT layout is sheet ``HP list Front MacP Current``, table ``B30:G51``: a header row,
then one row per hardpoint with B name, C code (``hp7``), D comment, E X, F Y, G Z in mm,
CEVT design axes (X rearward, Y right, Z up). Rows are found by their code, not by their
position: the code column is the column holding most ``hp<n>`` codes, the coordinate
columns are found from the header row above the first code (cells ``X``, ``Y``, ``Z``,
optionally followed by a unit such as ``X [mm]``); name and comment are the columns left
and right of the code. So inserted or moved rows, and a table moved as a whole, still read.
"""

from __future__ import annotations

import re
import zipfile
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import ParseError

from engine.errors import DesignError, finite_number

from addin.errors import WorkbookError
from addin.sheets.spec import Value, cell, column_letter
from addin.sheets.tables import Grid

TEMPLATE_SHEET = "HP list Front MacP Current"

#: Codes the engine needs; every other row is carried through (spring seats, ...).
REQUIRED_CODES = ("hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp44")

_CODE_RE = re.compile(r"^\s*hp\d+\s*$", re.IGNORECASE)
_AXIS_RE = re.compile(r"^\s*([xyz])(\s*\[.*\])?\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class HardpointRow:
    """One row of a hardpoint table: coordinates in mm in the table's frame."""

    name: str
    code: str
    comment: str
    xyz: tuple[float, float, float]
    row: int


@dataclass(frozen=True)
class HardpointTable:
    """A hardpoint table found on ``sheet``: its header row, columns and rows in order."""

    sheet: str
    header_row: int
    code_col: int
    xyz_cols: tuple[int, int, int]
    rows: list[HardpointRow]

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


def hardpoints_from_grid(grid: Grid, sheet: str,
                         required: tuple[str, ...] = REQUIRED_CODES) -> HardpointTable:
    """Find the hardpoint table in a sheet's cells (``grid[0][0]`` is A1) and read it.

    Raises WorkbookError naming the sheet, cell and code for a missing or duplicated
    code, a missing X/Y/Z header, or a coordinate that is empty or not a number.
    """
    codes = [(r, c) for r, values in enumerate(grid, start=1)
             for c, v in enumerate(values, start=1)
             if isinstance(v, str) and _CODE_RE.match(v)]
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
        found = {}
        for c, v in enumerate(grid[r - 1], start=1):
            match = _AXIS_RE.match(v) if isinstance(v, str) else None
            if match:
                found.setdefault(match.group(1).upper(), c)
        if len(found) == 3:
            return r, (found["X"], found["Y"], found["Z"])
    raise WorkbookError(f"{sheet}: no header row with X, Y and Z above the first hardpoint "
                        f"code (row {first_code_row})")


def sheet_grid(ws) -> Grid:
    """All values of an openpyxl worksheet from A1, as a list of rows."""
    return [list(r) for r in ws.iter_rows(min_row=1, min_col=1, values_only=True)]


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


def read_template(path: Path, sheet: str = TEMPLATE_SHEET, source=None) -> HardpointTable:
    """The hardpoint table of a CEVT template file (coordinates in the CEVT frame).

    ``source``: a file object to read instead of ``path`` (used to check a file written
    under a temporary name).
    """
    wb = open_workbook_values(path, source)
    try:
        name = find_sheet_name(wb.sheetnames, sheet, path)
        try:
            grid = sheet_grid(wb[name])
        except Exception as exc:  # read-only mode parses the sheet only now
            raise not_readable(path, exc, name) from None
        try:
            return hardpoints_from_grid(grid, name)
        except WorkbookError as exc:
            raise WorkbookError(f"{path}: {exc}") from None
    finally:
        wb.close()
