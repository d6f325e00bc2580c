"""Lossless export of hardpoints back into a CEVT template.

openpyxl would drop what it cannot read (pictures, notes' shapes, ...), so the export
edits the hardpoint sheet's XML inside the zip as text: new ``<c>`` cells are appended
to rows, new rows are inserted in order, ``dimension`` and row ``spans`` are widened.
Every existing cell element stays byte for byte, and every other zip member is copied
unchanged. New cells are inline strings and plain numbers, so the shared-string table
and the styles stay untouched.

What is written, in the first free columns right of everything on the sheet (cells,
merged ranges, pictures) after one blank column::

    header row - 1 : <comment>
    header row     : Export <YYYY-MM-DD HH:MM> | X | Y | Z
    hardpoint rows : <code> | x | y | z          (mm, CEVT axes, the row of that code)

The file is written by ``addin.safe_write``: to a temporary file next to the template
that then replaces it (a symbolic link's target is written); refused when Excel has it
open (a ``~$<name>`` lock file beside it), it is read-only, or the four new columns do
not fit before Excel's last column XFD.
"""

from __future__ import annotations

import html
import os
import re
import zipfile
from datetime import datetime
from pathlib import Path

from addin import safe_write
from addin.errors import WorkbookError
from addin.sheets.spec import cell, column_index, column_letter
from addin.templateio.template import HardpointTable, cell_text, find_sheet_name, not_readable, read_template
from engine.records import record

MAX_COLUMN = 16384   # XFD, Excel's last column


@record(frozen=True)
class ExportResult:
    """Where the export went: the sheet, its first new column and the rows written."""

    path: Path
    sheet: str
    first_column: str
    rows: int


def export_hardpoints(template: Path, points: dict[str, tuple[float, float, float]],
                      comment: str, when: datetime, sheet: str | None = None,
                      prefer: tuple[str | None, ...] = ()) -> ExportResult:
    """Write ``points`` (code -> CEVT x, y, z in mm) into the template's hardpoint sheet:
    ``sheet``, else the one found as Read finds it, ``prefer`` first
    (``addin.templateio.template.choose_sheet``).

    Every code of the template's table must be in ``points`` and vice versa, so that an
    export is a complete hardpoint set; anything else is refused before writing. The file
    is written by ``addin.safe_write`` (a symbolic link's target; refused when read-only or
    open in Excel).
    """
    template = Path(template)
    with safe_write.locked(template):
        table = read_template(template, sheet, prefer=prefer)
        check_complete(table, points, f"{template}: ")
        try:
            with zipfile.ZipFile(template) as zin:
                part = _sheet_part(zin, table.sheet)
                xml = zin.read(part).decode("utf-8")
                first_col = _last_used_column(zin, part, xml) + 2
        except (KeyError, ValueError, zipfile.BadZipFile) as exc:   # a part openpyxl did not need
            raise not_readable(template, exc, table.sheet) from None
        cells = hardpoint_columns(table, points, comment, when, first_col, f"{template}: ")
        new_xml = add_cells(xml, cells)
        safe_write.replace(template, lambda tmp: _write_zip(template, tmp, {part: new_xml.encode("utf-8")},
                                                            table.sheet))
    return ExportResult(template, table.sheet, column_letter(first_col), len(table.rows))


def check_complete(table: HardpointTable, points, where: str = "") -> None:
    """Refuse an export that is not exactly the template's set of hardpoint codes."""
    in_template = [r.code for r in table.rows]
    unknown = sorted(set(points) - set(in_template))
    if unknown:
        raise WorkbookError(f"{where}hardpoint {', '.join(unknown)} is not in the "
                            f"template's table on '{table.sheet}'; add the row there first")
    missing = [c for c in in_template if c not in points]
    if missing:
        raise WorkbookError(f"{where}no value to export for {', '.join(missing)}")


def hardpoint_columns(table: HardpointTable, points, comment: str, when: datetime,
                      col: int, where: str = "") -> dict[tuple[int, int], str | float]:
    """(row, col) -> value of every new cell of an export starting at column ``col``:
    the comment above the header, "Export <date>", X Y Z, then code and coordinates
    on each hardpoint's own row. Refused when the comment cannot be stored or the four
    columns do not fit before Excel's last column XFD."""
    cell_text(comment, "comment")
    if col + 3 > MAX_COLUMN:
        raise WorkbookError(f"{where}sheet '{table.sheet}' is used up to column "
                            f"{column_letter(col - 2)}; an export needs 4 more columns after a blank "
                            f"one, beyond Excel's last column {column_letter(MAX_COLUMN)}: delete "
                            "old exports or unused columns there")
    cells: dict[tuple[int, int], str | float] = {}
    head = table.header_row
    if comment and head > 1:
        cells[(head - 1, col)] = comment
    cells[(head, col)] = f"Export {when:%Y-%m-%d %H:%M}"
    for i, axis in enumerate("XYZ", start=1):
        cells[(head, col + i)] = axis
    for row in table.rows:
        cells[(row.row, col)] = row.code
        for i, v in enumerate(points[row.code], start=1):
            cells[(row.row, col + i)] = float(v)
    return cells


