"""Inputs that used to crash or hang the tool (issue 11 hardening, issue 12 items 8-9,
issue 13's engine-API edges): each is refused with one line naming the item, or solved.

Every bad design file is tried through `suskin solve` (exit status 2, one line on stderr,
nothing on stdout, no traceback); the same validation pass (engine.load_design ->
engine.inputs) serves the workbook commands and the worksheet functions, checked at the
end. Limits: engine.settings (MAX_*, MIN_TOLERANCE_MM) and engine.inputs.
"""
import json

import numpy as np
import pytest

import engine
from addin import cli
from engine import continuation
from engine.mechanisms import macpherson


@pytest.fixture
def design_file(tmp_path, standin_raw):
    """write(obj or text or bytes) -> path of a design file holding it."""
    def write(content):
        path = tmp_path / "design.json"
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content if isinstance(content, str) else json.dumps(content), encoding="utf-8")
        return path
    return write


def _solve_fails(path, capsys, *words):
    status = cli.main(["solve", str(path), "--analysis", "vertical", "--json"])
    out, err = capsys.readouterr()
    assert status == 2, err
    assert out == "" and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and len(lines[0]) < 300, err
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def _text(raw, old, new):
    text = json.dumps(raw)
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize("key,value,words", [
    ("bodies", ["hp36", "strut"], ["bodies", "a list"]),
    ("settings", "fast", ["settings", "a text"]),
    ("hardpoints", [[1, 2, 3]], ["hardpoints", "a list"]),
    ("frame", ["cevt"], ["frame"]),
    ("suspension", {"type": "macpherson"}, ["suspension"]),
])
def test_wrong_types_are_refused(design_file, standin_raw, capsys, key, value, words):
    standin_raw[key] = value
    _solve_fails(design_file(standin_raw), capsys, *words)


@pytest.mark.parametrize("old,new,words", [
    ("865.2", "1" * 5000, ["digits"]),                            # more digits than Python converts
    ("865.2", "1" + "0" * 400, ["hp7", "beyond"]),               # 10**400 as a coordinate
    ("865.2", "1e300", ["hp7", "beyond"]),                       # hp7 at 1e300
    ('"wheelbase_mm": 2730', '"wheelbase_mm": 1' + "0" * 400, ["wheelbase_mm"]),
    ('"steps": 50', '"steps": 1e12', ["steps", "limit"]),
    ('"steps": 50', '"steps": 1e300', ["steps", "limit"]),
    ('"steps": 50', '"steps": 100000000000000000000', ["steps"]),
    ('"steps": 50', '"steps": 200000', ["steps", "limit of 10000"]),
    ('"bump_mm": 80', '"bump_mm": NaN', ["NaN is not a number"]),
    ('"bump_mm": 80', '"bump_mm": Infinity', ["Infinity is not a number"]),
    ('"hp7": ', '"hp7": [1, 2, 3], "hp7": ', ["'hp7' appears twice"]),
    ('"hardpoints": {', '"hardpoints": {"hp20": [1, 2, 3], ', ["hp20", "derived"]),
    ('"tyre_loaded_radius_mm": 331.8', '"tyre_loaded_radius_mm": 1e300', ["tyre_loaded_radius_mm"]),
    ('"tolerance": 1e-06', '"tolerance": 1e-13', ["tolerance", "1e-10", "double precision"]),
    ('"tolerance": 1e-06', '"tolerance": 1e-14', ["tolerance", "1e-10"]),
])
def test_numbers_too_large_or_not_numbers_are_refused(design_file, standin_raw, capsys, old, new, words):
    _solve_fails(design_file(_text(standin_raw, old, new)), capsys, *words)


def test_every_hardpoint_times_1e300_is_refused(design_file, standin_raw, capsys):
    standin_raw["hardpoints"] = {c: [v * 1e300 for v in xyz] for c, xyz in standin_raw["hardpoints"].items()}
    _solve_fails(design_file(standin_raw), capsys, "beyond")


