"""Wiring between the VBA in the built workbooks and the Python it calls, and the button
logic of addin.actions, which must draw what the headless commands draw.

Excel cannot run here, so the VBA is read as text (extracted by olevba from the built
files) and every name it hands to Python is resolved in Python; the live-Excel edges
(addin.excel.entry, addin.excel.render) are only imported.
"""

import ast
import importlib
import inspect
import io
import re
import os
import shutil
import signal
import subprocess
import sys
import types
from datetime import datetime
from pathlib import Path

import openpyxl
import pytest
from oletools.olevba import VBA_Parser

from addin.build import vbaproject
from addin.build import workbook as build
from addin import commands
from addin import actions
from addin.excel import udf
from addin.errors import WorkbookError
from addin.sheets.figures import FIGURE_SHEETS
from addin.sheets.render_openpyxl import render_sheet
from addin.templateio.template import TEMPLATE_SHEET, read_template, sheet_grid
from addin.sheets.toolbook import INPUT

REPO = Path(__file__).resolve().parent.parent
CLOCK = datetime(2024, 5, 13, 13, 5, 1)


@pytest.fixture(scope="module")
def vba(tmp_path_factory):
    """Module name -> code of the VBA in the freshly built .xlsm and .xlam."""
    folder = tmp_path_factory.mktemp("built")
    build.build(folder)
    out = {}
    for kind in ("xlsm", "xlam"):
        parser = VBA_Parser(str(folder / f"{build.PROJECT_NAME}.{kind}"))
        out[kind] = {Path(name).stem: code for _, _, name, code in parser.extract_macros()}
        parser.close()
    return out


# --- RunPython ------------------------------------------------------------------------

def run_python_calls(code: str) -> list[tuple[str, str, int]]:
    """(module, function, number of arguments) of every RunPython call in ``code``."""
    calls = []
    for line in code.splitlines():
        match = re.search(r'RunPython "import ([\w.]+); ([\w.]+)\.(\w+)\((.*)$', line)
        if not match:
            continue
        imported, qualifier, function, rest = match.groups()
        assert imported == qualifier, line
        arguments = rest.count("SK_PyText(")
        assert rest.rstrip().endswith(')"'), f"command must close its call: {line}"
        calls.append((imported, function, arguments))
    return calls


@pytest.mark.parametrize("kind", ["xlsm", "xlam"])
def test_every_run_python_command_names_a_python_function_that_exists(vba, kind):
    ours = build.XLSM_MODULES if kind == "xlsm" else build.XLAM_MODULES
    calls = [call for name in ours for call in run_python_calls(vba[kind][name])]
    assert {f for _, f, _ in calls} == {"read", "vertical", "steering", "roll", "map", "export", "plot", "delete",
                                        "sensitivity", "targets", "apply"}
    for module_name, function, arguments in calls:
        function_object = getattr(importlib.import_module(module_name), function)
        assert callable(function_object)
        inspect.signature(function_object).bind(*["text"] * arguments)  # VBA passes this many


def test_button_macros_each_run_one_python_entry_point(vba):
    code = vba["xlsm"]["SuspensionButtons"]
    for macro in build.BUTTON_MACROS.values():
        body = re.search(rf"Sub {macro}\(\)(.*?)End Sub", code, re.S).group(1)
        assert len(run_python_calls(body)) == 1, macro
        assert run_python_calls(body)[0][1] == macro.removeprefix("SK_").lower()


# --- UDF wrappers -----------------------------------------------------------------------

def decorated_udfs() -> dict[str, ast.FunctionDef]:
    """Functions in addin/excel/udf.py decorated with @xw.func, read from the source."""
    tree = ast.parse((REPO / "addin" / "excel" / "udf.py").read_text())
    return {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)
            and any(ast.unparse(d) == "xw.func" for d in node.decorator_list)}


def test_every_udf_wrapper_matches_a_decorated_python_function(vba):
    for kind in ("xlsm", "xlam"):
        code = vba[kind]["xlwings_udfs"]
        wrappers = {name: params for name, params in re.findall(r"^Function (\w+)\(([^)]*)\)", code, re.M)}
        functions = decorated_udfs()
        assert set(wrappers) == set(functions)
        for name, params in wrappers.items():
            signature = inspect.signature(getattr(udf, name))
            vba_params = [p.strip() for p in params.split(",")]
            expected = [("Optional " if p.default is not p.empty else "") + p.name
                        for p in signature.parameters.values()]
            assert vba_params == expected, name
            arguments = ", ".join(signature.parameters)
            book = "ThisWorkbook" if kind == "xlsm" else "ActiveWorkbook"
            call = f'{name} = XLPy.CallUDF("addin.excel.udf", "{name}", Array({arguments}), {book}, Application.Caller)'
            assert call in code, name


