"""The build of the macro-enabled tool workbook and add-in, read back by independent tools:
zipfile + ElementTree for the package, oletools (olevba) for the VBA, LibreOffice headless
for a whole-application import. Excel itself cannot run here: docs/excel_checklist.md lists
what only Excel can confirm.
"""

import html
import io
import os
import re
import shutil
import subprocess
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path

import openpyxl
import pytest
import xlwings
from oletools.olevba import VBA_Parser

from addin.build import workbook as build
from addin import commands

XLWINGS_DIR = Path(xlwings.__file__).parent
REPO = Path(__file__).resolve().parent.parent
VBA_DIR = REPO / "addin" / "build" / "vba"
MAIN_NS = "{http://schemas.openxmlformats.org/spreadsheetml/2006/main}"
REL_NS = "{http://schemas.openxmlformats.org/package/2006/relationships}"
R_ID = "{http://schemas.openxmlformats.org/officeDocument/2006/relationships}id"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("built")
    assert build.main(["--out", str(folder)]) == 0
    return {"xlsm": folder / build.XLSM_NAME, "xlam": folder / build.XLAM_NAME}


def modules_of(path) -> dict[str, str]:
    """Module name -> source text, as olevba extracts it."""
    parser = VBA_Parser(str(path))
    try:
        return {Path(name).stem: code for _, _, name, code in parser.extract_macros()}
    finally:
        parser.close()


def lf(text: str) -> str:
    return text.replace("\r\n", "\n")


def sheets_of(path) -> list[tuple[str, str]]:
    """(sheet name, part) in workbook order, read with ElementTree."""
    with zipfile.ZipFile(path) as z:
        workbook = ET.fromstring(z.read("xl/workbook.xml"))
        rels = ET.fromstring(z.read("xl/_rels/workbook.xml.rels"))
    targets = {r.get("Id"): r.get("Target") for r in rels.iter(REL_NS + "Relationship")}
    return [(s.get("name"), "xl/" + targets[s.get(R_ID)].lstrip("/").removeprefix("xl/"))
            for s in workbook.iter(MAIN_NS + "sheet")]


def buttons_of(path) -> dict[str, list[tuple[str, str]]]:
    """Sheet -> [(label, macro)] read from the VML drawings with plain regular expressions."""
    out = {}
    with zipfile.ZipFile(path) as z:
        for name, part in sheets_of(path):
            rels_part = part.replace("worksheets/", "worksheets/_rels/") + ".rels"
            legacy = re.search(r'<legacyDrawing[^>]*r:id="([^"]+)"', z.read(part).decode())
            if not legacy:
                continue
            rels = z.read(rels_part).decode()
            target = re.search(rf'Id="{legacy.group(1)}"[^>]*Target="([^"]+)"|Target="([^"]+)"[^>]*Id="{legacy.group(1)}"',
                               rels)
            target = target.group(1) or target.group(2)
            vml = z.read("xl/drawings/" + Path(target).name).decode()
            for shape in re.findall(r"<v:shape .*?</v:shape>", vml, re.S):
                if 'ObjectType="Button"' in shape:
                    label = re.sub(r"<[^>]+>", "", re.search(r"<v:textbox.*?</v:textbox>", shape, re.S).group(0))
                    macro = re.search(r"<x:FmlaMacro>\[0\]!([^<]+)</x:FmlaMacro>", shape).group(1)
                    label, macro = html.unescape(label), html.unescape(macro)
                    out.setdefault(name, []).append((label, macro))
    return out


def public_subs(source: str) -> set[str]:
    return set(re.findall(r"^(?:Public\s+)?Sub\s+(\w+)\s*\(", source, re.M))


# --- the package ----------------------------------------------------------------------

def test_both_files_are_macro_enabled_packages(built):
    for kind, main_type in (("xlsm", "application/vnd.ms-excel.sheet.macroEnabled.main+xml"),
                            ("xlam", "application/vnd.ms-excel.addin.macroEnabled.main+xml")):
        with zipfile.ZipFile(built[kind]) as z:
            assert z.testzip() is None
            types = z.read("[Content_Types].xml").decode()
            assert f'PartName="/xl/workbook.xml" ContentType="{main_type}"' in types
            assert 'Extension="bin" ContentType="application/vnd.ms-office.vbaProject"' in types
            rels = z.read("xl/_rels/workbook.xml.rels").decode()
            assert re.search(r'Type="http://schemas.microsoft.com/office/2006/relationships/vbaProject" '
                             r'Target="vbaProject.bin"', rels)
            for name in z.namelist():
                if name.endswith((".xml", ".rels", ".vml")):
                    ET.fromstring(z.read(name))  # every XML part is well formed


