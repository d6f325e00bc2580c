"""Run sheets and figure sheets: names, layout specs, native charts, rebuild from cells,
design values, frames and signs, axes, readable cells, print setup, default comments."""

import math
from datetime import datetime

import numpy as np
import openpyxl
import pytest

import engine
from addin.commands import add_run, apply_template, new_tool_workbook, plot_runs, save_workbook
from addin.sheets.charts import charts_for_grid
from addin.sheets.figures import FIGURE_SHEETS, read_figure
from addin.sheets.kinds import RUN_KINDS, quantity
from addin.sheets.layout import exact_axis, fitted_axis
from addin.sheets.render_openpyxl import render_sheet, restore_charts
from addin.sheets.runsheet import describe_changes, read_run_inputs, run_sheet_name
from addin.sheets.spec import Block, SheetSpec, absolute_ref, column_index, column_letter, parse_cell
from addin.sheets.tables import (COMPARISON_MARKER, DESIGN_MARKER, read_data_tables,
                                 read_keyed_table)
from addin.sheets.toolbook import SETTINGS
from addin.templateio.template import read_template, sheet_grid
from test_template import TEMPLATE
from xlsx_inspect import chart_axes, charts_by_sheet, fit_problems

REBOUND, BUMP, RACK = -110.0, 80.0, 82.6


def clock_at(*hms):
    return lambda: datetime(2026, 12, 14, *hms)


def set_input(wb, key_or_code, value, column=None):
    """Set a setting (by key) or a hardpoint coordinate (code, column letter I/J/K) on Input."""
    ws = wb["Input"]
    for row in range(7, ws.max_row + 1):
        if column is None and ws.cell(row=row, column=4).value == key_or_code:
            ws.cell(row=row, column=2).value = value
            return
        if column and ws.cell(row=row, column=7).value == key_or_code:
            ws[f"{column}{row}"].value = value
            return
    raise KeyError(key_or_code)


@pytest.fixture(scope="module")
def tool():
    """Two vertical runs (the second: hp12 10 mm higher, static toe 0.1 deg, no comment)
    and one steering run, all plotted."""
    wb = new_tool_workbook()
    apply_template(wb, read_template(TEMPLATE), TEMPLATE.name)
    v = add_run(wb, "vertical", "baseline", clock=clock_at(13, 5, 1))
    s = add_run(wb, "steering", "baseline", clock=clock_at(13, 6, 30))
    hp12_z = next(wb["Input"].cell(row=r, column=11).value for r in range(7, 30)
                  if wb["Input"].cell(row=r, column=7).value == "hp12")
    set_input(wb, "hp12", hp12_z + 10.0, "K")
    set_input(wb, "static_toe_deg", 0.1)
    v2 = add_run(wb, "vertical", "", clock=clock_at(13, 7, 0))
    plot_runs(wb, [v.name, v2.name, s.name])
    return wb


@pytest.fixture(scope="module")
def saved(tool, tmp_path_factory):
    path = tmp_path_factory.mktemp("runsheets") / "tool.xlsx"
    save_workbook(tool, path)
    return path


def table_of(wb, sheet):
    [(table, _, _)] = read_data_tables(sheet_grid(wb[sheet]))
    return table


def test_run_sheet_names_from_finish_time_and_kind():
    t = datetime(2026, 12, 14, 13, 5, 1)
    assert run_sheet_name(t, "vertical", []) == "13 05 01 v"
    assert run_sheet_name(t, "steering", ["13 05 01 v"]) == "13 05 01 s"
    assert run_sheet_name(t, "vertical", ["13 05 01 v"]) == "13 05 01 v2"
    assert run_sheet_name(t, "vertical", ["13 05 01 V", "13 05 01 v2"]) == "13 05 01 v3"


