"""Double wishbone against physics: every link at every step, the Jacobian, mirror and
frame/origin independence, closed-form planar cases, installation ratios and anti-squat
against finite differences of the solved positions, and its design input."""
import copy
import dataclasses
import itertools
import json
import re
import subprocess
import sys

import numpy as np
import pytest

import engine
from dw_designs import (BODY_POINTS, FRONT, REAR, ROOT, check_mechanism, chrono, dist, example, front_view_ic,
                        mirrored, planar)
from engine.frames import to_iso
from engine.mechanisms import double_wishbone as dw
from engine.mechanisms.base import HOLDS, arm_point, arm_velocity
from engine.rotation import expmap

HMMWV = chrono("hmmwv_front")
GENERIC = chrono("generic")
needs_chrono = pytest.mark.skipif(HMMWV is None, reason="shared/reference/chrono not beside the clone")


DESIGNS = {"front example": lambda: example("front"), "rear example": lambda: example("rear")}
if HMMWV is not None:
    DESIGNS.update({f"hmmwv, damper on {on}": (lambda on=on: chrono("hmmwv_front", damper_on=on, spring_on=on))
                    for on in dw.ON})


@pytest.mark.parametrize("name", DESIGNS)
def test_vertical_sweep_keeps_every_link(name):
    d = engine.load_design(DESIGNS[name]())
    res = engine.vertical(d)
    s = d.settings
    assert res.stopped is None
    np.testing.assert_allclose(res.travel, np.linspace(s.rebound_mm, s.bump_mm, s.steps + 1))
    check_mechanism(d, res)
    np.testing.assert_allclose(res.points["hp9"][:, 2] - d.input_points["hp9"][2], res.travel, atol=1e-9)
    # the toe link / tie rod inner point does not move in a vertical sweep
    np.testing.assert_allclose(res.points["hp14"], np.repeat([d.input_points["hp14"]], len(res.travel), 0))
    assert set(res.characteristics) == set(engine.vertical_keys(d))
    assert "ir_spring" in res.characteristics
    assert ("anti_squat_tan" in res.characteristics) == (d.axle == "rear")


@pytest.mark.parametrize("mode", ["ground", "thesis"])
def test_steering_sweep_keeps_every_link(mode):
    d = engine.load_design(example("front"))
    res = engine.steering(d, mode=mode)
    assert res.stopped is None and len(res.travel) == d.settings.steps + 1
    check_mechanism(d, res)
    hp14 = np.asarray(d.input_points["hp14"])  # ISO input: the rack moves hp14 by +rack in y
    np.testing.assert_allclose(res.points["hp14"] - hp14, np.outer(res.travel, [0, 1, 0]), atol=1e-12)
    if mode == "ground":
        np.testing.assert_allclose(res.points["hp21"][:, 2], d.input_points["hp21"][2], atol=1e-9)
    else:
        np.testing.assert_allclose(res.points["hp6"][:, 2], d.input_points["hp6"][2], atol=1e-9)
    # the rack steers the wheel: + rack (to the left) turns a front wheel with the tie rod
    # behind the axle to the right
    assert res.characteristics["steer_left_deg"][-1] < -10


def test_newton_and_exact_residuals_vanish_at_design():
    """(The analytic Jacobian is checked for every mechanism in test_solver.py.)"""
    d = engine.load_design(example("front"))
    z = np.zeros(1)
    for hold, swept in itertools.product(HOLDS, ["travel", "rack"]):
        mech0 = dw.Mechanism([d], hold, swept)
        assert np.abs(mech0.evaluate(np.eye(3)[None], np.zeros((1, 3)), z)[0]).max() < 1e-12
        assert mech0.residual_mm(np.eye(3)[None], np.zeros((1, 3)), z)[0] < 1e-12