def test_tool_workbook_has_the_tool_sheets_and_the_xlwings_config(built):
    expected = commands.new_tool_workbook().sheetnames + [build.CONFIG_SHEET]
    assert [name for name, _ in sheets_of(built["xlsm"])] == expected
    assert [name for name, _ in sheets_of(built["xlam"])] == [build.CONFIG_SHEET]
    for kind in ("xlsm", "xlam"):
        keys = [(row.get("A"), row.get("B")) for row in cell_texts(built[kind], build.CONFIG_SHEET)]
        # xlwings reads column A down to the first blank key; a key there wins over the
        # user's own xlwings.conf file, so the interpreter is deliberately not one of them
        assert [k for k in keys if k[0]] == [("UDF Modules", "addin.excel.udf")]


def cell_texts(path, sheet: str) -> list[dict[str, str]]:
    """Per row, column letter -> text of the string cells of ``sheet`` (openpyxl will not
    open an .xlam, so the sheet XML is read directly)."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read(dict(sheets_of(path))[sheet]))
        shared = []
        if "xl/sharedStrings.xml" in z.namelist():
            shared = ["".join(si.itertext()) for si in ET.fromstring(z.read("xl/sharedStrings.xml"))]
    rows = []
    for row in root.iter(MAIN_NS + "row"):
        values = {}
        for c in row.iter(MAIN_NS + "c"):
            column = re.match(r"[A-Z]+", c.get("r")).group(0)
            if c.get("t") == "inlineStr":
                values[column] = "".join(c.find(MAIN_NS + "is").itertext())
            elif c.get("t") == "s":
                values[column] = shared[int(c.find(MAIN_NS + "v").text)]
        rows.append(values)
    return rows


# --- the VBA project --------------------------------------------------------------------

@pytest.mark.parametrize("kind, ours", [("xlsm", build.XLSM_MODULES), ("xlam", build.XLAM_MODULES)])
def test_every_module_extracted_by_olevba_equals_its_source(built, kind, ours):
    extracted = modules_of(built[kind])
    sheets = sheets_of(built[kind])
    documents = ["ThisWorkbook"] + [f"Sheet{i + 1}" for i in range(len(sheets))]
    assert set(extracted) == set(documents) | {"xlwings", "Dictionary"} | set(ours)
    # our modules: the .bas files (the add-in's UDF wrappers for an add-in, see
    # test_excel_wiring), byte for byte apart from line endings
    for name in ours:
        assert lf(extracted[name]) == lf(build.our_module(name, kind).source), name
    # xlwings's standalone module, as installed
    assert lf(extracted["xlwings"]) == lf((XLWINGS_DIR / "xlwings.bas").read_text(encoding="cp1252"))
    # the class: every line of the exported .cls after its VERSION/BEGIN/END header
    cls = lf((XLWINGS_DIR / "addin" / "Dictionary.cls").read_text(encoding="cp1252")).split("\n")
    body = cls[cls.index("END") + 1:]
    stored = lf(extracted["Dictionary"]).split("\n")
    assert [line for line in stored if not line.startswith("Attribute ")] == \
           [line for line in body if not line.startswith("Attribute ")]
    assert set(line for line in body if line.startswith("Attribute ")) <= set(stored)
    for name in documents:
        assert f'Attribute VB_Name = "{name}"' in extracted[name]


def test_code_names_of_workbook_and_sheets_match_the_document_modules(built):
    with zipfile.ZipFile(built["xlsm"]) as z:
        assert re.search(r'<workbookPr [^>]*codeName="ThisWorkbook"', z.read("xl/workbook.xml").decode())
        for i, (name, part) in enumerate(sheets_of(built["xlsm"])):
            assert re.search(rf'<sheetPr [^>]*codeName="Sheet{i + 1}"', z.read(part).decode()), name


# --- buttons and ribbon -----------------------------------------------------------------

def test_buttons_sit_where_the_sheet_specs_put_them_and_run_existing_macros(built):
    buttons = buttons_of(built["xlsm"])
    expected = {}
    for b in build.tool_buttons():
        expected.setdefault(b.sheet, []).append((b.label, b.macro))
    assert buttons == expected
    assert [label for label, _ in buttons["Input"]] == ["Read", "Vertical", "Steering", "Roll", "Map", "Export",
                                                        "Sensitivity", "Solve targets"]
    assert [label for label, _ in buttons["Vertical figure"]] == ["Plot", "Delete"]
    assert buttons["Sensitivity"] == [("Sensitivity", "SK_Sensitivity")]
    assert buttons["Targets"] == [("Solve targets", "SK_Targets"), ("Apply proposal", "SK_Apply")]
    subs = public_subs(modules_of(built["xlsm"])["SuspensionButtons"])
    for sheet, items in buttons.items():
        for label, macro in items:
            assert macro in subs, f"{sheet} button {label}: no Sub {macro}"


def _excel_column_px(width: float) -> int:
    """Excel's column-width-to-pixel rule for Calibri 11 (maximum digit width 7 px)."""
    return int(((256 * width + int(128 / 7)) / 256) * 7)


