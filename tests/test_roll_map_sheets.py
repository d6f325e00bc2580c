"""The roll and bump-steer map run kinds on their sheets, the steering run's turning
curvature, and the Roll and Map figures: values checked against the physics they must
obey on a sheet (mirror symmetry of the axle, wheel travel and rack position as the
displacement of the hardpoint columns beside them, in the sheet's frame), the map at
rack 0 against the vertical run, axes, legends, signs and readable cells."""

import math
from datetime import datetime

import numpy as np
import pytest

import openpyxl

import engine
from addin import actions
from addin.commands import add_run, apply_template, new_tool_workbook, plot_runs, save_workbook
from addin.sheets.charts import charts_for_grid
from addin.sheets.figures import FIGURE_SHEETS, read_figure
from addin.sheets.kinds import MINUS, RUN_KINDS
from addin.sheets.render_openpyxl import render_sheet
from addin.sheets.runsheet import read_run_inputs
from addin.sheets.tables import COMPARISON_MARKER, DESIGN_MARKER, read_data_tables, read_keyed_table
from addin.templateio.template import read_template, sheet_grid
from test_runsheets import set_input, snapshot_design
from test_template import TEMPLATE
from xlsx_inspect import fit_problems

RACKS = "-60, 0, 20"          # typed on Input in its frame: asymmetric, so a sign error shows


def clock_at(*hms):
    return lambda: datetime(2026, 12, 14, *hms)


def tool_in(frame):
    """A tool workbook with the stand-in in ``frame`` (ISO: X and Y of every point turned)."""
    wb = new_tool_workbook()
    apply_template(wb, read_template(TEMPLATE), TEMPLATE.name)
    if frame == "iso":
        ws = wb["Input"]
        for row in range(7, 28):
            for col in (9, 10):
                ws.cell(row=row, column=col).value = -ws.cell(row=row, column=col).value
        set_input(wb, "frame", "iso")
    set_input(wb, "map_rack_mm", RACKS)
    return wb


@pytest.fixture(scope="module")
def tool():
    """Roll, map and steering runs, then roll and map again with hp12 10 mm higher; both
    roll and both map runs plotted."""
    wb = tool_in("cevt")
    names = [add_run(wb, kind, "baseline", clock=clock_at(9, 0, i)).name
             for i, kind in enumerate(("roll", "map", "steering"))]
    hp12 = next(wb["Input"].cell(row=r, column=11).value for r in range(7, 30)
                if wb["Input"].cell(row=r, column=7).value == "hp12")
    set_input(wb, "hp12", hp12 + 10.0, "K")
    names += [add_run(wb, kind, "", clock=clock_at(9, 1, i)).name for i, kind in enumerate(("roll", "map"))]
    plot_runs(wb, [n for n in names if not n.endswith("s")])
    return wb


def table_of(wb, sheet):
    [(table, _, _)] = read_data_tables(sheet_grid(wb[sheet]))
    return table


def column(table, key):
    return np.array([np.nan if v is None else v for v in table.column(key)], dtype=float)


def at_design(table, key):
    return column(table, key)[column(table, table.keys[0]) == 0.0][0]


def test_roll_sheet_name_result_and_table(tool):
    ws = tool["09 00 00 r"]
    assert ws["A1"].value == "Roll run 09 00 00 r - MacPherson strut, front axle"
    assert ws["A3"].value.startswith("Complete: 21 steps over roll angle -3 .. 3 deg (0 = design).")
    table = table_of(tool, "09 00 00 r")
    assert table.kind == "roll" and table.keys[0] == "roll_deg" and table.x_range == (-3.0, 3.0)
    assert set(engine.ROLL_KEYS) | {"travel_left_mm", "travel_right_mm"} <= set(table.keys)
    assert {"hp9_z@left", "hp9_z@right", "hp21_y@left"} <= set(table.keys)
    assert table.label_of["hp9_z@right"] == "hp9 Z, right [mm]"