def _sheet_part(zin: zipfile.ZipFile, sheet: str) -> str:
    """Zip member name of the worksheet called ``sheet``."""
    workbook = zin.read("xl/workbook.xml").decode("utf-8")
    names = [_unescape(n) for n in re.findall(r'<(?:\w+:)?sheet\b[^>]*\bname="([^"]*)"', workbook)]
    name = find_sheet_name(names, sheet, Path(zin.filename or "template"))
    rid = None
    for tag in re.findall(r"<(?:\w+:)?sheet\b[^>]*>", workbook):
        if _unescape(_attr(tag, "name")) == name:
            match = re.search(r'\b\w+:id="([^"]*)"', tag)
            rid = match.group(1) if match else None
    if rid is None:
        raise WorkbookError(f"{zin.filename}: sheet '{name}' has no relationship id")
    rels = zin.read("xl/_rels/workbook.xml.rels").decode("utf-8")
    for tag in re.findall(r"<Relationship\b[^>]*>", rels):
        if _attr(tag, "Id") == rid:
            target = _attr(tag, "Target")
            return target.lstrip("/") if target.startswith("/") else "xl/" + target
    raise WorkbookError(f"{zin.filename}: sheet '{name}' has no worksheet part")


def _last_used_column(zin: zipfile.ZipFile, part: str, xml: str) -> int:
    """Rightmost column (1-based) holding a cell, a merged range or a picture."""
    cols = [column_index(c) for c in re.findall(r'<(?:\w+:)?c\b[^>]*\br="([A-Z]+)\d+"', xml)]
    for ref in re.findall(r'<(?:\w+:)?mergeCell\b[^>]*\bref="([^"]*)"', xml):
        cols += [column_index(re.match(r"[A-Z]+", p).group(0)) for p in ref.split(":")]
    cols += [c + 1 for c in _drawing_columns(zin, part)]
    return max(cols, default=0)


def _drawing_columns(zin: zipfile.ZipFile, part: str) -> list[int]:
    """0-based last columns of every anchored drawing object of the sheet."""
    folder, name = part.rsplit("/", 1)
    rels_name = f"{folder}/_rels/{name}.rels"
    if rels_name not in zin.namelist():
        return []
    rels = zin.read(rels_name).decode("utf-8")
    cols = []
    for tag in re.findall(r"<Relationship\b[^>]*>", rels):
        if not _attr(tag, "Type").endswith("/drawing"):
            continue
        target = os.path.normpath(f"{folder}/{_attr(tag, 'Target')}").replace(os.sep, "/")
        if target in zin.namelist():
            drawing = zin.read(target).decode("utf-8")
            cols += [int(c) for c in re.findall(
                r"<(?:\w+:)?(?:to|from)>\s*<(?:\w+:)?col>(\d+)</", drawing)]
    return cols