def _vml_parts(path):
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n).decode() for n in z.namelist() if n.endswith(".vml")}


def test_vml_shape_ids_sit_in_contiguous_blocks_of_their_own(built):
    seen = set()
    for name, vml in _vml_parts(built["xlsm"]).items():
        [data] = re.findall(r'<o:idmap[^>]*data="([^"]+)"', vml)
        blocks = [int(b) for b in data.split(",")]
        assert blocks == list(range(blocks[0], blocks[0] + len(blocks))), (name, data)   # contiguous
        assert not seen & set(blocks), name                    # no block shared by two drawings
        seen |= set(blocks)
        for shape_id in re.findall(r'<v:shape [^>]*id="_x0000_s(\d+)"', vml):
            assert int(shape_id) // 1024 in blocks, (name, shape_id)


def test_each_button_sits_where_its_anchor_says_and_in_view_on_a_small_screen(built):
    """margin-left/-top of every button agree with its x:Anchor cell and offset (Excel's
    column-width-to-pixel rule), and the buttons show on a 1366x768 screen at 100 %
    zoom without scrolling (about 1300 x 450 px of grid below the ribbon)."""
    with zipfile.ZipFile(built["xlsm"]) as z:
        parts = {n: z.read(n).decode() for n in z.namelist() if n.endswith((".xml", ".rels", ".vml"))}
    checked = 0
    for sheet, part in sheets_of(built["xlsm"]):
        xml = parts[part]
        legacy = re.search(r'<legacyDrawing[^>]*r:id="([^"]+)"', xml)
        if not legacy:
            continue
        rels = parts[part.replace("worksheets/", "worksheets/_rels/") + ".rels"]
        target = re.search(rf'<Relationship[^>]*Id="{legacy.group(1)}"[^>]*>', rels).group(0)
        vml = parts["xl/drawings/" + Path(re.search(r'Target="([^"]+)"', target).group(1)).name]
        widths = {}
        for col in re.finditer(r"<col ([^>]*)/>", xml):
            a = dict(re.findall(r'(\w+)="([^"]*)"', col.group(1)))
            for i in range(int(a["min"]) - 1, int(a["max"])):
                widths[i] = _excel_column_px(float(a["width"]))
        heights = {int(a["r"]) - 1: float(a["ht"]) * 4 / 3 for a in
                   (dict(re.findall(r'(\w+)="([^"]*)"', m)) for m in re.findall(r"<row ([^>]*)>", xml))
                   if "ht" in a}
        for shape in re.findall(r"<v:shape .*?</v:shape>", vml, re.S):
            if 'ObjectType="Button"' not in shape:
                continue
            left = float(re.search(r"margin-left:([\d.]+)pt", shape).group(1)) / 0.75
            top = float(re.search(r"margin-top:([\d.]+)pt", shape).group(1)) / 0.75
            width = float(re.search(r"width:([\d.]+)pt", shape).group(1)) / 0.75
            height = float(re.search(r"height:([\d.]+)pt", shape).group(1)) / 0.75
            c0, dx0, r0, dy0, c1, dx1, r1, dy1 = map(int, re.search(r"<x:Anchor>([^<]+)</x:Anchor>",
                                                                   shape).group(1).split(","))
            col_px = lambda c: sum(widths.get(i, 64) for i in range(c))  # noqa: E731
            row_px = lambda r: sum(heights.get(i, 20) for i in range(r))  # noqa: E731
            assert left == pytest.approx(col_px(c0) + dx0), sheet
            assert left + width == pytest.approx(col_px(c1) + dx1), sheet
            assert top == pytest.approx(row_px(r0) + dy0) and top + height == pytest.approx(row_px(r1) + dy1)
            assert left + width <= 1300 and top + height <= 450, (sheet, left, top)
            checked += 1
    assert checked == 8 + 2 * 4 + 1 + 2     # Input; Plot and Delete on the four figure sheets; Sensitivity, Targets


