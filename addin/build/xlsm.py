"""Turn an .xlsx written by openpyxl into a macro-enabled .xlsm or .xlam package.

What changes in the zip (everything else is copied byte for byte):

* ``[Content_Types].xml``: the workbook part becomes macro-enabled (workbook or add-in),
  ``.bin`` and ``.vml`` parts get their content types;
* ``xl/vbaProject.bin`` is added with its relationship from the workbook;
* ``xl/workbook.xml`` and every sheet get the ``codeName`` their VBA document module
  carries (``ThisWorkbook``, ``Sheet1``, ``Sheet2``, ... in workbook order);
* form buttons: each sheet with buttons gets them as VML shapes with a macro
  (``<x:FmlaMacro>``, the same Excel 2007 form-button markup XlsxWriter's
  ``insert_button`` writes). A sheet's comments already live in one VML drawing, and a
  sheet may have only one, so buttons are added to it when it exists. Shape ids stay
  in contiguous blocks of 1024 (``o:idmap``): buttons join the last block of an
  existing drawing (numbered from :data:`BUTTON_ID_OFFSET` in it, clear of the comment
  shapes openpyxl numbers from 1026), a new drawing takes the next free block. Each
  button's ``margin-left``/``margin-top`` and its ``x:Anchor`` cell and offset come from
  the same pixel position (Excel's column-width-to-pixel rule);
* ``.xlam`` only: the ``customUI/customUI.xml`` ribbon part and its relationship.
"""

from __future__ import annotations

import io
import posixpath
import re
import zipfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from xml.sax.saxutils import escape

from addin.sheets.layout import column_pixels
from addin.sheets.spec import parse_cell

WORKBOOK_CODE_NAME = "ThisWorkbook"
KINDS = {
    "xlsm": "application/vnd.ms-excel.sheet.macroEnabled.main+xml",
    "xlam": "application/vnd.ms-excel.addin.macroEnabled.main+xml",
}
_VBA_CONTENT_TYPE = "application/vnd.ms-office.vbaProject"
_VML_CONTENT_TYPE = "application/vnd.openxmlformats-officedocument.vmlDrawing"
_REL_NS = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
_PKG_REL_NS = "http://schemas.openxmlformats.org/package/2006/relationships"
_REL_VBA = "http://schemas.microsoft.com/office/2006/relationships/vbaProject"
_REL_VML = _REL_NS + "/vmlDrawing"
_REL_RIBBON = "http://schemas.microsoft.com/office/2006/relationships/ui/extensibility"
RIBBON_PART = "customUI/customUI.xml"

_V = "urn:schemas-microsoft-com:vml"
_O = "urn:schemas-microsoft-com:office:office"
_X = "urn:schemas-microsoft-com:office:excel"
for _prefix, _uri in (("v", _V), ("o", _O), ("x", _X)):
    ET.register_namespace(_prefix, _uri)

# Elements that follow <legacyDrawing> in a worksheet ([ECMA-376] CT_Worksheet order).
_AFTER_LEGACY_DRAWING = ("legacyDrawingHF", "drawingHF", "picture", "oleObjects", "controls",
                         "webPublishItems", "tableParts", "extLst")
_COLUMN_PIXELS = 64   # Excel's default column, 8.43 characters of Calibri 11
_ROW_PIXELS = 20      # Excel's default row, 15 pt
BUTTON_WIDTH = 120
_BUTTON_GAP = 6
BLOCK = 1024          # VML shape ids come in blocks of 1024 (o:idmap lists the blocks)
BUTTON_ID_OFFSET = 1000


class PackageError(ValueError):
    """An .xlsx that cannot be turned into the requested package."""


