"""Design assistance in the workbook (issue 9): the Sensitivity sheet, the Targets sheet,
proposal sheets, Apply proposal, SK_SENS, the suskin commands and their bad input.

Signs are checked through the workbook path: an entry of the Sensitivity sheet against a
central difference of run sheets made after moving the Input cell by +-h, in both frames.
"""

import hashlib
import re
import subprocess
import sys
from datetime import datetime

import numpy as np
import openpyxl
import pytest

import engine
from addin import actions, commands
from addin.cli import main
from addin.errors import WorkbookError
from addin.excel import udf
from addin.sheets.charts import charts_for_grid
from addin.sheets.kinds import quantity
from addin.sheets.proposal import ACHIEVED_MARKER, CHANGES_MARKER, EFFECTS_MARKER, HARDPOINTS_MARKER
from addin.sheets.render_openpyxl import render_sheet
from addin.sheets.sensitivity import FIRST_COL, FIRST_ROW, SHEET as SENSITIVITY, Sensitivity, sensitivity_spec
from addin.sheets.sensitivity import table_values
from addin.sheets.tables import DESIGN_MARKER, read_keyed_table
from addin.sheets.targets import SHEET as TARGETS
from addin.sheets.targets import read_problem
from addin.sheets.toolbook import INPUT, input_spec, read_input
from addin.templateio.template import TEMPLATE_SHEET, HardpointRow, read_template, sheet_grid
from test_runsheets import set_input
from test_template import TEMPLATE
from xlsx_inspect import charts_by_sheet, fit_problems

CLOCK = datetime(2026, 12, 14, 13, 5, 1)
H = 0.01          # mm, the central differences' step
COLUMN = {"x": "I", "y": "J", "z": "K"}


def tool_workbook(frame="cevt"):
    """A tool workbook with the example template's hardpoints on Input, in ``frame``
    (ISO: the same vehicle, X and Y turned)."""
    wb = commands.new_tool_workbook()
    table = read_template(TEMPLATE)
    if frame == "cevt":
        commands.apply_template(wb, table, TEMPLATE.name)
    else:
        rows = [HardpointRow(r.name, r.code, r.comment, (-r.xyz[0], -r.xyz[1], r.xyz[2]), r.row)
                for r in table.rows]
        render_sheet(wb, input_spec({"frame": frame}, rows, source=TEMPLATE.name))
    return wb


def compute_sensitivity(wb, clock=CLOCK):
    spec, summary = actions.sensitivity_outcome(commands.snapshot(wb), clock)
    render_sheet(wb, spec)
    return summary


def input_value(wb, coordinate):
    code, axis = coordinate.split(".")
    ws = wb[INPUT]
    row = next(r for r in range(7, ws.max_row + 1) if ws.cell(row=r, column=7).value == code)
    return ws[f"{COLUMN[axis]}{row}"].value


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module", params=["cevt", "iso"])
def sensitivity_tool(request):
    wb = tool_workbook(request.param)
    compute_sensitivity(wb)
    return wb


# --- the Sensitivity sheet -------------------------------------------------------------

def _run_value(wb, kind, key, column, seconds):
    name = commands.add_run(wb, kind, "fd", clock=lambda: CLOCK.replace(minute=30, second=seconds)).name
    value = read_keyed_table(sheet_grid(wb[name]), DESIGN_MARKER).values[column][key]
    del wb[name]
    return value


