"""Headless commands and the suskin CLI, on files, as a user runs them."""

import hashlib
import json
import re
import shutil
import zipfile
from datetime import datetime
from pathlib import Path

import openpyxl
import pytest

from addin import commands
from addin.cli import main
from addin.sheets.figures import read_figure
from addin.templateio.template import TEMPLATE_SHEET, read_template, sheet_grid
from addin.sheets.toolbook import INPUT, SETTINGS, read_input
from test_template import TEMPLATE
from xlsx_inspect import charts_by_sheet

STANDIN = Path(__file__).resolve().parent.parent.parent / "shared" / "reference" / "thesis_standin.json"
VERTICAL_CHARTS, STEERING_CHARTS = 10, 10
STEERING_SERIES = [2, 2] + [1] * (STEERING_CHARTS - 2)   # inner/outer; inner/ideal
ROLL_SERIES = [2, 2, 1, 1, 2, 1, 2, 2, 2]                # left and right wheel (the tracks: two)
MAP_SERIES = [5] * 6                                     # one line per rack position
FIXED_SHEETS = ["Cover", "Input", "Vertical figure", "Steering figure", "Roll figure", "Map figure", "Sensitivity",
                "Targets"]


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def template(tmp_path):
    path = tmp_path / "template.xlsx"
    shutil.copy(TEMPLATE, path)
    return path


@pytest.fixture
def tool(tmp_path, template):
    path = tmp_path / "tool.xlsx"
    assert main(["read", str(template), str(path)]) == 0
    return path


def run_sheets(path):
    return [n for n in openpyxl.load_workbook(path, read_only=True).sheetnames
            if re.fullmatch(r"\d\d \d\d \d\d [vsrm]\d*", n)]


def series_counts(path):
    return {sheet: [c.series for c in charts] for sheet, charts in charts_by_sheet(path).items()}


def test_read_makes_a_tool_workbook_with_settings_notes_and_hardpoints(tool):
    wb = openpyxl.load_workbook(tool)
    assert wb.sheetnames == FIXED_SHEETS
    ws = wb[INPUT]
    for row in range(7, 7 + len(SETTINGS)):
        setting = next(s for s in SETTINGS if s.key == ws.cell(row=row, column=4).value)
        assert ws.cell(row=row, column=3).value == setting.unit
        note = ws.cell(row=row, column=2).comment
        assert note is not None and f"[{setting.unit}]" in note.text
    codes = [ws.cell(row=r, column=7).value for r in range(7, 28)]
    assert codes == [r.code for r in read_template(TEMPLATE).rows]
    assert ws["I10"].value == 61.7     # hp7 X


def test_read_into_an_existing_tool_keeps_its_settings_and_runs(tool, template):
    wb = openpyxl.load_workbook(tool)
    assert wb[INPUT]["D10"].value == "steps"
    wb[INPUT]["B10"].value = 30
    wb.save(tool)
    assert main(["vertical", str(tool)]) == 0
    assert main(["read", str(template), str(tool)]) == 0
    wb = openpyxl.load_workbook(tool)
    assert wb[INPUT]["B10"].value == 30 and wb[INPUT]["D10"].value == "steps"
    [run] = run_sheets(tool)
    assert series_counts(tool)[run] == [1] * VERTICAL_CHARTS


def test_two_headless_commands_in_a_row_keep_every_chart(tool, capsys):
    assert main(["vertical", str(tool), "--comment", "baseline"]) == 0
    assert main(["steering", str(tool), "--comment", "baseline"]) == 0
    v, s = run_sheets(tool)
    assert v.endswith(" v") and s.endswith(" s")
    counts = series_counts(tool)
    assert counts[v] == [1] * VERTICAL_CHARTS
    assert counts[s] == STEERING_SERIES
    assert counts["Vertical figure"] == [] and counts["Cover"] == [] and counts["Input"] == []

    assert main(["plot", str(tool), "--runs", v, s]) == 0
    assert main(["vertical", str(tool), "--comment", "again"]) == 0
    counts = series_counts(tool)
    assert counts[v] == [1] * VERTICAL_CHARTS
    assert counts[s] == STEERING_SERIES
    assert counts["Vertical figure"] == [1] * VERTICAL_CHARTS
    assert counts["Steering figure"] == STEERING_SERIES
    assert len(run_sheets(tool)) == 3
    # every drawing holds charts only of its own sheet
    for sheet, charts in charts_by_sheet(tool).items():
        for chart in charts:
            assert all(ref.startswith(f"'{sheet}'!") for ref in chart.refs)
    err = capsys.readouterr().err
    assert "vertical run" in err and "52 steps" in err   # 50 intervals + travel 0


