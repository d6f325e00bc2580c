"""Run sheets and figure sheets: names, layout specs, native charts, rebuild from cells."""

from datetime import datetime

import openpyxl
import pytest

import engine
from addin.sheets.charts import GRAPHS, charts_for_grid
from addin.commands import add_run, apply_template, new_tool_workbook, plot_runs, save_workbook
from addin.sheets.figures import FIGURE_SHEETS, read_figure
from addin.sheets.render_openpyxl import render_sheet, restore_charts
from addin.sheets.runsheet import run_sheet_name
from addin.sheets.spec import (Block, SheetSpec, absolute_ref, column_index, column_letter,
                             parse_cell)
from addin.sheets.tables import read_data_tables, read_gains_table
from addin.templateio.template import read_template, sheet_grid
from test_template import TEMPLATE
from xlsx_inspect import charts_by_sheet


def clock_at(*hms):
    return lambda: datetime(2026, 12, 14, *hms)


@pytest.fixture(scope="module")
def tool():
    """A tool workbook in memory with one vertical and one steering run, both plotted."""
    wb = new_tool_workbook()
    apply_template(wb, read_template(TEMPLATE), TEMPLATE.name)
    v = add_run(wb, "vertical", "baseline", clock=clock_at(13, 5, 1))
    s = add_run(wb, "steering", "baseline", clock=clock_at(13, 6, 30))
    plot_runs(wb, [v.name, s.name])
    return wb


def test_run_sheet_names_from_finish_time_and_kind():
    t = datetime(2026, 12, 14, 13, 5, 1)
    assert run_sheet_name(t, "vertical", []) == "13 05 01 v"
    assert run_sheet_name(t, "steering", ["13 05 01 v"]) == "13 05 01 s"
    assert run_sheet_name(t, "vertical", ["13 05 01 v"]) == "13 05 01 v2"
    assert run_sheet_name(t, "vertical", ["13 05 01 V", "13 05 01 v2"]) == "13 05 01 v3"


def test_run_sheet_holds_summary_settings_hardpoints_gains_and_table(tool):
    ws = tool["13 05 01 v"]
    grid = sheet_grid(ws)
    assert ws["B3"].value == "13 05 01 v" and ws["B6"].value == "baseline"
    assert ws["B9"].value == "complete"
    settings = {row[3]: row[1] for row in grid[13:28] if row[3]}
    assert settings["steps"] == 50 and settings["frame"] == "cevt"
    codes = [row[6] for row in grid[13:40] if row[6]]
    assert {"hp3", "hp7", "hp36", "hp28", "hp20", "hp21", "hp46"} <= set(codes)
    [(table, _, _)] = read_data_tables(grid)
    assert table.kind == "vertical" and len(table.rows) == 51
    assert table.keys[0] == "travel_mm" and "residual_mm" in table.keys
    for key in engine.VERTICAL_KEYS:
        assert key in table.keys
    assert {"hp6_x", "hp6_y", "hp6_z", "hp28_z"} <= set(table.keys)
    assert table.label_of["camber_deg"] == "Camber [deg]"
    gains = read_gains_table(grid)
    assert gains.runs == ["13 05 01 v"]
    assert dict((k, u) for k, _, u in gains.rows)["camber_deg"] == "deg/m"
    assert gains.values["13 05 01 v"]["camber_deg"] == pytest.approx(-14.5, abs=1.5)


def test_vertical_run_sheet_has_the_thesis_graphs_with_units(tool):
    charts = charts_for_grid("13 05 01 v", sheet_grid(tool["13 05 01 v"]))
    assert [c.title for c in charts] == [g.title for g in GRAPHS["vertical"]]
    assert len(charts) == 11
    for chart in charts:
        assert chart.x_title == "Wheel travel [mm]"
        assert chart.y_title.endswith("]")
        [series] = chart.series
        assert series.sheet == "13 05 01 v"
    assert charts[0].y_title == "Camber [deg]"
    assert charts[-1].y_title == "Constraint residual [mm]"


def test_steering_run_sheet_graphs(tool):
    charts = charts_for_grid("13 06 30 s", sheet_grid(tool["13 06 30 s"]))
    assert [c.title for c in charts] == [g.title for g in GRAPHS["steering"]]
    steer = charts[0]
    assert [s.name for s in steer.series] == ["inner", "outer"] and steer.show_legend
    assert steer.y_title == "Steer angle [deg]" and steer.x_title == "Rack travel [mm]"


def test_series_ranges_point_at_the_right_columns(tool):
    ws = tool["13 05 01 v"]
    grid = sheet_grid(ws)
    [(table, row, col)] = read_data_tables(grid)
    camber = charts_for_grid(ws.title, grid)[0].series[0]
    first, last = camber.y_ref.split(":")
    r0, c0 = parse_cell(first)
    r1, _ = parse_cell(last)
    assert r1 - r0 + 1 == 51
    assert ws.cell(row=row + 1, column=c0).value == "camber_deg"
    assert [ws.cell(row=r, column=c0).value for r in range(r0, r1 + 1)] == \
        [t[table.keys.index("camber_deg")] for t in table.rows]
    assert camber.x_formula.startswith("'13 05 01 v'!$A$")


def test_figure_sheets_overlay_the_plotted_runs_from_their_own_copies(tool):
    grid = sheet_grid(tool[FIGURE_SHEETS["vertical"]])
    figure = read_figure("vertical", grid)
    assert [(r.name, r.comment, r.plot) for r in figure.runs] == [("13 05 01 v", "baseline", True)]
    [copy] = figure.tables
    assert copy.run == "13 05 01 v" and "hp6_x" not in copy.keys and "camber_deg" in copy.keys
    charts = charts_for_grid(FIGURE_SHEETS["vertical"], grid)
    assert len(charts) == 11
    assert all(s.sheet == "Vertical figure" for c in charts for s in c.series)
    assert figure.gains.runs == ["13 05 01 v"]


def test_second_run_adds_a_series_per_run_and_a_gains_column():
    wb = new_tool_workbook()
    apply_template(wb, read_template(TEMPLATE), TEMPLATE.name)
    names = [add_run(wb, "steering", c, clock=clock_at(9, 0, i)).name
             for i, c in enumerate(["a", "b"])]
    plot_runs(wb, names)
    charts = charts_for_grid("Steering figure", sheet_grid(wb["Steering figure"]))
    steer = charts[0]
    assert [s.name for s in steer.series] == ["09 00 00 s a inner", "09 00 00 s a outer",
                                               "09 00 01 s b inner", "09 00 01 s b outer"]
    assert all(len(c.series) == 2 for c in charts[1:])


def test_rebuilt_charts_equal_the_charts_drawn_from_the_spec(tool, tmp_path):
    """A saved and re-read workbook gets exactly the charts it was drawn with."""
    path = tmp_path / "tool.xlsx"
    save_workbook(tool, path)
    saved = charts_by_sheet(path)
    again = openpyxl.load_workbook(path)
    assert restore_charts(again) == sum(len(v) for v in saved.values())
    save_workbook(again, tmp_path / "again.xlsx")
    resaved = charts_by_sheet(tmp_path / "again.xlsx")
    assert {k: [(c.title, c.series, c.refs) for c in v] for k, v in saved.items()} == \
        {k: [(c.title, c.series, c.refs) for c in v] for k, v in resaved.items()}
    assert len(saved["13 05 01 v"]) == 11 and len(saved["13 06 30 s"]) == 8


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