def test_run_sheet_holds_date_result_settings_hardpoints_and_table(tool):
    ws = tool["13 05 01 v"]
    assert ws["A1"].value == "Vertical run 13 05 01 v - MacPherson strut, front axle"
    assert ws["A2"].value.startswith("Finished 2026-12-14 13:05:01. MacPherson strut, front axle "
                                     "(tie rod on the rack); left wheel.")   # the date and the type
    assert "Comment: baseline" in ws["A2"].value
    # one pass line instead of a residual chart
    assert ws["A3"].value.startswith("Complete: 52 steps over wheel travel -110 .. 80 mm")
    assert "largest residual" in ws["A3"].value and "<= tolerance 1E-06 mm: pass." in ws["A3"].value
    settings, points = read_run_inputs(sheet_grid(ws))
    assert settings["steps"] == 50 and settings["frame"] == "cevt" and settings["steer_mode"] == "ground"
    assert {"hp3", "hp7", "hp36", "hp28"} <= set(points) and "hp21" not in points
    assert points["hp7"] == (61.7, -577.1, 865.2)
    table = table_of(tool, "13 05 01 v")
    assert table.kind == "vertical" and len(table.rows) == 52
    assert table.keys[0] == "travel_mm" and "residual_mm" in table.keys
    assert set(engine.VERTICAL_KEYS) <= set(table.keys)
    assert {"hp6_x", "hp6_y", "hp6_z", "hp28_z"} <= set(table.keys)
    assert table.label_of["camber_deg"] == "Camber [deg]"
    assert (table.frame, table.side, table.x_range) == ("cevt", "left", (REBOUND, BUMP))
    assert ws.freeze_panes == "A7"      # title lines and table headers stay in view


@pytest.mark.parametrize("sheet, x_key, lo, hi", [("13 05 01 v", "travel_mm", REBOUND, BUMP),
                                                  ("13 06 30 s", "rack_mm", -RACK, RACK)])
def test_every_sweep_has_its_design_position_and_its_ends(tool, sheet, x_key, lo, hi):
    xs = table_of(tool, sheet).column(x_key)
    assert xs.count(0.0) == 1 and xs[0] == pytest.approx(lo) and xs[-1] == pytest.approx(hi)
    assert all(b > a for a, b in zip(xs, xs[1:]))


def test_design_values_are_the_design_and_sit_next_to_the_gains(tool):
    """At travel 0 the wheel is at its design: camber and toe are the static settings,
    the track is twice the wheel centre's distance from the centre plane."""
    design = read_keyed_table(sheet_grid(tool["13 05 01 v"]), DESIGN_MARKER)
    at, gain = design.values["design"], design.values["gain"]
    assert at["camber_deg"] == pytest.approx(-0.9, abs=1e-9)
    assert at["toe_deg"] == pytest.approx(0.04, abs=1e-9)
    assert at["track_mm"] == pytest.approx(2 * 780.0, abs=1e-9)
    assert at["wc_x_mm"] == pytest.approx(0.0, abs=1e-9)
    table = table_of(tool, "13 05 01 v")
    for key in ("rch_mm", "kpi_deg", "caster_deg", "scrub_mm", "trail_mm", "ir"):
        assert at[key] == table.at_x(key, 0.0)
    res = engine.vertical(engine.load_design(snapshot_design(tool, "13 05 01 v")))
    assert gain["camber_deg"] == pytest.approx(res.gains["camber_deg"])
    assert gain["wc_x_mm"] == pytest.approx(-res.gains["wc_x_mm"])     # CEVT X is rearward
    assert at["residual_mm"] == max(table.column("residual_mm")) <= 1e-6
    # a value that cannot be computed says why, in its cell
    assert at["anti_dive_pct"] == "needs CoG, brake"
    assert "cog_height_mm" in design.plus["anti_dive_pct"]
    steering = read_keyed_table(sheet_grid(tool["13 06 30 s"]), DESIGN_MARKER)
    # a minus sign, not a hyphen, so that the header does not break after it
    assert [h for _, h in steering.columns] == ["At design", "At rack \u221282.6 mm", "At rack +82.6 mm"]
    assert steering.values["design"]["steer_inner_deg"] == pytest.approx(0.0, abs=1e-9)
    assert steering.values["max"]["steer_inner_deg"] > steering.values["max"]["steer_outer_deg"] > 20