def test_plot_flags_from_the_sheet_and_delete(tool):
    for _ in range(2):
        assert main(["vertical", str(tool)]) == 0
    wb = openpyxl.load_workbook(tool)
    fig = wb["Vertical figure"]
    assert [fig.cell(row=r, column=1).value for r in (7, 8)] == run_sheets(tool)
    fig["B7"].value = 1
    fig["B8"].value = 1
    wb.save(tool)
    assert main(["plot", str(tool)]) == 0
    assert series_counts(tool)["Vertical figure"] == [2] * VERTICAL_CHARTS
    assert main(["plot", str(tool), "--delete"]) == 0
    assert series_counts(tool)["Vertical figure"] == []
    assert openpyxl.load_workbook(tool)["Vertical figure"]["B7"].value is None


def test_figure_stays_whole_when_the_run_sheet_is_deleted(tool):
    assert main(["vertical", str(tool), "--comment", "kept"]) == 0
    [run] = run_sheets(tool)
    assert main(["plot", str(tool), "--runs", run]) == 0
    wb = openpyxl.load_workbook(tool)
    del wb[run]
    wb.save(tool)
    assert main(["plot", str(tool)]) == 0
    charts = charts_by_sheet(tool)["Vertical figure"]
    assert [c.series for c in charts] == [1] * VERTICAL_CHARTS
    kept = read_figure("vertical", sheet_grid(openpyxl.load_workbook(tool)["Vertical figure"]))
    assert kept.summaries[run]["camber_deg@gain"] == pytest.approx(-14.5, abs=1.5)   # from the copy


def changes_line(path, sheet):
    return next(v for row in openpyxl.load_workbook(path)[sheet].iter_rows(values_only=True) for v in row
                if isinstance(v, str) and v.startswith("Changes since "))


def test_changes_are_counted_from_the_figures_last_run(tool):
    """A run's "Changes since" compares with the last run in its figure's run list; a run
    sheet taken out of that list is not "the previous run"."""
    clock = iter(datetime(2026, 12, 14, 13, 5, s) for s in range(3))
    first = commands.vertical_command(tool, "A", clock=lambda: next(clock)).name
    wb = openpyxl.load_workbook(tool)
    wb[INPUT]["B10"].value = 30    # steps
    wb.save(tool)
    second = commands.vertical_command(tool, "B", clock=lambda: next(clock)).name
    assert changes_line(tool, second).startswith(f"Changes since {first}: steps 50 -> 30")
    wb = openpyxl.load_workbook(tool)
    figure = wb["Vertical figure"]
    row = next(r for r in range(1, 30) if figure.cell(row=r, column=1).value == second)
    for col in range(1, 5):
        figure.cell(row=row, column=col).value = None     # the engineer took B off the list
    wb.save(tool)
    third = commands.vertical_command(tool, "C", clock=lambda: next(clock)).name
    # C has B's Input (steps 30): against A, not against B (which would say nothing changed)
    assert changes_line(tool, third).startswith(f"Changes since {first}: steps 50 -> 30")


def test_runs_finishing_in_the_same_second_get_unique_names(tool):
    clock = lambda: datetime(2026, 12, 14, 13, 5, 1)  # noqa: E731
    names = [commands.vertical_command(tool, clock=clock).name for _ in range(2)]
    names.append(commands.steering_command(tool, clock=clock).name)
    assert names == ["13 05 01 v", "13 05 01 v2", "13 05 01 s"]
    assert run_sheets(tool) == names


