"""Target solving (issue 9, section 2): recovery of a known design, conflicting and
unreachable targets, bounds, nothing but the free coordinates moves, bad input, CLI."""
import json
import subprocess
import sys
import time

import numpy as np
import pytest

import engine
from conftest import STANDIN_PATH

CURVE_TRAVELS = [-60.0, -30.0, 30.0, 60.0]


def _moved(raw, code, axis, offset):
    raw = json.loads(json.dumps(raw))
    raw["hardpoints"][code]["xyz".index(axis)] += offset
    return engine.load_design(raw)


def _unchanged_except(result, design, free):
    for code, p in design.input_points.items():
        if code in ("hp20", "hp21", "hp46"):
            continue      # derived: follow the moved points
        for k, axis in enumerate("xyz"):
            if f"{code}.{axis}" not in free:
                assert result.hardpoints[code][k] == p[k], f"{code}.{axis} moved"


def test_recovers_the_original_tie_rod_height(standin_raw):
    """hp14 z off by 5 mm; the original bump-steer curve and toe gain as targets bring it back."""
    original = engine.load_design(standin_raw)
    want = engine.vertical(original, travel_mm=CURVE_TRAVELS)
    design = _moved(standin_raw, "hp14", "z", 5.0)
    targets = [{"key": "toe_deg", "of": "gain", "value": want.gains["toe_deg"]},
               {"key": "toe_deg", "of": "curve", "travel_mm": CURVE_TRAVELS,
                "value": want.characteristics["toe_deg"].tolist()}]
    res = engine.solve_targets(design, targets, {"hp14.z": [-20, 20]})
    assert res.success, res.message
    assert res.changes["hp14.z"] == pytest.approx(-5.0, abs=1e-3)
    assert res.hardpoints["hp14"][2] == pytest.approx(standin_raw["hardpoints"]["hp14"][2], abs=1e-3)
    _unchanged_except(res, design, ["hp14.z"])
    gain = res.achieved[0]
    assert gain["met"] and gain["before"] != pytest.approx(gain["target"])
    assert gain["after"] == pytest.approx(gain["target"], abs=1e-6)
    assert res.achieved[1]["travel_mm"] == CURVE_TRAVELS and len(res.achieved[1]["after"]) == 4
    # the proposal is a design one can load and sweep: it gives the targets
    check = engine.vertical(engine.load_design(res.design.to_dict()), travel_mm=CURVE_TRAVELS)
    np.testing.assert_allclose(check.characteristics["toe_deg"], want.characteristics["toe_deg"], atol=1e-6)


def test_recovers_two_coordinates_from_three_kinds_of_target(standin_raw):
    original = engine.load_design(standin_raw)
    want = engine.vertical(original, travel_mm=CURVE_TRAVELS)
    raw = json.loads(json.dumps(standin_raw))
    raw["hardpoints"]["hp14"][2] += 3.0
    raw["hardpoints"]["hp3"][2] -= 4.0
    design = engine.load_design(raw)
    at_design = engine.vertical(original, travel_mm=[0.0])
    targets = [{"key": "rch_mm", "of": "design", "value": at_design.characteristics["rch_mm"][0]},
               {"key": "camber_deg", "of": "gain", "value": want.gains["camber_deg"]},
               {"key": "toe_deg", "of": "curve", "travel_mm": CURVE_TRAVELS,
                "value": want.characteristics["toe_deg"].tolist()}]
    res = engine.solve_targets(design, targets, {"hp14.z": [-10, 10], "hp3.z": [-10, 10]})
    assert res.success, res.message
    assert res.changes["hp14.z"] == pytest.approx(-3.0, abs=1e-3)
    assert res.changes["hp3.z"] == pytest.approx(4.0, abs=1e-3)
    _unchanged_except(res, design, ["hp14.z", "hp3.z"])