def xlwings_generator():
    """xlwings's own UDF-wrapper generator (xlwings/udfs.py), for its text only.

    xlwings.udfs imports pywin32 at the top; none of it is used to write the VBA text, so
    those three modules are replaced by empty ones for this import and removed after.
    """
    stubs = {name: types.ModuleType(name) for name in ("pythoncom", "pywintypes", "win32com", "win32com.client")}
    stubs["pythoncom"].CoInitialize = lambda: None
    stubs["pywintypes"].com_error = Exception
    stubs["win32com.client"].Dispatch = None
    saved = {name: sys.modules.get(name) for name in [*stubs, "xlwings.udfs"]}
    sys.modules.update(stubs)
    try:
        module = importlib.import_module("xlwings.udfs")
        return module.xlfunc, module.generate_vba_wrapper
    finally:
        for name, old in saved.items():
            if old is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = old


@pytest.mark.parametrize("kind", ["xlsm", "xlam"])
def test_udf_module_is_exactly_what_xlwings_import_functions_writes(kind):
    """The UDF wrappers in each built file are what xlwings's generator writes for a
    workbook of that kind (an add-in passes ActiveWorkbook, the tool workbook ThisWorkbook)."""
    from xlwings.utils import VBAWriter

    xlfunc, generate = xlwings_generator()
    module = types.ModuleType("addin.excel.udf")
    for name in decorated_udfs():
        f = getattr(udf, name)  # a copy, so that xlfunc's attributes stay off addin.excel.udf
        setattr(module, name, xlfunc(types.FunctionType(f.__code__, f.__globals__, name, f.__defaults__)))
    text = io.StringIO()
    writer = VBAWriter(text)  # the header lines as xlwings.udfs.import_udfs writes them
    writer.writeln('Attribute VB_Name = "xlwings_udfs"')
    writer.writeln("'Autogenerated code by xlwings - changes will be lost with next import!")
    writer.writeln("""#Const App = "Microsoft Excel" 'Adjust when using outside of Excel""")
    name = build.XLSM_NAME if kind == "xlsm" else build.XLAM_NAME
    generate("addin.excel.udf", module, text, types.SimpleNamespace(Name=name))
    assert build.our_module("xlwings_udfs", kind).source == vbaproject.crlf(text.getvalue())
    if kind == "xlsm":  # the source file itself is the tool workbook's
        assert (REPO / "addin" / "build" / "vba" / "xlwings_udfs.bas").read_text() == text.getvalue()


def test_excel_side_modules_import_here():
    for name in ("addin.excel.entry", "addin.excel.render"):
        importlib.import_module(name)


# --- the button logic, against the headless commands -------------------------------------

def cells_of(wb) -> actions.Cells:
    return actions.Cells({ws.title: sheet_grid(ws) for ws in wb.worksheets})


def grids_after(specs, wb=None) -> dict:
    """Cell values of ``specs`` drawn with the headless renderer."""
    wb = wb or openpyxl.Workbook()
    for spec in specs:
        render_sheet(wb, spec)
    return {spec.name: sheet_grid(wb[spec.name]) for spec in specs}


@pytest.fixture
def tool():
    wb = commands.new_tool_workbook()
    commands.apply_template(wb, read_template(commands.EXAMPLE_TEMPLATE), commands.EXAMPLE_TEMPLATE.name)
    return wb


def test_read_draws_the_input_sheet_the_headless_read_draws(tool):
    fresh = commands.new_tool_workbook()
    table = read_template(commands.EXAMPLE_TEMPLATE)
    specs = actions.read_specs(table, cells_of(fresh), commands.EXAMPLE_TEMPLATE.name)
    assert [s.name for s in specs] == ["Cover", INPUT]      # the Cover says what was read
    assert grids_after(specs)[INPUT] == sheet_grid(tool[INPUT])
    assert grids_after(specs)["Cover"] == sheet_grid(tool["Cover"])


def test_read_into_a_workbook_without_tool_sheets_sets_them_up():
    specs = actions.read_specs(read_template(commands.EXAMPLE_TEMPLATE),
                                    actions.Cells({"Sheet1": [[None]]}), "t.xlsx")
    assert [s.name for s in specs] == commands.new_tool_workbook().sheetnames