@pytest.mark.parametrize("content,words", [
    (b"[" * 100000 + b"]" * 100000, ["nested too deeply"]),
    (b"", ["is empty"]),
    (b" \n\t", ["is empty"]),
    (None, ["byte-order mark"]),
    ("utf-16", ["UTF-16"]),
    ("big", ["MB", "at most 1 MB"]),
    (b"\xff\xfe\x00junk", ["UTF-16"]),
    (b"{\"a\": \xe9}", ["not UTF-8"]),
])
def test_files_that_are_not_design_json_are_refused(design_file, standin_raw, capsys, content, words):
    text = json.dumps(standin_raw)
    data = {None: b"\xef\xbb\xbf" + text.encode(), "utf-16": text.encode("utf-16"),
            "big": (text[:-1] + ', "pad": "' + "x" * 3_000_000 + '"}').encode()}.get(content, content)
    _solve_fails(design_file(data), capsys, *words)


def test_a_folder_is_refused(tmp_path, capsys):
    _solve_fails(tmp_path, capsys, "is a folder")


# --- the engine API (issue 12 items 8 and 9, issue 13 engine-API edges) ------------------

def test_targets_that_are_not_finite_numbers_are_refused(standin_raw):
    d = engine.load_design(standin_raw)
    for bad, words in (([-30, float("nan"), 25], "travel_mm[1] = nan"), ([float("inf")], "travel_mm[0] = inf"),
                       ("abc", "expected a list of numbers"), ([], "non-empty"), ([10, 1e9], "travel_mm[1]"),
                       ([[1, 2]], "list of numbers"), (True, "list of numbers")):
        with pytest.raises(engine.DesignError, match=words.replace("[", r"\[").replace("]", r"\]")):
            engine.vertical(d, travel_mm=bad)
    for kwargs in ({"travel_mm": []}, {"rack_mm": []}, {"travel_mm": "abc"}, {"rack_mm": [0.0, 1e9]},
                   {"hold": "hub"}, {"travel_mm": [float("nan")]}):
        with pytest.raises(engine.DesignError):
            engine.sweep(d, **kwargs)
    with pytest.raises(engine.DesignError, match="rack_mm"):
        engine.vertical(d, rack_mm=float("nan"))
    with pytest.raises(engine.DesignError, match="steering mode"):
        engine.steering(d, mode=["ground"])


def test_every_travel_argument_follows_one_rule(standin_raw):
    """vertical, sweep, vertical_near, bump_steer_map and curve targets read their travels
    by one rule (engine.inputs.travels, review item 3): each value a number by the Numbers
    rule, within +-1000 mm (curve targets +-500 mm), at most 10 001 per call (curves: 101),
    the same message everywhere, naming the index."""
    d = engine.load_design(standin_raw)
    sweep = engine.vertical(d)
    calls = {"vertical": lambda t: engine.vertical(d, travel_mm=t),
             "sweep": lambda t: engine.sweep(d, travel_mm=t),
             "vertical_near": lambda t: engine.vertical_near(d, sweep, t),
             "bump_steer_map": lambda t: engine.bump_steer_map(d, travel_mm=t, rack_mm=[0.0])}
    for bad, message in ((["1_0"], "travel_mm[0] = '1_0' is not a plain decimal number"),
                         ([0.0, "\uff11"], "travel_mm[1] = '\uff11' is not a plain decimal number"),
                         ([1e5], "travel_mm[0] = 100000 is beyond +-1000 mm"),
                         ([0.0, float("nan")], "travel_mm[1] = nan is not a finite number"),
                         ([0.0, None], "travel_mm[1] = None is not a number"),
                         ([0.0] * 10_002, "travel_mm: 10002 values, at most 10001")):
        for name, call in calls.items():
            with pytest.raises(engine.DesignError) as error:
                call(bad)
            assert str(error.value).startswith(message), (name, str(error.value))
    # a plain decimal text is a number, as everywhere else
    assert engine.bump_steer_map(d, travel_mm=["10", 20.0], rack_mm=[0.0]).travel_mm.tolist() == [10.0, 20.0]
    assert engine.vertical(d, travel_mm=["10"]).characteristics["toe_deg"][0] == \
        engine.vertical(d, travel_mm=[10.0]).characteristics["toe_deg"][0]
    assert engine.vertical(d, rack_mm="5", travel_mm=[0.0]).characteristics["toe_deg"][0] == \
        engine.vertical(d, rack_mm=5.0, travel_mm=[0.0]).characteristics["toe_deg"][0]
    with pytest.raises(engine.DesignError, match="^rack_mm: 600 is beyond"):
        engine.vertical(d, rack_mm=600.0)
    with pytest.raises(engine.DesignError, match=r"^rack_mm\[0\] = 600 is beyond \+-500 mm"):
        engine.sweep(d, rack_mm=[600.0])
    for travel, message in (([0, 600], r"target 1: travel_mm\[1\] = 600 is beyond \+-500 mm"),
                            ([0, "1_0"], r"target 1: travel_mm\[1\] = '1_0' is not a plain decimal"),
                            (list(range(102)), "target 1: travel_mm: 102 values, at most 101")):
        target = {"key": "toe_deg", "of": "curve", "travel_mm": travel, "value": [0.0] * len(travel)}
        with pytest.raises(engine.DesignError, match=message):
            engine.solve_targets(d, [target], {"hp14.z": [-5, 5]})