def test_run_is_the_main_job(tmp_path, capsys):
    out = tmp_path / "results.xlsx"
    assert main(["run", "-o", str(out), "--comment", "example"]) == 0
    v, s, r, m = run_sheets(out)
    assert [v[-1], s[-1], r[-1], m[-1]] == ["v", "s", "r", "m"]
    counts = series_counts(out)
    assert counts[v] == counts["Vertical figure"] == [1] * VERTICAL_CHARTS
    assert counts[s] == counts["Steering figure"] == STEERING_SERIES
    assert counts[r] == counts["Roll figure"] == ROLL_SERIES
    assert counts[m] == MAP_SERIES
    assert counts["Map figure"] == [1] * 10       # one chart per rack position (toe, camber), a line per run
    err = capsys.readouterr().err.splitlines()
    assert err[:7] == ["[1/7] read 21 hardpoints from example_template.xlsx, sheet 'HP list Front MacP "
                       "Current' (MacPherson strut, front axle)", "[2/7] vertical run",
                       "[3/7] steering run", "[4/7] roll run", "[5/7] map run", "[6/7] figures",
                       "[7/7] saving results.xlsx"]
    assert err[-1].startswith(f"done: 4 runs, figures plotted, {out} written in ")
    assert openpyxl.load_workbook(out)["Vertical figure"]["B7"].value == 1


def test_run_with_a_template_and_export_round_trip(tmp_path, template):
    out = tmp_path / "results.xlsx"
    assert main(["run", str(template), "-o", str(out)]) == 0
    before = read_template(template).points()
    assert main(["export", str(out), str(template), "--comment", "as solved"]) == 0
    ws = openpyxl.load_workbook(template)[TEMPLATE_SHEET]
    assert "as solved" in [c.value for c in ws[29]]
    assert read_template(template).points() == before   # table itself untouched


