"""The double wishbone in the workbooks: its template sheets (HP list Front / Rear DW
Current), which sheet is read, the suspension type on Input, `suskin run` on both
examples, the run sheets' values against the engine on the design JSON, the rear axle's
refused steering run, the lossless export and the worksheet functions on its ranges."""

import hashlib
import re
import shutil
import sys
from datetime import datetime
from pathlib import Path

import numpy as np
import openpyxl
import pytest

import engine
from addin import actions, commands
from addin.cli import main
from addin.errors import WorkbookError
from addin.excel import udf
from addin.sheets.figures import comparison, read_figure
from addin.sheets.kinds import quantity
from addin.sheets.runsheet import read_run_inputs
from addin.sheets.spec import parse_cell
from addin.sheets.tables import DESIGN_MARKER, DataTable, read_data_tables, read_keyed_table
from addin.sheets.toolbook import (HARDPOINTS_COL, HARDPOINTS_ROW, INPUT, SETTINGS, SETTINGS_COL, SETTINGS_ROW,
                                   read_input)
from addin.templateio.export import export_hardpoints
from addin.templateio.template import TEMPLATE_SHEET, choose_sheet, read_template, sheet_grid
from dw_designs import example
from test_export import cell_elements, members

ROOT = Path(__file__).resolve().parent.parent
TEMPLATES = ROOT / "templates"
FRONT = TEMPLATES / "example_template_front_dw.xlsx"
REAR = TEMPLATES / "example_template_rear_dw.xlsx"
SHEETS = {"front": "HP list Front DW Current", "rear": "HP list Rear DW Current"}
FILES = {"front": FRONT, "rear": REAR}
#: the front template is Chrono's ISO set turned into CEVT axes and moved up this much
Z_SHIFT = {"front": 356.0, "rear": 0.0}
WHEN = datetime(2026, 12, 14, 13, 5, 1)
DW_CODES = ("hp3", "hp4", "hp6", "hp53", "hp54", "hp56", "hp9", "hp12", "hp14", "hp60", "hp61", "hp94", "hp57")


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def json_points_cevt(axle: str) -> dict[str, np.ndarray]:
    """The design JSON's hardpoints in the template's frame: CEVT axes, ground at z = 0."""
    design = engine.load_design(example(axle))
    return {code: np.asarray(design.to_input_frame(p) if design.frame == "cevt" else p * [-1, -1, 1])
            + [0.0, 0.0, Z_SHIFT[axle]] for code, p in design.points_iso.items()}


def setting_cell(ws, key):
    row = next(r for r in range(7, ws.max_row + 1) if ws.cell(row=r, column=4).value == key)
    return ws.cell(row=row, column=2)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """`suskin run` on both examples: axle -> (results workbook, stderr lines)."""
    folder = tmp_path_factory.mktemp("dw_run")
    out = {}
    for axle, template in FILES.items():
        path = folder / f"{axle}.xlsx"
        err = []
        commands.run_command(template, path, "example", progress=err.append)
        out[axle] = (path, err)
    return out


# --- the templates ------------------------------------------------------------------------

def test_generator_reproduces_both_committed_dw_templates(tmp_path):
    pytest.importorskip("xlsxwriter")
    sys.path.insert(0, str(TEMPLATES))
    try:
        import make_example_template
    finally:
        sys.path.pop(0)
    for axle, path in FILES.items():
        again = make_example_template.build_double_wishbone(axle, tmp_path / path.name)
        assert again.read_bytes() == path.read_bytes(), path.name


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_dw_template_has_the_macpherson_table_layout_and_is_the_json_design(axle):
    ws = openpyxl.load_workbook(FILES[axle])[SHEETS[axle]]
    table = read_template(FILES[axle])
    assert table.sheet == SHEETS[axle] and table.suspension == "double_wishbone" and table.axle == axle
    header = table.header_row
    assert [c.value for c in ws[header][1:7]] == ["Name", "Code", "Comment", "X", "Y", "Z"]   # B..G
    assert table.code_col == 3 and table.xyz_cols == (5, 6, 7)
    assert tuple(r.code for r in table.rows) == DW_CODES
    want = json_points_cevt(axle)
    for row in table.rows:       # code by code: a swapped row (hp6 / hp56, ...) fails here
        np.testing.assert_allclose(row.xyz, want[row.code], atol=1e-9, err_msg=row.code)
    names = {r.code: r.name for r in table.rows}
    assert names["hp56"] == "Upper ball joint" and names["hp6"] == "Lower ball joint"
    assert names["hp12"] == ("Tie rod outer" if axle == "front" else "Toe link outer")
    texts = " ".join(str(c.value) for row in ws.iter_rows() for c in row if c.value is not None)
    assert "not CEVT data" in texts
    if axle == "front":
        assert "Project Chrono" in texts and "BSD-3-Clause" in texts
    else:
        assert "SYNTHETIC" in texts