def test_reachable_targets_are_solved_beside_unreachable_ones(standin_raw):
    d = engine.load_design(standin_raw)
    res = engine.vertical(d, travel_mm=[10, 900])
    np.testing.assert_allclose(res.travel, [10.0])
    assert res.stopped is not None and "bump" in res.stopped["reason"]
    assert 200 < res.stopped["travel_mm"] < 900          # the lock-up, not "last solved 0 mm"
    exact = engine.vertical(d, travel_mm=[10])
    np.testing.assert_allclose(res.characteristics["camber_deg"], exact.characteristics["camber_deg"], atol=1e-9)
    assert not res.success and res.message == res.stopped["reason"]
    assert exact.success and exact.message == "complete"
    out = res.to_dict()
    assert out["success"] is False and out["message"] == res.stopped["reason"] and out["stopped"] == res.stopped


def test_reported_steps_never_exceed_the_tolerance(standin_raw):
    """A step whose exact residual is above the tolerance is reported as not converged:
    the lane keeps its solved prefix and says why (here a mechanism whose residual
    check is made to fail beyond 20 mm of travel)."""
    class Strict(macpherson.Mechanism):
        def residual_mm(self, R, t, s, lanes=slice(None)):
            res = super().residual_mm(R, t, s, lanes)
            return np.where(np.asarray(s) > 20.0, 1e-3, res)

    d = engine.load_design(standin_raw)
    mech = Strict([d, d], "wheel_centre", "travel")
    limits = [continuation.LaneLimits(1e-6, 100, 60.0)] * 2
    up, down = continuation.solve_targets(mech, [np.array([5.0, 15.0, 25.0, 35.0]), np.array([-5.0, -15.0])],
                                          limits)
    np.testing.assert_allclose(up.s, [5.0, 15.0])
    assert up.residual.max() <= 1e-6 and "above the tolerance" in up.stopped["reason"]
    assert up.stopped["s"] == 15.0
    np.testing.assert_allclose(down.s, [-5.0, -15.0])
    assert down.stopped is None


def test_an_iteration_limit_of_one_ends_without_hanging(standin_raw):
    """max_iterations = 1 leaves only tiny continuation steps: the walk's step budget
    stops the sweep with a reason instead of running for max_time_s."""
    standin_raw["settings"].update(max_iterations=1, max_time_s=3600)
    res = engine.steering(engine.load_design(standin_raw))
    assert res.stopped is not None
    assert res.residual_mm.max() <= 1e-6


def test_the_tolerance_floor_is_accepted(standin_raw):
    standin_raw["settings"]["tolerance"] = engine.settings.MIN_TOLERANCE_MM
    d = engine.load_design(standin_raw)
    res = engine.vertical(d)
    assert res.success and res.residual_mm.max() <= 1e-10
    big = dict(standin_raw, hardpoints={c: [v[0] + 9000.0, v[1], v[2] + 9000.0]
                                        for c, v in standin_raw["hardpoints"].items()})
    far = engine.vertical(engine.load_design(big))          # 9 m from the origin
    assert far.success and far.residual_mm.max() <= 1e-10


# --- the other entry points share the validation pass ---------------------------------