@pytest.mark.parametrize("frame", ["cevt", "iso"])
def test_roll_values_agree_with_the_hardpoint_columns_and_the_mirror(frame):
    """Each wheel's travel is its wheel centre's z displacement (travel_at = wheel centre),
    its x displacement is wc_x in the sheet's frame; the left wheel at +phi is the right
    one at -phi, and the roll centre then sits mirrored across y = 0."""
    wb = tool_in(frame)
    table = table_of(wb, add_run(wb, "roll", "", clock=clock_at(9, 0, 0)).name)
    assert table.frame == frame
    phi = column(table, "roll_deg")
    for side in ("left", "right"):
        for key, code in ((f"travel_{side}_mm", f"hp9_z@{side}"), (f"wc_x_{side}_mm", f"hp9_x@{side}")):
            hp = column(table, code)
            np.testing.assert_allclose(column(table, key), hp - hp[phi == 0.0][0], atol=1e-9)
    assert np.all(np.diff(phi) > 0)
    for key in ("camber_ground", "camber", "toe"):
        np.testing.assert_allclose(column(table, f"{key}_left_deg"), column(table, f"{key}_right_deg")[::-1],
                                   atol=1e-9)
    np.testing.assert_allclose(column(table, "rc_y_mm"), -column(table, "rc_y_mm")[::-1], atol=1e-9)
    # + roll = the left side up: the left wheel goes into rebound, whichever the frame
    assert column(table, "travel_left_mm")[-1] < 0 < column(table, "travel_right_mm")[-1]
    # the roll centre moves along the frame's Y: the same physical motion, opposite signs
    iso = engine.roll(engine.load_design(snapshot_design(wb, table.run)))
    sign = 1.0 if frame == "iso" else -1.0
    np.testing.assert_allclose(column(table, "rc_y_mm"), sign * iso.characteristics["rc_y_mm"], atol=1e-9)


def test_roll_design_values_and_gains(tool):
    design = read_keyed_table(sheet_grid(tool["09 00 00 r"]), DESIGN_MARKER)
    at, gain = design.values["design"], design.values["gain"]
    # at phi = 0 the ground line is the body's: camber to ground is the static camber
    assert at["camber_ground_left_deg"] == pytest.approx(-0.9, abs=1e-9)
    assert at["camber_ground_right_deg"] == pytest.approx(-0.9, abs=1e-9)
    # the roll centre at design is the vertical run's
    vertical = engine.vertical(engine.load_design(snapshot_design(tool, "09 00 00 r")))
    assert at["rch_mm"] == pytest.approx(vertical.characteristics["rch_mm"][list(vertical.travel).index(0.0)],
                                         abs=1e-9)
    res = engine.roll(engine.load_design(snapshot_design(tool, "09 00 00 r")))
    assert gain["camber_ground_left_deg"] == pytest.approx(res.gains["camber_ground_left_deg"])
    assert gain["rc_y_mm"] == pytest.approx(-res.gains["rc_y_mm"])        # CEVT Y: to the right
    assert at["roll_steer_pct"] == pytest.approx(res.gains["roll_steer_pct"])   # one value of the run
    assert gain["roll_steer_pct"] is None
    assert dict(design.columns)["gain"] == "Gain per deg of roll [unit/deg]"
    assert design.plus["rc_y_mm"] == "to +Y (vehicle right)" and design.plus["wc_x_left_mm"] == \
        "rearward (+X, CEVT)"


def test_roll_charts(tool):
    charts = charts_for_grid("09 00 00 r", sheet_grid(tool["09 00 00 r"]))
    assert [c.title.split("\n")[0] for c in charts] == [g.title for g in RUN_KINDS["roll"].graphs]
    for chart in charts:
        assert (chart.x.lo, chart.x.hi, chart.design_x) == (-3.0, 3.0, 0.0)     # exactly -Phi..+Phi
        assert chart.x.title == "Roll angle [deg], + left side up"
    camber = charts[0]
    assert [s.name for s in camber.series] == ["left wheel", "right wheel"] and camber.show_legend
    assert camber.y.title == "Camber to ground [deg], + top outward"
    rch = next(c for c in charts if c.title.startswith("Roll centre height"))
    assert rch.title == "Roll centre height\n99.8 mm at design, gain -3.77 mm/deg"
    lateral = next(c for c in charts if c.title.startswith("Roll centre lateral"))
    assert lateral.y.title == "Roll centre lateral position [mm], + to +Y, right"