def snapshot_design(wb, run):
    """The design JSON of a run sheet's inputs."""
    settings, points = read_run_inputs(sheet_grid(wb[run]))
    not_engine = {s.key for s in SETTINGS if not s.engine}
    engine_keys = {k: v for k, v in settings.items() if k not in not_engine and v is not None}
    return {"frame": settings["frame"], "suspension": settings["suspension"],
            "hardpoints": {c: list(p) for c, p in points.items()}, "settings": engine_keys}


@pytest.mark.parametrize("frame", ["cevt", "iso"])
def test_values_agree_in_sign_with_the_hardpoint_columns_of_their_sheet(frame):
    """One frame per sheet: wheel-centre X displacement is hp9 X minus its design value,
    rack travel is hp14 Y minus its design value, in the sheet's own frame."""
    wb = new_tool_workbook()
    apply_template(wb, read_template(TEMPLATE), TEMPLATE.name)
    if frame == "iso":   # the same design given in ISO: X and Y turn sign
        ws = wb["Input"]
        for row in range(7, 28):
            for col in (9, 10):
                ws.cell(row=row, column=col).value = -ws.cell(row=row, column=col).value
        set_input(wb, "frame", "iso")
    v = add_run(wb, "vertical", "", clock=clock_at(9, 0, 0)).name
    s = add_run(wb, "steering", "", clock=clock_at(9, 0, 1)).name
    for sheet, key, code in ((v, "wc_x_mm", "hp9_x"), (s, "rack_mm", "hp14_y"), (s, "wc_x_mm", "hp9_x")):
        table = table_of(wb, sheet)
        assert table.frame == frame
        value, hp = np.array(table.column(key)), np.array(table.column(code))
        design = hp[np.array(table.column(table.keys[0])) == 0.0][0]
        np.testing.assert_allclose(value, hp - design, atol=1e-9)
    rear = table_of(wb, v).at_x("wc_x_mm", BUMP)
    # the stand-in's wheel centre moves rearward in full bump: + in CEVT (X rearward),
    # - in ISO (X forward)
    assert (rear > 0) == (frame == "cevt")
    assert ("rearward (+X, CEVT)" if frame == "cevt" else "forward (+X, ISO)") in \
        read_keyed_table(sheet_grid(wb[v]), DESIGN_MARKER).plus["wc_x_mm"]


def test_vertical_charts_have_exact_travel_axes_and_fitted_value_axes(tool):
    grid = sheet_grid(tool["13 05 01 v"])
    charts = charts_for_grid("13 05 01 v", grid)
    [(table, _, col)] = read_data_tables(grid)
    # every graph whose key the run has, one after the other (a MacPherson has no spring
    # installation ratio, a front axle no anti-squat)
    drawn = [g.title for g in RUN_KINDS["vertical"].graphs if g.keys[0] in table.keys]
    assert [c.title.split("\n")[0] for c in charts] == drawn
    assert "Spring installation ratio" not in drawn and "Anti-squat" not in drawn
    assert "Constraint residual" not in [c.title for c in charts]     # a pass line instead
    for chart in charts:
        assert (chart.x.lo, chart.x.hi) == (REBOUND, BUMP) and chart.design_x == 0.0
        assert chart.x.major in (10, 20, 25, 50) and (BUMP - REBOUND) / chart.x.major <= 10
        [series] = chart.series
        key = table.keys[parse_cell(series.y_ref.split(":")[0])[1] - col]
        values = table.column(key)
        lo, hi = min(values), max(values)
        assert chart.y.lo <= lo and chart.y.hi >= hi
        assert chart.y.hi - chart.y.lo <= 3 * (hi - lo)           # fits the data, not 0..max
        assert chart.y.title.startswith(quantity(key).heading)
    kpi = next(c for c in charts if c.title.startswith("Kingpin"))
    assert kpi.y.lo > 0                                        # 11..16 deg is not drawn from 0
    assert charts[0].title == "Camber angle\n-0.90 deg at design, gain -14.5 deg/m"
    assert charts[0].y.title == "Camber [deg], + top outward"