def add_cells(xml: str, cells: dict[tuple[int, int], str | float]) -> str:
    """Sheet XML with ``cells`` added; every new cell must be right of a row's cells."""
    prefix = re.match(r"(?:<\?xml[^>]*>\s*)?<(\w+:)?worksheet\b", xml)
    if not prefix:
        raise WorkbookError("the hardpoint sheet's XML has no <worksheet> element")
    p = prefix.group(1) or ""
    by_row: dict[int, list[tuple[int, str | float]]] = {}
    for (r, c), v in sorted(cells.items()):
        by_row.setdefault(r, []).append((c, v))

    data = re.search(rf"<{p}sheetData\s*/>|<{p}sheetData\b[^>]*>(.*?)</{p}sheetData>", xml, re.S)
    if not data:
        raise WorkbookError("the hardpoint sheet's XML has no <sheetData> element")
    body = data.group(1) or ""
    row_re = re.compile(rf'<{p}row\b[^>]*\br="(\d+)"[^>]*?(?:/>|>.*?</{p}row>)', re.S)
    existing = {int(m.group(1)): m for m in row_re.finditer(body)}
    pieces, pos = [], 0
    pending = sorted(by_row)
    for number, match in sorted(existing.items(), key=lambda kv: kv[1].start()):
        while pending and pending[0] < number:
            pieces.append(body[pos:match.start()])
            pos = match.start()
            r = pending.pop(0)
            pieces.append(f'<{p}row r="{r}">{_cells_xml(p, r, by_row[r])}</{p}row>')
        pieces.append(body[pos:match.start()])
        if pending and pending[0] == number:
            pending.pop(0)
            pieces.append(_extend_row(p, match.group(0), number, by_row[number]))
        else:
            pieces.append(match.group(0))
        pos = match.end()
    pieces.append(body[pos:])
    for r in pending:
        pieces.append(f'<{p}row r="{r}">{_cells_xml(p, r, by_row[r])}</{p}row>')
    if data.group(0).endswith("/>"):
        open_tag = f"<{p}sheetData>"
    else:
        open_tag = re.match(rf"<{p}sheetData\b[^>]*>", data.group(0)).group(0)
    new_data = open_tag + "".join(pieces) + f"</{p}sheetData>"
    xml = xml[:data.start()] + new_data + xml[data.end():]
    return _widen_dimension(xml, p, cells)


def _extend_row(p: str, row_xml: str, number: int, cells: list[tuple[int, str | float]]) -> str:
    """A <row> element with ``cells`` appended (and its spans widened)."""
    last = max(c for c, _ in cells)
    open_tag = re.match(rf"<{p}row\b[^>]*?(/?)>", row_xml)
    tag = open_tag.group(0)
    spans = re.search(r'\bspans="(\d+):(\d+)"', tag)
    if spans:
        tag = tag.replace(spans.group(0),
                          f'spans="{spans.group(1)}:{max(last, int(spans.group(2)))}"')
    new = _cells_xml(p, number, cells)
    if open_tag.group(1):  # self-closing <row .../>
        return tag[:-2].rstrip() + ">" + new + f"</{p}row>"
    return tag + row_xml[open_tag.end():-len(f"</{p}row>")] + new + f"</{p}row>"


def _cells_xml(p: str, row: int, cells: list[tuple[int, str | float]]) -> str:
    out = []
    for col, value in cells:
        ref = cell(row, col)
        if isinstance(value, str):
            out.append(f'<{p}c r="{ref}" t="inlineStr"><{p}is><{p}t xml:space="preserve">'
                       f"{_escape(value)}</{p}t></{p}is></{p}c>")
        else:
            out.append(f'<{p}c r="{ref}"><{p}v>{value!r}</{p}v></{p}c>')
    return "".join(out)


def _widen_dimension(xml: str, p: str, cells) -> str:
    match = re.search(rf'<{p}dimension\b[^>]*\bref="([A-Z]+)(\d+)(?::([A-Z]+)(\d+))?"', xml)
    if not match:
        return xml
    c1, r1 = column_index(match.group(1)), int(match.group(2))
    c2 = column_index(match.group(3)) if match.group(3) else c1
    r2 = int(match.group(4)) if match.group(4) else r1
    rows = [r for r, _ in cells] + [r1, r2]
    cols = [c for _, c in cells] + [c1, c2]
    ref = f"{cell(min(rows), min(cols))}:{cell(max(rows), max(cols))}"
    old = match.group(0)
    new = old[:old.index('ref="')] + f'ref="{ref}"'
    return xml[:match.start()] + new + xml[match.end():]


def _write_zip(source: Path, tmp: Path, replaced: dict[str, bytes], sheet: str) -> None:
    """Copy the zip ``source`` with ``replaced`` members into ``tmp`` and check that the
    copy still reads (so a bad edit fails before the template is replaced)."""
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(tmp, "w") as zout:
        zout.comment = zin.comment
        for info in zin.infolist():
            data = replaced.get(info.filename)
            zout.writestr(info, zin.read(info) if data is None else data)
    with tmp.open("rb") as written:
        read_template(source, sheet, source=written)


def _attr(tag: str, name: str) -> str:
    match = re.search(rf'\b{name}="([^"]*)"', tag)
    return match.group(1) if match else ""


def _escape(text: str) -> str:
    """XML text: &, < and > as entities (xml.sax.saxutils.escape, whose import pulls in
    urllib, http and email - too slow for every click that imports this module)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _unescape(text: str) -> str:
    """An XML attribute value's text (entities and character references resolved)."""
    return html.unescape(text)