def test_input_cells_carry_validation_and_the_input_style(built):
    ws = openpyxl.load_workbook(built["xlsm"])["Input"]
    rules = {str(r.sqref): r for r in ws.data_validations.dataValidation}
    by_key = {ws.cell(row=r, column=4).value: f"B{r}" for r in range(7, 7 + 22)}
    assert rules[by_key["frame"]].type == "list" and rules[by_key["frame"]].formula1 == '"cevt,iso"'
    assert rules[by_key["steer_mode"]].formula1 == '"ground,thesis"'
    steps = rules[by_key["steps"]]
    assert (steps.type, steps.operator, steps.formula1, steps.formula2) == ("whole", "between", "1", "10000")
    assert rules[by_key["brake_front_fraction"]].formula2 == "1" and rules[by_key["steps"]].allow_blank
    assert ws[by_key["steps"]].style == "Input" and ws["A7"].style != "Input"
    assert rules[by_key["travel_at"]].formula1 == '"wheel_centre,contact_patch"'     # a drop-down
    roll = rules[by_key["roll_deg"]]
    at = by_key["roll_deg"]                     # 0 < roll_deg <= 15, as the engine: a formula
    assert (roll.type, roll.formula1, roll.formula2) == ("custom", f"AND(ISNUMBER({at}),{at}>0,{at}<=15)", None)
    assert rules[by_key["roll_steps"]].type == "whole" and rules[by_key["tyre_width_mm"]].allow_blank
    assert by_key["map_rack_mm"] not in rules and ws[by_key["map_rack_mm"]].style == "Input"   # a list: free text
    for key in ("travel_at", "roll_deg", "map_rack_mm", "rack_travel_per_rev_mm"):
        assert ws[by_key[key]].comment is not None


def test_ribbon_tab_controls_call_the_callback_with_tags_it_handles(built):
    with zipfile.ZipFile(built["xlam"]) as z:
        rels = z.read("_rels/.rels").decode()
        assert re.search(r'Type="http://schemas.microsoft.com/office/2006/relationships/ui/extensibility" '
                         r'Target="customUI/customUI.xml"', rels)
        ribbon = ET.fromstring(z.read("customUI/customUI.xml"))
    ns = "{http://schemas.microsoft.com/office/2006/01/customui}"
    tab = ribbon.find(f"{ns}ribbon/{ns}tabs/{ns}tab")
    assert tab.get("label") == "Suspension"
    controls = [e for e in tab.iter(ns + "button")]
    assert [c.get("tag") for c in controls] == ["read", "export", "vertical", "steering", "roll", "map",
                                                "plot", "delete", "sensitivity", "targets", "apply"]
    vba = modules_of(built["xlam"])
    cases = dict(re.findall(r'Case "(\w+)": (\w+)', vba["SuspensionRibbon"]))
    buttons_subs = public_subs(vba["SuspensionButtons"])
    for control in controls:
        module, procedure = control.get("onAction").split(".")
        assert procedure in public_subs(vba[module]), control.get("onAction")
        assert re.search(rf"Sub {procedure}\(control As Object\)", vba[module])
        assert cases[control.get("tag")] in buttons_subs
    assert set(cases.values()) == set(build.BUTTON_MACROS.values())


def test_build_refuses_a_button_whose_macro_is_missing(monkeypatch):
    monkeypatch.setitem(build.BUTTON_MACROS, "plot", "SK_NoSuchMacro")
    with pytest.raises(build.BuildError, match="SK_NoSuchMacro"):
        build.build_xlsm()


# --- the committed files ----------------------------------------------------------------

@pytest.mark.parametrize("kind", ["xlsm", "xlam"])
def test_committed_workbooks_are_what_the_build_makes(built, kind):
    """Every part equal except docProps/core.xml (openpyxl stamps it with the build time)."""
    committed = REPO / "templates" / built[kind].name
    assert committed.is_file(), f"run python -m addin.build and commit {committed.name}"
    with zipfile.ZipFile(committed) as old, zipfile.ZipFile(built[kind]) as new:
        assert sorted(old.namelist()) == sorted(new.namelist())
        for name in new.namelist():
            if name != "docProps/core.xml":
                assert old.read(name) == new.read(name), f"{committed.name}: {name} is out of date"