@pytest.mark.parametrize("frame", ["cevt", "iso"])
def test_map_rack_positions_are_the_rack_displacement_in_the_sheets_frame(frame):
    """At travel 0 of every rack position, hp14 (on the rack) has moved along the frame's
    Y by exactly that rack position - as typed on Input, in its frame."""
    wb = tool_in(frame)
    table = table_of(wb, add_run(wb, "map", "", clock=clock_at(9, 0, 0)).name)
    design_y = next(wb["Input"].cell(row=r, column=10).value for r in range(7, 30)
                    if wb["Input"].cell(row=r, column=7).value == "hp14")
    racks = [-60.0, 0.0, 20.0]
    assert [k for k in table.keys if k.startswith("toe_deg@")] == [f"toe_deg@{r:g}" for r in racks]
    for rack in racks:
        assert at_design(table, f"hp14_y@{rack:g}") - design_y == pytest.approx(rack, abs=1e-9)
        toe, change = column(table, f"toe_deg@{rack:g}"), column(table, f"toe_change_deg@{rack:g}")
        np.testing.assert_allclose(change, toe - at_design(table, f"toe_deg@{rack:g}"), atol=1e-12)
    ws = wb[table.run]
    assert ws["A3"].value.startswith("Complete: 52 steps over wheel travel -110 .. 80 mm (0 = design) "
                                     "at 3 rack positions -60, 0, 20 mm.")


def test_map_at_rack_0_is_the_vertical_run(tool):
    """Rack 0 of the map is the vertical run: the same poses, the same toe gain."""
    table = table_of(tool, "09 00 01 m")
    vertical = engine.vertical(engine.load_design(snapshot_design(tool, "09 00 01 m")))
    np.testing.assert_allclose(column(table, "toe_deg@0"), vertical.characteristics["toe_deg"], atol=1e-9)
    design = read_keyed_table(sheet_grid(tool["09 00 01 m"]), DESIGN_MARKER)
    assert design.values["gain"]["toe_deg@0"] == pytest.approx(vertical.gains["toe_deg"], rel=1e-9)
    assert design.values["gain"]["camber_deg@20"] != pytest.approx(vertical.gains["camber_deg"], rel=1e-3)
    assert design.values["max"]["toe_deg@-60"] == column(table, "toe_deg@-60")[-1]       # at bump +80
    assert [h for _, h in design.columns] == ["At design height", f"At rebound {MINUS}110 mm", "At bump +80 mm",
                                             "Gain per m travel [unit/m]"]
    assert design.rows[0] == ("toe_deg@-60", ["Toe, rack \u221260 mm", "deg"])


def test_map_charts_one_line_per_rack_position(tool):
    charts = charts_for_grid("09 00 01 m", sheet_grid(tool["09 00 01 m"]))
    assert [c.title.split("\n")[0] for c in charts] == [g.title for g in RUN_KINDS["map"].graphs]
    assert charts[0].title == "Bump steer: toe change, per rack position"
    for chart in charts:
        assert [s.name for s in chart.series] == [f"rack {MINUS}60 mm", "rack 0 mm", "rack 20 mm"]
        assert (chart.x.lo, chart.x.hi, chart.design_x) == (-110.0, 80.0, 0.0)
    assert charts[0].y.title == "Toe change [deg], + toe-in"