def test_dw_template_states_its_options_and_vehicle_data_by_key():
    stated = {k: v for k, (v, _) in read_template(REAR).stated.items()}
    raw = example("rear")
    assert stated["suspension"] == "double_wishbone" and stated["axle"] == "rear"
    assert stated["steered"] == "no" and stated["damper_on"] == "knuckle" and stated["spring_on"] == "lower"
    assert {k: stated[k] for k in raw["settings"]} == raw["settings"]
    front = read_template(FRONT).stated
    assert front["damper_on"][0] == front["spring_on"][0] == "lower"       # Chrono: both on the LCA
    assert front["tyre_loaded_radius_mm"] == (330, f"{SHEETS['front']}!C20")
    assert read_template(commands.EXAMPLE_TEMPLATE).stated == {}           # the MacPherson sheet has no keys


# --- which sheet ------------------------------------------------------------------------

def two_sheet_workbook(path: Path, names=(SHEETS["front"], SHEETS["rear"])) -> Path:
    """A workbook holding the front and rear DW sheets' values (under ``names``)."""
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for name, source in zip(names, (FRONT, REAR)):
        ws = wb.create_sheet(name)
        src = openpyxl.load_workbook(source)[SHEETS["front" if source == FRONT else "rear"]]
        for row in src.iter_rows():
            for c in row:
                if c.value is not None and not str(c.value).startswith("="):
                    ws.cell(row=c.row, column=c.column, value=c.value)
    wb.save(path)
    return path


def test_sheet_rule():
    path = Path("t.xlsx")
    macp, front, rear = TEMPLATE_SHEET, SHEETS["front"], SHEETS["rear"]
    assert choose_sheet(["Notes", rear], path) == rear                          # the one DW sheet
    assert choose_sheet([front, macp], path) == macp                            # the MacPherson sheet first
    assert choose_sheet([front, macp], path, prefer=(front,)) == front          # Input's template_sheet
    assert choose_sheet([" hp list rear dw current "], path) == " hp list rear dw current "
    assert choose_sheet(["Mine", rear], path, sheet="mine") == "Mine"           # --sheet
    with pytest.raises(WorkbookError, match=r"t.xlsx: 2 hardpoint sheets \('HP list Front DW Current', "
                                            r"'HP list Rear DW Current'\): say which one - suskin: --sheet "
                                            r"NAME; tool workbook: type it into Input's setting template_sheet"):
        choose_sheet([front, rear], path, prefer=("gone",))
    with pytest.raises(WorkbookError, match=r"sheet 'HP list Front MacP Current' not found \(sheets: Notes\); "
                                            r"the tool reads .*'HP list Rear DW Current'"):
        choose_sheet(["Notes"], path)
    with pytest.raises(WorkbookError, match="sheet 'Other' not found"):
        choose_sheet([rear], path, sheet="Other")


