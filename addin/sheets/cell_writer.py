"""A faster writer for the plain cells of a worksheet, byte for byte openpyxl's own.

openpyxl saves each cell by building an ElementTree element and serialising it through
et_xmlfile's pure-Python incremental writer (~10 us a cell, most of a run click's saving
time for a run sheet's ~5,000 cells). The cells our sheets are made of are plain: a
finite number, a string without leading/trailing whitespace (what ``str.strip`` removes:
openpyxl marks those ``xml:space="preserve"``), or an empty styled cell. For
those, ``fast_cells()`` writes the same XML text directly, a row's cells in one write;
every other cell (formula, date, bool, rich text, a hyperlink, non-finite numbers,
strings that need ``xml:space``) goes through openpyxl's own cell writer unchanged, and
cell notes are collected as openpyxl collects them.

Used as a context manager around ``Workbook.save``; it swaps openpyxl's row writer
(``openpyxl.worksheet._writer.WorksheetWriter.write_row``) for ``write_plain_row`` and
restores it afterwards. Only the standard-library writer is replaced: with lxml installed
openpyxl uses its lxml writer and this does nothing. ``tests/test_cell_writer.py`` saves
the same workbooks both ways and compares every zip part, so an openpyxl whose XML
differs fails there instead of writing different files. Both writers give the same
bytes, so a save in another thread that overlaps the block is only slower or faster,
never different.
"""
from __future__ import annotations

from contextlib import contextmanager
from math import isfinite
from xml.etree.ElementTree import _escape_cdata

from openpyxl.cell import _writer as openpyxl_cells
from openpyxl.comments.comment_sheet import CommentRecord
from openpyxl.worksheet import _writer as sheet_writer

_OWN_CELL = openpyxl_cells.etree_write_cell
_OWN_ROW = sheet_writer.WorksheetWriter.write_row


def plain_cell_text(cell, style: str) -> str | None:
    """The XML openpyxl's ``etree_write_cell`` writes for a plain ``cell`` whose style
    attribute is ``style`` (``' s="3"'``, or "" unstyled); None: not a plain cell."""
    if cell.hyperlink is not None:   # (a MergedCell has the property, not the slot)
        return None
    value, kind = cell._value, cell.data_type
    if kind == "n":
        if value is None:
            return f'<c r="{cell.coordinate}"{style} t="n" />'
        if type(value) is not bool and isinstance(value, (float, int)) and isfinite(value):
            return f'<c r="{cell.coordinate}"{style} t="n"><v>{"%.16g" % value}</v></c>'
    elif kind == "s" and type(value) is str and value and value.strip() == value:
        return f'<c r="{cell.coordinate}"{style} t="inlineStr"><is><t>{_escape_cdata(value)}</t></is></c>'
    return None


def write_plain_row(self, xf, row, row_idx):
    """openpyxl's ``WorksheetWriter.write_row``, its plain cells' XML joined into one write.

    A cell's style id is openpyxl's own (``cell.style_id``: its style array's index in the
    workbook's style list, added there when new), looked up once per distinct style of the row.
    """
    attrs = {"r": f"{row_idx}"}
    attrs.update(self.ws.row_dimensions.get(row_idx, {}))
    with xf.element("row", attrs):
        text = []
        styles = {}   # style array bytes -> ' s="id"'
        for cell in row:
            if cell._comment is not None:
                self.ws._comments.append(CommentRecord.from_cell(cell))
            styled = cell.has_style
            if cell._value is None and not styled and not cell._comment:
                continue
            style = ""
            if styled:
                key = cell._style.tobytes()
                style = styles.get(key)
                if style is None:
                    style = styles[key] = f' s="{cell.style_id}"'
            plain = plain_cell_text(cell, style)
            if plain is not None:
                text.append(plain)
                continue
            if text:
                xf._file("".join(text))
                text = []
            _OWN_CELL(xf, self.ws, cell, styled)
        if text:
            xf._file("".join(text))


@contextmanager
def fast_cells():
    """Within the block, openpyxl saves worksheet rows with ``write_plain_row``."""
    swapped = sheet_writer.write_cell is _OWN_CELL and sheet_writer.WorksheetWriter.write_row is _OWN_ROW
    if not swapped:  # lxml's writer, or already swapped
        yield
        return
    sheet_writer.WorksheetWriter.write_row = write_plain_row
    try:
        yield
    finally:
        sheet_writer.WorksheetWriter.write_row = _OWN_ROW