@pytest.mark.parametrize("entry, coordinate, kind, column", [
    ("gains.toe_deg", "hp14.z", "vertical", "gain"),           # bump steer by the tie-rod height
    ("gains.wc_x_mm", "hp4.x", "vertical", "gain"),            # an X component by an X coordinate
    ("gains.wc_x_mm", "hp4.z", "vertical", "gain"),            # an X component by a Z coordinate
    ("design.rch_mm", "hp3.z", "vertical", "design"),
    ("design.kpi_deg", "hp6.y", "vertical", "design"),         # a Y coordinate: inboard or outboard
    ("steering.rack_gain_deg_per_mm", "hp12.x", "steering", "design"),   # along the rack (Y) by X
])
def test_an_entry_is_the_difference_of_run_sheets_after_moving_the_input_cell(sensitivity_tool, entry, coordinate,
                                                                                 kind, column):
    """The chain of signs: the entry is d(value as its run sheet shows it)/d(Input cell),
    both in the frame of Input."""
    wb = sensitivity_tool
    shown = table_values(sheet_grid(wb[SENSITIVITY]))[(coordinate, entry)]
    code, axis = coordinate.split(".")
    now = input_value(wb, coordinate)
    values = []
    for i, step in enumerate((H, -H)):
        set_input(wb, code, now + step, COLUMN[axis])
        values.append(_run_value(wb, kind, entry.split(".")[1], column, i))
    set_input(wb, code, now, COLUMN[axis])
    difference = (values[0] - values[1]) / (2 * H)
    assert abs(difference) > 1e-3, "a lever that moves something"
    assert shown == pytest.approx(difference, rel=2e-4)


def test_a_roll_entry_follows_the_frame_too(sensitivity_tool):
    """Roll-centre lateral migration (a Y component) by hp3 z, against engine.roll's
    coefficient of the designs Input gives with the cell moved, shown in Input's frame."""
    wb = sensitivity_tool
    shown = table_values(sheet_grid(wb[SENSITIVITY]))[("hp3.z", "roll.rc_y_mm")]
    now, values = input_value(wb, "hp3.z"), []
    for step in (H, -H):
        set_input(wb, "hp3", now + step, "K")
        data = read_input(sheet_grid(wb[INPUT]))
        gain = engine.roll(engine.load_design(data.design_dict())).gains["rc_y_mm"]
        values.append(quantity("rc_y_mm").in_frame(gain, data.frame))
    set_input(wb, "hp3", now, "K")
    assert shown == pytest.approx((values[0] - values[1]) / (2 * H), rel=2e-4)


def test_both_frames_give_the_same_levers_with_the_signs_of_their_frames():
    """Every entry in CEVT = the ISO entry times -1 for an X/Y coordinate, times -1 for
    a quantity along X/Y (kinds.Quantity.axis)."""
    sheets = {}
    for frame in ("cevt", "iso"):
        wb = tool_workbook(frame)
        compute_sensitivity(wb)
        sheets[frame] = table_values(sheet_grid(wb[SENSITIVITY]))
    assert sheets["cevt"].keys() == sheets["iso"].keys() and len(sheets["cevt"]) > 1000
    flipped = 0
    for (coordinate, entry), value in sheets["cevt"].items():
        sign = -1.0 if coordinate[-1] in "xy" else 1.0
        sign *= -1.0 if quantity(entry.split(".")[1]).axis in ("x", "y") else 1.0
        assert value == pytest.approx(sign * sheets["iso"][(coordinate, entry)], abs=1e-12)
        flipped += sign < 0 and abs(value) > 1e-6
    assert flipped > 100


def test_the_sheet_lists_input_coordinates_levers_and_what_it_leaves_out():
    wb = tool_workbook()
    summary = compute_sensitivity(wb)
    assert "strongest lever of the toe gain: hp14.z +1.09 deg/m per mm" in summary
    grid = sheet_grid(wb[SENSITIVITY])
    rows = [r[0] for r in grid[FIRST_ROW - 1:] if isinstance(r[0], str)
            and (re.fullmatch(r"hp\d+\.[xyz]", r[0]) or r[0].startswith("static_"))]
    # Input's order, in the frame typed there; hp36 and the extra points move nothing
    codes = [c.split(".")[0] for c in rows if c[0] == "h"]
    assert list(dict.fromkeys(codes)) == ["hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp44"]
    assert rows[-2:] == ["static_camber_deg", "static_toe_deg"]
    assert grid[FIRST_ROW - 1][2] == 8.4         # hp3.x as on Input
    text = "\n".join(str(v) for row in grid for v in row if isinstance(v, str))
    assert "Not listed, they move nothing (points the mechanism does not use): hp10, hp11, hp36, hp15," in text
    assert "Camber (design)" in text          # no hardpoint moves camber at design
    keys = grid[FIRST_ROW - 5]                 # key row
    toe = keys.index("toe_deg")                # the first toe_deg: the gains come first
    levers = [row[toe] for row in grid if isinstance(row[toe], str) and row[toe].startswith("hp")]
    res = engine.sensitivity(engine.load_design(read_input(sheet_grid(wb[INPUT])).design_dict()))
    assert [lever.split()[0] for lever in levers[:5]] == res.top()["gains"]["toe_deg"]
    assert levers[0] == "hp14.z +1.09"
    assert keys.index("camber_deg") == FIRST_COL - 1 and grid[FIRST_ROW - 6][FIRST_COL - 1].startswith("Gains")