# --- LibreOffice ----------------------------------------------------------------------

def soffice() -> str:
    path = shutil.which("soffice") or shutil.which("libreoffice")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("LibreOffice (soffice) is not installed, and CI must run this test")
        pytest.skip("LibreOffice (soffice) is not installed")
    return path


def libreoffice_round_trip(source: Path, tmp_path: Path) -> Path:
    """Open ``source`` in LibreOffice headless and save it again as .xlsm."""
    out = tmp_path / "out"
    subprocess.run([soffice(), f"-env:UserInstallation=file://{tmp_path / 'profile'}", "--headless",
                    "--norestore", "--infilter=Calc MS Excel 2007 VBA XML",
                    "--convert-to", "xlsm:Calc MS Excel 2007 VBA XML", "--outdir", str(out), str(source)],
                   check=True, capture_output=True, timeout=240)
    converted = out / (source.stem + ".xlsm")
    assert converted.is_file(), "LibreOffice wrote nothing"
    return converted


def code_lines(source: str) -> list[str]:
    """A module's code without attribute lines and trailing blank lines (LibreOffice
    rewrites attributes and adds a final line break when it saves a VBA project)."""
    return [line for line in lf(source).rstrip("\n").split("\n") if not line.startswith("Attribute ")]


def test_libreoffice_keeps_sheets_buttons_and_vba_of_the_tool_workbook(built, tmp_path):
    converted = libreoffice_round_trip(built["xlsm"], tmp_path)
    assert [n for n, _ in sheets_of(converted)] == [n for n, _ in sheets_of(built["xlsm"])]
    # LibreOffice resolves each button's macro in the VBA project and writes it back as
    # Module.Procedure: the button found our Sub in our module.
    found = {sheet: [(label, macro) for label, macro in items]
             for sheet, items in _lo_buttons(converted).items()}
    expected = {sheet: [(label, f"SuspensionButtons.{macro}") for label, macro in items]
                for sheet, items in buttons_of(built["xlsm"]).items()}
    assert found == expected
    before, after = modules_of(built["xlsm"]), modules_of(converted)
    assert set(after) == set(before)
    for name in before:
        if name == "Dictionary":  # LibreOffice adds its own class header and footer lines
            assert _in_order(code_lines(before[name]), code_lines(after[name]))
        else:
            assert code_lines(after[name]) == code_lines(before[name]), name


def _in_order(lines: list[str], within: list[str]) -> bool:
    rest = iter(within)
    return all(any(line == other for other in rest) for line in lines)


def test_libreoffice_opens_the_add_in_with_its_vba_and_ribbon(built, tmp_path):
    converted = libreoffice_round_trip(built["xlam"], tmp_path)
    assert [n for n, _ in sheets_of(converted)] == [build.CONFIG_SHEET]
    before, after = modules_of(built["xlam"]), modules_of(converted)
    assert set(after) == set(before)
    for name in build.XLAM_MODULES:
        assert code_lines(after[name]) == code_lines(before[name]), name
    with zipfile.ZipFile(converted) as z:
        assert b'label="Suspension"' in z.read("customUI/customUI.xml")


def _lo_buttons(path) -> dict[str, list[tuple[str, str]]]:
    """Buttons as LibreOffice writes them: VML shapes whose macro has no "[0]!" prefix."""
    out = {}
    with zipfile.ZipFile(path) as z:
        for name, part in sheets_of(path):
            rels_part = part.replace("worksheets/", "worksheets/_rels/") + ".rels"
            if rels_part not in z.namelist():
                continue
            rels = z.read(rels_part).decode()
            for target in re.findall(r'Target="([^"]+\.vml)"', rels):
                vml = z.read("xl/drawings/" + Path(target).name).decode()
                for shape in re.findall(r"<v:shape .*?</v:shape>", vml, re.S):
                    macro = re.search(r"<x:FmlaMacro>([^<]+)</x:FmlaMacro>", shape)
                    if 'ObjectType="Button"' in shape and macro:
                        label = re.sub(r"<[^>]+>", "", re.search(r"<v:textbox.*?</v:textbox>", shape, re.S).group(0))
                        out.setdefault(name, []).append((label.strip(), macro.group(1)))
    return out


# --- packaging of any .xlsx ---------------------------------------------------------------