def test_steering_charts_the_turning_curvature(tool):
    table = table_of(tool, "09 00 02 s")
    curvature, radius = column(table, "turning_curvature_per_m"), column(table, "turning_radius_mm")
    mean = column(table, "steer_left_deg") + column(table, "steer_right_deg")
    straight = column(table, "rack_mm") == 0.0
    assert curvature[straight] == 0.0 and np.isnan(radius[straight]).all()
    np.testing.assert_allclose(np.abs(curvature[~straight]) * radius[~straight], 1000.0, rtol=1e-12)
    assert np.all(np.sign(curvature[~straight]) == np.sign(mean[~straight]))     # + turning left
    chart = next(c for c in charts_for_grid("09 00 02 s", sheet_grid(tool["09 00 02 s"]))
                 if c.title.startswith("Turning curvature"))
    assert chart.y.title == "Turning curvature 1/R [1/m], + turning left"
    assert chart.y.lo < 0 < chart.y.hi and chart.y.hi < 1     # finite through straight ahead


def test_roll_figure_overlays_runs_and_compares_gains(tool):
    grid = sheet_grid(tool[FIGURE_SHEETS["roll"]])
    figure = read_figure("roll", grid)
    assert [(r.name, r.plot) for r in figure.runs] == [("09 00 00 r", True), ("09 01 00 r", True)]
    charts = charts_for_grid(FIGURE_SHEETS["roll"], grid)
    assert len(charts) == len(RUN_KINDS["roll"].graphs)
    # several lines per run: the run by name (its comment is in the run list), then the wheel
    assert [s.name for s in charts[0].series] == ["09 00 00 r left wheel", "09 00 00 r right wheel",
                                                  "09 01 00 r left wheel", "09 01 00 r right wheel"]
    assert [s.name for s in charts[2].series] == ["09 00 00 r baseline", "09 01 00 r hp12 z +10.0 mm"]
    assert all((c.x.lo, c.x.hi) == (-3.0, 3.0) for c in charts)
    table = read_keyed_table(grid, COMPARISON_MARKER)
    a, b, d = (table.values[k] for k in ("09 00 00 r", "09 01 00 r", "diff:09 01 00 r"))
    assert d["rch_mm@gain"] == pytest.approx(b["rch_mm@gain"] - a["rch_mm@gain"])
    assert d["roll_steer_pct@design"] == pytest.approx(b["roll_steer_pct@design"] - a["roll_steer_pct@design"])
    units = {key: labels[1] for key, labels in table.rows}
    assert units["camber_ground_left_deg@gain"] == "deg/deg" and units["rc_y_mm@gain"] == "mm/deg"


def test_map_figure_one_chart_per_rack_position_one_line_per_run(tool):
    grid = sheet_grid(tool[FIGURE_SHEETS["map"]])
    charts = charts_for_grid(FIGURE_SHEETS["map"], grid)
    assert [c.title for c in charts] == [f"{what}, rack {r} mm" for what in ("Bump steer: toe change", "Camber change")
                                         for r in (f"{MINUS}60", "0", "20")]
    for chart in charts:
        assert [s.name for s in chart.series] == ["09 00 01 m baseline", "09 01 01 m hp12 z +10.0 mm"]
    rows = [key for key, _ in read_keyed_table(grid, COMPARISON_MARKER).rows]
    assert rows[:4] == ["toe_deg@-60@design", "toe_deg@-60@min", "toe_deg@-60@max", "toe_deg@-60@gain"]
    assert {r.partition("@")[0] for r in rows} == {"toe_deg", "camber_deg", "residual_mm"}


def test_new_sheets_show_every_cell_whole_and_print_as_set_up(tool, tmp_path):
    path = tmp_path / "tool.xlsx"
    save_workbook(tool, path)
    sheets = ["Input", "09 00 00 r", "09 00 01 m", "09 00 02 s", FIGURE_SHEETS["roll"], FIGURE_SHEETS["map"]]
    assert fit_problems(path, sheets) == []
    for name in sheets[1:4]:
        assert len(str(tool[name].print_area).split(",")) == 2      # charts; design values and table
    for name in sheets[4:]:
        assert len(str(tool[name].print_area).split(",")) == 1
        assert (tool[name].page_setup.fitToWidth, tool[name].page_setup.fitToHeight) == (1, 1)