def test_read_adds_a_figure_sheet_that_was_deleted(tool):
    del tool["Steering figure"]
    specs = actions.read_specs(read_template(commands.EXAMPLE_TEMPLATE), cells_of(tool), "t.xlsx")
    assert [s.name for s in specs] == ["Cover", INPUT, "Steering figure"]


@pytest.mark.parametrize("kind", ["vertical", "steering", "roll", "map"])
def test_a_run_draws_the_run_and_figure_sheets_the_headless_run_draws(tool, kind):
    outcome = actions.run_outcome(kind, "first try", cells_of(tool), CLOCK)
    headless = commands.add_run(tool, kind, "first try", clock=lambda: CLOCK)
    assert outcome.name == headless.name == "13 05 01 " + kind[0]     # v, s, r, m
    drawn = grids_after(outcome.specs)
    assert drawn[outcome.name] == sheet_grid(tool[headless.name])
    assert drawn[FIGURE_SHEETS[kind]] == sheet_grid(tool[FIGURE_SHEETS[kind]])
    assert [c.title for c in outcome.specs[0].charts]  # the run sheet carries its charts


def test_a_run_brings_back_a_deleted_figure_sheet_as_the_headless_run_does(tool):
    del tool["Steering figure"]
    outcome = actions.run_outcome("steering", "", cells_of(tool), CLOCK)
    commands.add_run(tool, "steering", "", clock=lambda: CLOCK)
    assert grids_after(outcome.specs)["Steering figure"] == sheet_grid(tool["Steering figure"])


def test_plot_and_delete_draw_what_the_headless_plot_draws(tool):
    commands.add_run(tool, "vertical", "a", clock=lambda: CLOCK)
    commands.add_run(tool, "vertical", "b", clock=lambda: CLOCK.replace(second=2))
    runs = ["13 05 01 v", "13 05 02 v"]
    commands.plot_runs(tool, runs)
    flagged = cells_of(tool)
    spec = actions.plot_spec("vertical", flagged)
    assert grids_after([spec])["Vertical figure"] == sheet_grid(tool["Vertical figure"])
    assert len(spec.charts) and all(len(c.series) == 2 for c in spec.charts)
    cleared = actions.delete_spec("vertical", flagged)
    assert all(not c.series for c in cleared.charts)
    commands.plot_runs(tool, [])
    assert grids_after([cleared])["Vertical figure"] == sheet_grid(tool["Vertical figure"])


def test_plot_keeps_working_from_the_figure_copy_when_a_run_sheet_is_gone(tool):
    commands.add_run(tool, "vertical", "a", clock=lambda: CLOCK)
    commands.plot_runs(tool, ["13 05 01 v"])
    del tool["13 05 01 v"]
    spec = actions.plot_spec("vertical", cells_of(tool))
    assert all(len(c.series) == 1 for c in spec.charts)


def test_export_writes_the_cells_the_headless_export_writes(tool, tmp_path):
    template = tmp_path / "template.xlsx"
    shutil.copy(commands.EXAMPLE_TEMPLATE, template)
    path = tmp_path / "tool.xlsx"
    commands.save_workbook(tool, path)
    result = commands.export_command(path, template, "for review", clock=lambda: CLOCK)
    original = openpyxl.load_workbook(commands.EXAMPLE_TEMPLATE)[TEMPLATE_SHEET]
    exported = openpyxl.load_workbook(template)[TEMPLATE_SHEET]
    grid = sheet_grid(original)
    used = openpyxl.utils.column_index_from_string(result.first_column) - 2
    new = actions.export_cells(cells_of(tool), TEMPLATE_SHEET, grid, used, "for review", CLOCK)
    assert new
    for (row, col), value in new.items():
        assert original.cell(row, col).value is None
        assert exported.cell(row, col).value == value


def test_user_mistakes_are_refused_with_plain_words(tool):
    with pytest.raises(WorkbookError, match="'Input' is not a figure sheet"):
        actions.figure_kind("Input")
    with pytest.raises(WorkbookError, match="click Read first"):
        actions.run_outcome("vertical", "", actions.Cells({"Sheet1": [[None]]}), CLOCK)
    broken = cells_of(tool)
    row = next(r for r in broken.grids[INPUT] if "hp7" in r)
    row[row.index("hp7") + 3] = "abc"
    with pytest.raises(WorkbookError, match=r"Input!J\d+ \(hp7 Y\): 'abc' is not a number"):
        actions.run_outcome("vertical", "", broken, CLOCK)