@dataclass(frozen=True)
class FormButton:
    """A form button on ``sheet`` whose top-left corner is ``dx_px`` pixels right of the
    top-left corner of the cell ``anchor``.

    ``width_px`` None: as wide as the space up to the next button in its row allows,
    at most :data:`BUTTON_WIDTH` pixels.
    """

    sheet: str
    anchor: str
    label: str
    macro: str
    width_px: int | None = None
    height_px: int = 30
    dx_px: int = 0


def sheet_names(xlsx: bytes) -> list[str]:
    """The sheet names of a workbook package, in workbook order."""
    with zipfile.ZipFile(io.BytesIO(xlsx)) as package:
        return [name for name, _ in _sheets(package)]


def sheet_code_name(index: int) -> str:
    """The VBA code name of the sheet at 0-based ``index``: Sheet1, Sheet2, ..."""
    return f"Sheet{index + 1}"


def package(xlsx: bytes, vba_project: bytes, kind: str, buttons: list[FormButton] = (),
            ribbon_xml: str | None = None) -> bytes:
    """The bytes of the .xlsm or .xlam (``kind``) made from ``xlsx``."""
    if kind not in KINDS:
        raise PackageError(f"package kind must be one of {sorted(KINDS)}, got {kind!r}")
    if (ribbon_xml is not None) != (kind == "xlam"):
        raise PackageError("a ribbon belongs in an .xlam add-in, and an add-in needs one")
    with zipfile.ZipFile(io.BytesIO(xlsx)) as source:
        parts = {info.filename: source.read(info) for info in source.infolist()}
        sheets = _sheets(source)
    if "xl/vbaProject.bin" in parts:
        raise PackageError("the workbook already has a VBA project")
    names = [name for name, _ in sheets]
    for button in buttons:
        if button.sheet not in names:
            raise PackageError(f"button {button.label!r}: no sheet {button.sheet!r} "
                               f"(sheets: {', '.join(names)})")

    parts["[Content_Types].xml"] = _content_types(parts["[Content_Types].xml"].decode(), kind).encode()
    parts["xl/vbaProject.bin"] = vba_project
    parts["xl/_rels/workbook.xml.rels"] = _add_relationship(
        parts["xl/_rels/workbook.xml.rels"].decode(), _REL_VBA, "vbaProject.bin").encode()
    parts["xl/workbook.xml"] = _set_code_name(parts["xl/workbook.xml"].decode(), "workbookPr",
                                              WORKBOOK_CODE_NAME).encode()
    for index, (name, part) in enumerate(sheets):
        xml = _set_code_name(parts[part].decode(), "sheetPr", sheet_code_name(index))
        parts[part] = xml.encode()
        on_sheet = [b for b in buttons if b.sheet == name]
        if on_sheet:
            _add_buttons(parts, part, on_sheet)
    if ribbon_xml is not None:
        ET.fromstring(ribbon_xml)  # refuse malformed ribbon XML here, not in Excel
        parts[RIBBON_PART] = ribbon_xml.encode()
        parts["_rels/.rels"] = _add_relationship(parts["_rels/.rels"].decode(), _REL_RIBBON,
                                                 RIBBON_PART).encode()

    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as target:
        for name, data in parts.items():
            info = zipfile.ZipInfo(name, date_time=(2024, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            target.writestr(info, data)
    return out.getvalue()


def _sheets(package: zipfile.ZipFile) -> list[tuple[str, str]]:
    """(sheet name, part path) of every worksheet, in workbook order."""
    workbook = ET.fromstring(package.read("xl/workbook.xml"))
    rels = _relationships(package.read("xl/_rels/workbook.xml.rels").decode(), "xl/workbook.xml")
    main = workbook.tag[:workbook.tag.index("}") + 1]
    return [(sheet.get("name"), rels[sheet.get(f"{{{_REL_NS}}}id")])
            for sheet in workbook.iter(main + "sheet")]


def _relationships(xml: str, owner: str) -> dict[str, str]:
    """Relationship id -> part path (resolved against the owning part's folder)."""
    root = ET.fromstring(xml)
    folder = posixpath.dirname(owner)
    out = {}
    for rel in root.iter(f"{{{_PKG_REL_NS}}}Relationship"):
        target = rel.get("Target")
        path = target.lstrip("/") if target.startswith("/") else posixpath.normpath(
            posixpath.join(folder, target))
        out[rel.get("Id")] = path
    return out


def _content_types(xml: str, kind: str) -> str:
    xml, count = re.subn(r'(<Override PartName="/xl/workbook\.xml" ContentType=")[^"]*(")',
                         lambda m: m.group(1) + KINDS[kind] + m.group(2), xml)
    if count != 1:
        raise PackageError("[Content_Types].xml has no entry for /xl/workbook.xml")
    for extension, content_type in (("bin", _VBA_CONTENT_TYPE), ("vml", _VML_CONTENT_TYPE)):
        if f'Extension="{extension}"' not in xml:
            xml = xml.replace("</Types>", f'<Default Extension="{extension}" '
                                          f'ContentType="{content_type}"/></Types>')
    return xml


def _add_relationship(xml: str, rel_type: str, target: str) -> str:
    """Add a relationship and return the new XML (its id is unique in the part)."""
    rel = f'<Relationship Id="{_new_relationship_id(xml)}" Type="{rel_type}" Target="{target}"/>'
    return xml.replace("</Relationships>", rel + "</Relationships>")


def _new_relationship_id(xml: str) -> str:
    taken = set(re.findall(r'Id="([^"]+)"', xml))
    number = 1
    while f"rId{number}" in taken:
        number += 1
    return f"rId{number}"


def _set_code_name(xml: str, element: str, code_name: str) -> str:
    """Give ``<workbookPr>`` / ``<sheetPr>`` the attribute codeName, creating it if absent."""
    start = re.search(rf"<{element}(\s[^>]*?)?(/?)>", xml)
    if start:
        attributes = re.sub(r'\scodeName="[^"]*"', "", start.group(1) or "")
        tag = f'<{element} codeName="{code_name}"{attributes}{start.group(2)}>'
        return xml[:start.start()] + tag + xml[start.end():]
    root = re.search(r"<(workbook|worksheet)\b[^>]*>", xml)
    if not root:
        raise PackageError(f"no <{element}> place found in the part")
    return xml[:root.end()] + f'<{element} codeName="{code_name}"/>' + xml[root.end():]


# --- form buttons -------------------------------------------------------------------

def used_blocks(parts: dict[str, bytes]) -> set[int]:
    """Every VML shape-id block (``o:idmap`` data) used by a drawing of the package."""
    blocks = set()
    for name, data in parts.items():
        if name.endswith(".vml"):
            for found in re.findall(rb'<o:idmap\b[^>]*\bdata="([^"]*)"', data):
                blocks |= {int(b) for b in found.decode().split(",") if b.strip().isdigit()}
    return blocks


def _add_buttons(parts: dict[str, bytes], sheet_part: str, buttons: list[FormButton]) -> None:
    """Put ``buttons`` into the sheet's VML drawing, creating the drawing if needed."""
    rels_part = posixpath.join(posixpath.dirname(sheet_part), "_rels",
                               posixpath.basename(sheet_part) + ".rels")
    empty_rels = f'<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n<Relationships xmlns="{_PKG_REL_NS}"></Relationships>'
    rels_xml = parts[rels_part].decode() if rels_part in parts else empty_rels
    sheet_xml = parts[sheet_part].decode()
    legacy = re.search(r'<legacyDrawing\b[^>]*\br:id="([^"]+)"', sheet_xml)
    if legacy:
        vml_part = _relationships(rels_xml, sheet_part)[legacy.group(1)]
        vml = ET.fromstring(parts[vml_part])
    else:
        vml_part = _free_part_name(parts, "xl/drawings/vmlDrawing{}.vml")
        vml = ET.fromstring(f'<xml xmlns:v="{_V}" xmlns:o="{_O}" xmlns:x="{_X}"/>')
        rel_id = _new_relationship_id(rels_xml)
        target = posixpath.relpath(vml_part, posixpath.dirname(sheet_part))
        rels_xml = rels_xml.replace(
            "</Relationships>", f'<Relationship Id="{rel_id}" Type="{_REL_VML}" Target="{target}"/>'
                                "</Relationships>")
        tag = f'<legacyDrawing xmlns:r="{_REL_NS}" r:id="{rel_id}"/>'
        sheet_xml = _insert_legacy_drawing(sheet_xml, tag)
    _add_button_shapes(vml, buttons, max(used_blocks(parts), default=0) + 1,
                       _column_pixels(sheet_xml), _row_pixels(sheet_xml))
    parts[vml_part] = ET.tostring(vml, encoding="utf-8", xml_declaration=False)
    parts[rels_part] = rels_xml.encode()
    parts[sheet_part] = sheet_xml.encode()


def _free_part_name(parts: dict[str, bytes], pattern: str) -> str:
    number = 1
    while pattern.format(number) in parts:
        number += 1
    return pattern.format(number)


def _insert_legacy_drawing(sheet_xml: str, tag: str) -> str:
    """Insert ``tag`` where CT_Worksheet wants <legacyDrawing>: before the elements that follow it."""
    positions = [m.start() for name in _AFTER_LEGACY_DRAWING
                 for m in [re.search(rf"<{name}\b", sheet_xml)] if m]
    at = min(positions) if positions else sheet_xml.rindex("</worksheet>")
    return sheet_xml[:at] + tag + sheet_xml[at:]


def _column_pixels(sheet_xml: str) -> dict[int, int]:
    """0-based column index -> width in pixels (Excel's rule), for columns with a set width."""
    widths = {}
    for col in re.finditer(r"<col\b([^>]*)/?>", sheet_xml):
        attributes = dict(re.findall(r'(\w+)="([^"]*)"', col.group(1)))
        if "width" not in attributes:
            continue
        pixels = column_pixels(float(attributes["width"]))
        for index in range(int(attributes["min"]) - 1, min(int(attributes["max"]), 16384)):
            widths[index] = pixels
    return widths


def _row_pixels(sheet_xml: str) -> dict[int, int]:
    """0-based row index -> height in pixels, for rows with a set height."""
    heights = {}
    for row in re.finditer(r"<row\b([^>]*)>", sheet_xml):
        attributes = dict(re.findall(r'(\w+)="([^"]*)"', row.group(1)))
        if "ht" in attributes:
            heights[int(attributes["r"]) - 1] = int(round(float(attributes["ht"]) * 4 / 3))
    return heights


def _cell_at(position: int, sizes: dict[int, int], default: int) -> tuple[int, int]:
    """(0-based index, offset in pixels) of the cell holding pixel ``position``."""
    index = 0
    while position >= sizes.get(index, default):
        position -= sizes.get(index, default)
        index += 1
    return index, position


def _start(sizes: dict[int, int], default: int, index: int) -> int:
    """Pixel position of the left (top) edge of column (row) ``index``."""
    return sum(sizes.get(i, default) for i in range(index))


def _shape_ids(vml: ET.Element, block: int) -> tuple[int, ET.Element]:
    """(first free shape number, idmap element): the drawing's last block when it has
    one, else ``block``; the idmap lists every block its shapes use."""
    layout = vml.find(f"{{{_O}}}shapelayout")
    if layout is None:
        layout = ET.Element(f"{{{_O}}}shapelayout", {f"{{{_V}}}ext": "edit"})
        ET.SubElement(layout, f"{{{_O}}}idmap", {f"{{{_V}}}ext": "edit", "data": str(block)})
        vml.insert(0, layout)
        return block * BLOCK + 1, layout.find(f"{{{_O}}}idmap")
    idmap = layout.find(f"{{{_O}}}idmap")
    last = max(int(b) for b in idmap.get("data").split(","))
    taken = [int(m) for shape in vml.iter(f"{{{_V}}}shape")
             for m in re.findall(r"_x0000_s(\d+)", shape.get("id", ""))]
    return max([last * BLOCK + BUTTON_ID_OFFSET] + [t + 1 for t in taken]), idmap


def _add_button_shapes(vml: ET.Element, buttons: list[FormButton], block: int,
                       columns: dict[int, int], rows: dict[int, int]) -> None:
    """Append the button shape type and one VML shape per button (XlsxWriter's insert_button markup)."""
    first_id, idmap = _shape_ids(vml, block)
    vml.append(ET.fromstring(
        f'<v:shapetype xmlns:v="{_V}" xmlns:o="{_O}" id="_x0000_t201" coordsize="21600,21600" '
        'o:spt="201" path="m,l,21600r21600,l21600,xe"><v:stroke joinstyle="miter"/>'
        '<v:path shadowok="f" o:extrusionok="f" strokeok="f" fillok="f" o:connecttype="rect"/>'
        '<o:lock v:ext="edit" shapetype="t"/></v:shapetype>'))
    corners = []
    for b in buttons:
        row, col = (i - 1 for i in parse_cell(b.anchor))
        corners.append((_start(columns, _COLUMN_PIXELS, col) + b.dx_px, row))
    for number, (button, (x, row)) in enumerate(zip(buttons, corners)):
        width = button.width_px
        if width is None:
            following = [other for other, r in corners if r == row and other > x]
            width = min([BUTTON_WIDTH] + [other - x - _BUTTON_GAP for other in following])
        col, col_offset = _cell_at(x, columns, _COLUMN_PIXELS)
        right, right_offset = _cell_at(x + width, columns, _COLUMN_PIXELS)
        top = _start(rows, _ROW_PIXELS, row)
        bottom, bottom_offset = _cell_at(top + button.height_px, rows, _ROW_PIXELS)
        shape_id = first_id + number
        vml.append(ET.fromstring(
            f'<v:shape xmlns:v="{_V}" xmlns:o="{_O}" xmlns:x="{_X}" '
            f'id="_x0000_s{shape_id}" type="#_x0000_t201" '
            f'style="position:absolute;margin-left:{0.75 * x:g}pt;margin-top:{0.75 * top:g}pt;'
            f'width:{0.75 * width:g}pt;height:{0.75 * button.height_px:g}pt;'
            f'z-index:{number + 1};mso-wrap-style:tight" o:button="t" fillcolor="buttonFace [67]" '
            'strokecolor="windowText [64]" o:insetmode="auto">'
            '<v:fill color2="buttonFace [67]" o:detectmouseclick="t"/><o:lock v:ext="edit" rotation="t"/>'
            '<v:textbox style="mso-direction-alt:auto" o:singleclick="f"><div style="text-align:center">'
            f'<font face="Calibri" size="220" color="#000000">{escape(button.label)}</font></div></v:textbox>'
            '<x:ClientData ObjectType="Button">'
            f'<x:Anchor>{col}, {col_offset}, {row}, 0, {right}, {right_offset}, {bottom}, {bottom_offset}</x:Anchor>'
            '<x:PrintObject>False</x:PrintObject><x:AutoFill>False</x:AutoFill>'
            f'<x:FmlaMacro>{escape("[0]!" + button.macro)}</x:FmlaMacro>'
            '<x:TextHAlign>Center</x:TextHAlign><x:TextVAlign>Center</x:TextVAlign>'
            '</x:ClientData></v:shape>'))
    blocks = sorted({int(b) for b in idmap.get("data").split(",")}
                    | {(first_id + i) // BLOCK for i in range(len(buttons))})
    idmap.set("data", ",".join(str(b) for b in blocks))