def test_chart_xml_has_the_axes_of_the_specs(saved):
    axes = chart_axes(saved)
    for sheet, lo, hi in (("13 05 01 v", REBOUND, BUMP), ("13 06 30 s", -RACK, RACK),
                          ("Vertical figure", REBOUND, BUMP)):
        for title, x, y in axes[sheet]:
            if title.startswith("Outer over inner"):
                continue
            assert (x.lo, x.hi) == (lo, hi), (sheet, title)
            assert x.gridlines and y.gridlines                 # vertical gridlines too
            assert y.crosses_at == 0.0                         # the design position marked
            assert y.lo is not None and y.lo != 0.0 or title.startswith(("Steer angle", "Ackermann")), title


def test_steering_charts_name_the_wheel_and_plot_outer_over_inner(tool):
    charts = charts_for_grid("13 06 30 s", sheet_grid(tool["13 06 30 s"]))
    titles = [c.title.split("\n")[0] for c in charts]
    assert titles[0] == "Steer angle, inner and outer wheel"
    assert "Camber angle, left wheel" in titles and "Wheel centre X displacement, left wheel" in titles
    assert not any(t.startswith("Toe") for t in titles)         # toe would repeat the steer angle
    ackermann = charts[1]
    assert [(s.name, s.dashed) for s in ackermann.series] == [("outer", False), ("ideal Ackermann", True)]
    table = table_of(tool, "13 06 30 s")
    x_col = parse_cell(ackermann.series[0].x_ref.split(":")[0])[1]
    [(_, _, col)] = read_data_tables(sheet_grid(tool["13 06 30 s"]))
    assert table.keys[x_col - col] == "steer_inner_deg"
    assert ackermann.x.lo == 0.0 and ackermann.design_x is None
    # the ideal curve is exact Ackermann: cot(outer) - cot(inner) = track / wheelbase
    inner, ideal = (np.radians(table.column(k)) for k in ("steer_inner_deg", "steer_outer_ideal_deg"))
    steered = inner > 0.01
    np.testing.assert_allclose(1 / np.tan(ideal[steered]) - 1 / np.tan(inner[steered]), 1560.0 / 2730.0,
                               rtol=1e-9)
    # the steering package's single values are on the sheet too
    design = read_keyed_table(sheet_grid(tool["13 06 30 s"]), DESIGN_MARKER).values["design"]
    iso = engine.steering(engine.load_design(snapshot_design(tool, "13 06 30 s"))).summary
    assert design["rack_gain_deg_per_mm"] == pytest.approx(-iso["rack_gain_deg_per_mm"])   # CEVT rack +Y
    assert design["left_lock_rack_mm"] == pytest.approx(-iso["left_lock_rack_mm"])
    assert design["left_lock_inner_deg"] == pytest.approx(iso["left_lock_inner_deg"])
    assert design["steering_ratio"] == "needs rack per rev"