def _with_setting(cells, key, value):
    grid = cells.grids[INPUT]
    row = next(r for r in grid if len(r) > 3 and r[3] == key)
    row[1] = value
    return cells


@pytest.mark.parametrize("kind", ["roll", "map", "vertical"])
@pytest.mark.parametrize("key, value, message", [
    ("roll_deg", 20, r"Input!B24 \(roll_deg\): 20 must be greater than 0 and at most 15 deg"),
    ("roll_deg", 0, r"Input!B24 \(roll_deg\): 0 must be greater than 0"),
    ("map_rack_mm", " ; ", r"Input!B26 \(map_rack_mm\) is empty: give at least one rack position"),
    ("map_rack_mm", "-40, 100", r"Input!B26 \(map_rack_mm\): 100 mm is beyond the rack travel \(rack_travel_mm = 82.6\)"),
    ("travel_at", "hub", r"Input!B23 \(travel_at\): 'hub' is not one of wheel_centre, contact_patch"),
])
def test_a_bad_setting_is_refused_naming_its_cell_before_anything_is_drawn(tool, kind, key, value, message):
    """What the Roll / Map buttons show in their message box (addin.excel.entry shows the
    WorkbookError's text): the cell and the setting."""
    with pytest.raises(WorkbookError, match=f"^{message}"):
        actions.run_outcome(kind, "", _with_setting(cells_of(tool), key, value), CLOCK)


def test_entry_points_run_their_own_kind(monkeypatch):
    """Each button's entry point hands its own kind and the comment to the run."""
    from addin.excel import entry
    seen = []
    monkeypatch.setattr(entry, "_button", lambda title, work: seen.append((title, work("book"))))
    monkeypatch.setattr(entry, "_run", lambda book, kind, comment: f"{book}: {kind} {comment}")
    for name in ("vertical", "steering", "roll", "map"):
        getattr(entry, name)(f"c-{name}")
    assert seen == [(name.capitalize(), f"book: {name} c-{name}") for name in ("vertical", "steering", "roll", "map")]


# --- the VBA that builds RunPython's argument, run by LibreOffice Basic -----------------

AWKWARD = [
    r"C:\Temp\Öst & Väst 100%\O'Neil\template.xlsx",
    r"\\server\share\CEVT mall (kopia)\hp list.xlsm",
    'comment with "quotes", ^carets^, <angles>, |pipes|, !bangs! and a tab\there',
    "",
    "snö → 2 mm ≈ 0.1°",
]


def run_basic(tmp_path: Path, main: str, modules: list[str]) -> list[str]:
    """Lines written by ``main`` (the body of a Sub Main that calls ``Emit text``), run by
    LibreOffice Basic in VBA mode (Option VBASupport 1) together with the VBA ``modules``
    (texts of .bas files; their Attribute and Option lines are dropped).

    This runs our VBA in an interpreter other than Excel's: it shows that the code compiles
    and does what it should there, not that Excel agrees in every detail. LibreOffice
    answers a compile error with a dialog nobody can close, so that shows as a timeout.
    """
    from xml.sax.saxutils import escape

    from test_build import soffice

    out = tmp_path / "out.txt"
    bodies = "\n".join(line for text in modules for line in text.splitlines()
                       if not line.startswith(("Attribute ", "Option ")))
    basic = f'''Option VBASupport 1

Private out As Object

Sub Main
    On Error GoTo failed
    out = CreateUnoService("com.sun.star.io.TextOutputStream")
    out.setOutputStream(CreateUnoService("com.sun.star.ucb.SimpleFileAccess").openFileWrite(ConvertToURL("{out}")))
    out.setEncoding("UTF-8")
{main}
    out.closeOutput()
    Exit Sub
failed:
    Emit "ERROR " & Err & ": " & Error$
    out.closeOutput()
End Sub

Sub Emit(ByVal text As String)
    out.writeString(text & Chr(10))
End Sub

{bodies}
'''
    profile = tmp_path / "profile"
    office = [soffice(), f"-env:UserInstallation=file://{profile}", "--headless", "--invisible", "--norestore"]
    _office(office + ["--terminate_after_init"])
    (profile / "user" / "basic" / "Standard" / "Module1.xba").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<!DOCTYPE script:module PUBLIC "-//OpenOffice.org//DTD OfficeDocument 1.0//EN" "module.dtd">\n'
        '<script:module xmlns:script="http://openoffice.org/2000/script" script:name="Module1" '
        f'script:language="StarBasic">{escape(basic)}</script:module>', encoding="utf-8")
    _office(office + ["macro:///Standard.Module1.Main"])
    assert out.is_file(), "LibreOffice did not run the Basic macro"
    lines = out.read_text(encoding="utf-8").split("\n")[:-1]
    assert not any(line.startswith("ERROR") for line in lines), lines
    return lines


