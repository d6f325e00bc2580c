"""Build the macro-enabled tool workbook and the add-in from sources: ``python -m addin.build``.

Writes ``templates/SuspensionKinematics.xlsm`` (the thesis's tool workbook: the sheets of
``addin.commands.new_tool_workbook`` with form buttons and the VBA project) and
``templates/SuspensionKinematics.xlam`` (an add-in with the "Suspension" ribbon tab that
works on the active workbook). Both carry, as VBA modules:

* xlwings's own standalone modules from the installed xlwings package (``xlwings.bas``
  and its ``Dictionary`` class), so users need no separate xlwings add-in;
* ``addin/vba/SuspensionButtons.bas`` (the button macros), ``addin/vba/xlwings_udfs.bas``
  (the UDF wrappers) and, in the add-in, ``addin/vba/SuspensionRibbon.bas`` (the ribbon
  callback, ribbon from ``addin/vba/customUI.xml``);
* a document module for the workbook and for every sheet.

Each workbook has an ``xlwings.conf`` sheet (xlwings's sheet settings) naming the UDF
module, with notes on how to point xlwings at another Python. The build refuses to
write a workbook whose buttons or ribbon controls name a macro the VBA does not define.
"""

from __future__ import annotations

import argparse
import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import xlwings
from openpyxl import Workbook

from addin import actions, commands
from addin.build import vbaproject
from addin.build import xlsm
from addin.sheets.toolbook import input_spec

VBA_DIR = Path(__file__).resolve().parent / "vba"
TEMPLATES = Path(__file__).resolve().parents[2] / "templates"
PROJECT_NAME = "SuspensionKinematics"
XLSM_NAME = f"{PROJECT_NAME}.xlsm"
XLAM_NAME = f"{PROJECT_NAME}.xlam"

#: headless command of a ButtonSpec -> the VBA macro its form button runs
BUTTON_MACROS = {"read": "SK_Read", "vertical": "SK_Vertical", "steering": "SK_Steering",
                 "roll": "SK_Roll", "map": "SK_Map",
                 "export": "SK_Export", "plot": "SK_Plot", "delete": "SK_Delete",
                 "sensitivity": "SK_Sensitivity",
                 "targets": "SK_Targets",
                 "apply": "SK_Apply"}
XLSM_MODULES = ("SuspensionButtons", "xlwings_udfs")
XLAM_MODULES = ("SuspensionButtons", "SuspensionRibbon", "xlwings_udfs")

CONFIG_SHEET = "xlwings.conf"
#: xlwings reads key/value pairs from A1 down to the first blank key; a key present here
#: wins over the user's %USERPROFILE%\.xlwings\xlwings.conf, so the interpreter is not set
#: here but added by the user when needed (see docs/windows_install.md).
CONFIG = (("UDF Modules", "addin.excel.udf"),)
CONFIG_NOTES = (
    "xlwings settings of this workbook: one key in column A, its value in column B, no blank rows.",
    "UDF Modules: the Python module of the worksheet functions SK_CHAR, SK_GAIN, SK_SWEEP.",
    "To use a Python that is not the one on PATH, add a row: Interpreter_Win | full path of its "
    "python.exe (or run 'python -m xlwings.cli config create --force' once with that Python).",
    "Show Console | TRUE shows Python's console window, to see what it prints.",
)

_PROCEDURE = re.compile(r"^\s*(?:Public\s+|Private\s+)?(Sub|Function)\s+(\w+)\s*\(", re.IGNORECASE | re.MULTILINE)


class BuildError(RuntimeError):
    """Sources that do not make a working workbook."""


def xlwings_modules() -> list[vbaproject.Module]:
    """xlwings's standalone VBA (module ``xlwings`` and class ``Dictionary``) from the installed package."""
    package = Path(xlwings.__file__).resolve().parent
    return [vbaproject.standard_module((package / "xlwings.bas").read_text(encoding="cp1252")),
            vbaproject.class_module((package / "addin" / "Dictionary.cls").read_text(encoding="cp1252"))]


def our_module(name: str, kind: str = "xlsm") -> vbaproject.Module:
    """The module ``addin/build/vba/<name>.bas`` for a workbook of ``kind`` ("xlsm"/"xlam").

    The UDF wrappers are written for the tool workbook (``ThisWorkbook``); in the add-in
    they pass ``ActiveWorkbook`` instead, as xlwings's generator writes them for an .xlam.
    """
    source = (VBA_DIR / f"{name}.bas").read_text(encoding="cp1252")
    if name == "xlwings_udfs" and kind == "xlam":
        source = source.replace(", ThisWorkbook, Application.Caller)", ", ActiveWorkbook, Application.Caller)")
    return vbaproject.standard_module(source)