def test_figure_sheets_name_every_run_and_compare_it_with_the_first(tool):
    grid = sheet_grid(tool[FIGURE_SHEETS["vertical"]])
    figure = read_figure("vertical", grid)
    assert [(r.name, r.plot, r.date) for r in figure.runs] == [
        ("13 05 01 v", True, "2026-12-14"), ("13 07 00 v", True, "2026-12-14")]
    assert figure.runs[1].comment == "hp12 z +10.0 mm; static_toe_deg 0.04 -> 0.1"
    charts = charts_for_grid(FIGURE_SHEETS["vertical"], grid)
    assert len(charts) == 10 and all(c.show_legend for c in charts)
    assert [s.name for s in charts[0].series] == ["13 05 01 v baseline",
                                                  "13 07 00 v hp12 z +10.0 mm; static_toe_deg 0.04 -> 0.1"]
    table = read_keyed_table(grid, COMPARISON_MARKER)
    headers = dict(table.columns)
    assert headers["13 05 01 v"] == "13 05 01 v\nbaseline"
    assert headers["diff:13 07 00 v"] == "13 07 00 v\nminus 13 05 01 v"
    a, b, d = (table.values[k] for k in ("13 05 01 v", "13 07 00 v", "diff:13 07 00 v"))
    for row in ("camber_deg@gain", "toe_deg@design", "rch_mm@design", "kpi_deg@gain"):
        assert d[row] == pytest.approx(b[row] - a[row])
    assert d["toe_deg@design"] == pytest.approx(0.06)
    assert a["anti_dive_pct@design"] == "needs CoG, brake"
    # number formats by unit: angles 0.00, lengths 0.0, gains 3 significant figures
    ws = tool[FIGURE_SHEETS["vertical"]]
    [(top, left)] = [(c.row, c.column) for row in ws.iter_rows() for c in row if c.value == COMPARISON_MARKER]
    value_cols = [left + 3 + i for i in range(len(table.columns))]   # after key, label, unit
    assert [ws.cell(row=top + 1, column=c).value for c in value_cols] == \
        ["13 05 01 v", "13 07 00 v", "diff:13 07 00 v"]      # two runs and their difference
    cells = {ws.cell(row=r, column=left).value: [ws.cell(row=r, column=c) for c in value_cols]
             for r in range(top + 3, top + 3 + len(table.rows))}
    assert {c.number_format for c in cells["camber_deg@design"]} == {"0.00"}
    assert {c.number_format for c in cells["track_mm@design"]} == {"0.0"}
    assert [c.number_format for c in cells["residual_mm@design"][:2]] == ["0.0E+00", "0.0E+00"]
    gains = cells["rch_mm@gain"]
    for c in gains:
        digits = c.number_format.partition(".")[2]
        assert math.floor(math.log10(abs(c.value))) + 1 + len(digits) in (3, 4)   # 3 s.f. (-2377: 4)
    steering = read_figure("steering", sheet_grid(tool[FIGURE_SHEETS["steering"]]))
    assert len(steering.tables) == 1
    rows = [key for key, _ in read_keyed_table(sheet_grid(tool[FIGURE_SHEETS["steering"]]),
                                               COMPARISON_MARKER).rows]
    assert "rack_gain_deg_per_mm@design" in rows and "rack_gain_deg_per_mm@min" not in rows   # one value
    assert {"camber_deg@design", "camber_deg@min", "camber_deg@max"} <= set(rows)
    single = charts_for_grid(FIGURE_SHEETS["steering"], sheet_grid(tool[FIGURE_SHEETS["steering"]]))
    assert single[2].show_legend and single[2].series[0].name == "13 06 30 s baseline"


def test_a_run_without_comment_says_what_changed_and_lists_it(tool):
    ws = tool["13 07 00 v"]
    assert ws["A5"].value.startswith("Changes since 13 05 01 v: hp12 z +10.0 mm; static_toe_deg 0.04 -> 0.1  ")
    assert "Comment: hp12 z +10.0 mm; static_toe_deg 0.04 -> 0.1" in ws["A2"].value
    listed = [c.value for row in ws.iter_rows() for c in row if isinstance(c.value, str)
              and c.value.startswith("  ")]
    assert listed == ["  hp12 z +10.0 mm", "  static_toe_deg 0.04 -> 0.1"]
    assert tool["13 05 01 v"]["A5"].value.startswith("First vertical run")


def test_changes_are_counted_in_the_new_frame():
    before = ({"frame": "cevt", "steps": 50}, {"hp9": (10.0, -780.0, 331.8), "hp7": (61.7, -577.1, 865.2)})
    after = ({"frame": "iso", "steps": 60}, {"hp9": (-10.0, 780.0, 331.8), "hp12": (1.0, 2.0, 3.0)})
    flip = lambda p: (-p[0], -p[1], p[2])  # noqa: E731
    assert describe_changes(before, after, flip) == ["hp7 removed", "hp12 added", "frame cevt -> iso",
                                                      "steps 50 -> 60"]
    assert describe_changes(before, before) == []
    small = (before[0], {"hp9": (10.004, -780.0, 331.8), "hp7": before[1]["hp7"]})
    assert describe_changes(before, small) == ["hp9 x +0.004 mm"]


