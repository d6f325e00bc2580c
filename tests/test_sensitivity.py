"""Sensitivity (issue 9, section 1): exact derivatives against central differences of full
sweeps, closed-form and invariance checks, the tolerance stack against sampling, JSON."""
import copy
import importlib
import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

import engine
from conftest import ROOT, STANDIN_PATH
from engine.frames import to_iso
from engine.results import GAIN_KEYS
from engine.sensitivity import SETTING_PARAMETERS, coordinates, moved_design
from engine.sweeps import solve_poses, travel_hold

FD_STEP = 1e-2       # mm / deg; the sweeps' round-off (~1e-13 mm) over 2h stays far below 1e-5
REL_TOL = 1e-5
sens = importlib.import_module("engine.sensitivity")  # the module (engine.sensitivity is the function)


def _asymmetric_right_iso(raw):
    """The stand-in turned into an ISO right-hand wheel, every point moved off its place
    by a few mm (seeded), with the strut aligning point hp36, the anti-% settings, travel
    measured at the contact patch, a steering-ratio setting and a tyre width."""
    rng = np.random.default_rng(9)
    pts = {}
    for code, xyz in raw["hardpoints"].items():
        p = to_iso(xyz, "cevt") * np.array([1.0, -1.0, 1.0]) + rng.normal(scale=4.0, size=3)
        pts[code] = p
    pts["hp36"] = pts["hp7"] + 0.15 * (pts["hp7"] - pts["hp44"])
    settings = dict(raw["settings"], static_camber_deg=-1.6, static_toe_deg=-0.25, cog_height_mm=560.0,
                    brake_front_fraction=0.68, drive_front_fraction=1.0, travel_at="contact_patch",
                    rack_travel_per_rev_mm=52.0, tyre_width_mm=225.0)
    return {"frame": "iso", "hardpoints": {c: [float(v) for v in p] for c, p in pts.items()},
            "settings": settings}


def _designs():
    """The stand-in (CEVT, left), its asymmetric right-hand ISO variant, and every other
    bundled example design (templates/*.json with hardpoints: one per suspension type)."""
    raw = json.loads(STANDIN_PATH.read_text())
    designs = {"standin_cevt_left": engine.load_design(raw),
               "asymmetric_iso_right": engine.load_design(_asymmetric_right_iso(copy.deepcopy(raw)))}
    for path in sorted((ROOT / "templates").glob("*.json")):
        example = json.loads(path.read_text())
        if "hardpoints" in example and path.name != STANDIN_PATH.name:
            designs[path.stem] = engine.load_design(example)
    return designs


DESIGNS = _designs()


def _moved_raw(design, name, offset):
    """Design JSON with one coordinate moved, built by hand (not by the code under test)."""
    raw = design.to_dict()
    if name in SETTING_PARAMETERS:
        raw["settings"][name] += offset
    else:
        code, axis = name.split(".")
        raw["hardpoints"][code]["xyz".index(axis)] += offset
    return raw


def _central_differences(design, names):
    """d/dp of the values at design and of the gains from full vertical sweeps of the
    designs moved by +-FD_STEP (engine.vertical's own -10/0/+10 solves and gains)."""
    moved = [engine.load_design(_moved_raw(design, n, s * FD_STEP)) for n in names for s in (1, -1)]
    res = engine.batch_vertical(moved, travel_mm=[0.0])
    plus, minus = res[0::2], res[1::2]
    d = {k: np.array([(a.characteristics[k][0] - b.characteristics[k][0]) / (2 * FD_STEP)
                      for a, b in zip(plus, minus)]) for k in engine.vertical_keys(design)}
    g = {k: np.array([(a.gains[k] - b.gains[k]) / (2 * FD_STEP) for a, b in zip(plus, minus)])
         for k in plus[0].gains if plus[0].gains[k] is not None}
    return d, g


def _moved_designs(design, names, **settings):
    """The designs moved by +FD_STEP and -FD_STEP in each coordinate, in that order."""
    out = []
    for n in names:
        for sign in (1, -1):
            raw = _moved_raw(design, n, sign * FD_STEP)
            raw["settings"].update(settings)
            out.append(engine.load_design(raw))
    return out


def _fd_of(results, table):
    """Central differences {key: (P,)} of table(result) -> {key: value} over +-h pairs."""
    plus, minus = [table(r) for r in results[0::2]], [table(r) for r in results[1::2]]
    return {k: np.array([(a[k] - b[k]) / (2 * FD_STEP) for a, b in zip(plus, minus)])
            for k in plus[0] if plus[0][k] is not None and "_lock_rack_mm" not in k}