def test_equations_are_complex_step_safe():
    """Derivatives with respect to a design coordinate by the complex step (as the
    sensitivity analysis takes them) equal central differences: the mechanism keeps the
    imaginary part through its constants, equations and Jacobian, and so do the arms.
    (Wheel-centre driver: the base class's "ground" driver is the sensitivity work's.)"""
    d = engine.load_design(example("front"))
    R = expmap(np.array([[0.03, -0.02, 0.04]]))
    t = np.array([[1.0, -2.0, 6.0]])
    s = np.array([5.0])
    h, eps = 1e-30, 1e-5
    for code, axis in (("hp53", 2), ("hp12", 0), ("hp9", 1)):
        def moved(step):
            p = dict(d.points_iso)
            p[code] = p[code] + step * np.eye(3)[axis]
            return dataclasses.replace(d, points_iso=p)
        F_c, J_c, _ = dw.Mechanism([moved(1j * h)], "wheel_centre", "rack").evaluate(R + 0j, t + 0j, s)
        Fp, Jp, _ = dw.Mechanism([moved(eps)], "wheel_centre", "rack").evaluate(R, t, s)
        Fm, Jm, _ = dw.Mechanism([moved(-eps)], "wheel_centre", "rack").evaluate(R, t, s)
        np.testing.assert_allclose(F_c.imag / h, (Fp - Fm) / (2 * eps), rtol=1e-6, atol=1e-8, err_msg=code)
        np.testing.assert_allclose(J_c.imag / h, (Jp - Jm) / (2 * eps), rtol=1e-5, atol=1e-8, err_msg=code)
    p = {c: d.points_iso[c][None] for c in ("hp3", "hp4", "hp6", "hp94")}
    a = (p["hp4"] - p["hp3"]) / np.linalg.norm(p["hp4"] - p["hp3"])
    tangent = np.cross(a, p["hp6"] - p["hp3"])   # the ball joint's direction on its circle
    x = arm_point(p["hp3"] + 0j, p["hp4"] + 0j, p["hp6"] + 0j, p["hp6"] + 1j * h * tangent, p["hp94"] + 0j)
    v = arm_velocity(p["hp3"], p["hp4"], p["hp6"], tangent, p["hp94"])
    # a first-order motion of the ball joint moves the arm's point by the arm's velocity field
    np.testing.assert_allclose(x.real, p["hp94"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(x.imag / h, v, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("which", ["front", "rear"])
def test_mirrored_design_is_the_same_suspension(which):
    raw = example(which)
    left, right = (engine.vertical(engine.load_design(r)) for r in (raw, mirrored(raw)))
    assert engine.load_design(mirrored(raw)).side == -engine.load_design(raw).side
    for k, v in left.characteristics.items():
        np.testing.assert_allclose(right.characteristics[k], v, rtol=1e-9, atol=1e-9, err_msg=k)
    for k, v in left.gains.items():
        assert (right.gains[k] is None) == (v is None), k
        if v is not None:
            assert right.gains[k] == pytest.approx(v, rel=1e-8, abs=1e-8), k
    for code in ("hp56", "hp94", "hp60"):
        np.testing.assert_allclose(right.points[code] * [1, -1, 1], left.points[code], atol=1e-9)


def test_mirrored_front_steers_the_same_car():
    raw = example("front")
    left, right = (engine.steering(engine.load_design(r)) for r in (raw, mirrored(raw)))
    for k in ("steer_left_deg", "steer_right_deg", "steer_inner_deg", "ackermann_pct"):
        np.testing.assert_allclose(right.characteristics[k], left.characteristics[k], atol=1e-9, err_msg=k)
    for k in ("camber_deg", "toe_deg", "kpi_deg", "caster_deg", "arm_angle_deg"):
        np.testing.assert_allclose(right.characteristics[k], left.characteristics[k][::-1], atol=1e-9, err_msg=k)


def test_frame_and_origin_do_not_change_results():
    """The front example (ISO, z = 0 near the wheel centre) given in the CEVT frame with
    its origin moved 1.2 m forward, 0.3 m up: the same characteristics and gains."""
    raw = example("front")
    shift = np.array([1200.0, 0.0, 300.0])  # ISO; y = 0 must stay the centre plane
    moved = copy.deepcopy(raw)
    moved["frame"] = "cevt"
    moved["hardpoints"] = {c: [float(v) for v in to_iso(np.array(p) + shift, "cevt")]
                           for c, p in raw["hardpoints"].items()}
    a, b = (engine.vertical(engine.load_design(r)) for r in (raw, moved))
    for k, v in a.characteristics.items():
        np.testing.assert_allclose(b.characteristics[k], v, rtol=1e-9, atol=1e-8, err_msg=k)
    for k, v in a.gains.items():
        if v is not None:
            assert b.gains[k] == pytest.approx(v, rel=1e-7, abs=1e-7), k
    np.testing.assert_allclose(to_iso(b.points["hp56"], "cevt") - shift, a.points["hp56"], atol=1e-9)


def test_parallel_equal_wishbones_keep_camber():
    """Parallel, equal-length wishbones (a parallelogram in front view): the knuckle only
    translates, so camber (and, with the tie rod parallel to the lower wishbone, toe and
    KPI) stay at their design values over the whole travel."""
    res = engine.vertical(engine.load_design(planar(upper_length=400.0)))
    assert res.stopped is None
    for k in ("camber_deg", "toe_deg", "kpi_deg", "caster_deg"):
        assert np.abs(res.characteristics[k] - res.characteristics[k][0]).max() < 1e-9, k
    # the wheel centre swings on the wishbones' circle: track narrows both ways
    track = res.characteristics["track_mm"]
    i = int(np.flatnonzero(res.travel == 0)[0])
    assert track[0] < track[i] and track[-1] < track[i]


def test_swing_arm_roll_centre_and_camber_gain_by_the_classic_construction():
    """Converging wishbones in a planar front view: the roll centre is where the line from
    the contact centre through the instant centre (wishbone lines' intersection) crosses
    the centre plane, and the camber rate is -1 / (wheel centre - instant centre) in y
    (rad per mm of wheel travel, left wheel)."""
    raw = planar(upper_length=250.0, upper_slope=0.12, lower_slope=-0.06)
    d = engine.load_design(raw)
    res = engine.vertical(d)
    pts = res.points
    assert res.stopped is None
    for i in range(0, len(res.travel), 5):
        ic = front_view_ic(pts, i)
        c = pts["hp21"][i, 1:]
        rc = c[1] + (ic[1] - c[1]) * (0.0 - c[0]) / (ic[0] - c[0])
        # height above the ground, which is at the contact centre's height in every step
        assert res.characteristics["rch_mm"][i] == pytest.approx(rc - c[1], abs=1e-8)
    i = int(np.flatnonzero(res.travel == 0)[0])
    ic = front_view_ic(pts, i)
    assert 100 < res.characteristics["rch_mm"][i] < 200  # the case is not trivial
    h = 1e-3
    fine = engine.vertical(d, travel_mm=[-h, h])
    rate = np.diff(np.radians(fine.characteristics["camber_deg"]))[0] / (2 * h)
    assert rate == pytest.approx(-1.0 / (pts["hp9"][i, 1] - ic[0]), rel=1e-6)


def _rate(design, key_of_points, h=1e-3):
    """Central difference d(value)/d(travel) at design of a function of the solved points."""
    fine = engine.vertical(design, travel_mm=[-h, h])
    v = key_of_points(fine.points)
    return (v[1] - v[0]) / (2 * h)


@pytest.mark.parametrize("on", ["lower", "upper", "knuckle"])
def test_installation_ratios_match_the_solved_spring_and_damper_lengths(on):
    """ir = wheel travel / damper compression, from the instant screw and (on a wishbone)
    the wishbone's rotation; checked against the solved damper length's finite difference."""
    raw = example("front")
    raw["damper_on"] = on
    raw["spring_on"] = "upper" if on == "lower" else "lower"
    d = engine.load_design(raw)
    if on == "upper":  # put the damper's lower end on the upper wishbone for real
        raw["hardpoints"]["hp94"] = [float(v) for v in 0.4 * d.points_iso["hp53"] + 0.6 * d.points_iso["hp56"]]
        d = engine.load_design(raw)
    res = engine.vertical(d, travel_mm=[0.0])
    for key, (lower, upper) in (("ir", ("hp94", "hp57")), ("ir_spring", ("hp60", "hp61"))):
        dlen = _rate(d, lambda p: dist(p, lower, upper))
        assert res.characteristics[key][0] == pytest.approx(-1.0 / dlen, rel=1e-6), key


def test_rear_axle_anti_squat():
    """Rear axle: anti-squat tan is the slope wheel centre -> side-view instant centre,
    + when that is ahead and above, i.e. the wheel centre moves rearward in bump:
    anti_squat_tan = -d(wc_x)/d(travel); % on the rear driving share."""
    raw = example("rear")
    d = engine.load_design(raw)
    res = engine.vertical(d)
    g = res.gains
    slope = _rate(d, lambda p: to_iso(p["hp9"], "cevt")[:, 0])
    assert g["anti_squat_tan"] == pytest.approx(-slope, rel=1e-6)
    assert g["anti_squat_tan"] > 0  # the example is built with anti-squat
    s = d.settings
    assert g["anti_squat_pct"] == pytest.approx(
        g["anti_squat_tan"] * (1 - s.drive_front_fraction) * s.wheelbase_mm / s.cog_height_mm * 100)
    front_axle = {"anti_dive_tan", "anti_lift_tan", "anti_dive_pct", "anti_lift_pct"}
    assert not front_axle & (set(g) | set(res.characteristics))  # front-axle quantities: not a rear axle's
    raw["settings"]["drive_front_fraction"] = 0.4  # all-wheel drive: 60 % on the rear
    assert engine.vertical(engine.load_design(raw)).gains["anti_squat_pct"] == pytest.approx(0.6 * g["anti_squat_pct"])
    front = engine.vertical(engine.load_design(example("front"))).gains
    assert "anti_squat_tan" not in front and front["anti_dive_pct"] is not None


def test_batch_equals_single_designs_and_keeps_each_designs_keys():
    raws = [example("front"), example("rear"), dict(example("front"), damper_on="knuckle")]
    designs = [engine.load_design(r) for r in raws]
    for one, batch in zip(designs, engine.batch_vertical(designs)):
        alone = engine.vertical(one)
        assert set(batch.characteristics) == set(alone.characteristics)
        assert batch.gains.keys() == alone.gains.keys()
        for k, v in alone.characteristics.items():
            np.testing.assert_allclose(batch.characteristics[k], v, rtol=1e-9, atol=1e-9, err_msg=k)


def test_a_batch_refuses_mixed_suspension_types(standin_raw):
    with pytest.raises(engine.DesignError, match="different suspension types"):
        engine.batch_vertical([engine.load_design(standin_raw), engine.load_design(example("front"))])


# --- design input ---------------------------------------------------------------------------

def test_role_names_and_codes_are_the_same_design():
    raw = example("rear")  # given by role names
    coded = copy.deepcopy(raw)
    coded["hardpoints"] = {dw.ALIASES[k]: v for k, v in raw["hardpoints"].items()}
    a, b = (engine.load_design(r) for r in (raw, coded))
    assert a.points_iso.keys() == b.points_iso.keys()
    for c in a.points_iso:
        np.testing.assert_array_equal(a.points_iso[c], b.points_iso[c])
    assert a.bodies == b.bodies and a.axle == "rear" and not a.steered
    assert a.bodies["hp14"] == "chassis" and a.bodies["hp94"] == "knuckle" and a.bodies["hp60"] == "lower_wishbone"
    assert a.fixed_bodies == {c: a.bodies[c] for c in dw.REQUIRED_CODES + ("hp20",)}


def test_macpherson_accepts_its_role_names_too(standin_raw):
    from engine.mechanisms import macpherson
    named = copy.deepcopy(standin_raw)
    codes = {v: k for k, v in macpherson.ALIASES.items()}
    named["hardpoints"] = {codes.get(c, c): v for c, v in standin_raw["hardpoints"].items()}
    assert "top_mount" in named["hardpoints"] and "hp7" not in named["hardpoints"]
    a, b = (engine.vertical(engine.load_design(r)) for r in (standin_raw, named))
    assert a.to_dict() == b.to_dict()


def test_unsteered_design_has_no_rack_travel():
    d = engine.load_design(example("rear"))
    with pytest.raises(engine.DesignError, match="not steered"):
        engine.steering(d)
    with pytest.raises(engine.DesignError, match="not steered"):
        engine.vertical(d, rack_mm=5.0)
    with pytest.raises(engine.DesignError, match="not steered"):
        engine.sweep(d, travel_mm=0.0, rack_mm=np.linspace(-5, 5, 3))


def test_a_point_on_a_wishbone_moves_with_it():
    raw = example("front")
    raw["hardpoints"]["hp70"] = [-100.0, 650.0, 230.0]   # e.g. an anti-roll bar link on the upper wishbone
    raw["hardpoints"]["hp71"] = [50.0, 700.0, -220.0]    # and one on the lower wishbone
    raw["bodies"] = {"hp70": "upper_wishbone", "hp71": "lower_wishbone"}
    d = engine.load_design(raw)
    res = engine.vertical(d)
    for code, body in (("hp70", "upper_wishbone"), ("hp71", "lower_wishbone")):
        for other in BODY_POINTS[body]:
            np.testing.assert_allclose(dist(res.points, code, other), dist(d.input_points, code, other),
                                       atol=1e-8)
        assert np.ptp(res.points[code][:, 2]) > 10  # it really moves


@pytest.mark.parametrize("change,message", [
    (lambda r: r["hardpoints"].pop("hp56"), "hardpoint hp56 (upper ball joint) is missing"),
    (lambda r: r["hardpoints"].update(upper_ball=r["hardpoints"]["hp56"]), "hp56 is given twice"),
    (lambda r: r["hardpoints"].update(hp54=r["hardpoints"]["hp53"]), "coincident upper wishbone pivots"),
    (lambda r: r["hardpoints"].update(hp56=[0.7 * a + 0.3 * b for a, b in zip(r["hardpoints"]["hp53"],
                                                                               r["hardpoints"]["hp54"])]),
     "hp56 lies on the upper wishbone pivot axis"),
    (lambda r: r["hardpoints"].update(hp61=r["hardpoints"]["hp60"]), "zero-length spring"),
    (lambda r: r.update(damper_on="strut"), "damper_on: 'strut' is not one of lower, upper, knuckle"),
    (lambda r: r.update(spring_on=["lower"]), "spring_on: ['lower'] is not one of lower, upper, knuckle"),
    (lambda r: r.update(steered="no"), "steered: 'no' is not true or false"),
    (lambda r: r.update(axle="middle"), "axle: 'middle' is not one of front, rear"),
    (lambda r: r.update(bodies={"hp94": "chassis"}), "hp94: its body is fixed by the mechanism"),
    (lambda r: r.update(bodies={"hp70": "strut"}), "body 'strut' is not one of"),
])
def test_bad_double_wishbone_input_is_named(change, message):
    raw = example("front")
    change(raw)
    with pytest.raises(engine.DesignError, match=re.escape(message)):
        engine.load_design(raw)


def test_macpherson_refuses_double_wishbone_options(standin_raw):
    standin_raw["damper_on"] = "lower"
    with pytest.raises(engine.DesignError, match="damper_on applies to suspension 'double_wishbone'"):
        engine.load_design(standin_raw)


def test_mechanism_module_exposes_codes_and_names_for_the_sheets():
    assert set(dw.REQUIRED_CODES) <= set(dw.HARDPOINT_NAMES)
    assert set(dw.ALIASES.values()) == set(dw.REQUIRED_CODES)
    from engine.mechanisms import macpherson
    shared = {"hp3", "hp4", "hp6", "hp9", "hp12", "hp14"}
    assert shared <= set(macpherson.REQUIRED_CODES) & set(dw.REQUIRED_CODES)
    # the double wishbone's own codes are neither MacPherson codes nor rows of the CEVT example template
    from addin.templateio.template import read_template
    template = {r.code for r in read_template(ROOT / "templates" / "example_template.xlsx").rows}
    own = set(dw.REQUIRED_CODES) - shared
    assert len(template) == 21 and not own & (set(macpherson.HARDPOINT_NAMES) | template)


# --- command line -----------------------------------------------------------------------------

def _suskin(*args):
    return subprocess.run([sys.executable, "-m", "addin.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("analysis", ["vertical", "steering"])
def test_suskin_solve_a_front_double_wishbone(analysis):
    out = _suskin("solve", FRONT, "--analysis", analysis, "--json")
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert obj["analysis"] == analysis and obj["stopped"] is None and max(obj["residual_mm"]) <= 1e-9
    keys = engine.VERTICAL_KEYS + ("ir_spring",) if analysis == "vertical" else engine.STEERING_KEYS
    assert set(keys) <= set(obj["characteristics"])
    assert {"hp53", "hp54", "hp56", "hp57", "hp60", "hp61", "hp94"} <= set(obj["points"])


def test_suskin_solve_refuses_steering_a_toe_link_axle():
    out = _suskin("solve", REAR, "--analysis", "steering", "--json")
    assert out.returncode == 2 and out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "rear_double_wishbone.json" in lines[0] and "not steered" in lines[0]
    ok = _suskin("solve", REAR, "--analysis", "vertical", "--json")
    assert ok.returncode == 0 and "anti_squat_tan" in json.loads(ok.stdout)["characteristics"]


def test_axle_and_steered_are_for_every_type(standin_raw):
    """A MacPherson may be a rear axle too (anti-squat), and unsteered (hp14 on the body)."""
    front = engine.vertical(engine.load_design(standin_raw))
    standin_raw.update(axle="rear", steered=False)
    d = engine.load_design(standin_raw)
    assert d.bodies["hp14"] == "chassis"
    rear = engine.vertical(d)
    np.testing.assert_array_equal(rear.characteristics["camber_deg"], front.characteristics["camber_deg"])
    np.testing.assert_array_equal(rear.characteristics["anti_squat_tan"], -front.characteristics["anti_lift_tan"])
    assert "anti_squat_tan" not in front.characteristics
    with pytest.raises(engine.DesignError, match="not steered"):
        engine.steering(d)