def test_an_input_sheet_made_before_the_new_settings_still_runs_with_their_defaults():
    """Input sheets written before travel_at, roll_deg, ... existed lack their rows."""
    from addin.sheets.toolbook import ADDED_LATER, read_input
    wb = tool_in("cevt")
    grid = [row for row in sheet_grid(wb["Input"]) if not (len(row) > 3 and row[3] in ADDED_LATER[1:])]
    data = read_input(grid)
    assert not set(ADDED_LATER[1:]) & set(data.settings)
    design = engine.load_design(data.design_dict())
    assert (design.settings.roll_deg, design.settings.travel_at, design.settings.map_racks) == \
        (3.0, "wheel_centre", (-82.6, -41.3, 0.0, 41.3, 82.6))
    cells = actions.Cells({**{ws.title: sheet_grid(ws) for ws in wb.worksheets}, "Input": grid})
    outcome = actions.run_outcome("roll", "", cells, datetime(2026, 12, 14, 9, 0, 0))
    assert outcome.steps == 21 and outcome.specs[0].charts[0].x.lo == -3.0    # the default range
    book = openpyxl.Workbook()
    render_sheet(book, outcome.specs[0])
    settings, _ = read_run_inputs(sheet_grid(book[outcome.name]))
    assert (settings["roll_deg"], settings["roll_steps"], settings["travel_at"]) == (3.0, 20, "wheel_centre")


def test_input_notes_explain_each_new_setting_with_unit_and_sign():
    from addin.sheets.toolbook import SETTINGS
    notes = {s.key: s.note for s in SETTINGS}
    assert "left side up" in notes["roll_deg"] and "at most 15" in notes["roll_deg"]
    assert "cevt: + = rack to +Y, the vehicle's right" in notes["map_rack_mm"]
    assert "contact_patch" in notes["travel_at"] and "bump + = up" in notes["travel_at"]
    assert "mm/rev" in notes["rack_travel_per_rev_mm"] and "kerb-to-kerb" in notes["tyre_width_mm"]


def test_map_gains_come_from_the_engines_one_solve(monkeypatch):
    """engine.bump_steer_map carries the gains (the secant between -10 and +10 mm per m at
    each rack position) from its one solve, so `suskin solve --analysis map --json` has
    them, and the Map button's sheet shows those numbers without solving the map again
    (review item 6: addin.actions solved the map a second time for them)."""
    wb = tool_in("cevt")
    _, design = actions.input_design(actions.Cells({"Input": sheet_grid(wb["Input"])}))
    res = engine.bump_steer_map(design)
    for i, rack in enumerate(res.rack_mm):
        ends = engine.sweep(design, travel_mm=np.array([-10.0, 10.0]), rack_mm=float(rack))
        for key in engine.MAP_KEYS:
            want = (ends.characteristics[key][1] - ends.characteristics[key][0]) / 0.020
            assert res.gains[key][i] == pytest.approx(want, rel=1e-9, abs=1e-9), (key, rack)
    assert res.to_dict()["gains"]["toe_deg"] == [float(g) for g in res.gains["toe_deg"]]
    calls = []
    real = engine.bump_steer_map
    monkeypatch.setattr(engine, "bump_steer_map", lambda *a, **k: calls.append(k) or real(*a, **k))
    name = add_run(wb, "map", "", clock=clock_at(10, 0, 0)).name
    assert calls == [{}]                                           # one solve, the settings' map
    gains = read_keyed_table(sheet_grid(wb[name]), DESIGN_MARKER).values["gain"]
    for i, rack in enumerate(res.rack_mm):
        shown = -rack + 0.0                                        # CEVT: rack + to the right
        assert gains[f"toe_deg@{shown:g}"] == pytest.approx(res.gains["toe_deg"][i], rel=1e-12)
        assert gains[f"wc_x_mm@{shown:g}"] == pytest.approx(-res.gains["wc_x_mm"][i], rel=1e-12)   # CEVT X rearward
