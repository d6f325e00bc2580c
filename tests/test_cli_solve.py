"""`suskin solve DESIGN.json --analysis ... --json` (issue 2 item 6), as a user runs it."""
import json
import subprocess
import sys

import numpy as np
import pytest

import engine
from addin.cli import main
from conftest import STANDIN_PATH


def _suskin(*args):
    return subprocess.run([sys.executable, "-m", "addin.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("analysis,extra,travel_key", [
    ("vertical", [], "travel_mm"),
    ("steering", ["--steer-mode", "thesis"], "rack_mm"),
])
def test_solve_prints_one_json_object(analysis, extra, travel_key):
    out = _suskin("solve", STANDIN_PATH, "--analysis", analysis, *extra, "--json")
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert obj["analysis"] == analysis and obj["stopped"] is None
    for key in ("characteristics", "gains", "points", "residual_mm", travel_key):
        assert key in obj
    n = len(obj[travel_key])
    assert n == (52 if analysis == "vertical" else 51)   # 50 steps + 1, and travel 0 added
    assert 0.0 in obj[travel_key]
    keys = engine.VERTICAL_KEYS if analysis == "vertical" else engine.STEERING_KEYS
    assert set(keys) <= set(obj["characteristics"])
    assert all(len(v) == n for v in obj["characteristics"].values())
    assert max(obj["residual_mm"]) <= 1e-9
    # points come back in the input's frame (CEVT: the front-left wheel has y < 0)
    assert all(p[1] < 0 for p in obj["points"]["hp9"])
    # the same numbers as the Python API
    res = engine.vertical(engine.load_design(STANDIN_PATH)) if analysis == "vertical" else \
        engine.steering(engine.load_design(STANDIN_PATH), mode="thesis")
    np.testing.assert_allclose(obj["characteristics"]["camber_deg"], res.characteristics["camber_deg"])
    if analysis == "vertical":
        assert obj["gains"]["camber_deg"] == pytest.approx(res.gains["camber_deg"])


def test_solve_bad_design_exits_2_with_one_line(tmp_path):
    raw = json.loads(STANDIN_PATH.read_text())
    raw["hardpoints"]["hp7"][2] = "high"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    out = _suskin("solve", bad, "--analysis", "vertical", "--json")
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "hp7" in lines[0] and "Traceback" not in out.stderr
    raw = json.loads(STANDIN_PATH.read_text())
    raw["settings"]["steps"] = 0
    bad.write_text(json.dumps(raw))
    out = _suskin("solve", bad, "--analysis", "steering", "--json")
    assert out.returncode == 2 and "steps" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("analysis", ["roll", "map"])
def test_solve_roll_and_map_print_json(analysis):
    out = _suskin("solve", STANDIN_PATH, "--analysis", analysis, "--json")
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert obj["analysis"] == analysis and obj["success"] is True and obj["message"] == "complete"
    if analysis == "roll":
        assert len(obj["roll_deg"]) == 21 and set(obj["points"]) == {"left", "right"}
        assert set(engine.ROLL_KEYS) == set(obj["characteristics"])
    else:
        assert len(obj["rack_mm"]) == 5 and len(obj["characteristics"]["toe_deg"][0]) == 52   # + travel 0
        assert set(obj["gains"]) == set(engine.MAP_KEYS) and len(obj["gains"]["toe_deg"]) == 5   # per rack, per m


@pytest.mark.parametrize("setting,value,analysis", [
    ("roll_deg", 0, "roll"), ("roll_deg", 20, "roll"), ("map_rack_mm", [], "map"),
    ("map_rack_mm", [0, 100], "map"), ("travel_at", "axle", "vertical"),
])
def test_bad_roll_and_map_settings_exit_2_with_one_line(tmp_path, capsys, setting, value, analysis):
    """In-process (addin.cli.main, as the console script calls it): exit 2, one line."""
    raw = json.loads(STANDIN_PATH.read_text())
    raw["settings"][setting] = value
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    assert main(["solve", str(bad), "--analysis", analysis, "--json"]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and f"setting {setting}" in lines[0] and "Traceback" not in out.err


def test_solve_sensitivity_takes_the_steer_mode(capsys):
    """`suskin solve --analysis sensitivity --steer-mode thesis` makes the steering table in
    the thesis's mode, as engine.sensitivity(design, "thesis") (review item 5: it was ground)."""
    design = engine.load_design(STANDIN_PATH)
    tables = {}
    for mode in ("ground", "thesis"):
        assert main(["solve", str(STANDIN_PATH), "--analysis", "sensitivity", "--steer-mode", mode, "--json"]) == 0
        tables[mode] = json.loads(capsys.readouterr().out)
        want = engine.sensitivity(design, mode)
        assert tables[mode]["values"]["steering"] == want.to_dict()["values"]["steering"]
        assert tables[mode]["steering"]["rack_gain_deg_per_mm"] == \
            pytest.approx(list(want.steering["rack_gain_deg_per_mm"]), abs=1e-15)
    ground, thesis = (tables[m]["values"]["steering"]["rack_gain_deg_per_mm"] for m in ("ground", "thesis"))
    assert thesis == pytest.approx(ground, rel=0.05) and thesis != ground      # another constraint set
