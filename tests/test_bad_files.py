"""Issues 12 and 13, workbook and file side: every reproducer of the fuzz run, as a user
runs it. A refusal is exit status 2 and one line on stderr naming the cell, key or path;
nothing is written, every input stays byte-identical, no temporary file is left."""

import hashlib
import json
import os
import re
import shutil
import stat
import subprocess
import sys
import time
import zipfile
from datetime import datetime
from pathlib import Path

import openpyxl
import pytest

import engine
from addin import actions, commands, safe_write
from addin.cli import main
from addin.errors import WorkbookError
from addin.excel import udf
from addin.sheets.runsheet import OTHER_WHEEL_NOTE
from addin.sheets.toolbook import INPUT
from addin.templateio.export import MAX_COLUMN, export_hardpoints
from addin.templateio.template import TEMPLATE_SHEET, read_template
from test_commands import run_sheets, template, tool  # noqa: F401 (fixtures)

ROOT = Path(__file__).resolve().parent.parent
TEMPLATE = ROOT / "templates" / "example_template.xlsx"
SHEET_PART = "xl/worksheets/sheet1.xml"   # the hardpoint sheet of the example template
WHEN = datetime(2026, 12, 14, 13, 5, 1)


@pytest.fixture
def folder(tmp_path):
    return tmp_path   # where the template and tool fixtures put their files


def state(folder: Path) -> dict[str, tuple[str, int]]:
    """Every entry of the folder: name -> (sha256 or "link -> target", permission bits)."""
    out = {}
    for p in sorted(folder.iterdir()):
        if p.is_symlink():
            out[p.name] = (f"link -> {os.readlink(p)}", 0)
        elif p.is_dir():
            out[p.name] = ("folder", stat.S_IMODE(p.stat().st_mode))
        else:
            out[p.name] = (hashlib.sha256(p.read_bytes()).hexdigest(), stat.S_IMODE(p.stat().st_mode))
    return out


def refused(capsys, folder: Path, argv: list[str], *expected: str) -> str:
    """Run ``suskin argv``: exit 2, one line on stderr holding ``expected``, the folder
    exactly as it was (nothing written, no temporary or lock file left)."""
    capsys.readouterr()
    before = state(folder)
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"suskin {argv[0]}: error: ")
    for text in expected:
        assert text in lines[0]
    assert "Traceback" not in captured.err and captured.out == ""
    assert state(folder) == before
    return lines[0]