def test_plotting_one_figure_leaves_the_other_as_it_was(tmp_path):
    wb = new_tool_workbook()
    apply_template(wb, read_template(TEMPLATE), TEMPLATE.name)
    vs = [add_run(wb, "vertical", c, clock=clock_at(8, 0, i)).name for i, c in enumerate("ab")]
    ss = [add_run(wb, "steering", c, clock=clock_at(8, 1, i)).name for i, c in enumerate("ab")]
    plot_runs(wb, vs)
    path = tmp_path / "t.xlsx"
    for kind, runs, other in (("steering", ss, "vertical"), ("vertical", vs[:1], "steering")):
        save_workbook(wb, path)
        before_cells = sheet_grid(wb[FIGURE_SHEETS[other]])
        before_charts = [(c.title, c.series, c.refs) for c in charts_by_sheet(path)[FIGURE_SHEETS[other]]]
        plotted = plot_runs(wb, runs)
        assert list(plotted) == [kind] and plotted[kind] == runs
        save_workbook(wb, path)
        assert sheet_grid(wb[FIGURE_SHEETS[other]]) == before_cells
        assert [(c.title, c.series, c.refs) for c in charts_by_sheet(path)[FIGURE_SHEETS[other]]] == \
            before_charts
    assert [r.plot for r in read_figure("vertical", sheet_grid(wb["Vertical figure"])).runs] == [True, False]
    assert [r.plot for r in read_figure("steering", sheet_grid(wb["Steering figure"])).runs] == [True, True]


def test_every_cell_shows_whole(saved):
    """Every number fits its column in its format, no text is cut by the next cell, and
    every wrapped header fits its column and row (Input, run sheets, figure tables)."""
    assert fit_problems(saved) == []


def test_the_width_check_finds_a_narrow_column(saved, tmp_path):
    wb = openpyxl.load_workbook(saved)
    [(_, row, col)] = read_data_tables(sheet_grid(wb["13 05 01 v"]))
    letter = column_letter(col + 4)                       # track width: 1524.2 ...
    wb["13 05 01 v"].column_dimensions[letter].width = 5
    wb.save(tmp_path / "narrow.xlsx")
    problems = fit_problems(tmp_path / "narrow.xlsx", ["13 05 01 v"])
    assert problems and all(f"!{letter}" in p for p in problems)


def test_print_setup_of_every_sheet(tool):
    run, figure, inp = tool["13 05 01 v"], tool["Vertical figure"], tool["Input"]
    for ws in (run, figure, inp):
        assert ws.page_setup.orientation == "landscape" and ws.sheet_properties.pageSetUpPr.fitToPage
        assert (ws.page_setup.fitToWidth, ws.page_setup.fitToHeight) == (1, 1)
    assert len(str(run.print_area).split(",")) == 2       # charts; design values and table
    assert len(str(figure.print_area).split(",")) == 1 and len(str(inp.print_area).split(",")) == 1


def test_rebuilt_charts_equal_the_charts_drawn_from_the_spec(saved, tmp_path):
    """A saved and re-read workbook gets exactly the charts it was drawn with."""
    saved_charts = charts_by_sheet(saved)
    again = openpyxl.load_workbook(saved)
    assert restore_charts(again) == sum(len(v) for v in saved_charts.values())
    save_workbook(again, tmp_path / "again.xlsx")
    resaved = charts_by_sheet(tmp_path / "again.xlsx")
    assert {k: [(c.title, c.series, c.refs) for c in v] for k, v in saved_charts.items()} == \
        {k: [(c.title, c.series, c.refs) for c in v] for k, v in resaved.items()}
    assert chart_axes(saved) == chart_axes(tmp_path / "again.xlsx")
    assert len(saved_charts["13 05 01 v"]) == 10 and len(saved_charts["13 06 30 s"]) == 10


def test_axes_with_round_units():
    travel = exact_axis(-110, 80)
    assert (travel.lo, travel.hi, travel.major) == (-110, 80, 20)   # ticks on tens
    assert exact_axis(-100, 80).major == 20                          # ... through 0
    rack = exact_axis(-82.6, 82.6)
    assert rack.major == pytest.approx(41.3) and rack.number_format == "0.0"   # -T, 0, +T
    kpi = fitted_axis([10.9, 14.5, 16.2])
    assert 0 < kpi.lo <= 10.9 and kpi.hi >= 16.2 and kpi.major in (1, 2)   # not forced to 0
    steps = (kpi.hi - kpi.lo) / kpi.major
    assert steps == round(steps) and 4 <= steps <= 8 and kpi.lo % kpi.major == 0
    assert fitted_axis([1560.0, 1560.0]).hi > fitted_axis([1560.0, 1560.0]).lo   # a flat line
    assert fitted_axis([None]) is None