def test_recovers_coordinates_from_roll_and_steering_targets(standin_raw):
    """Roll steer (engine.roll) brings hp14 z back; the left-lock turning radius
    (engine.steering's summary) brings the steering arm's hp12 x back."""
    original = engine.load_design(standin_raw)
    roll_steer = engine.roll(original).gains["roll_steer_pct"]
    radius = engine.steering(original).summary["left_lock_radius_mm"]
    raw = json.loads(json.dumps(standin_raw))
    raw["hardpoints"]["hp14"][2] += 3.0
    raw["hardpoints"]["hp12"][0] -= 2.0
    design = engine.load_design(raw)
    targets = [{"key": "roll_steer_pct", "of": "roll", "value": roll_steer},
               {"key": "left_lock_radius_mm", "of": "steering", "value": radius}]
    res = engine.solve_targets(design, targets, {"hp14.z": [-10, 10], "hp12.x": [-10, 10]})
    assert res.success, res.message
    assert res.changes["hp14.z"] == pytest.approx(-3.0, abs=1e-3)
    assert res.changes["hp12.x"] == pytest.approx(2.0, abs=1e-3)
    assert res.achieved[0]["unit"] == "%" and res.achieved[1]["unit"] == "mm"
    assert engine.roll(res.design).gains["roll_steer_pct"] == pytest.approx(roll_steer, abs=1e-3)


def test_conflicting_targets_give_the_best_compromise_and_say_so(standin_raw):
    design = engine.load_design(standin_raw)
    targets = [{"key": "toe_deg", "of": "gain", "value": -2.0},
               {"key": "toe_deg", "of": "gain", "value": 2.0}]
    res = engine.solve_targets(design, targets, {"hp14.z": [-20, 20]})
    assert not res.success
    assert "target 1 (toe_deg, gain)" in res.message and "target 2 (toe_deg, gain)" in res.message
    assert "off by" in res.message
    # equal weights: the least-squares compromise is the midpoint
    assert res.achieved[0]["after"] == pytest.approx(0.0, abs=1e-6)
    assert res.achieved[0]["error"] == pytest.approx(2.0, abs=1e-6)
    assert not res.achieved[0]["met"] and not res.achieved[1]["met"]
    # a heavier weight pulls the compromise its way (weighted least squares)
    targets[1]["weight"] = 3.0
    res = engine.solve_targets(design, targets, {"hp14.z": [-20, 20]})
    assert res.achieved[0]["after"] == pytest.approx(1.6, abs=1e-6)   # (1*-2 + 9*2) / 10


def test_bounds_are_respected_and_named_when_a_target_is_out_of_reach(standin_raw):
    design = engine.load_design(standin_raw)
    free = {"hp14.z": [-1.5, 2.5]}
    res = engine.solve_targets(design, [{"key": "toe_deg", "of": "gain", "value": 0.0}], free)
    assert not res.success
    assert -1.5 <= res.changes["hp14.z"] <= 2.5
    assert res.changes["hp14.z"] == pytest.approx(2.5)   # as far as allowed towards the target
    assert "hp14.z at its upper bound" in res.message
    assert res.achieved[0]["before"] < res.achieved[0]["after"] < 0.0
    _unchanged_except(res, design, free)
    # bounds that keep today's value out: the solver stays inside them all the same
    res = engine.solve_targets(design, [{"key": "toe_deg", "of": "gain", "value": -20.0}], {"hp14.z": [3, 8]})
    assert 3.0 <= res.changes["hp14.z"] <= 8.0 and not res.success


def test_a_target_no_free_coordinate_moves_is_named(standin_raw):
    design = engine.load_design(standin_raw)
    targets = [{"key": "rch_mm", "of": "design", "value": 95.0},
               {"key": "toe_deg", "of": "design", "value": 0.5}]   # set by static_toe_deg only
    res = engine.solve_targets(design, targets, {"hp3.z": [-20, 20], "hp4.z": [-20, 20]})
    assert not res.success
    assert res.achieved[0]["met"] and not res.achieved[1]["met"]
    assert "target 2 (toe_deg, design)" in res.message and "does not depend on any free coordinate" in res.message
    # static toe is a parameter too: freeing it meets the target
    res = engine.solve_targets(design, targets, {"hp3.z": [-20, 20], "static_toe_deg": [-1, 1]})
    assert res.success and res.changes["static_toe_deg"] == pytest.approx(0.46, abs=1e-6)
    assert res.design.settings.static_toe_deg == pytest.approx(0.5)


