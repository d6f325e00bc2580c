"""The worksheet functions called as Excel calls them: 2-D lists of cell values (numbers
as floats, blanks as None) cut from the Input sheet of a real tool workbook, compared with
the engine run on the design the headless reader (addin.sheets.toolbook.read_input) finds there.
"""

import numpy as np
import pytest

import engine
from addin import commands
from addin.excel import udf
from addin.templateio.template import read_template, sheet_grid
from addin.sheets.toolbook import HARDPOINTS_COL, HARDPOINTS_ROW, INPUT, SETTINGS, SETTINGS_COL, SETTINGS_ROW, read_input


def as_excel(rows):
    """Values the way Excel hands a range to xlwings: every number a float."""
    return [[float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for v in row]
            for row in rows]


@pytest.fixture(scope="module")
def input_grid():
    wb = commands.new_tool_workbook()
    commands.apply_template(wb, read_template(commands.EXAMPLE_TEMPLATE), "example")
    return sheet_grid(wb[INPUT])


@pytest.fixture(scope="module")
def ranges(input_grid):
    """(hardpoints, settings) as Input!F6:L27 and Input!A6:D21 with their header rows."""
    hp_last = max(r for r, row in enumerate(input_grid, start=1)
                  if len(row) > HARDPOINTS_COL and row[HARDPOINTS_COL] is not None)
    hardpoints = [row[HARDPOINTS_COL - 1:HARDPOINTS_COL + 6] for row in input_grid[HARDPOINTS_ROW - 1:hp_last]]
    settings = [row[SETTINGS_COL - 1:SETTINGS_COL + 3]
                for row in input_grid[SETTINGS_ROW - 1:SETTINGS_ROW + len(SETTINGS)]]
    return as_excel(hardpoints), as_excel(settings)


@pytest.fixture(scope="module")
def design(input_grid):
    return engine.load_design(read_input(input_grid).design_dict())


@pytest.fixture(autouse=True)
def empty_cache():
    udf.clear_cache()
    yield
    udf.clear_cache()