def ribbon_xml() -> str:
    return (VBA_DIR / "customUI.xml").read_text(encoding="utf-8")


def ribbon_actions(xml: str) -> list[tuple[str, str]]:
    """(onAction macro, tag) of every ribbon control."""
    return [(e.get("onAction"), e.get("tag")) for e in ET.fromstring(xml).iter()
            if e.get("onAction") is not None]


def public_procedures(modules: list[vbaproject.Module]) -> set[str]:
    """Names a button or ribbon may call: ``Proc`` and ``Module.Proc`` of every public Sub."""
    names = set()
    for module in modules:
        for match in _PROCEDURE.finditer(module.source):
            if match.group(1).lower() == "sub" and not match.group(0).lstrip().lower().startswith("private"):
                names |= {match.group(2), f"{module.name}.{match.group(2)}"}
    return names


def _with_config_sheet(wb: Workbook) -> bytes:
    """``wb`` plus the xlwings.conf sheet, saved as .xlsx bytes."""
    ws = wb.create_sheet(CONFIG_SHEET)
    for row, (key, value) in enumerate(CONFIG, start=1):
        ws.cell(row, 1, key)
        ws.cell(row, 2, value)
    for row, note in enumerate(CONFIG_NOTES, start=1):
        ws.cell(row, 4, note)
    ws.column_dimensions["A"].width = 18
    ws.column_dimensions["B"].width = 40
    out = io.BytesIO()
    wb.save(out)
    return out.getvalue()


def _vba_project(xlsx: bytes, names: tuple[str, ...], kind: str) -> tuple[bytes, list[vbaproject.Module]]:
    modules = [vbaproject.document_module(xlsm.WORKBOOK_CODE_NAME, vbaproject.WORKBOOK_BASE)]
    modules += [vbaproject.document_module(xlsm.sheet_code_name(i), vbaproject.WORKSHEET_BASE)
                for i, _ in enumerate(xlsm.sheet_names(xlsx))]
    modules += xlwings_modules() + [our_module(name, kind) for name in names]
    return vbaproject.build_vba_project(PROJECT_NAME, modules), modules


def tool_buttons() -> list[xlsm.FormButton]:
    """The form buttons of the tool workbook, from the sheet specs that lay it out."""
    specs = [input_spec({}, [])] + actions.blank_sheets()
    return [xlsm.FormButton(spec.name, b.anchor, b.label, BUTTON_MACROS[b.command], dx_px=b.dx_px)
            for spec in specs for b in spec.buttons]


def build_xlsm() -> bytes:
    """The tool workbook with buttons, VBA and UDF wrappers."""
    xlsx = _with_config_sheet(commands.new_tool_workbook())
    project, modules = _vba_project(xlsx, XLSM_MODULES, "xlsm")
    buttons = tool_buttons()
    _check_macros([b.macro for b in buttons], modules, "button")
    return xlsm.package(xlsx, project, "xlsm", buttons)


def build_xlam() -> bytes:
    """The add-in: the ribbon tab, the same macros and UDFs, only the xlwings.conf sheet."""
    wb = Workbook()
    wb.remove(wb.active)
    xlsx = _with_config_sheet(wb)
    project, modules = _vba_project(xlsx, XLAM_MODULES, "xlam")
    ribbon = ribbon_xml()
    _check_macros([macro for macro, _ in ribbon_actions(ribbon)], modules, "ribbon control")
    return xlsm.package(xlsx, project, "xlam", ribbon_xml=ribbon)


def _check_macros(macros: list[str], modules: list[vbaproject.Module], what: str) -> None:
    known = public_procedures(modules)
    missing = sorted({m for m in macros if m not in known})
    if missing:
        raise BuildError(f"{what} macro {', '.join(missing)} is not a public Sub of the VBA project")


def build(folder: Path = TEMPLATES) -> list[Path]:
    """Write both files into ``folder``; returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, data in ((XLSM_NAME, build_xlsm()), (XLAM_NAME, build_xlam())):
        path = folder / name
        path.write_bytes(data)
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m addin.build", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=TEMPLATES, help="folder to write into (default: templates/)")
    args = parser.parse_args(argv)
    for path in build(args.out):
        print(f"wrote {path} ({path.stat().st_size:,} bytes)")
    return 0