def test_the_solve_stops_at_max_time_with_the_best_so_far(standin_raw):
    standin_raw["settings"]["max_time_s"] = 0.02
    design = engine.load_design(standin_raw)
    targets = [{"key": "toe_deg", "of": "gain", "value": -2.0}, {"key": "toe_deg", "of": "gain", "value": 2.0}]
    t0 = time.perf_counter()
    res = engine.solve_targets(design, targets, {"hp14.z": [-20, 20], "hp12.z": [-20, 20]},
                               {"starts": 20, "max_evaluations": 5000})
    # a guard against a hang (the solve must stop near max_time_s), not a speed figure:
    # generous, as the shared machine can be slow
    assert time.perf_counter() - t0 < 30.0
    assert not res.success and "max time reached" in res.message
    # the best found so far: no worse than today's design (whose toe gain is -6.7 deg/m)
    assert abs(res.achieved[0]["after"]) <= abs(res.achieved[0]["before"])


def test_no_time_at_all_moves_nothing_and_says_so(standin_raw):
    standin_raw["settings"]["max_time_s"] = 1e-9
    design = engine.load_design(standin_raw)
    res = engine.solve_targets(design, [{"key": "rch_mm", "of": "design", "value": 80.0}], {"hp3.z": [-5, 5]})
    assert not res.success and "nothing moved" in res.message and res.changes == {"hp3.z": 0.0}
    assert json.loads(json.dumps(res.to_dict()))["cost"] is None
    assert res.hardpoints["hp3"] == list(design.input_points["hp3"])


TARGET = {"key": "toe_deg", "of": "gain", "value": 0.0}


@pytest.mark.parametrize("targets,free,options,words", [
    ([{"key": "toe", "of": "gain", "value": 0}], {"hp14.z": [-5, 5]}, None, ["target 1", "'toe'"]),
    ([{"key": "toe_deg", "of": "slope", "value": 0}], {"hp14.z": [-5, 5]}, None, ["target 1", "'slope'"]),
    ([TARGET, {"key": "toe_deg", "of": "curve", "travel_mm": [-10, 10], "value": [0]}], {"hp14.z": [-5, 5]},
     None, ["target 2", "2 points", "1"]),
    ([TARGET], {"hp36.z": [-5, 5]}, None, ["hp36.z", "no such hardpoint"]),
    ([TARGET], {"hp14.w": [-5, 5]}, None, ["hp14.w", "x, y or z"]),
    ([TARGET], {"hp21.z": [-5, 5]}, None, ["hp21.z", "derived"]),
    ([TARGET], {"hp14.z": [5, -5]}, None, ["hp14.z", "lower bound 5", "upper bound -5"]),
    ([TARGET], {"hp14.z": [0, 0]}, None, ["hp14.z", "nothing to move"]),
    ([TARGET], {"hp14.z": [-5]}, None, ["hp14.z", "[lower, upper]"]),
    ([TARGET], {}, None, ["no free coordinate"]),
    ([], {"hp14.z": [-5, 5]}, None, ["targets"]),
    ([dict(TARGET, wieght=2)], {"hp14.z": [-5, 5]}, None, ["target 1", "'wieght'"]),
    ([dict(TARGET, weight=0)], {"hp14.z": [-5, 5]}, None, ["target 1", "weight"]),
    ([dict(TARGET, value="low")], {"hp14.z": [-5, 5]}, None, ["target 1", "value", "'low'"]),
    ([{"key": "anti_dive_pct", "of": "gain", "value": 30}], {"hp3.z": [-5, 5]}, None,
     ["target 1", "cog_height_mm"]),
    ([{"key": "toe_deg", "of": "curve", "travel_mm": [900], "value": [0]}], {"hp14.z": [-5, 5]}, None,
     ["target 1", "travel_mm"]),
    ([TARGET], {"hp14.z": [-5, 5]}, {"restarts": 3}, ["'restarts'"]),
    ([{"key": "roll_camber", "of": "roll", "value": 0}], {"hp3.z": [-5, 5]}, None, ["target 1", "'roll_camber'"]),
    ([{"key": "steering_ratio", "of": "steering", "value": 15}], {"hp12.x": [-5, 5]}, None,
     ["target 1", "rack_travel_per_rev_mm"]),
    ([{"key": "left_lock_rack_mm", "of": "steering", "value": 80}], {"hp12.x": [-5, 5]}, None,
     ["target 1", "'left_lock_rack_mm'"]),
    ([TARGET], {"hp14.z": [-5, 5]}, {"starts": 0}, ["starts"]),
])
def test_bad_input_names_the_item(standin_raw, targets, free, options, words):
    design = engine.load_design(standin_raw)
    with pytest.raises(engine.DesignError) as err:
        engine.solve_targets(design, targets, free, options)
    for w in words:
        assert w in str(err.value), str(err.value)


