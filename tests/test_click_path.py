"""What a click imports (issue 11): every Excel button starts a fresh Python, so what the
headless commands and the button entry points import is part of every click.

The commands read, vertical, steering, plot and export (and solve) run, one after the
other, in one fresh interpreter; after each, the modules it loaded are checked: no scipy
(it belongs to the optimisation and cross-check code, engine/global_coordinates.py), no
xlwings for the headless commands, and numpy.ma (which np.unique drags in) not either.
The layouts of the design assistance (addin.sheets.sensitivity, .targets, .proposal)
are for their own buttons only, and the template export module for Export: a vertical,
steering, roll, map or plot click (a fresh Python each, in the CLI and in Excel) does
not load them. The timing itself is a benchmark (benchmarks/bench_click.py), not a test.
"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "templates" / "example_template.xlsx"
STANDIN = ROOT / "templates" / "thesis_standin.json"

_SCRIPT = """
import json, sys
from addin import cli
report = {}
for argv in json.loads(sys.argv[1]):
    status = cli.main(argv)
    report[argv[0]] = [status, sorted(m for m in sys.modules if m.split(".")[0] in ("scipy", "xlwings")
                                      or m == "numpy.ma" or m.startswith("numpy.ma."))]
print(json.dumps(report))
"""


def test_commands_import_no_scipy_and_no_xlwings(tmp_path):
    tool, template = tmp_path / "tool.xlsx", tmp_path / "template.xlsx"
    shutil.copy(EXAMPLE, template)
    argvs = [["read", str(template), str(tool)], ["vertical", str(tool)], ["steering", str(tool)],
             ["plot", str(tool)], ["export", str(tool), str(template)],
             ["solve", str(STANDIN), "--analysis", "vertical"]]
    out = subprocess.run([sys.executable, "-c", _SCRIPT, json.dumps(argvs)], capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert list(report) == [a[0] for a in argvs]
    for command, (status, loaded) in report.items():
        assert status == 0, (command, out.stderr)
        assert loaded == [], f"suskin {command} imported {loaded}"


def test_button_entry_points_import_no_scipy():
    """The Excel buttons' module (addin.excel.entry, what RunPython imports) and the
    worksheet functions need xlwings, but not scipy."""
    code = ("import sys, addin.excel.entry, addin.excel.udf; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'scipy' or m.split('.')[:2] == ['numpy', 'ma']))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


#: modules of one button each: not on the path of a run or plot click
ASSIST_MODULES = ("addin.sheets.sensitivity", "addin.sheets.targets", "addin.sheets.proposal")
EXPORT_MODULE = "addin.templateio.export"

_LOADED = """
import json, sys
from addin import cli
loaded = {}
for argv in json.loads(sys.argv[1]):
    assert cli.main(argv) == 0, argv
    loaded[argv[0]] = sorted(m for m in sys.modules if m.startswith("addin"))
print(json.dumps(loaded))
"""


def test_run_and_plot_clicks_do_not_load_other_buttons_modules(tmp_path):
    """A fresh Python per click: the CLI's vertical, steering, roll, map and plot load
    neither the design-assistance layouts nor the export; Export loads the export
    module (it is the one that needs it) and Sensitivity its own layout."""
    tool, template = tmp_path / "tool.xlsx", tmp_path / "template.xlsx"
    shutil.copy(EXAMPLE, template)
    prepared = subprocess.run([sys.executable, "-m", "addin.cli", "read", str(template), str(tool)],
                              capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert prepared.returncode == 0, prepared.stderr
    for argv in (["vertical"], ["steering"], ["roll"], ["map"], ["plot"], ["export", str(template)],
                 ["sensitivity"]):
        command = [argv[0], str(tool), *argv[1:]]
        out = subprocess.run([sys.executable, "-c", _LOADED, json.dumps([command])], capture_output=True,
                             text=True, cwd=tmp_path, timeout=120)
        assert out.returncode == 0, out.stderr
        loaded = json.loads(out.stdout.strip().splitlines()[-1])[argv[0]]
        assert "addin.sheets.runsheet" in loaded      # the check sees what a click loads
        expected = {"export": {EXPORT_MODULE}, "sensitivity": {"addin.sheets.sensitivity"}}.get(argv[0], set())
        assert set(loaded) & {*ASSIST_MODULES, EXPORT_MODULE} == expected, (argv[0], loaded)


def test_button_entry_points_do_not_load_other_buttons_modules():
    """What RunPython imports for every button (addin.excel.entry) leaves the
    design-assistance layouts and the export to the buttons that use them."""
    code = ("import sys, addin.excel.entry; "
            "print(sorted(m for m in sys.modules if m.startswith('addin')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    loaded = set(json.loads(out.stdout.strip().replace("'", '"')))
    assert "addin.actions" in loaded
    assert loaded & {*ASSIST_MODULES, EXPORT_MODULE} == set(), loaded


def test_a_run_reads_only_the_sheets_it_needs(tmp_path):
    """A command's snapshot (commands.snapshot) lists every sheet in order but reads a
    sheet's values only when asked: a vertical run looks back for its previous run and
    stops there - the earlier vertical run sheet is not read."""
    from addin import actions, commands
    from addin.templateio.template import sheet_grid
    tool = tmp_path / "tool.xlsx"
    commands.read_command(EXAMPLE, tool)
    first = commands.vertical_command(tool, clock=lambda: commands.datetime(2026, 5, 13, 10, 0, 0)).name
    last = commands.vertical_command(tool, clock=lambda: commands.datetime(2026, 5, 13, 10, 0, 1)).name
    wb = commands.load_tool_workbook(tool)
    cells = commands.snapshot(wb)
    assert cells.names == wb.sheetnames and "Input" in cells.grids and "Nothing" not in cells.grids
    assert cells.grids._grids == {}                              # nothing read yet
    outcome = actions.run_outcome("vertical", "", cells, commands.datetime(2026, 5, 13, 10, 0, 2), None)
    assert outcome.specs[0].name not in cells.grids              # the new sheet: not in this snapshot
    read = set(cells.grids._grids)
    assert {"Input", "Vertical figure", last} <= read and first not in read, read
    assert cells.grids[first] == sheet_grid(wb[first])           # read when asked


def test_lazy_grids_read_each_sheet_once_and_only_when_asked():
    """actions.LazyGrids (the snapshot of the headless commands and of the Excel buttons):
    a sheet's reader runs on its first use only; listing, `in` and a grid put in read nothing."""
    from addin.actions import Cells, LazyGrids
    calls = []
    readers = {name: (lambda name=name: calls.append(name) or [[name]]) for name in ("Cover", "Input", "Run")}
    grids = LazyGrids(readers)
    cells = Cells(grids)
    assert cells.names == ["Cover", "Input", "Run"] and "Input" in grids and "Other" not in grids
    assert calls == []
    assert cells.grid("Input") == [["Input"]] and grids["Input"] == [["Input"]] and calls == ["Input"]
    grids["New"] = [["drawn"]]
    del grids["Cover"]
    assert list(grids) == ["Input", "Run", "New"] and len(grids) == 3 and grids["New"] == [["drawn"]]
    assert calls == ["Input"]
    from addin.errors import WorkbookError
    with pytest.raises(WorkbookError, match="sheet 'Cover' not found"):
        cells.grid("Cover")