def test_worksheet_functions_and_workbooks_refuse_the_same(standin_raw, tmp_path, capsys):
    from addin import commands
    from addin.excel import udf
    hardpoints = [["code", "X", "Y", "Z"]] + [[c, *xyz] for c, xyz in standin_raw["hardpoints"].items()]
    hardpoints[4][2] = 1e300                                     # hp7 y
    settings = [[k, v] for k, v in standin_raw["settings"].items()]
    value = udf.SK_CHAR(hardpoints, settings, "camber_deg", 10.0)
    assert value.startswith("#VALUE!") and "beyond" in value, value
    settings = [[k, 200000 if k == "steps" else v] for k, v in standin_raw["settings"].items()]
    hardpoints[4][2] = standin_raw["hardpoints"]["hp7"][1]
    assert "steps" in udf.SK_GAIN(hardpoints, settings, "camber_deg")
    tool = tmp_path / "tool.xlsx"
    assert cli.main(["read", str(commands.EXAMPLE_TEMPLATE), str(tool)]) == 0
    wb = commands.load_tool_workbook(tool)
    from addin.sheets.toolbook import INPUT
    ws = wb[INPUT]
    cell = next(c for row in ws.iter_rows() for c in row if c.value == "steps")
    ws.cell(cell.row, cell.column - 2).value = 200000
    commands.save_workbook(wb, tool)
    before = tool.read_bytes()
    capsys.readouterr()
    assert cli.main(["vertical", str(tool)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "steps" in err[0] and "limit" in err[0], err
    assert tool.read_bytes() == before


def _allows(rule, x):
    """What Excel's data validation ``rule`` (addin.sheets.spec.Validation) lets into its cell."""
    if rule.kind == "whole" and x != int(x):
        return False
    lo, hi = rule.minimum, rule.maximum
    return ((lo is None or (x > lo if rule.minimum_open else x >= lo))
            and (hi is None or (x < hi if rule.maximum_open else x <= hi)))


def _engine_takes(raw_settings, key, x):
    """Whether engine.load_design takes the setting ``key`` = x (the bump > rebound relation
    aside: it is no limit of either)."""
    from engine.settings import settings_from_dict
    try:
        settings_from_dict({**raw_settings, key: x})
    except engine.DesignError as exc:
        assert key in str(exc), str(exc)
        return "must be greater than rebound_mm" in str(exc)
    return True


def test_every_input_limit_is_the_engines(standin_raw):
    """The Input sheet's data validation of every number setting lets in exactly what the
    engine takes: each end where the engine's is, open or closed as the engine's, no end
    where the engine has none (review item 4: Input allowed max_iterations 10000, tolerance
    1e-15, steps 1000 only, roll_deg 0, ...)."""
    from addin.sheets.toolbook import SETTINGS
    raw = dict(standin_raw["settings"])
    checked = 0
    for s in SETTINGS:
        if not s.engine or s.choices or s.text or s.racks:
            continue
        rule = s.validation("B7")
        assert rule is not None and rule.kind == ("whole" if s.whole else "decimal"), s.key
        for end in (rule.minimum, rule.maximum):
            if end is None:
                continue
            step = 1.0 if s.whole else max(abs(end), 1e-3) * 1e-6
            for x in (end - step, end, end + step):
                assert _allows(rule, x) == _engine_takes(raw, s.key, x), (s.key, x, rule)
            checked += 1
        for far in (-1e9, 1e9):      # no end on Input: none in the engine either
            if (rule.minimum is None and far < 0) or (rule.maximum is None and far > 0):
                assert _allows(rule, far) and _engine_takes(raw, s.key, far), (s.key, far)
    assert checked == 2 * 16 + 2       # every number setting has its two ends, the optional two their lower


def test_an_open_end_is_an_excel_formula():
    """An end the engine excludes (roll_deg > 0, |static camber| < 45, tolerance < 1) is
    stated as an Excel custom formula on the cell; closed ends keep "between"."""
    from addin.sheets.toolbook import SETTINGS
    rules = {s.key: s.validation("B24") for s in SETTINGS}
    assert rules["roll_deg"].custom_formula == "AND(ISNUMBER(B24),B24>0,B24<=15)"
    assert rules["static_camber_deg"].custom_formula == "AND(ISNUMBER(B24),B24>-45,B24<45)"
    assert rules["tolerance"].custom_formula == "AND(ISNUMBER(B24),B24>=1e-10,B24<1)"
    assert rules["tyre_width_mm"].custom_formula == "AND(ISNUMBER(B24),B24>0)"
    assert rules["steps"].custom_formula is None and (rules["steps"].minimum, rules["steps"].maximum) == (1, 10000)
    assert rules["roll_deg"].prompt == "A number greater than 0 and at most 15 deg"