def _compare(exact, fd, what):
    """Relative error <= REL_TOL where the derivative is not ~0 (above 1e-3 of its
    column's largest: below, the differences' round-off, ~1e-11, is a large part of it),
    and absolute error <= REL_TOL x that scale elsewhere."""
    worst = 0.0
    for key, ref in fd.items():
        got = exact[key]
        scale = np.abs(ref).max()
        if scale < 1e-12:       # e.g. wc_x at design: identically 0
            assert np.abs(got).max() < 1e-9, (what, key)
            continue
        big = np.abs(ref) > 1e-3 * scale
        rel = np.abs(got[big] - ref[big]) / np.abs(ref[big])
        assert rel.max() <= REL_TOL, (what, key, rel.max())
        assert np.abs(got[~big] - ref[~big]).max(initial=0) <= REL_TOL * scale, (what, key)
        worst = max(worst, rel.max())
    return worst


@pytest.mark.parametrize("name", list(DESIGNS))
def test_sensitivity_matches_central_differences_of_full_sweeps(name):
    design = DESIGNS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("error", np.exceptions.ComplexWarning)  # no imaginary part dropped
        res = engine.sensitivity(design)
    assert res.success
    assert res.coordinates == coordinates(design)
    fd_design, fd_gains = _central_differences(design, res.coordinates)
    assert set(fd_gains) == set(res.gains)   # incl. anti_*_pct for the design that sets them
    _compare(res.design, fd_design, name + " design")
    _compare(res.gains, fd_gains, name + " gains")
    # the values carried along are the sweep's own
    sweep = engine.vertical(design, travel_mm=[0.0])
    for k in engine.vertical_keys(design):
        assert res.values["design"][k] == pytest.approx(sweep.characteristics[k][0], rel=1e-9, abs=1e-9)
    for k, v in sweep.gains.items():
        if v is not None:
            assert res.values["gains"][k] == pytest.approx(v, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("name", list(DESIGNS))
def test_roll_and_steering_tables_match_central_differences_of_full_runs(name):
    """The roll coefficients (engine.roll) and the steering package (engine.steering's
    summary: rack gain, steering ratio, lock angles, radius and kerb diameter) likewise."""
    design = DESIGNS[name]
    res = engine.sensitivity(design)
    assert res.success and res.roll and bool(res.steering) == design.steered   # a toe link: no steering
    moved = _moved_designs(design, res.coordinates, roll_steps=2, steps=4)   # coarse grids: same values
    fd_roll = _fd_of([engine.roll(d) for d in moved], lambda r: r.gains)
    assert set(fd_roll) == set(res.roll)
    _compare(res.roll, fd_roll, name + " roll")
    assert res.values["roll"] == pytest.approx(engine.roll(design).gains, rel=1e-9, abs=1e-9)
    if not design.steered:
        with pytest.raises(engine.DesignError, match="not steered"):
            engine.steering(design)
        return
    fd_steer = _fd_of([engine.steering(d) for d in moved], lambda r: r.summary)
    assert set(fd_steer) == set(res.steering)
    _compare(res.steering, fd_steer, name + " steering")
    summary = engine.steering(design).summary
    assert res.values["steering"] == pytest.approx({k: summary[k] for k in res.values["steering"]}, rel=1e-9)


@pytest.mark.parametrize("name", list(DESIGNS))
def test_closed_form_derivatives_and_signs(name):
    design = DESIGNS[name]
    res = engine.sensitivity(design)
    i = res.coordinates.index
    # at design the wheel's angles are the static settings: d camber/d static camber = 1 ...
    assert res.design["camber_deg"][i("static_camber_deg")] == pytest.approx(1.0, abs=1e-12)
    assert res.design["toe_deg"][i("static_toe_deg")] == pytest.approx(1.0, abs=1e-12)
    # ... and no hardpoint moves them
    mm = [j for j, c in enumerate(res.coordinates) if c not in SETTING_PARAMETERS]
    assert np.abs(res.design["camber_deg"][mm]).max() < 1e-12
    assert np.abs(res.design["toe_deg"][mm]).max() < 1e-12
    # track = 2 |y| of the wheel centre: +2 per mm outboard; in CEVT (Y right) the left
    # wheel's y is negative, in ISO the right wheel's: there d track / d hp9.y = -2
    outboard = np.sign(design.input_points["hp9"][1])
    assert res.design["track_mm"][i("hp9.y")] == pytest.approx(2.0 * outboard, abs=1e-12)
    # KPI grows when the kingpin's upper point (MacPherson: the top mount) moves inboard
    upper = design.mechanism.ROLES["kingpin_upper"]
    assert -outboard * res.design["kpi_deg"][i(f"{upper}.y")] > 0
    # caster grows when it moves rearward (CEVT +x, ISO -x)
    rearward = 1.0 if design.frame == "cevt" else -1.0
    assert rearward * res.design["caster_deg"][i(f"{upper}.x")] > 0


@pytest.mark.parametrize("name", list(DESIGNS))
def test_moving_every_point_together_changes_nothing(name):
    """A rigid shift of the whole design along x or z (the ground moves with hp9) leaves
    every characteristic and gain unchanged: the derivatives over the codes sum to 0."""
    design = DESIGNS[name]
    res = engine.sensitivity(design)
    for axis in "xz":
        rows = [j for j, c in enumerate(res.coordinates) if c.endswith("." + axis)]
        for table in (res.design, res.gains):
            for key, col in table.items():
                scale = max(np.abs(col).max(), 1e-12)
                assert abs(col[rows].sum()) <= 1e-9 * scale, (axis, key)


def test_points_off_the_mechanism_have_zero_rows():
    res = engine.sensitivity(DESIGNS["asymmetric_iso_right"])
    for axis in "xyz":
        j = res.coordinates.index(f"hp36.{axis}")
        assert all(abs(col[j]) < 1e-12 for col in [*res.design.values(), *res.gains.values()])


def test_moving_hp9_z_moves_the_ground_and_spindle_point_with_it():
    design = DESIGNS["standin_cevt_left"]
    moved = moved_design(design, {"hp9.z": 5.0})
    for code in ("hp9", "hp20", "hp21"):
        np.testing.assert_allclose(moved.points_iso[code] - design.points_iso[code], [0, 0, 5.0], atol=1e-12)
    assert moved.points_iso["hp7"] == pytest.approx(design.points_iso["hp7"])


def test_design_to_dict_loads_back_to_the_same_design():
    for design in DESIGNS.values():
        again = engine.load_design(json.loads(json.dumps(design.to_dict())))
        assert again.frame == design.frame and again.side == design.side and again.settings == design.settings
        assert set(again.points_iso) == set(design.points_iso)
        for code, p in design.points_iso.items():
            np.testing.assert_array_equal(again.points_iso[code], p)


def test_tolerance_stack_is_the_spread_of_randomly_built_designs():
    """RSS of independent tolerances = standard deviation of the characteristic when every
    coordinate is drawn with that standard deviation (first order): checked by building 400
    designs with every hardpoint coordinate off by N(0, 0.2 mm)."""
    design = DESIGNS["standin_cevt_left"]
    res = engine.sensitivity(design)
    sd = 0.2
    stack = res.tolerance_stack({c: sd for c in res.coordinates if c not in SETTING_PARAMETERS})
    rng = np.random.default_rng(4)
    names = [c for c in res.coordinates if c not in SETTING_PARAMETERS]
    samples = []
    for _ in range(400):
        raw = design.to_dict()
        for name in names:
            code, axis = name.split(".")
            raw["hardpoints"][code]["xyz".index(axis)] += rng.normal(scale=sd)
        samples.append(engine.load_design(raw))
    runs = engine.batch_vertical(samples, travel_mm=[0.0])
    for key in ("rch_mm", "kpi_deg", "caster_deg", "scrub_mm"):
        spread = np.std([r.characteristics[key][0] for r in runs], ddof=1)
        assert spread == pytest.approx(stack.design[key], rel=0.12), key
    for key in ("toe_deg", "camber_deg", "rch_mm"):
        spread = np.std([r.gains[key] for r in runs], ddof=1)
        assert spread == pytest.approx(stack.gains[key], rel=0.12), key


def test_tolerance_stack_worst_coordinates_and_defaults():
    res = engine.sensitivity(DESIGNS["standin_cevt_left"])
    stack = res.tolerance_stack()
    # default +-1 mm on every coordinate, 0 on static camber/toe
    assert all(stack.tolerance[c] == (0.0 if c in SETTING_PARAMETERS else 1.0) for c in res.coordinates)
    toe = res.gains["toe_deg"]
    mm = [j for j, c in enumerate(res.coordinates) if c not in SETTING_PARAMETERS]
    assert stack.gains["toe_deg"] == pytest.approx(np.sqrt((toe[mm] ** 2).sum()))
    worst = stack.worst["gains"]["toe_deg"]
    assert len(worst) == 5 and worst[0][0] == res.top()["gains"]["toe_deg"][0]
    assert [w[1] for w in worst] == sorted((w[1] for w in worst), reverse=True)
    assert sum(w[2] for w in worst) <= 1.0 + 1e-12
    # one tolerance alone: its contribution is the whole spread
    only = res.tolerance_stack({c: 0.0 for c in res.coordinates} | {"hp14.z": 0.5})
    assert only.gains["toe_deg"] == pytest.approx(0.5 * abs(toe[res.coordinates.index("hp14.z")]))
    assert only.worst["gains"]["toe_deg"][0][0] == "hp14.z" and only.worst["gains"]["toe_deg"][0][2] == 1.0
    with pytest.raises(engine.DesignError, match="hp99.x"):
        res.tolerance_stack({"hp99.x": 1.0})
    with pytest.raises(engine.DesignError, match="hp3.x"):
        res.tolerance_stack({"hp3.x": -1.0})


@pytest.mark.parametrize("mode", ["sideways", ["ground"], None])
def test_a_bad_steering_mode_is_refused_as_the_steering_run_refuses_it(standin_raw, mode):
    with pytest.raises(engine.DesignError, match="steering mode .* is not one of ground, thesis"):
        engine.sensitivity(engine.load_design(standin_raw), steer_mode=mode)


def test_bump_steer_lever_is_the_tie_rod_height():
    """The tie rod's inner point height is the classic bump-steer lever: it tops the toe-gain
    column, and raising hp14 at this geometry moves the toe gain towards toe-in."""
    res = engine.sensitivity(DESIGNS["standin_cevt_left"])
    assert res.top()["gains"]["toe_deg"][0] == "hp14.z"
    assert res.gains["toe_deg"][res.coordinates.index("hp14.z")] > 0


def test_one_derivative_by_name_and_its_bad_names():
    res = engine.sensitivity(DESIGNS["standin_cevt_left"])
    j = res.coordinates.index("hp14.z")
    assert res.derivative("toe_deg", "hp14.z", "gain") == res.gains["toe_deg"][j]
    assert res.derivative("rch_mm", "hp14.z") == res.design["rch_mm"][j]
    for args, word in ((("toe", "hp14.z", "gain"), "'toe'"), (("toe_deg", "hp14.q"), "'hp14.q'"),
                       (("toe_deg", "hp14.z", "curve"), "'curve'")):
        with pytest.raises(engine.DesignError, match=word):
            res.derivative(*args)


def test_to_dict_is_the_documented_json():
    design = DESIGNS["asymmetric_iso_right"]
    res = engine.sensitivity(design)
    obj = json.loads(json.dumps(res.to_dict()))
    n = len(obj["coordinates"])
    assert obj["coordinates"][:3] == ["hp3.x", "hp3.y", "hp3.z"] and n == 9 * 3 + 2
    assert set(obj["design"]) == set(engine.VERTICAL_KEYS) == set(engine.vertical_keys(design))
    assert set(GAIN_KEYS) - {"ir_spring"} | {"anti_dive_pct", "anti_lift_pct"} <= set(obj["gains"])
    assert all(len(v) == n for v in [*obj["design"].values(), *obj["gains"].values()])
    assert obj["units"]["coordinates"]["hp3.x"] == "mm" and obj["units"]["coordinates"]["static_toe_deg"] == "deg"
    assert obj["units"]["design"]["rch_mm"] == "mm" and obj["units"]["gains"]["toe_deg"] == "deg/m"
    assert obj["labels"]["design"]["rch_mm"] == "Roll centre height"
    assert len(obj["top"]["design"]["rch_mm"]) == 5 and len(obj["top"]["design"]["scrub_mm"]) == 5
    # KPI at design is the front-view angle of hp6 -> hp7: only their y and z move it
    assert set(obj["top"]["design"]["kpi_deg"]) == {"hp6.y", "hp6.z", "hp7.y", "hp7.z"}
    assert obj["top"]["design"]["wc_x_mm"] == []     # 0 at design whatever moves
    assert obj["tolerance_stack"]["gains"]["toe_deg"] > 0 and obj["success"] is True


def test_out_of_reach_gains_say_so():
    raw = json.loads(STANDIN_PATH.read_text())
    raw["settings"]["max_time_s"] = 1e-9          # the continuation stops at once
    res = engine.sensitivity(engine.load_design(raw))
    assert not res.success and res.gains == {} and "travel" in res.message
    assert res.design["camber_deg"][res.coordinates.index("static_camber_deg")] == pytest.approx(1.0)


def test_engine_and_sensitivity_do_not_import_scipy_optimize():
    code = ("import sys, engine, addin.cli; engine.sensitivity(engine.load_design(sys.argv[1])); "
            "print('scipy.optimize' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(STANDIN_PATH)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_parameter_jacobian_by_complex_step_is_exact():
    """J_p = dF/dp at a fixed pose (travel +10 mm) by complex step against fourth-order
    (Richardson) central differences of the mechanism's equations on designs built by
    load_design: they agree to the differences' own error; and the complex step does not
    depend on its step (1e-20 .. 1e-40) beyond 1e-12 of the largest entry: no truncation
    error, exact to round-off."""
    design = DESIGNS["asymmetric_iso_right"]
    names = coordinates(design)
    sol = solve_poses([design], travel_hold([design]), "travel", [np.array([10.0])])
    R, t = sol.R, sol.t
    hold = travel_hold([design])
    mech_type = design.mechanism.Mechanism

    def residuals(designs):
        mech = mech_type(designs, hold, "travel")
        n = len(designs)
        return mech.evaluate(np.repeat(R, n, 0), np.repeat(t, n, 0), np.full(n, 10.0))[0]

    def complex_step(h):
        sens.STEP, saved = h, sens.STEP
        try:
            return residuals(sens.complex_step_designs(design, names)).imag / h
        finally:
            sens.STEP = saved

    def central(h):
        plus = residuals([moved_design(design, {n: h}) for n in names])
        minus = residuals([moved_design(design, {n: -h}) for n in names])
        return (plus - minus) / (2 * h)
    exact = complex_step(1e-30)
    fd = (4 * central(1e-3) - central(2e-3)) / 3
    scale = np.abs(exact).max()
    assert np.abs(exact - fd).max() <= 1e-8 * scale
    for h in (1e-20, 1e-40):
        assert np.abs(complex_step(h) - exact).max() <= 1e-12 * scale
    # and the whole table likewise
    res = sens.derivatives(design, names, [-10.0, 10.0])[1]
    sens.STEP = 1e-40
    try:
        again = sens.derivatives(design, names, [-10.0, 10.0])[1]
    finally:
        sens.STEP = 1e-30
    for key, col in res.items():
        assert np.abs(again[key] - col).max() <= 1e-12 * max(np.abs(col).max(), 1e-300), key


@pytest.mark.parametrize("name", ["asymmetric_iso_right", "front_double_wishbone"])
def test_complex_motion_keeps_the_constraints_and_is_the_screw_there(name):
    """complex_motion's first-order motion (one evaluation of the equations per motion):
    the complex poses satisfy the constraints to first order (Im F / h = J_q dq + J_p
    + dF/ds ds/dp = 0, against the size of J_p) for travels and roll travels whose value
    moves with the track, and the screw it gives (its derivative from rows stepped along
    the pose unknowns) is the instant screw solved afresh at those complex poses; the same
    for the rack, whose design pose (rack 0) does not move."""
    design = DESIGNS[name]
    names = coordinates(design)
    moved = sens.complex_step_designs(design, names)
    own = -design.side * sens.roll_travel(design, 1.0)
    travels = np.array([-10.0, 0.0, 10.0, own])
    hold = travel_hold([design])
    sol = solve_poses([design], hold, "travel", [travels])
    s = np.array([np.full(len(names), x, complex) for x in travels])
    s[3] = [-design.side * sens.roll_travel(d, 1.0) for d in moved]       # complex: the track moves
    cases = [("travel", hold, s, sol.R, sol.t, True)]
    if design.steered:
        racks = np.array([0.0, 30.0])
        rack = solve_poses([design], "ground", "rack", [racks])
        cases.append(("rack", "ground", np.repeat(racks[:, None], len(names), 1), rack.R, rack.t, False))
    for swept, held, s, R, t, screws in cases:
        Rc, tc, tau = sens.complex_motion(design, moved, held, swept, s, R, t, screws)
        k, n = s.shape
        mech = design.mechanism.Mechanism(moved, held, swept)
        lanes = np.tile(np.arange(n), k)
        F, _, _ = mech.evaluate(np.repeat(R, n, 0), np.repeat(t, n, 0), s.ravel(), lanes)
        scale = np.abs(F.imag).max()
        Fc, Jc, dFc = mech.evaluate(Rc.reshape(-1, 3, 3), tc.reshape(-1, 3), s.ravel(), lanes)
        assert scale > 0 and np.abs(Fc.imag).max() <= 1e-9 * scale
        fresh = np.linalg.solve(Jc, -dFc[..., None])[..., 0].reshape(k, n, 6)[:len(tau)]
        assert np.abs(tau.real - fresh.real).max() <= 1e-12 * np.abs(fresh.real).max()
        assert np.abs(tau.imag - fresh.imag).max() <= 1e-9 * np.abs(fresh.imag).max(), swept