def test_text_that_looks_like_a_formula_stays_text(tmp_path):
    wb = openpyxl.Workbook()
    render_sheet(wb, SheetSpec("S", blocks=[Block("A1", [["=1+1", 2.5]])]))
    wb.save(tmp_path / "s.xlsx")
    ws = openpyxl.load_workbook(tmp_path / "s.xlsx")["S"]
    assert ws["A1"].value == "=1+1" and ws["A1"].data_type == "s"


def test_a1_helpers():
    for col in (1, 26, 27, 52, 703, 16384):
        assert column_index(column_letter(col)) == col
    assert column_letter(16384) == "XFD" and parse_cell("AB12") == (12, 28)
    assert absolute_ref("Rob's run", "B40:B90") == "'Rob''s run'!$B$40:$B$90"


def test_block_style_and_anchor_are_checked():
    with pytest.raises(ValueError, match="unknown block style"):
        Block("A1", [[1]], "fancy")
    with pytest.raises(ValueError, match="not an A1 cell"):
        Block("1A", [[1]])


def test_a_new_run_kind_is_a_few_lines_of_data(monkeypatch, tmp_path):
    """A roll run (x = roll angle, deg) with a map-like chart (one line per rack
    position) needs only its RunKind entry: name, x range, charts, sheet, axes and the
    rebuild from cells all come from the layout code."""
    from addin.sheets.kinds import Graph, RunKind, SummaryColumn
    from addin.sheets.runsheet import Run, run_sheet_spec
    roll = RunKind(name="roll", letter="r", x_key="roll_deg",
                   x_range=lambda s: (-float(s["roll_deg"]), float(s["roll_deg"])),
                   graphs=(Graph("Roll centre height", ("rch_mm",)),
                           Graph("Toe over roll, per rack position", ("toe_deg@*",), axis="Toe")),
                   summary_keys=("rch_mm", "residual_mm"),
                   columns=(SummaryColumn("design", "design", lambda lo, hi: "At design", "at design"),),
                   figure_sheet="Roll figure")
    monkeypatch.setitem(RUN_KINDS, "roll", roll)
    result = {"roll_deg": [-3.0, 0.0, 3.0], "residual_mm": [1e-13, 0.0, 2e-13], "points": {},
              "characteristics": {"rch_mm": [80.0, 99.8, 120.0], "toe_deg@rack -20": [0.1, 0.0, -0.1],
                                  "toe_deg@rack 20": [0.3, 0.2, 0.1]}}
    run = Run(run_sheet_name(datetime(2026, 12, 14, 9, 0, 0), "roll", []), "roll", "", datetime(2026, 12, 14),
              "cevt", "left", [("Roll angle", 3.0, "deg", "roll_deg"), ("Tolerance", 1e-6, "mm", "tolerance")],
              [], result)
    spec = run_sheet_spec(run)
    assert spec.name == "09 00 00 r"
    rch, toe = spec.charts
    assert (rch.x.lo, rch.x.hi, rch.design_x) == (-3.0, 3.0, 0.0)
    assert rch.x.title == "Roll angle [deg], + left side up"
    assert rch.title == "Roll centre height\n99.8 mm at design"
    assert [s.name for s in toe.series] == ["rack -20", "rack 20"] and toe.show_legend
    assert toe.y.title == "Toe [deg], + toe-in"
    wb = openpyxl.Workbook()
    render_sheet(wb, spec)
    assert charts_for_grid(spec.name, sheet_grid(wb[spec.name])) == spec.charts
    save_workbook(wb, tmp_path / "roll.xlsx")
    assert fit_problems(tmp_path / "roll.xlsx") == []