MINIMAL_XLSX = {  # a workbook as another writer might make it: no <sheetPr>, a table
    "[Content_Types].xml": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
        '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
        '<Default Extension="xml" ContentType="application/xml"/>'
        '<Override PartName="/xl/workbook.xml" ContentType="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet.main+xml"/>'
        '<Override PartName="/xl/worksheets/sheet1.xml" ContentType="application/vnd.openxmlformats-officedocument.spreadsheetml.worksheet+xml"/>'
        '<Override PartName="/xl/tables/table1.xml" ContentType="application/vnd.openxmlformats-officedocument.spreadsheetml.table+xml"/>'
        '</Types>',
    "_rels/.rels": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/relationships/officeDocument" Target="xl/workbook.xml"/>'
        '</Relationships>',
    "xl/workbook.xml": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<workbook xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main" '
        'xmlns:r="http://schemas.openxmlformats.org/officeDocument/2006/relationships">'
        '<sheets><sheet name="Data" sheetId="1" r:id="rId1"/></sheets></workbook>',
    "xl/_rels/workbook.xml.rels": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/relationships/worksheet" Target="worksheets/sheet1.xml"/>'
        '</Relationships>',
    "xl/worksheets/sheet1.xml": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<worksheet xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main" '
        'xmlns:r="http://schemas.openxmlformats.org/officeDocument/2006/relationships">'
        '<cols><col min="4" max="4" width="30" customWidth="1"/></cols>'
        '<sheetData><row r="1"><c r="A1" t="inlineStr"><is><t>a</t></is></c></row></sheetData>'
        '<tableParts count="1"><tablePart r:id="rId1"/></tableParts></worksheet>',
    "xl/worksheets/_rels/sheet1.xml.rels": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/relationships/table" Target="../tables/table1.xml"/>'
        '</Relationships>',
    "xl/tables/table1.xml": '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
        '<table xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main" id="1" name="T" '
        'displayName="T" ref="A1:A2"><tableColumns count="1"><tableColumn id="1" name="a"/></tableColumns></table>',
}


def test_packaging_works_on_an_xlsx_from_another_writer(tmp_path):
    from addin.build import vbaproject, xlsm

    data = io.BytesIO()
    with zipfile.ZipFile(data, "w") as z:
        for name, text in MINIMAL_XLSX.items():
            z.writestr(name, text)
    modules = [vbaproject.document_module("ThisWorkbook", vbaproject.WORKBOOK_BASE),
               vbaproject.document_module("Sheet1", vbaproject.WORKSHEET_BASE),
               vbaproject.standard_module('Attribute VB_Name = "M"\nSub Go()\nEnd Sub\n')]
    buttons = [xlsm.FormButton("Data", "C2", "Go & back", "Go"), xlsm.FormButton("Data", "D2", "Go", "Go")]
    out = tmp_path / "other.xlsm"
    out.write_bytes(xlsm.package(data.getvalue(), vbaproject.build_vba_project("P", modules), "xlsm", buttons))
    assert buttons_of(out) == {"Data": [("Go & back", "Go"), ("Go", "Go")]}
    with zipfile.ZipFile(out) as z:
        sheet = z.read("xl/worksheets/sheet1.xml").decode()
        vml = z.read("xl/drawings/vmlDrawing1.vml").decode()
        ET.fromstring(sheet)
    assert sheet.index("<legacyDrawing") < sheet.index("<tableParts")  # CT_Worksheet order
    assert '<sheetPr codeName="Sheet1"/>' in sheet
    # the first button stops short of the second (column C is 64 px wide), the second is
    # the full width inside column D (width 30 = 210 px by Excel's rule)
    anchors = re.findall(r"<x:Anchor>([^<]+)</x:Anchor>", vml)
    assert anchors == ["2, 0, 1, 0, 2, 58, 2, 10", "3, 0, 1, 0, 3, 120, 2, 10"]
    assert set(modules_of(out)) == {"ThisWorkbook", "Sheet1", "M"}


def test_packaging_refuses_what_it_cannot_do():
    from addin.build import xlsm

    wb = commands.new_tool_workbook()
    data = io.BytesIO()
    wb.save(data)
    xlsx = data.getvalue()
    with pytest.raises(xlsm.PackageError, match="no sheet 'Nope'"):
        xlsm.package(xlsx, b"", "xlsm", [xlsm.FormButton("Nope", "A1", "x", "X")])
    with pytest.raises(xlsm.PackageError, match="kind must be one of"):
        xlsm.package(xlsx, b"", "xlsx")
    with pytest.raises(xlsm.PackageError, match="ribbon belongs in an .xlam"):
        xlsm.package(xlsx, b"", "xlam")