def test_tolerances_are_read_back_and_give_the_spread(tmp_path, capsys):
    wb = tool_workbook()
    compute_sensitivity(wb)
    ws = wb[SENSITIVITY]
    row = next(r for r in range(FIRST_ROW, ws.max_row) if ws.cell(row=r, column=1).value == "hp14.z")
    ws.cell(row=row, column=5).value = 2.5
    ws.cell(row=row + 1, column=5).value = None          # hp44.x blank: the default again
    compute_sensitivity(wb, CLOCK.replace(second=9))
    ws = wb[SENSITIVITY]
    assert ws.cell(row=row, column=5).value == 2.5 and ws.cell(row=row + 1, column=5).value == 1.0
    res = engine.sensitivity(engine.load_design(read_input(sheet_grid(wb[INPUT])).design_dict()))
    d = np.asarray(res.gains["toe_deg"])
    tol = np.array([2.5 if c == "hp14.z" else 0.0 if c.startswith("static") else 1.0 for c in res.coordinates])
    keys = [c.value for c in ws[FIRST_ROW - 4]]
    spread = ws.cell(row=FIRST_ROW - 1, column=keys.index("toe_deg") + 1).value
    assert spread == pytest.approx(float(np.sqrt(((d * tol) ** 2).sum())), rel=1e-12)
    # text in a tolerance cell: one line naming the cell, nothing written
    ws.cell(row=row, column=5).value = "two"
    path = tmp_path / "tool.xlsx"
    commands.save_workbook(wb, path)
    before = digest(path)
    assert main(["sensitivity", str(path)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"suskin sensitivity: error: Sensitivity!E{row} (hp14.z tolerance): 'two' is not a number")
    assert digest(path) == before


def test_colour_scales_print_pages_and_readable_cells(tmp_path):
    wb = tool_workbook()
    compute_sensitivity(wb)
    path = tmp_path / "tool.xlsx"
    commands.save_workbook(wb, path)
    assert fit_problems(path, [SENSITIVITY]) == []
    ws = openpyxl.load_workbook(path)[SENSITIVITY]
    rules = {str(r.sqref): r.rules[0].colorScale for r in ws.conditional_formatting}
    keys = [c.value for c in ws[FIRST_ROW - 4]]
    letter = openpyxl.utils.get_column_letter(keys.index("toe_deg") + 1)
    [(ref, scale)] = [(ref, s) for ref, s in rules.items() if ref.startswith(letter + str(FIRST_ROW))]
    low, mid, high = (float(v.val) for v in scale.cfvo)
    toe = table_values(sheet_grid(wb[SENSITIVITY]))[("hp14.z", "gains.toe_deg")]
    assert (low, mid) == (-high, 0.0) and high == pytest.approx(toe)    # symmetric, to the strongest lever
    assert ref == f"{letter}{FIRST_ROW}:{letter}{FIRST_ROW + 23}"                 # the 24 hardpoint rows
    assert len(rules) == len([k for k in keys if k and not k.startswith("#")])
    assert len(str(ws.print_area).split(",")) == 4 and ws.print_title_cols == "$A:$E"
    assert ws.freeze_panes == f"F{FIRST_ROW}"


def test_an_undefined_entry_is_a_blank_cell(tmp_path):
    """A derivative that is not finite (a roll centre at infinity) is left blank; the
    column's colour scale and levers use the finite entries."""
    wb = tool_workbook()
    data = read_input(sheet_grid(wb[INPUT]))
    res = engine.sensitivity(engine.load_design(data.design_dict()))
    res.tables["gains"]["toe_deg"][res.coordinates.index("hp3.x")] = float("nan")
    order, names, values = actions._coordinates(data)
    sens = Sensitivity(res, order, names, values, {}, CLOCK, "left")
    render_sheet(wb, sensitivity_spec(sens))
    commands.save_workbook(wb, tmp_path / "tool.xlsx")
    shown = table_values(sheet_grid(openpyxl.load_workbook(tmp_path / "tool.xlsx")[SENSITIVITY]))
    assert shown[("hp3.x", "gains.toe_deg")] is None and shown[("hp14.z", "gains.toe_deg")] > 1


# --- SK_SENS -------------------------------------------------------------------------------

def _ranges(wb):
    grid = sheet_grid(wb[INPUT])
    return [row[5:12] for row in grid[5:28]], [row[0:4] for row in grid[5:22]]


def test_sk_sens_gives_the_sheets_entries_and_is_cached(sensitivity_tool, monkeypatch):
    hardpoints, settings = _ranges(sensitivity_tool)
    shown = table_values(sheet_grid(sensitivity_tool[SENSITIVITY]))
    udf.clear_cache()
    calls = []
    real = engine.sensitivity
    monkeypatch.setattr(engine, "sensitivity", lambda *a: calls.append(1) or real(*a))
    for coordinate, entry, of in (("hp14.z", "gains.toe_deg", "gain"), ("hp12.x", "steering.rack_gain_deg_per_mm",
                                                                         "steering"),
                                  ("hp4.z", "gains.wc_x_mm", "gain"), ("hp3.z", "design.rch_mm", None),
                                  ("hp3.z", "roll.rc_y_mm", "roll")):
        args = (hardpoints, settings, entry.split(".")[1], coordinate) + ((of,) if of else ())
        assert udf.SK_SENS(*args) == shown[(coordinate, entry)]
    assert len(calls) == 1
    assert udf.SK_SENS(hardpoints, settings, "toe", "hp14.z", "gain").startswith("#VALUE! sensitivity: no gains key")
    assert "not a coordinate" in udf.SK_SENS(hardpoints, settings, "toe_deg", "hp99.z", "gain")
    assert udf.SK_SENS(hardpoints, settings, "toe_deg", "hp14.z", "gainz").startswith("#VALUE! of 'gainz'")


# --- Targets, proposals, Apply -----------------------------------------------------------------

def test_a_new_tool_solves_zero_bump_steer_and_apply_copies_it_into_input(tmp_path, capsys):
    """The example of a new tool workbook (toe gain 0 by hp14.z within +-20 mm), as a new
    user runs it: targets, apply, a vertical run of the result, export."""
    template, tool = tmp_path / "template.xlsx", tmp_path / "tool.xlsx"
    template.write_bytes(TEMPLATE.read_bytes())
    assert main(["read", str(template), str(tool)]) == 0
    before = sheet_grid(openpyxl.load_workbook(tool)[INPUT])
    assert main(["targets", str(tool), "--comment", "zero bump steer"]) == 0
    err = capsys.readouterr().err
    assert "met - the target is met" in err and "Move hp14.z +6.132 mm (Tie rod inner Z 271.5 -> 277.632)" in err
    wb = openpyxl.load_workbook(tool)
    [name] = [n for n in wb.sheetnames if n.endswith(" t")]
    assert sheet_grid(wb[INPUT]) == before                                   # Input not changed
    grid = sheet_grid(wb[name])
    design = engine.load_design(read_input(before).design_dict())
    res = engine.solve_targets(design, [{"key": "toe_deg", "of": "gain", "value": 0.0, "weight": 1.0,
                                         "tolerance": 0.001}], {"hp14.z": [-20, 20]})
    changes = read_keyed_table(grid, CHANGES_MARKER)
    assert changes.values["change"]["hp14.z"] == pytest.approx(res.changes["hp14.z"], abs=1e-9)
    assert changes.values["input"]["hp14.z"] == 271.5
    achieved = read_keyed_table(grid, ACHIEVED_MARKER)
    [key] = [k for k, _ in achieved.rows]
    assert achieved.values["before"][key] == pytest.approx(-6.682, abs=1e-3)
    assert abs(achieved.values["after"][key]) <= 1e-3 and achieved.values["met"][key] == "yes"
    effects = read_keyed_table(grid, EFFECTS_MARKER)
    assert effects.values["gain_after"]["toe_deg"] == pytest.approx(achieved.values["after"][key], abs=1e-9)
    hardpoints = read_keyed_table(grid, HARDPOINTS_MARKER)
    assert hardpoints.values["z"]["hp14"] == pytest.approx(271.5 + res.changes["hp14.z"], abs=1e-9)
    assert hardpoints.values["input_z"]["hp14"] == 271.5 and hardpoints.plus["hp14"].startswith("z +6.13")
    # the charts overlay Input (before) and the proposal (after), and come back from the cells
    charts = charts_by_sheet(tool)[name]
    assert len(charts) == 10 and all(c.series == 2 for c in charts)
    assert [c.title for c in charts_for_grid(name, grid)] == [c.title for c in charts]
    assert fit_problems(tool, [name, TARGETS]) == []

    assert main(["apply", str(tool), name]) == 0
    assert capsys.readouterr().err.strip() == f"apply: proposal '{name}' into Input: hp14 z 271.5 -> 277.632"
    after = sheet_grid(openpyxl.load_workbook(tool)[INPUT])
    moved = [(r, c) for r, row in enumerate(after) for c, v in enumerate(row) if v != before[r][c]]
    assert len(moved) == 1                                                   # one cell: hp14 Z
    assert after[moved[0][0]][6] == "hp14" and after[moved[0][0]][10] == pytest.approx(277.632, abs=1e-3)
    assert main(["vertical", str(tool)]) == 0
    wb = openpyxl.load_workbook(tool)
    run = [n for n in wb.sheetnames if n.endswith(" v")][-1]
    assert abs(read_keyed_table(sheet_grid(wb[run]), DESIGN_MARKER).values["gain"]["toe_deg"]) <= 1e-3
    assert wb[run]["A5"].value.startswith("First vertical run")   # the proposal is not a vertical run
    assert main(["export", str(tool), str(template), "--comment", "zero bump steer"]) == 0
    ws = openpyxl.load_workbook(template)[TEMPLATE_SHEET]
    row = next(r for r in range(30, 52) if ws.cell(row=r, column=3).value == "hp14")
    assert [c.value for c in ws[row]][-3:] == [160.2, -365.0, pytest.approx(277.632, abs=1e-3)]   # new columns


def _targets(wb, targets=(), free=(), row0=8, free0=21):
    """Write target rows (key, of, value, weight, tolerance, travel) and free rows into Targets."""
    ws = wb[TARGETS]
    for i, values in enumerate(targets):
        for j, v in enumerate(values):
            ws.cell(row=row0 + i, column=j + 1).value = v
    for i, values in enumerate(free):
        for j, v in enumerate(values):
            ws.cell(row=free0 + i, column=j + 1).value = v


def _solve(wb):
    outcome = actions.targets_outcome("", commands.snapshot(wb), CLOCK)
    for spec in outcome.specs:
        render_sheet(wb, spec)
    return outcome


def test_targets_are_typed_in_the_frame_of_input():
    """A rack gain typed in CEVT signs is the engine's with the opposite sign, and the
    proposal shows it in CEVT signs again; a curve target takes a list."""
    wb = tool_workbook("cevt")
    _targets(wb, [("rack_gain_deg_per_mm", "steering", 0.41, 1, 1e-5, None)], [("hp12.x", -15, 15)])
    outcome = _solve(wb)
    res = outcome.result
    assert res.success and res.achieved[0]["target"] == -0.41                # ISO sign for the engine
    assert engine.steering(res.design).summary["rack_gain_deg_per_mm"] == pytest.approx(-0.41, abs=1e-5)
    achieved = read_keyed_table(sheet_grid(wb[outcome.name]), ACHIEVED_MARKER)
    [rack] = [k for k, _ in achieved.rows]
    assert achieved.values["target"][rack] == 0.41
    assert achieved.values["after"][rack] == pytest.approx(0.41, abs=1e-5)
    assert achieved.values["before"][rack] == pytest.approx(0.3964, abs=1e-4)
    _targets(wb, [("toe_deg", "curve", "0.1", 1, 0.01, "-30; 30")])
    design = engine.load_design(read_input(sheet_grid(wb[INPUT])).design_dict())
    [curve] = read_problem(sheet_grid(wb[TARGETS]), design)[0]
    assert curve == {"key": "toe_deg", "of": "curve", "weight": 1, "tolerance": 0.01,
                     "travel_mm": [-30.0, 30.0], "value": [0.1, 0.1]}


def test_a_target_that_cannot_be_met_says_so_on_the_proposal():
    wb = tool_workbook()
    _targets(wb, [("toe_deg", "gain", 0, 1, None, None), ("toe_deg", "gain", 5, 1, None, None)])
    outcome = _solve(wb)
    assert not outcome.result.success
    ws = wb[outcome.name]
    assert ws["A3"].value.startswith("NOT MET: ") and "off by" in ws["A3"].value
    met = read_keyed_table(sheet_grid(ws), ACHIEVED_MARKER).values["met"]
    assert sorted(met.values()) == ["NO", "NO"]


def test_a_proposal_is_not_the_previous_vertical_run():
    wb = tool_workbook()
    first = commands.add_run(wb, "vertical", "", clock=lambda: CLOCK)
    _solve(wb)
    second = commands.add_run(wb, "vertical", "", clock=lambda: CLOCK.replace(minute=6))
    assert wb[second.name]["A5"].value.startswith(f"Changes since {first.name}: none")


@pytest.mark.parametrize("targets, free, message", [
    ([("toe", "gain", 0)], [], "Targets!A8: 'toe' is not a gain key (known: camber_deg, toe_deg"),
    ([("toe_deg", "gains", 0)], [], "Targets!B8 (target toe_deg): 'of' 'gains' is not one of design, gain, curve"),
    ([("toe_deg", "gain", 0, "abc")], [], "Targets!D8 (toe_deg weight): 'abc' is not a number"),
    ([("toe_deg", "gain", "zero")], [], "Targets!C8 (toe_deg value): 'zero' is not a number"),
    ([("toe_deg", "curve", "0, 0", 1, None, "-50, 0, 50")], [], "Targets!C8 (toe_deg curve): 2 values for 3"),
    ([("toe_deg", "gain", 0, 1, None, "-50")], [], "Targets!F8 (toe_deg): travels are for 'curve' targets only"),
    ([("anti_dive_pct", "gain", 50)], [], "Targets!A8 (anti_dive_pct, gain): gain anti_dive_pct needs the settings"),
    ([(None, "gain", 0)], [], "Targets!A8: the row has values but no key"),
    ([], [("hp14.z", 20, -20)], "Targets!B21:C21 (hp14.z): the lower bound 20 must be below the upper bound -20"),
    ([], [("hp99.z", -1, 1)], "Targets!A21: free coordinate 'hp99.z': the design has no such hardpoint"),
    ([], [("hp14.z", "-1x", 1)], "Targets!B21 (hp14.z lower bound): '-1x' is not a number"),
    ([], [("hp20.z", -1, 1)], "Targets!A21: free coordinate 'hp20.z': hp20 is derived"),
    ([], [(None, None, None)], "Targets: no free coordinate - fill in a row under 'Free coordinates'"),
])
def test_bad_targets_name_the_cell(targets, free, message):
    wb = tool_workbook()
    _targets(wb, [row + (None,) * (6 - len(row)) for row in targets], free)
    with pytest.raises(WorkbookError) as error:
        actions.targets_outcome("", commands.snapshot(wb), CLOCK)
    assert str(error.value).startswith(message), str(error.value)


def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys):
    wb = tool_workbook()
    _targets(wb, [("toe", "gain", 0)])
    path = tmp_path / "tool.xlsx"
    commands.save_workbook(wb, path)
    before = digest(path)
    for argv, message in ((["targets", str(path)], "suskin targets: error: Targets!A8: 'toe' is not a gain key"),
                          (["apply", str(path), "Input"], "suskin apply: error: sheet 'Input' is not a target proposal"),
                          (["apply", str(path), "13 05 01 t"], "suskin apply: error: no sheet '13 05 01 t'")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith(message) and len(err.strip().splitlines()) == 1, err
        assert digest(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tool.xlsx"]


def test_apply_refuses_a_proposal_of_another_frame_and_copies_free_settings():
    wb = tool_workbook()
    _targets(wb, [("camber_deg", "gain", -15.0, 1, 0.01, None)], [("static_camber_deg", -0.5, 0.5)])
    outcome = _solve(wb)
    name, writes, changes = actions.apply_cells(outcome.name, commands.snapshot(wb))
    assert name == outcome.name and len(writes) == 1 and changes[0].startswith("static_camber_deg -0.9 -> ")
    assert writes == {(14, 2): pytest.approx(-0.9 + outcome.result.changes["static_camber_deg"])}
    assert actions.apply_cells("", commands.snapshot(wb))[0] == outcome.name     # blank: the last one
    set_input(wb, "frame", "iso")
    with pytest.raises(WorkbookError, match="Input: the frame is iso, proposal .* is in cevt"):
        actions.apply_cells(outcome.name, commands.snapshot(wb))


def test_the_excel_buttons_draw_what_the_commands_draw(tmp_path):
    """actions (the Excel path) and the headless commands make the same cells."""
    wb = tool_workbook()
    path = tmp_path / "tool.xlsx"
    commands.save_workbook(wb, path)
    commands.sensitivity_command(path, clock=lambda: CLOCK)
    outcome = commands.targets_command(path, clock=lambda: CLOCK)
    drawn = openpyxl.Workbook()
    render_sheet(drawn, actions.sensitivity_outcome(commands.snapshot(wb), CLOCK)[0])
    [proposal] = actions.targets_outcome("", commands.snapshot(wb), CLOCK).specs
    render_sheet(drawn, proposal)
    drawn.save(tmp_path / "drawn.xlsx")      # both through a file: openpyxl stores 15 digits
    saved, drawn = openpyxl.load_workbook(path), openpyxl.load_workbook(tmp_path / "drawn.xlsx")
    for name in (SENSITIVITY, outcome.name):
        assert sheet_grid(drawn[name]) == sheet_grid(saved[name]), name


def test_read_adds_the_design_sheets_to_an_older_tool_workbook(tmp_path):
    wb = tool_workbook()
    del wb[SENSITIVITY], wb[TARGETS]
    path = tmp_path / "old.xlsx"
    commands.save_workbook(wb, path)
    commands.read_command(TEMPLATE, path)
    names = openpyxl.load_workbook(path, read_only=True).sheetnames
    assert names[-2:] == [SENSITIVITY, TARGETS]
    assert [s.name for s in actions.read_specs(read_template(TEMPLATE), commands.snapshot(wb), "t.xlsx")] == \
        ["Cover", INPUT, SENSITIVITY, TARGETS]          # the Cover says what was read


def test_only_solve_targets_imports_scipy_optimize(tmp_path):
    """read, vertical, steering, roll, map, plot, export and sensitivity in one Python: no
    scipy.optimize; then targets: it is there (the check can fail)."""
    template, path = tmp_path / "template.xlsx", tmp_path / "tool.xlsx"
    template.write_bytes(TEMPLATE.read_bytes())
    code = ("import sys; from addin.cli import main; t, x = sys.argv[1:3]\n"
            "for argv in (['read', x, t], ['vertical', t], ['steering', t], ['roll', t], ['map', t], ['plot', t],\n"
            "             ['export', t, x],\n"
            "             ['sensitivity', t]):\n"
            "    assert main(argv) == 0, argv\n"
            "print('scipy.optimize' in sys.modules)\n"
            "assert main(['targets', t]) == 0\n"
            "print('scipy.optimize' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(path), str(template)], capture_output=True, text=True,
                         timeout=240)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "True"]