def test_a_travel_todays_design_cannot_reach_is_bad_input(standin_raw):
    design = engine.load_design(standin_raw)
    with pytest.raises(engine.DesignError, match="cannot reach wheel travel 450"):
        engine.solve_targets(design, [{"key": "toe_deg", "of": "curve", "travel_mm": [450], "value": [0]}],
                             {"hp14.z": [-5, 5]})


def test_to_dict_is_json_with_the_documented_fields(standin_raw):
    design = engine.load_design(standin_raw)
    res = engine.solve_targets(design, [TARGET], {"hp14.z": [-20, 20]})
    obj = json.loads(json.dumps(res.to_dict()))
    assert obj["success"] is True and obj["analysis"] == "targets" and obj["frame"] == "cevt"
    assert set(obj["changes"]) == {"hp14.z"} and "hp21" in obj["hardpoints"]
    assert obj["achieved"][0]["key"] == "toe_deg" and obj["achieved"][0]["unit"] == "deg/m"
    assert obj["design"]["hardpoints"]["hp14"][2] == pytest.approx(obj["hardpoints"]["hp14"][2])


def _suskin(*args):
    return subprocess.run([sys.executable, "-m", "addin.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_cli_sensitivity_and_targets_json(tmp_path):
    out = _suskin("solve", STANDIN_PATH, "--analysis", "sensitivity", "--json")
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert obj["analysis"] == "sensitivity" and len(obj["coordinates"]) == 26
    direct = engine.sensitivity(engine.load_design(STANDIN_PATH))
    np.testing.assert_allclose(obj["gains"]["toe_deg"], direct.gains["toe_deg"])
    problem = tmp_path / "targets.json"
    problem.write_text(json.dumps({"targets": [TARGET], "free": {"hp14.z": [-20, 20]}}))
    out = _suskin("solve", STANDIN_PATH, "--targets", problem, "--json")
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert obj["success"] and abs(obj["achieved"][0]["after"]) < 1e-3 and "hp14.z" in out.stderr


@pytest.mark.parametrize("content,words", [
    ({"targets": [TARGET], "free": {"hp14.z": [3, -3]}}, ["targets.json", "hp14.z", "lower bound"]),
    ({"targets": [TARGET], "frees": {}}, ["'frees'"]),
    ("not json", ["targets.json", "JSON"]),
])
def test_cli_bad_targets_exit_2_with_one_line(tmp_path, content, words):
    problem = tmp_path / "targets.json"
    problem.write_text(content if isinstance(content, str) else json.dumps(content))
    out = _suskin("solve", STANDIN_PATH, "--targets", problem, "--json")
    assert out.returncode == 2 and out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_cli_needs_exactly_one_of_analysis_and_targets(tmp_path):
    out = _suskin("solve", STANDIN_PATH, "--json")
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1 and "--targets" in out.stderr