def test_a_workbook_with_both_dw_sheets_needs_the_sheet_named(tmp_path, capsys):
    both = two_sheet_workbook(tmp_path / "both.xlsx")
    tool = tmp_path / "tool.xlsx"
    assert main(["read", str(both), str(tool)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "2 hardpoint sheets ('HP list Front DW Current', 'HP list Rear DW Current')" in err[0]
    assert not tool.exists()
    assert main(["read", str(both), str(tool), "--sheet", SHEETS["rear"]]) == 0
    assert "from 'HP list Rear DW Current'" in capsys.readouterr().err
    # the next Read (Excel's button has no --sheet) takes Input's template_sheet
    wb = openpyxl.load_workbook(tool)
    assert setting_cell(wb[INPUT], "template_sheet").value == SHEETS["rear"]
    assert main(["read", str(both), str(tool)]) == 0
    assert read_input(sheet_grid(openpyxl.load_workbook(tool)[INPUT])).design["axle"] == "rear"


def test_a_sheet_of_another_name_is_typed_by_its_codes(tmp_path):
    path = two_sheet_workbook(tmp_path / "named.xlsx", names=("Front suspension", "Notes"))
    table = read_template(path, "Front suspension")
    assert table.suspension == "double_wishbone" and len(table.rows) == 13


def test_a_dw_sheet_missing_a_code_names_it(tmp_path):
    path = tmp_path / "bad.xlsx"
    wb = openpyxl.load_workbook(REAR)
    ws = wb[SHEETS["rear"]]
    row = next(r for r in range(1, ws.max_row + 1) if ws.cell(row=r, column=3).value == "hp56")
    ws.cell(row=row, column=3).value = "hp58"
    wb.save(path)
    with pytest.raises(WorkbookError, match=r"HP list Rear DW Current: hardpoint hp56 not found"):
        read_template(path)


def test_a_bad_stated_option_names_the_template_cell(tmp_path, capsys):
    path = tmp_path / "bad.xlsx"
    wb = openpyxl.load_workbook(REAR)
    ws = wb[SHEETS["rear"]]
    row = next(r for r in range(1, 40) if ws.cell(row=r, column=5).value == "damper_on")
    ws.cell(row=row, column=3).value = "kuckle"
    wb.save(path)
    assert main(["run", str(path), "-o", str(tmp_path / "out.xlsx")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"suskin run: error: HP list Rear DW Current!C{row} (damper_on): 'kuckle' is not one of "
        "lower, upper, knuckle")
    assert not (tmp_path / "out.xlsx").exists()


# --- Input with the type ------------------------------------------------------------------

def test_read_puts_the_type_and_options_on_input_with_drop_downs_and_notes(tmp_path):
    tool = tmp_path / "tool.xlsx"
    commands.read_command(REAR, tool)
    ws = openpyxl.load_workbook(tool)[INPUT]
    values = {key: setting_cell(ws, key).value for key in
              ("suspension", "axle", "steered", "damper_on", "spring_on", "template_sheet", "tyre_loaded_radius_mm")}
    assert values == {"suspension": "double_wishbone", "axle": "rear", "steered": "no", "damper_on": "knuckle",
                      "spring_on": "lower", "template_sheet": SHEETS["rear"], "tyre_loaded_radius_mm": 320}
    lists = {str(dv.sqref): dv.formula1 for dv in ws.data_validations.dataValidation if dv.type == "list"}
    assert lists[setting_cell(ws, "suspension").coordinate] == '"macpherson,double_wishbone"'
    assert lists[setting_cell(ws, "axle").coordinate] == '"front,rear"'
    assert lists[setting_cell(ws, "steered").coordinate] == '"yes,no"'
    assert lists[setting_cell(ws, "damper_on").coordinate] == '"lower,upper,knuckle"'
    assert lists[setting_cell(ws, "spring_on").coordinate] == '"lower,upper,knuckle"'
    assert setting_cell(ws, "template_sheet").coordinate not in lists          # free text
    body = next(f for ref, f in lists.items() if ref.startswith("L"))
    assert body == '"knuckle,chassis,rack,lower_wishbone,upper_wishbone"'     # the DW's bodies
    for key in ("suspension", "axle", "steered", "damper_on", "spring_on", "template_sheet"):
        assert setting_cell(ws, key).comment is not None
    assert "double_wishbone" in setting_cell(ws, "suspension").comment.text
    cover = openpyxl.load_workbook(tool)["Cover"]
    assert cover["A2"].value == "Design on Input: double wishbone, rear axle"
    assert cover["A3"].value == f"13 hardpoints from {REAR.name}, sheet '{SHEETS['rear']}'"


def test_read_of_another_type_replaces_the_type_and_keeps_what_the_template_does_not_give(tmp_path):
    tool = tmp_path / "tool.xlsx"
    commands.read_command(REAR, tool)
    wb = openpyxl.load_workbook(tool)
    setting_cell(wb[INPUT], "max_iterations").value = 50
    wb.save(tool)
    commands.read_command(commands.EXAMPLE_TEMPLATE, tool)
    ws = openpyxl.load_workbook(tool)[INPUT]
    assert setting_cell(ws, "suspension").value == "macpherson"
    for key in ("damper_on", "spring_on", "steered"):
        assert setting_cell(ws, key).value is None
    assert setting_cell(ws, "max_iterations").value == 50               # typed, not in the template
    assert setting_cell(ws, "tyre_loaded_radius_mm").value == 320       # kept: the MacPherson sheet has no keys
    data = read_input(sheet_grid(ws))
    assert data.design == {"suspension": "macpherson", "axle": "front"} and "hp7" in data.table.points()


def test_input_options_are_checked_and_edited_options_reach_the_engine(tmp_path, capsys):
    tool = tmp_path / "tool.xlsx"
    commands.read_command(REAR, tool)
    wb = openpyxl.load_workbook(tool)
    cell = setting_cell(wb[INPUT], "damper_on")
    cell.value = "kuckle"
    wb.save(tool)
    before = digest(tool)
    assert main(["vertical", str(tool)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"suskin vertical: error: Input!{cell.coordinate} (damper_on): 'kuckle' is not one of lower, upper, knuckle")
    assert digest(tool) == before
    wb = openpyxl.load_workbook(tool)
    setting_cell(wb[INPUT], "damper_on").value = "knuckle"
    wb.save(tool)
    first = commands.vertical_command(tool, "on the knuckle")
    wb = openpyxl.load_workbook(tool)
    setting_cell(wb[INPUT], "damper_on").value = "lower"
    wb.save(tool)
    second = commands.vertical_command(tool)
    wb = openpyxl.load_workbook(tool)
    raw = example("rear")
    for run, options in ((first.name, {}), (second.name, {"damper_on": "lower"})):
        ir = read_keyed_table(sheet_grid(wb[run]), DESIGN_MARKER).values["design"]["ir"]
        res = engine.vertical(engine.load_design({**raw, **options}))
        assert ir == pytest.approx(float(res.characteristics["ir"][list(res.travel).index(0.0)]), abs=1e-12)
    knuckle, lower = (read_keyed_table(sheet_grid(wb[r]), DESIGN_MARKER).values["design"]["ir"]
                      for r in (first.name, second.name))
    assert knuckle != pytest.approx(lower, rel=1e-3)          # the option changes the result
    assert read_run_inputs(sheet_grid(wb[second.name]))[0]["damper_on"] == "lower"
    assert "damper_on knuckle -> lower" in wb[second.name]["A5"].value


def test_an_option_of_another_type_is_refused_naming_the_cell(tmp_path, capsys):
    tool = tmp_path / "tool.xlsx"
    commands.read_command(commands.EXAMPLE_TEMPLATE, tool)
    wb = openpyxl.load_workbook(tool)
    cell = setting_cell(wb[INPUT], "damper_on")
    cell.value = "upper"
    wb.save(tool)
    assert main(["vertical", str(tool)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"suskin vertical: error: Input!{cell.coordinate} (damper_on): 'upper' applies to another suspension "
        "type, not to macpherson; clear the cell")


def test_an_input_sheet_made_before_the_type_settings_reads_as_a_macpherson():
    wb = commands.new_tool_workbook()
    commands.apply_template(wb, read_template(commands.EXAMPLE_TEMPLATE), "t.xlsx")
    grid = [row for row in sheet_grid(wb[INPUT])
            if not (len(row) > 3 and row[3] in ("suspension", "axle", "steered", "damper_on", "spring_on",
                                                 "template_sheet"))]
    data = read_input(grid)
    assert data.design == {"suspension": "macpherson"} and data.template_sheet is None


# --- suskin run on both templates -------------------------------------------------------------

def test_run_on_the_front_template_makes_every_run(results):
    path, err = results["front"]
    assert err[:7] == [f"[1/7] read 13 hardpoints from {FRONT.name}, sheet '{SHEETS['front']}' "
                       "(double wishbone, front axle)", "[2/7] vertical run", "[3/7] steering run",
                       "[4/7] roll run", "[5/7] map run", "[6/7] figures", f"[7/7] saving {path.name}"]
    wb = openpyxl.load_workbook(path)
    runs = [n for n in wb.sheetnames if re.fullmatch(r"\d\d \d\d \d\d [vsrm]\d*", n)]
    assert [n[-1] for n in runs] == ["v", "s", "r", "m"]
    for name in runs:
        assert wb[name]["A1"].value.endswith(" - double wishbone, front axle")
        assert "Double wishbone, front axle (tie rod on the rack); damper and spring lower ends on the lower " \
               "wishbone; left wheel." in wb[name]["A2"].value
    for figure in ("Vertical figure", "Steering figure", "Roll figure", "Map figure"):
        assert wb[figure]["A4"].value.endswith("Suspension: double wishbone, front axle."), figure
    assert wb["Cover"]["A2"].value == "Design on Input: double wishbone, front axle"


def test_run_on_the_rear_template_leaves_the_steering_run_out_with_a_note(results):
    path, err = results["rear"]
    assert err == [f"[1/6] read 13 hardpoints from {REAR.name}, sheet '{SHEETS['rear']}' (double wishbone, "
                   "rear axle)",
                   "  no steering run: the design is not steered (steered = no: a toe link)",
                   "[2/6] vertical run", "[3/6] roll run", "[4/6] map run", "[5/6] figures",
                   f"[6/6] saving {path.name}"]
    wb = openpyxl.load_workbook(path)
    runs = [n for n in wb.sheetnames if re.fullmatch(r"\d\d \d\d \d\d [vsrm]\d*", n)]
    assert [n[-1] for n in runs] == ["v", "r", "m"]
    for name in runs:
        assert wb[name]["A1"].value.endswith(" - double wishbone, rear axle")
        assert "(toe link fixed to the body); damper lower end on the knuckle, spring lower end on the lower " \
               "wishbone" in wb[name]["A2"].value
    assert read_figure("steering", sheet_grid(wb["Steering figure"])).runs == []
    for figure in ("Vertical figure", "Roll figure", "Map figure"):
        assert wb[figure]["A4"].value.endswith("Suspension: double wishbone, rear axle."), figure
    # the rear axle's map: the one rack position 0 (a toe link has no rack), so its toe
    # curve is the vertical run's
    [(table, _, _)] = read_data_tables(sheet_grid(wb[runs[2]]))
    [(vertical, _, _)] = read_data_tables(sheet_grid(wb[runs[0]]))
    toe = [k for k in table.keys if k.startswith("toe_deg@")]
    assert len(toe) == 1
    np.testing.assert_allclose(table.column(toe[0]), vertical.column("toe_deg"), atol=1e-9)


def test_run_prints_three_runs_and_exits_0_on_the_rear_template(tmp_path, capsys):
    assert main(["run", str(REAR), "-o", str(tmp_path / "r.xlsx")]) == 0
    assert capsys.readouterr().err.splitlines()[-1].startswith("done: 3 runs, figures plotted")


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_run_sheet_values_are_the_engines_on_the_design_json(results, axle):
    """The per-step table, the design values and the gains of the vertical run sheet equal
    engine.vertical on the design JSON, key by key and code by code (a hp6 / hp56 mix-up
    anywhere between template, Input and engine fails here)."""
    wb = openpyxl.load_workbook(results[axle][0])
    run = next(n for n in wb.sheetnames if n.endswith(" v"))
    grid = sheet_grid(wb[run])
    [(table, _, _)] = read_data_tables(grid)
    assert table.setup == f"DW {axle}" and table.frame == "cevt"
    res = engine.vertical(engine.load_design(example(axle)))
    np.testing.assert_array_equal(table.column("travel_mm"), res.travel)
    keys = engine.vertical_keys(engine.load_design(example(axle)))
    shown = [k for k in keys if k in table.keys]
    assert "ir_spring" in shown and ("anti_squat_tan" in shown) == (axle == "rear")
    assert ("anti_dive_tan" in table.keys) == (axle == "front")             # front-axle quantities
    for key in shown:
        want = [quantity(key).in_frame(float(v), "cevt") for v in res.characteristics[key]]
        np.testing.assert_allclose(table.column(key), want, rtol=1e-9, atol=1e-9, err_msg=key)
    shift = np.array([0.0, 0.0, Z_SHIFT[axle]])
    design = engine.load_design(example(axle))
    for code in DW_CODES + ("hp20", "hp21"):
        got = np.column_stack([table.column(f"{code}_{a}") for a in "xyz"])
        iso = engine.frames.to_iso(res.points[code], design.frame)
        np.testing.assert_allclose(got, engine.frames.from_iso(iso, "cevt") + shift, atol=1e-9, err_msg=code)
    values = read_keyed_table(grid, DESIGN_MARKER).values
    gain_keys = ["camber_deg", "toe_deg", "rch_mm", "kpi_deg", "ir", "ir_spring"]
    for key in gain_keys:
        assert values["gain"][key] == pytest.approx(res.gains[key], rel=1e-9, abs=1e-9), key
    if axle == "rear":
        assert values["design"]["anti_squat_pct"] == pytest.approx(res.gains["anti_squat_pct"], rel=1e-12)
        assert "anti_dive_pct" not in values["design"] and "anti_lift_tan" not in values["design"]
    else:
        assert values["design"]["anti_dive_pct"] == pytest.approx(res.gains["anti_dive_pct"], rel=1e-12)
        assert "anti_squat_tan" not in values["design"]


def test_front_steering_sheet_is_the_engines_steering(results):
    wb = openpyxl.load_workbook(results["front"][0])
    run = next(n for n in wb.sheetnames if n.endswith(" s"))
    [(table, _, _)] = read_data_tables(sheet_grid(wb[run]))
    res = engine.steering(engine.load_design(example("front")))
    # CEVT rack travel is + to the vehicle's right: the rows run in the opposite order
    np.testing.assert_allclose(table.column("rack_mm"), -res.travel[::-1], atol=1e-12)
    np.testing.assert_allclose(table.column("steer_inner_deg"), res.characteristics["steer_inner_deg"][::-1],
                               atol=1e-9)
    np.testing.assert_allclose(table.column("kpi_deg"), res.characteristics["kpi_deg"][::-1], atol=1e-9)


def test_dw_results_show_whole(results):
    from xlsx_inspect import fit_problems
    for path, _ in results.values():
        assert fit_problems(path) == []


# --- the rear axle's steering run ---------------------------------------------------------------

def test_steering_of_the_rear_axle_is_refused_with_one_line(tmp_path, capsys):
    tool = tmp_path / "tool.xlsx"
    commands.read_command(REAR, tool)
    before = digest(tool)
    assert main(["steering", str(tool), "--comment", "try"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    ref = setting_cell(openpyxl.load_workbook(tool)[INPUT], "steered").coordinate
    assert err == [f"suskin steering: error: Input!{ref} (steered): no steering run - the design is a double "
                   "wishbone, rear axle with a toe link (steered = no: hp14 is fixed to the body, there is no rack)"]
    assert digest(tool) == before
    # the Steering button's logic (addin.actions, what addin.excel.entry shows in a message box)
    cells = commands.snapshot(openpyxl.load_workbook(tool))
    with pytest.raises(WorkbookError, match=r"\(steered\): no steering run"):
        actions.run_outcome("steering", "", cells, WHEN)


# --- export back into a DW template -----------------------------------------------------------

def test_export_into_the_dw_template_is_lossless(tmp_path):
    template = tmp_path / REAR.name
    shutil.copy(REAR, template)
    out = tmp_path / "results.xlsx"
    commands.run_command(template, out)
    before = members(template)
    old_xml = dict(before)["xl/worksheets/sheet1.xml"].decode()
    old_cells = {c.coordinate: (c.value, c.number_format, c.comment and c.comment.text)
                 for row in openpyxl.load_workbook(template)[SHEETS["rear"]].iter_rows() for c in row}
    done = commands.export_command(out, template, "as solved", clock=lambda: WHEN)
    assert done.sheet == SHEETS["rear"] and done.rows == 13
    after = members(template)
    assert [n for n, _ in after] == [n for n, _ in before]
    assert [n for (n, a), (_, b) in zip(before, after) if a != b] == ["xl/worksheets/sheet1.xml"]
    new_xml = dict(after)["xl/worksheets/sheet1.xml"].decode()
    assert all(element in new_xml for element in cell_elements(old_xml))
    ws = openpyxl.load_workbook(template)[SHEETS["rear"]]
    for ref, value in old_cells.items():
        assert (ws[ref].value, ws[ref].number_format, ws[ref].comment and ws[ref].comment.text) == value, ref
    table = read_template(template)
    col = openpyxl.utils.column_index_from_string(done.first_column)
    assert ws.cell(row=table.header_row - 1, column=col).value == "as solved"
    for row in table.rows:
        assert [ws.cell(row=row.row, column=col + i).value for i in range(4)] == [row.code, *row.xyz]
    # and the round trip: reading the exported template gives the same design
    assert table.points() == read_template(REAR).points() and table.stated == read_template(REAR).stated


def test_export_finds_the_sheet_of_inputs_type_in_a_workbook_with_several(tmp_path):
    both = two_sheet_workbook(tmp_path / "both.xlsx")
    tool = tmp_path / "tool.xlsx"
    commands.read_command(REAR, tool)
    wb = openpyxl.load_workbook(tool)
    setting_cell(wb[INPUT], "template_sheet").value = None      # found by Input's type and axle instead
    wb.save(tool)
    assert commands.export_command(tool, both).sheet == SHEETS["rear"]
    assert read_template(both, SHEETS["rear"]).points() == read_template(REAR).points()   # its table untouched
    with pytest.raises(WorkbookError, match="no value to export for hp4"):     # a set that is not the sheet's
        export_hardpoints(both, {"hp3": (0.0, 0.0, 0.0)}, "", WHEN, SHEETS["front"])


# --- worksheet functions on DW ranges -----------------------------------------------------------

def excel_ranges(grid):
    """(Input!F6:L.., Input!A6:D..) as Excel hands them to xlwings: numbers as floats."""
    def floats(rows):
        return [[float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for v in row]
                for row in rows]
    last = max(r for r, row in enumerate(grid, start=1) if len(row) > HARDPOINTS_COL and row[HARDPOINTS_COL])
    hardpoints = [row[HARDPOINTS_COL - 1:HARDPOINTS_COL + 6] for row in grid[HARDPOINTS_ROW - 1:last]]
    settings = [row[SETTINGS_COL - 1:SETTINGS_COL + 3] for row in grid[SETTINGS_ROW - 1:SETTINGS_ROW + len(SETTINGS)]]
    return floats(hardpoints), floats(settings)


@pytest.fixture(scope="module")
def dw_ranges():
    out = {}
    for axle, template in FILES.items():
        wb = commands.new_tool_workbook()
        commands.apply_template(wb, read_template(template), template.name)
        out[axle] = excel_ranges(sheet_grid(wb[INPUT]))
    return out


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_worksheet_functions_on_dw_ranges_are_the_engines(dw_ranges, axle):
    udf.clear_cache()
    hardpoints, settings = dw_ranges[axle]
    res = engine.vertical(engine.load_design(example(axle)))
    i = list(res.travel).index(20.0)
    for key in ("camber_deg", "kpi_deg", "rch_mm", "ir", "ir_spring"):
        assert udf.SK_CHAR(hardpoints, settings, key, 20.0) == pytest.approx(
            float(res.characteristics[key][i]), rel=1e-9, abs=1e-9), key
        assert udf.SK_GAIN(hardpoints, settings, key) == pytest.approx(float(res.gains[key]), rel=1e-9), key
    if axle == "rear":
        assert udf.SK_GAIN(hardpoints, settings, "anti_squat_pct") == pytest.approx(res.gains["anti_squat_pct"])
        assert udf.SK_SWEEP(hardpoints, settings, None, "steering").startswith(
            "#VALUE! the design is not steered")
    else:
        table = udf.SK_SWEEP(hardpoints, settings, [["steer_inner_deg"]], "steering")
        steer = engine.steering(engine.load_design(example(axle)))
        assert [r[1] for r in table[1:]] == pytest.approx(list(steer.characteristics["steer_inner_deg"]), abs=1e-9)
    sweep = udf.SK_SWEEP(hardpoints, settings, [["ir_spring"]])
    assert sweep[0] == ["travel_mm", "ir_spring"] and len(sweep) == len(res.travel) + 1


def test_worksheet_functions_read_the_type_and_options_from_the_settings_range(dw_ranges):
    udf.clear_cache()
    hardpoints, settings = dw_ranges["rear"]
    short = [row for row in settings if row[3] not in ("suspension", "axle", "steered", "damper_on", "spring_on")]
    assert udf.SK_CHAR(hardpoints, short, "camber_deg", 0.0) == (
        "#VALUE! the hardpoints are a double_wishbone's but the settings give suspension macpherson: include "
        "Input's suspension rows in the settings range (Input!A6:D34)")
    lower = [[r[0], "lower" if r[3] == "damper_on" else r[1], r[2], r[3]] for r in settings]
    raw = example("rear")
    want = engine.vertical(engine.load_design({**raw, "damper_on": "lower"})).gains["ir"]
    assert udf.SK_GAIN(hardpoints, lower, "ir") == pytest.approx(want, rel=1e-9)
    assert udf.SK_GAIN(hardpoints, settings, "ir") != pytest.approx(want, rel=1e-3)
    bad = [[r[0], "kuckle" if r[3] == "damper_on" else r[1], r[2], r[3]] for r in settings]
    assert udf.SK_GAIN(hardpoints, bad, "ir") == "#VALUE! setting damper_on: 'kuckle' is not one of lower, upper, knuckle"
    # two-column key, value rows work the same
    pairs = [[r[3], r[1]] for r in settings[1:]]
    assert udf.SK_GAIN(hardpoints, pairs, "ir") == udf.SK_GAIN(hardpoints, settings, "ir")
    assert settings[-1][3] == "template_sheet" and len(settings) == 29         # Input!A6:D34


# --- the figure sheets and the tables' type tag -----------------------------------------------------

def test_per_step_table_keeps_its_type_and_an_old_table_reads_as_a_macpherson():
    table = DataTable("13 05 01 v", "vertical", "a comment", ["travel_mm"], ["Wheel travel [mm]"], [[0.0]],
                      "cevt", "left", (-10.0, 10.0), "DW rear")
    grid = [[None] * 20 for _ in range(6)]
    for block in table.blocks(1, 1):
        r, c = parse_cell(block.anchor)
        for i, row in enumerate(block.rows):
            for j, v in enumerate(row):
                grid[r - 1 + i][c - 1 + j] = v
    [(back, _, _)] = read_data_tables(grid)
    assert (back.setup, back.axle, back.comment) == ("DW rear", "rear", "a comment")
    grid[0][9], grid[0][10] = "old comment", None        # the layout before the tag: comment in its place
    [(old, _, _)] = read_data_tables(grid)
    assert (old.setup, old.axle, old.comment) == ("", "front", "old comment")


def test_figure_comparison_keeps_each_axles_own_quantities(results):
    wb = openpyxl.load_workbook(results["rear"][0])
    figure = read_figure("vertical", sheet_grid(wb["Vertical figure"]))
    table, _ = comparison(figure, "cevt")
    keys = {rk.split("@")[0] for rk, _ in table.rows}
    assert {"anti_squat_tan", "anti_squat_pct", "ir_spring"} <= keys
    assert not keys & {"anti_dive_tan", "anti_lift_tan", "anti_dive_pct", "anti_lift_pct"}


def test_excel_buttons_logic_reads_and_exports_the_dw_sheet_the_headless_commands_do(tmp_path):
    """What addin.excel.entry does around Read and Export, on cell values: the sheet it
    chooses (Input's template_sheet first) and the cells it writes."""
    both = two_sheet_workbook(tmp_path / "both.xlsx")
    tool = tmp_path / "tool.xlsx"
    commands.read_command(both, tool, SHEETS["rear"])
    cells = commands.snapshot(openpyxl.load_workbook(tool))
    names = openpyxl.load_workbook(both, read_only=True).sheetnames
    assert choose_sheet(names, both, prefer=actions.template_preference(cells)) == SHEETS["rear"]
    name = choose_sheet(names, both, prefer=actions.export_preference(read_input(cells.grid(INPUT))))
    assert name == SHEETS["rear"]
    specs = actions.read_specs(read_template(both, prefer=actions.template_preference(cells)), cells, both.name)
    assert [s.name for s in specs] == ["Cover", INPUT]
    grid = sheet_grid(openpyxl.load_workbook(both)[name])
    used = max(len(row) for row in grid)
    new = actions.export_cells(cells, name, grid, used, "for review", WHEN)
    result = commands.export_command(tool, both, "for review", clock=lambda: WHEN)
    assert result.sheet == name and openpyxl.utils.column_index_from_string(result.first_column) == used + 2
    exported = openpyxl.load_workbook(both)[name]
    assert new and all(exported.cell(row, col).value == value for (row, col), value in new.items())


def test_a_figure_of_a_macpherson_and_a_rear_dw_run_says_each_type_and_each_axles_quantities():
    wb = commands.new_tool_workbook()
    commands.apply_template(wb, read_template(commands.EXAMPLE_TEMPLATE), "macp.xlsx")
    macp = commands.add_run(wb, "vertical", "strut", clock=lambda: WHEN)
    commands.apply_template(wb, read_template(REAR), REAR.name)
    rear = commands.add_run(wb, "vertical", "rear", clock=lambda: datetime(2026, 12, 14, 13, 6, 0))
    commands.plot_runs(wb, [macp.name, rear.name])
    grid = sheet_grid(wb["Vertical figure"])
    assert grid[3][0].endswith(f"Suspension per run: {macp.name} MacPherson strut, front axle; "
                               f"{rear.name} double wishbone, rear axle.")
    table = read_keyed_table(grid, "Comparison of the plotted runs")
    assert table.values[macp.name]["anti_dive_pct@design"] == "needs CoG, brake"
    assert table.values[rear.name]["anti_dive_pct@design"] is None              # not a rear axle's
    assert table.values[macp.name]["anti_squat_pct@design"] is None             # not a front axle's
    assert table.values[rear.name]["anti_squat_pct@design"] == pytest.approx(
        engine.vertical(engine.load_design(example("rear"))).gains["anti_squat_pct"])
    assert "suspension macpherson -> double_wishbone" in wb[rear.name]["A5"].value


def test_design_sheets_work_on_a_rear_dw_with_its_own_columns(tmp_path):
    """Sensitivity (and its worksheet function) on the rear axle: the DW's coordinates,
    its anti-squat and spring-ratio columns, no front-axle anti-dive / anti-lift columns."""
    tool = tmp_path / "tool.xlsx"
    commands.read_command(REAR, tool)
    commands.sensitivity_command(tool)
    grid = sheet_grid(openpyxl.load_workbook(tool)["Sensitivity"])
    cells = {v for row in grid for v in row if isinstance(v, str)}
    assert {"hp53.z", "hp56.z", "hp94.y", "hp60.z"} <= cells and "hp7.z" not in cells
    assert {"anti_squat_pct", "ir_spring"} <= cells
    assert not cells & {"anti_dive_tan", "anti_lift_tan", "anti_dive_pct", "anti_lift_pct"}
    hardpoints, settings = excel_ranges(sheet_grid(openpyxl.load_workbook(tool)[INPUT]))
    sens = engine.sensitivity(engine.load_design(example("rear")))
    want = sens.derivative("anti_squat_pct", "hp54.z", of="gain")
    assert udf.SK_SENS(hardpoints, settings, "anti_squat_pct", "hp54.z", "gain") == pytest.approx(want, rel=1e-9)