def _office(command: list[str], timeout: float = 45) -> None:
    """Run LibreOffice; on a hang (a dialog nobody can close) kill its whole process group."""
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        pytest.fail(f"LibreOffice did not finish within {timeout} s (a compile error in the VBA?)")


def vba_source(name: str) -> str:
    return (REPO / "addin" / "build" / "vba" / f"{name}.bas").read_text(encoding="cp1252")


def test_our_vba_modules_compile_in_libreoffice_basic(tmp_path):
    modules = [vba_source(name) for name in dict.fromkeys(build.XLSM_MODULES + build.XLAM_MODULES)]
    assert run_basic(tmp_path, '    Emit "compiled"', modules) == ["compiled"]


def test_text_for_run_python_survives_cmd_and_reads_back_in_python(tmp_path):
    """SK_PyText turns a path or comment into a Python literal for RunPython's command line,
    which xlwings runs as  cmd.exe /C python -c "...":  no character there may mean
    something to cmd.exe, and Python must read the literal back as the original text."""
    (tmp_path / "in.txt").write_text("\n".join(AWKWARD), encoding="utf-8")
    main = f'''    inp = CreateUnoService("com.sun.star.io.TextInputStream")
    inp.setInputStream(CreateUnoService("com.sun.star.ucb.SimpleFileAccess").openFileRead(ConvertToURL("{tmp_path / 'in.txt'}")))
    inp.setEncoding("UTF-8")
    For i = 1 To {len(AWKWARD)}
        Emit SK_PyText(inp.readLine())
    Next i'''
    literals = run_basic(tmp_path, main, [vba_source("SuspensionButtons")])
    assert len(literals) == len(AWKWARD)
    for text, literal in zip(AWKWARD, literals):
        assert re.fullmatch(r"'[A-Za-z0-9 .,:;_+=/()#@$~{}\\'-]*'", literal), literal
        assert ast.literal_eval(literal) == text
        ast.parse(f"import addin.excel.entry; addin.excel.entry.read({literal})")


def test_design_assistance_is_wired_from_buttons_and_ribbon_to_python(vba):
    """Sensitivity, Solve targets and Apply proposal: form-button macros, ribbon tags and
    the Python entry points they run; the SK_SENS wrapper with its optional ``of``."""
    from addin.excel import entry

    macros = {"sensitivity": "SK_Sensitivity", "targets": "SK_Targets", "apply": "SK_Apply"}
    for command, macro in macros.items():
        assert build.BUTTON_MACROS[command] == macro
        body = re.search(rf"Sub {macro}\(\)(.*?)End Sub", vba["xlsm"]["SuspensionButtons"], re.S).group(1)
        [(module, function, arguments)] = run_python_calls(body)
        assert (module, function) == ("addin.excel.entry", command)
        inspect.signature(getattr(entry, function)).bind(*["text"] * arguments)
        assert f'Case "{command}": {macro}' in vba["xlam"]["SuspensionRibbon"]
    assert [b.macro for b in build.tool_buttons() if b.sheet == "Input"][-2:] == ["SK_Sensitivity", "SK_Targets"]
    wrapper = re.search(r"^Function SK_SENS\(([^)]*)\)", vba["xlsm"]["xlwings_udfs"], re.M).group(1)
    assert wrapper == "hardpoints, settings, key, coordinate, Optional of"


def test_design_assistance_buttons_draw_what_the_headless_commands_draw(tool):
    spec, _ = actions.sensitivity_outcome(cells_of(tool), CLOCK)
    assert spec.colour_scales and spec.print_title_columns == "A:E"
    outcome = actions.targets_outcome("", cells_of(tool), CLOCK)
    assert outcome.name == "13 05 01 t" and outcome.result.success
    before = sheet_grid(tool[INPUT])
    drawn = grids_after(outcome.specs, tool)
    assert sheet_grid(tool[INPUT]) == before           # Solve targets leaves Input alone
    name, writes, changes = actions.apply_cells("13 05 01 t", cells_of(tool))
    assert len(writes) == 1 and changes == ["hp14 z 271.5 -> 277.632"]
    [(row, col)] = writes
    assert drawn[outcome.name] and before[row - 1][6] == "hp14" and col == 11