def edited_zip(src: Path, dst: Path, member: str, edit) -> Path:
    """A copy of the zip ``src`` with ``member``'s text replaced by ``edit(text)``."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == member:
                data = edit(data.decode("utf-8")).encode("utf-8")
            zout.writestr(info, data)
    return dst


def template_with(folder: Path, edit_sheet) -> Path:
    """A template (openpyxl copy of the example) with ``edit_sheet(ws)`` applied."""
    path = folder / "edited.xlsx"
    wb = openpyxl.load_workbook(TEMPLATE)
    edit_sheet(wb[TEMPLATE_SHEET])
    wb.save(path)
    return path


# --- the number rule (13; 12.2) ----------------------------------------------------------

NOT_NUMBERS = [
    ("1e999", "is not a finite number"),
    ("nan", "is not a finite number"),
    ("inf", "is not a finite number"),
    ("-Infinity", "is not a finite number"),
    ("8_65.2", "is not a plain decimal number"),
    ("\uff16\uff11.\uff17", "is not a plain decimal number"),     # full-width "61.7"
    ("61,7", "is not a number"),
    ("0x3d", "is not a number"),
]


@pytest.mark.parametrize("text, reason", NOT_NUMBERS)
def test_template_coordinate_text_must_be_a_plain_finite_number(capsys, folder, text, reason):
    bad = template_with(folder, lambda ws: ws.__setitem__("F34", text))
    line = refused(capsys, folder, ["read", str(bad), str(folder / "tool.xlsx")],
                   f"{TEMPLATE_SHEET}!F34 (hp7 Y): {text!r} {reason}")
    assert str(bad) in line
    refused(capsys, folder, ["run", str(bad), "-o", str(folder / "results.xlsx")],
            f"{TEMPLATE_SHEET}!F34 (hp7 Y): {text!r} {reason}")


def test_plain_decimal_text_is_still_a_number(folder):
    ok = template_with(folder, lambda ws: [ws.__setitem__("E34", " +61.7 "), ws.__setitem__("F34", "-5.771E2"),
                                           ws.__setitem__("G34", ".5e3")])
    row = next(r for r in read_template(ok).rows if r.code == "hp7")
    assert row.xyz == (61.7, -577.1, 500.0)


@pytest.mark.parametrize("text, reason", NOT_NUMBERS[:6])
def test_input_settings_and_hardpoints_follow_the_same_rule(capsys, folder, tool, text, reason):
    wb = openpyxl.load_workbook(tool)
    assert wb[INPUT]["D8"].value == "bump_mm" and wb[INPUT]["G10"].value == "hp7"
    wb[INPUT]["B8"] = text
    wb.save(tool)
    refused(capsys, folder, ["vertical", str(tool)], f"{INPUT}!B8 (bump_mm): {text!r} {reason}")
    wb[INPUT]["B8"] = 80
    wb[INPUT]["J10"] = text
    wb.save(tool)
    refused(capsys, folder, ["steering", str(tool)], f"{INPUT}!J10 (hp7 Y): {text!r} {reason}")


@pytest.mark.parametrize("text, reason", NOT_NUMBERS[:6])
def test_worksheet_function_ranges_follow_the_same_rule(standin_raw, text, reason):
    hardpoints = [["Code", "X", "Y", "Z"]] + [[c, *xyz] for c, xyz in standin_raw["hardpoints"].items()]
    settings = [[k, v] for k, v in standin_raw["settings"].items()] + [["frame", standin_raw["frame"]]]
    bad_hp = [row if row[0] != "hp7" else ["hp7", row[1], text, row[3]] for row in hardpoints]
    assert udf.SK_GAIN(bad_hp, settings, "camber_deg").startswith(f"#VALUE! hp7: y {text!r} {reason}")
    bad_st = [row if row[0] != "steps" else ["steps", text] for row in settings]
    assert udf.SK_CHAR(hardpoints, bad_st, "camber_deg", 0).startswith(f"#VALUE! setting steps {text!r} {reason}")
    assert udf.SK_CHAR(hardpoints, settings, "camber_deg", text).startswith(f"#VALUE! travel_mm {text!r} {reason}")


@pytest.mark.parametrize("text, reason", NOT_NUMBERS[:6])
def test_design_json_numbers_given_as_text_follow_the_same_rule(standin_raw, text, reason):
    standin_raw["hardpoints"]["hp7"][1] = text
    with pytest.raises(engine.DesignError, match=re.escape(f"hp7: y = {text!r} {reason}")):
        engine.load_design(standin_raw)


def test_design_json_real_numbers_and_plain_text_numbers_are_taken(standin_raw):
    expected = engine.load_design(standin_raw).points_iso["hp7"]
    x, y, z = standin_raw["hardpoints"]["hp7"]
    standin_raw["hardpoints"]["hp7"] = [repr(float(x)), f" {y!r} ", int(z) if z == int(z) else z]
    standin_raw["settings"]["steps"] = "50"
    design = engine.load_design(standin_raw)
    assert (design.points_iso["hp7"] == expected).all() and design.settings.steps == 50


@pytest.mark.parametrize("stored, shown", [("1e999", "inf"), ("-1E400", "-inf")])
def test_number_cell_that_is_not_finite_is_refused(capsys, folder, stored, shown):
    bad = edited_zip(TEMPLATE, folder / "bad.xlsx", SHEET_PART, lambda xml: xml.replace(
        '<c r="F34" s="5"><v>-577.1</v></c>', f'<c r="F34" s="5"><v>{stored}</v></c>'))
    refused(capsys, folder, ["read", str(bad), str(folder / "tool.xlsx")],
            f"{TEMPLATE_SHEET}!F34 (hp7 Y): {shown} is not a finite number")


def test_a_32000_character_cell_gives_a_short_error_line(capsys, folder):
    bad = template_with(folder, lambda ws: ws.__setitem__("F34", "7" * 16000 + "x" * 16000))
    line = refused(capsys, folder, ["read", str(bad), str(folder / "tool.xlsx")],
                   f"{TEMPLATE_SHEET}!F34 (hp7 Y): '7777", "... (32000 characters) is not a number")
    assert len(line) < 300


# --- damaged workbooks (13; 12.5) -------------------------------------------------------

def _number_cell_abc(xml):
    return xml.replace('<c r="F34" s="5"><v>-577.1</v></c>', '<c r="F34" s="5"><v>abc</v></c>')


def _shared_string_past_the_table(xml):
    return xml.replace('<c r="C34" t="s"><v>39</v></c>', '<c r="C34" t="s"><v>99999</v></c>')


def _truncated(xml):
    return xml[:len(xml) // 2]


@pytest.mark.parametrize("damage, what", [
    (_number_cell_abc, "damaged content (ValueError"),
    (_shared_string_past_the_table, "damaged content (IndexError"),
    (_truncated, "damaged XML"),
])
def test_damaged_part_inside_a_valid_zip_is_not_a_readable_workbook(capsys, folder, tool, damage, what):
    assert damage(zipfile.ZipFile(TEMPLATE).read(SHEET_PART).decode()) != \
        zipfile.ZipFile(TEMPLATE).read(SHEET_PART).decode()
    bad = edited_zip(TEMPLATE, folder / "bad.xlsx", SHEET_PART, damage)
    expected = f"{bad}: not a readable workbook: {what}"
    refused(capsys, folder, ["read", str(bad), str(folder / "new.xlsx")], expected)
    refused(capsys, folder, ["run", str(bad), "-o", str(folder / "results.xlsx")], expected)
    refused(capsys, folder, ["export", str(tool), str(bad)], expected)
    # the same damage in a tool workbook's Input sheet
    with zipfile.ZipFile(tool) as z:
        names = z.namelist()
    broken_tool = edited_zip(tool, folder / "broken_tool.xlsx", "xl/worksheets/sheet2.xml",
                             lambda xml: xml[:len(xml) // 2])
    assert "xl/worksheets/sheet2.xml" in names
    refused(capsys, folder, ["vertical", str(broken_tool)], f"{broken_tool}: not a readable workbook: ")


def test_damaged_part_only_export_reads_is_not_a_readable_workbook(capsys, folder, tool):
    bad = folder / "bad_drawing.xlsx"
    with zipfile.ZipFile(TEMPLATE) as zin, zipfile.ZipFile(bad, "w") as zout:
        for info in zin.infolist():
            zout.writestr(info, b"\xff\xfe<damaged" if info.filename == "xl/drawings/drawing1.xml"
                          else zin.read(info))
    refused(capsys, folder, ["export", str(tool), str(bad)],
            f"{bad}: not a readable workbook: damaged content (UnicodeDecodeError")


# --- writes: one rule for every command (12.3, 12.6, 13) -------------------------------------

def test_read_only_tool_is_refused_by_every_write(capsys, folder, template, tool):
    os.chmod(tool, 0o444)
    try:
        for argv in (["vertical", str(tool)], ["steering", str(tool)], ["plot", str(tool)],
                     ["read", str(template), str(tool)], ["run", str(template), "-o", str(tool)]):
            refused(capsys, folder, argv, f"{tool}: the file is read-only")
        os.chmod(tool, 0o644)
        os.chmod(template, 0o444)
        refused(capsys, folder, ["export", str(tool), str(template)], f"{template}: the file is read-only")
    finally:
        os.chmod(tool, 0o644)
        os.chmod(template, 0o644)


def test_read_only_folder_is_refused(capsys, folder, template, tool):
    os.chmod(folder, 0o555)
    try:
        refused(capsys, folder, ["vertical", str(tool)], f"{folder}: the folder is read-only")
        refused(capsys, folder, ["run", str(template), "-o", str(folder / "results.xlsx")],
                f"{folder}: the folder is read-only")
    finally:
        os.chmod(folder, 0o755)


def test_run_into_a_folder_or_a_name_too_long(capsys, folder, template):
    out = folder / "results"
    out.mkdir()
    refused(capsys, folder, ["run", str(template), "-o", str(out)], "must be an .xlsx file")
    out_xlsx = folder / "results.xlsx"
    out_xlsx.mkdir()
    refused(capsys, folder, ["run", str(template), "-o", str(out_xlsx)], f"{out_xlsx}: is a folder, not a file")
    long = folder / ("r" * 300 + ".xlsx")
    refused(capsys, folder, ["run", str(template), "-o", str(long)], "the file name is too long for the file system")
    refused(capsys, folder, ["read", str(template), str(long)], "the file name is too long")
    refused(capsys, folder, ["run", str(template), "-o", str(folder / "missing" / "r.xlsx")],
            f"{folder / 'missing'}: folder not found")


def test_export_through_a_symlink_writes_the_file_it_points_to(folder, template, tool):
    store = folder / "store"
    store.mkdir()
    real = store / "real_template.xlsx"
    template.rename(real)
    link = folder / "template.xlsx"
    link.symlink_to(real)
    assert main(["export", str(tool), str(link), "--comment", "via link"]) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    wb = openpyxl.load_workbook(real)
    assert "via link" in [c.value for row in wb[TEMPLATE_SHEET].iter_rows() for c in row]
    # a tool workbook through a link, too
    tool_real = store / "tool.xlsx"
    tool.rename(tool_real)
    tool.symlink_to(tool_real)
    assert main(["vertical", str(tool)]) == 0
    assert tool.is_symlink() and len(run_sheets(tool_real)) == 1
    assert sorted(p.name for p in store.iterdir()) == ["real_template.xlsx", "tool.xlsx"]


def test_sheet_name_with_blanks_around_it_is_found_by_read_and_export(folder, tool):
    spaced = folder / "spaced.xlsx"
    wb = openpyxl.load_workbook(TEMPLATE)
    wb[TEMPLATE_SHEET].title = f" {TEMPLATE_SHEET} "
    wb.save(spaced)
    assert main(["read", str(spaced), str(folder / "other_tool.xlsx")]) == 0
    assert main(["export", str(tool), str(spaced)]) == 0
    table = read_template(spaced)
    assert table.sheet == f" {TEMPLATE_SHEET} "
    ws = openpyxl.load_workbook(spaced)[table.sheet]
    assert ws.cell(row=table.header_row, column=9).value.startswith("Export ")


def test_read_into_a_new_xlsm_builds_the_macro_enabled_tool(folder, template):
    if not commands.TOOL_XLSM.is_file():
        pytest.skip("macro-enabled tool workbook not built")
    tool = folder / "new.xlsm"
    assert main(["read", str(template), str(tool)]) == 0
    with zipfile.ZipFile(tool) as z:
        types = z.read("[Content_Types].xml").decode()
        assert "application/vnd.ms-excel.sheet.macroEnabled.main+xml" in types
        assert z.read("xl/vbaProject.bin") == zipfile.ZipFile(commands.TOOL_XLSM).read("xl/vbaProject.bin")
    wb = openpyxl.load_workbook(tool, keep_vba=True)
    assert wb[INPUT]["G10"].value == "hp7" and wb[INPUT]["I10"].value == 61.7
    assert main(["vertical", str(tool)]) == 0 and len(run_sheets(tool)) == 1


def test_read_into_a_file_that_is_not_a_tool_workbook_name(capsys, folder, template):
    refused(capsys, folder, ["read", str(template), str(folder / "tool.xls")],
            "a tool workbook is an .xlsx or .xlsm file")


# --- temporary files (13) ---------------------------------------------------------------

def test_stale_temporary_files_of_ours_are_removed_and_nothing_else(folder, tool):
    real = tool.resolve()
    tag = safe_write.lock_path(real).name[len(".~suskin-"):-len(".lock")]
    stale = folder / f".~suskin-99999999-{tag}-x1y2.tmp"
    other_workbook = folder / ".~suskin-99999999-0123456789-x1y2.tmp"
    not_ours = folder / ".~export-abc.xlsx"
    for p in (stale, other_workbook, not_ours):
        p.write_bytes(b"left by a killed command")
    assert main(["vertical", str(tool)]) == 0
    assert not stale.exists() and other_workbook.exists() and not_ours.exists()
    assert sorted(p.name for p in folder.iterdir() if p.name.startswith(".~suskin")) == [other_workbook.name]


def test_a_failed_write_leaves_no_temporary_file_and_the_file_as_it_was(folder, tool):
    before = state(folder)
    seen = []

    def write(tmp):
        seen.append(tmp.name)
        tmp.write_bytes(b"half")
        raise KeyboardInterrupt   # killed (SIGTERM unwinds the same way) mid-write

    with pytest.raises(KeyboardInterrupt):
        safe_write.replace(tool, write)
    assert re.fullmatch(rf"\.~suskin-{os.getpid()}-[0-9a-f]{{10}}-\w+\.tmp", seen[0])
    assert state(folder) == before

    def disk_full(tmp):
        tmp.write_bytes(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(WorkbookError, match=r"tool.xlsx: cannot write the file \(No space left on device\)"):
        safe_write.replace(tool, disk_full)
    assert state(folder) == before


# --- concurrent commands (12.4) ---------------------------------------------------------

def _suskin(*args):
    return subprocess.Popen([sys.executable, "-m", "addin.cli", *args], stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_two_vertical_commands_at_once_keep_both_runs(folder, tool):
    procs = [_suskin("vertical", str(tool), "--comment", f"process {i}") for i in range(2)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    assert [rc for rc, _ in results] == [0, 0], results
    names = [re.search(r"run '([^']+)'", err).group(1) for _, err in results]
    assert len(set(names)) == 2 and sorted(run_sheets(tool)) == sorted(names)
    figure = openpyxl.load_workbook(tool)["Vertical figure"]
    listed = {c.value for row in figure.iter_rows() for c in row if isinstance(c.value, str)}
    assert {"process 0", "process 1"} <= listed and set(names) <= listed
    assert sorted(p.name for p in folder.iterdir()) == ["template.xlsx", "tool.xlsx"]


HOLD = """
import signal, sys, time
from addin import safe_write
signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
with safe_write.locked(sys.argv[1]):
    print("held", flush=True)
    time.sleep(float(sys.argv[2]))