@pytest.mark.skipif(not STANDIN.exists(), reason="shared reference data not present")
def test_solve_prints_the_engine_json(capsys):
    assert main(["solve", str(STANDIN), "--analysis", "steering", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["analysis"] == "steering" and len(res["rack_mm"]) == 51


def test_solve_bad_design_exits_2(tmp_path, capsys):
    design = tmp_path / "d.json"
    design.write_text(json.dumps({"frame": "cevt", "hardpoints": {"hp3": [0, 0, 0]},
                                  "settings": {}}))
    assert main(["solve", str(design), "--analysis", "vertical", "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("suskin solve: error: ") and "Traceback" not in captured.err


# --- item 8: bad input -------------------------------------------------------------

def broken_template(tmp_path, edit):
    path = tmp_path / "bad.xlsx"
    wb = openpyxl.load_workbook(TEMPLATE)
    edit(wb)
    wb.save(path)
    return path


def _missing_code(wb):
    wb[TEMPLATE_SHEET]["C34"].value = None


def _text_in_coordinate(wb):
    wb[TEMPLATE_SHEET]["F34"].value = "abc"


def _sheet_not_there(wb):
    wb[TEMPLATE_SHEET].title = "Front"


@pytest.mark.parametrize("edit, message", [
    (_missing_code, "HP list Front MacP Current: hardpoint hp7 not found"),
    (_text_in_coordinate, "HP list Front MacP Current!F34 (hp7 Y): 'abc' is not a number"),
    (_sheet_not_there, "sheet 'HP list Front MacP Current' not found"),
    (None, "not a readable workbook: not a zip package"),
])
def test_bad_template_exits_2_and_writes_nothing(tmp_path, capsys, edit, message):
    if edit is None:
        bad = tmp_path / "bad.xlsx"
        bad.write_text("this is a text file")
    else:
        bad = broken_template(tmp_path, edit)
    before = digest(bad)
    out, tool = tmp_path / "results.xlsx", tmp_path / "tool.xlsx"
    assert main(["run", str(bad), "-o", str(out)]) == 2
    assert main(["read", str(bad), str(tool)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "".join(lines)
    err = lines   # the error alone: no progress line before it
    assert [line.split(": error: ")[0] for line in err] == ["suskin run", "suskin read"]
    assert all(message in line and str(bad) in line for line in err)
    assert not out.exists() and not tool.exists()
    assert digest(bad) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.xlsx"]


def test_empty_setting_exits_2_and_leaves_the_tool_untouched(tool, capsys):
    wb = openpyxl.load_workbook(tool)
    wb[INPUT]["B10"].value = None    # steps
    wb.save(tool)
    before = digest(tool)
    assert main(["vertical", str(tool)]) == 2
    assert capsys.readouterr().err.strip() == (
        "suskin vertical: error: Input!B10 (steps): the cell is empty, a value is needed")
    assert digest(tool) == before
    assert sorted(p.name for p in tool.parent.iterdir()) == ["template.xlsx", "tool.xlsx"]


def test_engine_rejection_is_reported_against_input(tool, capsys):
    wb = openpyxl.load_workbook(tool)
    wb[INPUT]["J11"].value = 0      # hp9 Y = 0: side unknown
    wb.save(tool)
    before = digest(tool)
    assert main(["vertical", str(tool)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("suskin vertical: error: Input: hardpoint hp9") and "y = 0" in err
    assert digest(tool) == before


def test_run_before_read_says_what_to_do(tmp_path, capsys):
    tool = tmp_path / "empty.xlsx"
    commands.save_workbook(commands.new_tool_workbook(), tool)
    before = digest(tool)
    assert main(["vertical", str(tool)]) == 2
    assert capsys.readouterr().err.strip() == (
        "suskin vertical: error: Input: no hardpoints in the table at F6 - read a "
        "template first (Read, or suskin read TEMPLATE TOOL)")
    assert digest(tool) == before


def test_deleted_figure_sheet_comes_back_with_the_next_run(tool):
    wb = openpyxl.load_workbook(tool)
    del wb["Vertical figure"]
    wb.save(tool)
    assert main(["vertical", str(tool), "--comment", "after delete"]) == 0
    figure = openpyxl.load_workbook(tool)["Vertical figure"]
    assert (figure["A7"].value, figure["D7"].value) == (run_sheets(tool)[0], "after delete")


def test_tool_that_is_not_a_tool_workbook(template, capsys):
    before = digest(template)
    assert main(["vertical", str(template)]) == 2
    assert "sheet 'Input' not found - not a tool workbook" in capsys.readouterr().err
    assert digest(template) == before


def test_missing_tool_file(tmp_path, capsys):
    assert main(["steering", str(tmp_path / "none.xlsx")]) == 2
    assert "none.xlsx: file not found" in capsys.readouterr().err


def test_results_must_be_xlsx(tmp_path, capsys):
    assert main(["run", "-o", str(tmp_path / "r.csv")]) == 2
    assert "must be an .xlsx file" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_results_never_replace_the_template(template, capsys):
    before = digest(template)
    assert main(["run", str(template), "-o", str(template)]) == 2
    assert "would replace the template" in capsys.readouterr().err
    assert digest(template) == before


def test_run_that_stops_keeps_what_converged(tool, capsys):
    wb = openpyxl.load_workbook(tool)
    assert wb[INPUT]["D8"].value == "bump_mm"
    wb[INPUT]["B8"].value = 600      # far beyond what the strut can reach
    wb.save(tool)
    assert main(["vertical", str(tool)]) == 0
    assert "STOPPED: bump: the mechanism locks" in capsys.readouterr().err
    [run] = run_sheets(tool)
    ws = openpyxl.load_workbook(tool)[run]
    assert ws["A3"].value.startswith("STOPPED: bump: the mechanism locks")
    charts = charts_by_sheet(tool)[run]
    assert len(charts) == VERTICAL_CHARTS
    column, last_row = re.search(r"\$([A-Z]+)\$(\d+)$", charts[0].refs[0]).groups()
    x = openpyxl.utils.column_index_from_string(column)
    assert ws.cell(row=int(last_row), column=x).value > 80   # beyond the design bump, below 600
    assert ws.cell(row=int(last_row) + 1, column=x).value is None


def test_tool_open_in_excel_is_not_overwritten(tool, capsys):
    lock = tool.with_name("~$" + tool.name)
    lock.write_text("")
    before = digest(tool)
    assert main(["vertical", str(tool)]) == 2
    assert "open in Excel" in capsys.readouterr().err
    assert digest(tool) == before


BUILT_XLSM = TEMPLATE.parent / "SuspensionKinematics.xlsm"


def _buttons_by_sheet(path):
    """Sheet name -> macros of the form buttons drawn on it (via the sheet's VML part)."""
    with zipfile.ZipFile(path) as z:
        workbook = z.read("xl/workbook.xml").decode()
        rels = z.read("xl/_rels/workbook.xml.rels").decode()
        out = {}
        for name, rid in re.findall(r'<sheet name="([^"]*)"[^>]*r:id="([^"]*)"', workbook):
            target = re.search(rf'Id="{rid}"[^>]*Target="([^"]*)"|Target="([^"]*)"[^>]*Id="{rid}"',
                               rels)
            part = (target.group(1) or target.group(2)).lstrip("/")
            part = part if part.startswith("xl/") else "xl/" + part
            sheet_rels = part.replace("worksheets/", "worksheets/_rels/") + ".rels"
            macros = []
            if sheet_rels in z.namelist():
                for vml in re.findall(r'Target="([^"]*\.vml)"', z.read(sheet_rels).decode()):
                    vml = vml.lstrip("/") if vml.startswith("/") else "xl/" + vml.lstrip("./")
                    macros += re.findall(r"<(?:\w+:)?FmlaMacro>([^<]+)</", z.read(vml).decode())
            out[name] = sorted(macros)
        return out


def _code_names(path):
    """Sheet name -> its VBA code name (ties the sheet to its document module)."""
    wb = openpyxl.load_workbook(path, keep_vba=True)
    return {ws.title: ws.sheet_properties.codeName for ws in wb.worksheets}


@pytest.mark.skipif(not BUILT_XLSM.exists(), reason="macro-enabled tool workbook not built")
def test_headless_commands_keep_the_xlsm_buttons_and_vba(tmp_path, template):
    tool = tmp_path / "tool.xlsm"
    shutil.copy(BUILT_XLSM, tool)
    before = _buttons_by_sheet(tool)
    names_before = _code_names(tool)
    assert any(before.values()) and all(names_before.values())
    assert main(["read", str(template), str(tool)]) == 0
    assert main(["vertical", str(tool)]) == 0
    [run] = run_sheets(tool)
    assert main(["plot", str(tool), "--runs", run]) == 0
    after = _buttons_by_sheet(tool)
    assert {k: v for k, v in after.items() if k in before} == before
    names_after = _code_names(tool)
    assert {k: v for k, v in names_after.items() if k in names_before} == names_before
    with zipfile.ZipFile(tool) as z, zipfile.ZipFile(BUILT_XLSM) as original:
        assert z.read("xl/vbaProject.bin") == original.read("xl/vbaProject.bin")
    assert series_counts(tool)["Vertical figure"] == [1] * VERTICAL_CHARTS


# --- roll and the bump-steer map ---------------------------------------------------------

def test_roll_and_map_commands_add_their_run_sheets_and_figures(tool, capsys):
    assert main(["roll", str(tool), "--comment", "baseline"]) == 0
    assert main(["map", str(tool)]) == 0
    r, m = run_sheets(tool)
    assert r.endswith(" r") and m.endswith(" m")
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"roll run '{r}': 21 steps in ") and err[1].startswith(f"map run '{m}': 52 steps in ")
    counts = series_counts(tool)
    assert counts[r] == ROLL_SERIES and counts[m] == MAP_SERIES
    wb = openpyxl.load_workbook(tool)
    assert wb[m]["A2"].value.endswith("Comment: first map run")          # no comment given
    assert [run.name for run in read_figure("roll", sheet_grid(wb["Roll figure"])).runs] == [r]
    assert main(["plot", str(tool), "--figure", "map", "--runs", m]) == 0
    counts = series_counts(tool)
    assert counts["Map figure"] == [1] * 10 and counts["Roll figure"] == []   # a chart per rack: toe, camber


@pytest.mark.parametrize("command", ["roll", "map"])
@pytest.mark.parametrize("key, value, line", [
    ("roll_deg", 0, "Input!B24 (roll_deg): 0 must be greater than 0 and at most 15 deg"),
    ("roll_deg", 15.5, "Input!B24 (roll_deg): 15.5 must be greater than 0 and at most 15 deg"),
    ("roll_steps", 0, "Input!B25 (roll_steps): 0 must be a whole number from 1 to 1000"),
    ("map_rack_mm", ",", "Input!B26 (map_rack_mm) is empty: give at least one rack position"),
    ("map_rack_mm", "0, -83", "Input!B26 (map_rack_mm): -83 mm is beyond the rack travel (rack_travel_mm = 82.6)"),
    ("map_rack_mm", "0, 0", "Input!B26 (map_rack_mm): a rack position appears twice"),
    ("travel_at", "axle", "Input!B23 (travel_at): 'axle' is not one of wheel_centre, contact_patch"),
])
def test_bad_roll_and_map_settings_exit_2_with_one_line_naming_the_cell(tool, capsys, command, key, value, line):
    wb = openpyxl.load_workbook(tool)
    row = next(r for r in range(7, 40) if wb[INPUT].cell(row=r, column=4).value == key)
    wb[INPUT].cell(row=row, column=2).value = value
    wb.save(tool)
    before = digest(tool)
    assert main([command, str(tool)]) == 2
    assert capsys.readouterr().err.splitlines() == [f"suskin {command}: error: {line}"]
    assert digest(tool) == before


def test_rack_positions_are_typed_in_the_frame_of_input(tool):
    """A CEVT Input's map_rack_mm is + to +Y (the right): the engine, in ISO, gets it turned,
    and the run sheet keeps it as typed."""
    wb = openpyxl.load_workbook(tool)
    row = next(r for r in range(7, 40) if wb[INPUT].cell(row=r, column=4).value == "map_rack_mm")
    wb[INPUT].cell(row=row, column=2).value = "-50, 10"
    wb.save(tool)
    assert main(["map", str(tool)]) == 0
    [m] = run_sheets(tool)
    grid = sheet_grid(openpyxl.load_workbook(tool)[m])
    assert next(r[r.index("map_rack_mm") + 2] for r in grid if "map_rack_mm" in r) == "-50, 10"
    data = read_input(sheet_grid(openpyxl.load_workbook(tool)[INPUT]))
    assert data.settings["map_rack_mm"] == (50.0, -10.0) and data.typed["map_rack_mm"] == "-50, 10"


def test_headless_runs_record_inputs_steer_mode_as_the_buttons_do(tool):
    """suskin vertical / roll / map write Input's steer_mode on the run sheet, as the Excel
    buttons (mode None: Input's) do, so alternating them adds no false change to the
    default comment (review item 2: they wrote "ground" whatever Input said)."""
    from addin.sheets.runsheet import read_run_inputs
    wb = openpyxl.load_workbook(tool)
    row = next(r for r in range(7, 40) if wb[INPUT].cell(row=r, column=4).value == "steer_mode")
    wb[INPUT].cell(row=row, column=2).value = "thesis"
    commands.add_run(wb, "vertical")                       # the button's path: mode None
    wb.save(tool)
    for command in ("vertical", "roll", "map"):
        assert main([command, str(tool)]) == 0
    wb = openpyxl.load_workbook(tool)
    sheets = run_sheets(tool)
    assert len(sheets) == 4
    assert [read_run_inputs(sheet_grid(wb[s]))[0]["steer_mode"] for s in sheets] == ["thesis"] * 4
    assert wb[sheets[1]]["A2"].value.endswith("Comment: no change")      # vertical after the button's vertical