def test_characteristics_at_solved_steps_are_the_engines_numbers(ranges, design):
    hardpoints, settings = ranges
    result = engine.vertical(design)
    for key in ("camber_deg", "toe_deg", "kpi_deg", "rch_mm", "ir", "scrub_mm"):
        for i in (0, 7, len(result.travel) // 2, len(result.travel) - 1):
            value = udf.SK_CHAR(hardpoints, settings, key, float(result.travel[i]))
            assert value == float(result.characteristics[key][i]), (key, i)


def test_characteristics_between_steps_are_solved_exactly(ranges, design):
    hardpoints, settings = ranges
    travel = np.array([-55.5, -12.3, 0.0, 7.7, 41.0])
    exact = engine.sweep(design, travel_mm=travel, rack_mm=0.0)   # pose characteristics, solved there
    for key in ("camber_deg", "toe_deg", "track_mm", "wc_x_mm", "kpi_deg", "caster_deg"):
        sign = -1.0 if key == "wc_x_mm" else 1.0     # in the settings' frame, CEVT: X rearward
        for t, want in zip(travel, exact.characteristics[key]):
            assert udf.SK_CHAR(hardpoints, settings, key, float(t)) == pytest.approx(sign * float(want), abs=1e-9), \
                (key, t)
    for key in ("rch_mm", "ir", "anti_dive_tan"):   # rate characteristics, against the engine
        want = engine.vertical(design, travel_mm=[7.7]).characteristics[key][0]
        assert udf.SK_CHAR(hardpoints, settings, key, 7.7) == pytest.approx(float(want), abs=1e-9)


def test_gains_are_the_engines(ranges, design):
    hardpoints, settings = ranges
    gains = engine.vertical(design).gains
    for key in ("camber_deg", "toe_deg", "rch_mm", "caster_deg", "anti_dive_tan"):
        assert udf.SK_GAIN(hardpoints, settings, key) == gains[key]


def test_sweep_spills_the_engines_table(ranges, design):
    hardpoints, settings = ranges
    result = engine.vertical(design)
    table = udf.SK_SWEEP(hardpoints, settings, [["camber_deg", "toe_deg"]])
    assert table[0] == ["travel_mm", "camber_deg", "toe_deg"]
    assert len(table) == len(result.travel) + 1
    assert [row[0] for row in table[1:]] == [float(t) for t in result.travel]
    assert [row[2] for row in table[1:]] == [float(v) for v in result.characteristics["toe_deg"]]
    every = udf.SK_SWEEP(hardpoints, settings, None)
    assert every[0] == ["travel_mm", *result.characteristics]
    assert udf.SK_SWEEP(hardpoints, settings, [["camber_deg, toe_deg"]])[0] == table[0]


def test_steering_sweep(ranges, design):
    hardpoints, settings = ranges
    result = engine.steering(design)
    table = udf.SK_SWEEP(hardpoints, settings, [["steer_inner_deg"]], "steering")
    assert table[0] == ["rack_mm", "steer_inner_deg"]
    assert [row[1] for row in table[1:]] == [None if np.isnan(v) else float(v)
                                             for v in result.characteristics["steer_inner_deg"]]


def test_bare_code_xyz_rows_and_key_value_settings_read_the_same(ranges, design):
    hardpoints, settings = ranges
    bare = [[row[1], row[3], row[4], row[5]] for row in hardpoints[1:]]
    pairs = [[row[3], row[1]] for row in settings[1:]]
    assert udf.SK_GAIN(bare, pairs, "camber_deg") == udf.SK_GAIN(hardpoints, settings, "camber_deg")


def _with(rows, code, column, value):
    out = [list(r) for r in rows]
    row = next(r for r in out if code in r)
    row[column] = value
    return out


@pytest.mark.parametrize("change, message", [
    (lambda hp, st: (_with(hp, "hp7", 4, "abc"), st), "#VALUE! hp7: y 'abc' is not a number"),
    (lambda hp, st: (_with(hp, "hp9", 5, None), st), "#VALUE! hp9: z is empty"),
    (lambda hp, st: ([r for r in hp if "hp7" not in r], st), "#VALUE! hardpoint hp7 (strut top mount) is missing"),
    (lambda hp, st: (hp + [list(next(r for r in hp if "hp3" in r))], st), "#VALUE! hp3: appears twice"),
    (lambda hp, st: ([[None] * 7], st), "#VALUE! hardpoints: no hardpoint codes"),
    (lambda hp, st: (hp, _with(st, "bump_mm", 1, "lots")), "#VALUE! setting bump_mm 'lots' is not a number"),
    (lambda hp, st: (hp, _with(st, "steps", 1, None)), "#VALUE! setting steps is empty"),
    (lambda hp, st: (hp, [r for r in st if "wheelbase_mm" not in r]), "#VALUE! settings: wheelbase_mm not in"),
    (lambda hp, st: (hp, _with(st, "frame", 1, "sae")), "#VALUE! frame: 'sae' is not one of cevt, iso"),
])
def test_bad_ranges_give_an_error_value_that_names_the_problem(ranges, change, message):
    hardpoints, settings = change(*ranges)
    assert udf.SK_CHAR(hardpoints, settings, "camber_deg", 0.0).startswith(message)
    assert udf.SK_SWEEP(hardpoints, settings, None).startswith(message)


def test_bad_arguments_give_error_values(ranges):
    hardpoints, settings = ranges
    assert udf.SK_CHAR(hardpoints, settings, "camber", 0.0).startswith("#VALUE! key 'camber' is not one of camber_deg")
    assert udf.SK_CHAR(hardpoints, settings, "camber_deg", None) == "#VALUE! travel_mm is empty"
    assert udf.SK_CHAR(hardpoints, settings, "camber_deg", "up") == "#VALUE! travel_mm 'up' is not a number"
    assert udf.SK_CHAR(hardpoints, settings, "camber_deg", 500.0).startswith(
        "#N/A wheel travel 500 mm is outside the solved range -110..80 mm")
    assert udf.SK_GAIN(hardpoints, settings, "anti_dive_pct").startswith("#N/A gain anti_dive_pct is not available")
    assert udf.SK_SWEEP(hardpoints, settings, None, "sideways").startswith("#VALUE! analysis: 'sideways' is not one of")


def test_solved_sweeps_are_cached_by_their_inputs(ranges, monkeypatch):
    hardpoints, settings = ranges
    calls, between = [], []
    real, real_near = engine.vertical, engine.vertical_near

    def counting(design, travel_mm=None):
        (calls if travel_mm is None else between).append(travel_mm)
        return real(design, travel_mm=travel_mm)

    def counting_near(design, sweep, travel_mm):   # between steps: from the cached sweep's poses
        between.append(travel_mm)
        return real_near(design, sweep, travel_mm)

    monkeypatch.setattr(engine, "vertical", counting)
    monkeypatch.setattr(engine, "vertical_near", counting_near)
    first = udf.SK_CHAR(hardpoints, settings, "camber_deg", 10.0)
    for key in ("toe_deg", "camber_deg", "kpi_deg"):
        udf.SK_CHAR(hardpoints, settings, key, 20.0)
    udf.SK_GAIN(hardpoints, settings, "camber_deg")
    udf.SK_SWEEP(hardpoints, settings, None)
    assert len(calls) == 1
    assert between == [[10.0], [20.0]]   # each travel between steps solved once
    moved = _with(hardpoints, "hp3", 5, hardpoints[[r[1] for r in hardpoints].index("hp3")][5] + 2.0)
    assert isinstance(udf.SK_CHAR(moved, settings, "camber_deg", 10.0), float)
    assert udf.SK_CHAR(moved, settings, "camber_deg", 10.0) != first
    assert len(calls) == 2
    assert udf.SK_CHAR(hardpoints, settings, "camber_deg", 10.0) == first
    assert len(calls) == 2


def test_cache_is_bounded(ranges, monkeypatch):
    hardpoints, settings = ranges
    monkeypatch.setattr(udf, "CACHE_SIZE", 3)
    for bump in (60.0, 65.0, 70.0, 75.0, 80.0):
        udf.SK_GAIN(hardpoints, _with(settings, "bump_mm", 1, bump), "camber_deg")
    assert len(udf._cache) == 3


# --- roll, the bump-steer map and the steering package ------------------------------------

CEVT_FLIP = -1.0      # the settings' frame is cevt: X rearward, Y right (ISO turned about Z)


def test_roll_values_are_the_engines_and_mirror_between_steps(ranges, design):
    hardpoints, settings = ranges
    res = engine.roll(design)
    i = int(np.flatnonzero(res.roll_deg == 3.0)[0])
    char = lambda key, phi: udf.SK_CHAR(hardpoints, settings, key, phi, "roll")  # noqa: E731
    assert char("camber_ground_left_deg", 3.0) == float(res.characteristics["camber_ground_left_deg"][i])
    assert char("rc_y_mm", 3.0) == CEVT_FLIP * float(res.characteristics["rc_y_mm"][i])   # + right in CEVT
    half_track = char("track_ground_mm", 0.0) / 2       # -(T/2) tan(phi), T: contact-centre track
    assert char("travel_left_mm", 3.0) == pytest.approx(-half_track * np.tan(np.radians(3.0)), rel=1e-12)
    # between steps: solved exactly; the left wheel at +phi is the right one at -phi
    for key in ("camber_ground", "toe", "camber"):
        assert char(f"{key}_left_deg", 1.234) == pytest.approx(char(f"{key}_right_deg", -1.234), abs=1e-9)
    assert char("rch_mm", 1.234) == pytest.approx(char("rch_mm", -1.234), abs=1e-9)
    assert char("rc_y_mm", 1.234) == pytest.approx(-char("rc_y_mm", -1.234), abs=1e-9)
    assert char("rch_mm", 0.0) == pytest.approx(float(engine.vertical(design).characteristics["rch_mm"][
        list(engine.vertical(design).travel).index(0.0)]), abs=1e-9)
    assert char("rch_mm", 3.5).startswith("#N/A roll angle 3.5 deg is outside the solved range -3..3 deg")


def test_single_values_of_roll_and_steering(ranges, design):
    hardpoints, settings = ranges
    roll = engine.roll(design).gains
    assert udf.SK_GAIN(hardpoints, settings, "camber_ground_left_deg", "roll") == roll["camber_ground_left_deg"]
    assert udf.SK_GAIN(hardpoints, settings, "rc_y_mm", "roll") == CEVT_FLIP * roll["rc_y_mm"]
    steer_pct = udf.SK_GAIN(hardpoints, settings, "roll_steer_pct", "roll")
    assert steer_pct == pytest.approx(100 * udf.SK_GAIN(hardpoints, settings, "steer_mean_deg", "roll"))
    package = engine.steering(design).summary
    assert udf.SK_GAIN(hardpoints, settings, "rack_gain_deg_per_mm", "steering") == \
        CEVT_FLIP * package["rack_gain_deg_per_mm"]          # per mm of rack to +Y, the right in CEVT
    assert udf.SK_GAIN(hardpoints, settings, "left_lock_radius_mm", "steering") == package["left_lock_radius_mm"]
    assert udf.SK_GAIN(hardpoints, settings, "steering_ratio", "steering").startswith("#N/A gain steering_ratio")
    assert udf.SK_GAIN(hardpoints, settings, "toe_deg", "map").startswith("#VALUE! the map run has no single values")


def test_steering_values_at_and_between_steps(ranges, design):
    hardpoints, settings = ranges
    res = engine.steering(design)
    i = 10
    char = lambda key, rack: udf.SK_CHAR(hardpoints, settings, key, rack, "steering")  # noqa: E731
    cevt = -float(res.travel[i])                                         # ISO rack -x = CEVT +x
    assert char("steer_left_deg", cevt) == float(res.characteristics["steer_left_deg"][i])
    assert char("turning_radius_mm", 0.0).startswith("#N/A turning_radius_mm is not defined at 0 mm")
    # between steps: the pose the general sweep solves with the contact centre held (ground mode)
    held = engine.sweep(design, rack_mm=np.array([-10.0]), hold="ground")
    for key in ("camber_deg", "toe_deg", "kpi_deg"):
        assert char(key, 10.0) == pytest.approx(float(held.characteristics[key][0]), abs=1e-9)


def test_steering_between_steps_with_map_rack_positions_set(ranges, design):
    """Between steps of a steering run whose settings set map_rack_mm beyond the point's
    rack travel: solved over that rack travel without rebuilding the design (review item 1:
    it gave "#VALUE! setting map_rack_mm: 40 mm is beyond the rack travel")."""
    hardpoints, settings = ranges
    racks = _with(settings, "map_rack_mm", 1, "-40, 0, 40")
    value = udf.SK_CHAR(hardpoints, racks, "toe_deg", 12.345, "steering")
    held = engine.sweep(design, rack_mm=np.array([-12.345]), hold="ground")     # CEVT +12.345 = ISO -12.345
    assert value == pytest.approx(float(held.characteristics["toe_deg"][0]), abs=1e-9)
    thesis = _with(racks, "steer_mode", 1, "thesis")
    held = engine.sweep(design, rack_mm=np.array([-12.345]), hold="ball_joint")
    assert udf.SK_CHAR(hardpoints, thesis, "toe_deg", 12.345, "steering") == \
        pytest.approx(float(held.characteristics["toe_deg"][0]), abs=1e-9)


def test_map_values_at_and_between_grid_points(ranges, design):
    hardpoints, settings = ranges
    res = engine.bump_steer_map(design)
    r, t = int(np.flatnonzero(np.isclose(res.rack_mm, 41.3))[0]), int(np.flatnonzero(res.travel_mm == 80.0)[0])
    char = lambda key, travel, rack: udf.SK_CHAR(hardpoints, settings, key, travel, "map", rack)  # noqa: E731
    assert char("toe_deg", 80.0, -41.3) == float(res.characteristics["toe_deg"][r, t])   # rack in CEVT
    # off the grid: the rack set at design height, then wheel travel with the rack held
    held = engine.sweep(design, travel_mm=np.array([7.7]), rack_mm=-20.0, hold="wheel_centre")
    for key in ("toe_deg", "camber_deg", "caster_deg"):
        assert char(key, 7.7, 20.0) == pytest.approx(float(held.characteristics[key][0]), abs=1e-9)
    assert char("toe_deg", 7.7, None) == "#VALUE! rack_mm is empty"
    assert char("toe_deg", 7.7, 90.0).startswith("#N/A rack 90 mm is beyond the rack travel 82.6 mm")
    table = udf.SK_SWEEP(hardpoints, settings, [["toe_deg"]], "map")
    assert table[0] == ["rack_mm", "travel_mm", "toe_deg"]
    assert len(table) == 1 + len(res.rack_mm) * len(res.travel_mm)
    racks = [row[0] for row in table[1:]]
    assert racks == sorted(racks) and racks[0] == -82.6        # in CEVT, ordered by rack then travel
    first = [row for row in table[1:] if row[0] == -82.6]
    assert [row[2] for row in first] == [float(v) for v in res.characteristics["toe_deg"][-1]]   # ISO +82.6


def test_new_settings_are_read_and_checked(ranges, design):
    hardpoints, settings = ranges
    contact = _with(settings, "travel_at", 1, "contact_patch")
    assert udf.SK_GAIN(hardpoints, contact, "camber_deg") != udf.SK_GAIN(hardpoints, settings, "camber_deg")
    assert udf.SK_GAIN(hardpoints, contact, "camber_deg") == pytest.approx(engine.vertical(engine.load_design(
        {**design.to_dict(), "settings": {**design.to_dict()["settings"], "travel_at": "contact_patch"}})).gains["camber_deg"])
    three = _with(settings, "map_rack_mm", 1, "-40, 0, 40")
    table = udf.SK_SWEEP(hardpoints, three, [["toe_deg"]], "map")
    assert sorted({row[0] for row in table[1:]}) == [-40.0, 0.0, 40.0]
    old = [row for row in settings if not any(k in row for k in ("travel_at", "roll_deg", "roll_steps",
                                                                "map_rack_mm", "tyre_width_mm",
                                                                "rack_travel_per_rev_mm"))]
    assert udf.SK_GAIN(hardpoints, old, "camber_deg", "roll").startswith("#VALUE! gain 'camber_deg'")  # defaults
    assert isinstance(udf.SK_GAIN(hardpoints, old, "rch_mm", "roll"), float)


@pytest.mark.parametrize("key, value, message", [
    ("roll_deg", 20.0, "#VALUE! setting roll_deg: 20 must be greater than 0 and at most 15 deg"),
    ("roll_deg", 0.0, "#VALUE! setting roll_deg: 0 must be greater than 0"),
    ("map_rack_mm", " ; ", "#VALUE! setting map_rack_mm is empty: give at least one rack position"),
    ("map_rack_mm", "-40, 100", "#VALUE! setting map_rack_mm: 100 mm is beyond the rack travel"),
    ("travel_at", "hub", "#VALUE! setting travel_at: 'hub' is not one of wheel_centre, contact_patch"),
])
def test_bad_new_settings_give_an_error_value_naming_the_setting(ranges, key, value, message):
    hardpoints, settings = ranges
    bad = _with(settings, key, 1, value)
    assert udf.SK_CHAR(hardpoints, bad, "rch_mm", 0.0, "roll").startswith(message)
    assert udf.SK_SWEEP(hardpoints, bad, None, "map").startswith(message)