"""


def _hold_lock(path, seconds):
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(path), str(seconds)],
                              stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    return holder


@pytest.mark.slow
def test_a_command_waits_for_another_process_that_holds_the_workbook(folder, tool):
    holder = _hold_lock(tool, 3.0)
    before = tool.read_bytes()
    waiting = _suskin("vertical", str(tool))
    time.sleep(1.5)
    assert waiting.poll() is None and tool.read_bytes() == before   # still waiting
    assert holder.wait(timeout=60) == 0
    assert waiting.wait(timeout=120) == 0 and len(run_sheets(tool)) == 1
    assert sorted(p.name for p in folder.iterdir()) == ["template.xlsx", "tool.xlsx"]


def test_a_command_gives_up_waiting_with_a_message(capsys, folder, tool, monkeypatch):
    monkeypatch.setattr(safe_write, "LOCK_WAIT_S", 0.3)
    holder = _hold_lock(tool, 30.0)
    try:
        before = tool.read_bytes()
        capsys.readouterr()
        assert main(["vertical", str(tool)]) == 2
        [line] = capsys.readouterr().err.splitlines()
        assert re.search(rf"{re.escape(str(tool))}: another suskin command \(process {holder.pid}\) is "
                         r"still writing the file after 0.3 s \(lock file \.~suskin-\w+\.lock\)", line)
        assert tool.read_bytes() == before
    finally:
        holder.terminate()
        holder.wait(timeout=60)
    assert sorted(p.name for p in folder.iterdir()) == ["template.xlsx", "tool.xlsx"]


def test_a_lock_left_by_a_killed_process_does_not_block(folder, tool):
    holder = _hold_lock(tool, 60.0)
    holder.kill()
    holder.wait(timeout=60)
    assert safe_write.lock_path(tool.resolve()).exists()   # left behind, but not held
    assert main(["vertical", str(tool)]) == 0
    assert sorted(p.name for p in folder.iterdir()) == ["template.xlsx", "tool.xlsx"]


# --- comments (12.7) ----------------------------------------------------------------------

@pytest.mark.parametrize("comment, what", [
    ("a\x07b", "comment: character U+0007 at position 2 is a control character"),
    ("ok\x00", "comment: character U+0000 at position 3 is a control character"),
    ("x\udcff", "comment: character U+DCFF at position 2 is not a character a workbook can store"),
    ("x" * 40000, "comment: 40000 characters, a cell holds at most 32767"),
])
def test_comment_a_cell_cannot_hold_is_refused(capsys, folder, template, tool, comment, what):
    for argv in (["vertical", str(tool)], ["steering", str(tool)], ["export", str(tool), str(template)],
                 ["run", str(template), "-o", str(folder / "results.xlsx")]):
        refused(capsys, folder, argv + ["--comment", comment], what)


def test_comment_from_the_excel_dialog_is_checked_on_the_python_side(tool):
    cells = commands.snapshot(commands.load_tool_workbook(tool))
    with pytest.raises(WorkbookError, match=re.escape("comment: character U+0007 at position 2")):
        actions.run_outcome("vertical", "a\x07b", cells, WHEN)
    grid = [list(r) for r in openpyxl.load_workbook(TEMPLATE)[TEMPLATE_SHEET].iter_rows(values_only=True)]
    with pytest.raises(WorkbookError, match=re.escape("comment: character U+001B at position 1")):
        actions.export_cells(cells, TEMPLATE_SHEET, grid, 10, "\x1b[31m", WHEN)
    tabbed = actions.run_outcome("vertical", "line one\nline two\tend", cells, WHEN)
    assert tabbed.steps == 52   # 50 intervals and travel 0


# --- export beyond XFD (12.1) ---------------------------------------------------------------

def test_export_that_would_go_past_column_xfd_is_refused(capsys, folder, tool):
    full = template_with(folder, lambda ws: ws.cell(row=1, column=MAX_COLUMN - 3, value="used"))
    refused(capsys, folder, ["export", str(tool), str(full)],
            f"{full}: sheet '{TEMPLATE_SHEET}' is used up to column XFA", "Excel's last column XFD")
    fits = template_with(folder, lambda ws: ws.cell(row=1, column=MAX_COLUMN - 5, value="used"))
    assert main(["export", str(tool), str(fits)]) == 0
    assert read_template(fits).rows   # still a readable template, export in XFA..XFD
    ws = openpyxl.load_workbook(fits)[TEMPLATE_SHEET]
    assert ws.cell(row=30, column=MAX_COLUMN - 3).value.startswith("Export ") and ws.max_column == MAX_COLUMN
    cells = commands.snapshot(commands.load_tool_workbook(tool))
    grid = [list(r) for r in openpyxl.load_workbook(TEMPLATE)[TEMPLATE_SHEET].iter_rows(values_only=True)]
    with pytest.raises(WorkbookError, match="beyond Excel's last column XFD"):
        actions.export_cells(cells, TEMPLATE_SHEET, grid, MAX_COLUMN - 4, "", WHEN)


# --- messages (13) --------------------------------------------------------------------------

def test_run_on_bad_input_prints_the_error_alone(capsys, folder):
    bad = template_with(folder, lambda ws: ws.__setitem__("G40", "deep"))
    refused(capsys, folder, ["run", str(bad), "-o", str(folder / "results.xlsx")], "G40")
    coincident = template_with(folder, lambda ws: [ws.__setitem__(c, ws[c.replace("34", "33")].value)
                                                   for c in ("E34", "F34", "G34")])
    line = refused(capsys, folder, ["run", str(coincident), "-o", str(folder / "results.xlsx")])
    assert f"suskin run: error: {INPUT}: " in line


def test_stopped_steering_run_says_the_other_wheel_is_blank(folder, tool):
    wb = openpyxl.load_workbook(tool)
    assert wb[INPUT]["D11"].value == "rack_travel_mm"
    wb[INPUT]["B11"] = 200
    wb.save(tool)
    assert main(["steering", str(tool)]) == 0
    [name] = run_sheets(tool)
    result = openpyxl.load_workbook(tool)[name]["A3"].value      # the run sheet's result line
    assert result.startswith("STOPPED: rack ") and f"; {OTHER_WHEEL_NOTE}. " in result


def test_stopped_steering_sweep_other_wheel_is_the_mirror_where_solved(standin_raw):
    """The engine side of the note: the design (left) wheel's steer angle is there at every
    solved step; the right wheel's at rack r is minus the left's at -r, None where -r was
    not solved."""
    standin_raw["settings"].update(rack_travel_mm=200, steps=20)
    res = engine.steering(engine.load_design(standin_raw)).to_dict()
    assert res["stopped"] is not None and engine.load_design(standin_raw).side == 1
    rack, c = res["rack_mm"], res["characteristics"]
    assert all(v is not None for v in c["steer_left_deg"])
    left = dict(zip(rack, c["steer_left_deg"]))
    for r, right in zip(rack, c["steer_right_deg"]):
        if -r in left:
            assert right == pytest.approx(-left[-r], abs=1e-9)
        else:
            assert right is None
    assert any(v is None for v in c["steer_right_deg"])
