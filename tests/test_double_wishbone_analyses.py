"""The analyses built for any mechanism, on the double wishbone: roll (both wheels), the
bump-steer map, the steering package, travel measured at the contact patch, sensitivity
and target solving - each checked against physics (links, symmetry, a closed-form roll
centre, finite differences) or by recovering a known design."""
import json

import numpy as np
import pytest

import engine
from dw_designs import check_links, check_mechanism, dist, example, front_view_ic, planar


@pytest.mark.parametrize("which", ["front", "rear"])
def test_roll_keeps_both_wheels_linked_and_symmetric(which):
    d = engine.load_design(example(which))
    res = engine.roll(d)
    assert res.stopped is None and res.residual_mm.max() <= 1e-9
    for wheel in ("left", "right"):
        check_links(d, res.points[wheel])
    c = res.characteristics
    flip = slice(None, None, -1)  # roll grid symmetric about 0
    np.testing.assert_allclose(res.roll_deg, -res.roll_deg[flip])
    np.testing.assert_allclose(c["rch_mm"], c["rch_mm"][flip], atol=1e-8)
    np.testing.assert_allclose(c["rc_y_mm"], -c["rc_y_mm"][flip], atol=1e-8)
    np.testing.assert_allclose(c["camber_left_deg"], c["camber_right_deg"][flip], atol=1e-10)
    zero = int(np.flatnonzero(res.roll_deg == 0)[0])
    vertical = engine.vertical(d, travel_mm=[0.0])
    assert c["rch_mm"][zero] == pytest.approx(vertical.characteristics["rch_mm"][0], abs=1e-8)


def test_roll_centre_in_roll_by_the_classic_construction():
    """A planar swing-arm axle rolled: each side's line from its contact centre through
    its instant centre (the wishbone lines' intersection); the roll centre is where they
    meet, its height measured from the line through both contact centres."""
    d = engine.load_design(planar(upper_length=250.0, upper_slope=0.12, lower_slope=-0.06))
    res = engine.roll(d)
    L, R = res.points["left"], res.points["right"]
    for i in range(0, len(res.roll_deg), 4):
        lines = []
        for pts in (L, R):
            c = pts["hp21"][i, 1:]
            lines.append((c, front_view_ic(pts, i) - c))
        (c1, u1), (c2, u2) = lines
        k = np.linalg.solve(np.column_stack([u1, -u2]), c2 - c1)
        rc = c1 + k[0] * u1
        ground = c2[1] + (rc[0] - c2[0]) * (c1[1] - c2[1]) / (c1[0] - c2[0])
        assert res.characteristics["rc_y_mm"][i] == pytest.approx(rc[0], abs=1e-7)
        assert res.characteristics["rch_mm"][i] == pytest.approx(rc[1] - ground, abs=1e-7)
    assert np.ptp(res.characteristics["rc_y_mm"]) > 50  # the roll centre migrates


def test_bump_steer_map_of_a_double_wishbone():
    d = engine.load_design(example("front"))
    m = engine.bump_steer_map(d)
    assert m.stopped is None and np.nanmax(m.residual_mm) <= 1e-9
    vertical = engine.vertical(d)
    row = int(np.flatnonzero(m.rack_mm == 0)[0])
    for key in ("toe_deg", "camber_deg", "caster_deg", "track_mm"):
        np.testing.assert_allclose(m.characteristics[key][row], vertical.characteristics[key], atol=1e-9)
    for r, rack in enumerate(m.rack_mm):
        pts = {c: p[r] for c, p in m.points.items()}
        check_links(d, pts)
        np.testing.assert_allclose(pts["hp14"][:, 1] - d.input_points["hp14"][1], rack, atol=1e-12)
    # more rack, more toe change: the map is not flat along the rack
    assert np.ptp(m.characteristics["toe_deg"][:, 0]) > 5


def test_bump_steer_map_of_a_toe_link_axle_is_one_row():
    raw = example("rear")
    raw["settings"]["rack_travel_mm"] = 40.0
    d = engine.load_design(raw)
    m = engine.bump_steer_map(d)
    assert list(m.rack_mm) == [0.0] and m.stopped is None
    np.testing.assert_allclose(m.characteristics["toe_deg"][0], engine.vertical(d).characteristics["toe_deg"],
                               atol=1e-9)
    with pytest.raises(engine.DesignError, match="not steered"):
        engine.bump_steer_map(d, rack_mm=[0, 20])


def test_steering_package_rack_gain_of_a_double_wishbone():
    """The rack gain at centre (exact, from the tangent) against the central difference of
    the design wheel's steer angle over rack +-h, contact centre held at the ground."""
    d = engine.load_design(example("front"))
    res = engine.steering(d)
    h = 1e-3
    fine = engine.sweep(d, travel_mm=0.0, rack_mm=np.array([-h, h]), hold="ground")
    steer = -fine.characteristics["toe_deg"] * d.side   # left wheel: heading = -toe
    assert res.summary["rack_gain_deg_per_mm"] == pytest.approx((steer[1] - steer[0]) / (2 * h), rel=1e-6)
    assert res.summary["left_lock_inner_deg"] > 15


def test_travel_at_the_contact_patch():
    raw = example("front")
    raw["settings"]["travel_at"] = "contact_patch"
    d = engine.load_design(raw)
    res = engine.vertical(d)
    assert res.stopped is None
    check_mechanism(d, res)
    np.testing.assert_allclose(res.points["hp21"][:, 2] - d.input_points["hp21"][2], res.travel, atol=1e-9)
    h = 1e-3  # installation ratio per mm of contact-centre travel
    fine = engine.vertical(d, travel_mm=[-h, h])
    dlen = np.diff(dist(fine.points, "hp94", "hp57"))[0] / (2 * h)
    assert engine.vertical(d, travel_mm=[0.0]).characteristics["ir"][0] == pytest.approx(-1 / dlen, rel=1e-6)


def test_sensitivity_covers_the_double_wishbones_own_keys():
    """(Every bundled example, the double wishbones too, is checked against central
    differences in test_sensitivity.py.) Here: its tables hold ir_spring and, for the rear
    axle, anti-squat; a toe-link axle has no steering table and that is no failure."""
    front, rear = (engine.sensitivity(engine.load_design(example(w))) for w in ("front", "rear"))
    assert front.success and rear.success, rear.message
    assert "ir_spring" in front.design and "ir_spring" in front.gains and "anti_squat_tan" not in front.gains
    assert {"anti_squat_tan", "anti_squat_pct"} <= set(rear.gains) and "anti_dive_pct" not in rear.gains
    assert front.steering and not rear.steering
    i = rear.coordinates.index
    # anti-squat grows when the lower wishbone's front pivot rises (its side-view line
    # tilts up towards the front; CEVT z is up)
    assert rear.gains["anti_squat_tan"][i("hp3.z")] > 0


def test_target_solve_recovers_a_rear_double_wishbones_upper_pivots():
    """Upper-wishbone pivots off in z; the original anti-squat and roll-centre height as
    targets bring them back, and the proposal loads back as the same kind of design."""
    raw = example("rear")
    want = engine.vertical(engine.load_design(raw))
    moved = json.loads(json.dumps(raw))
    moved["hardpoints"]["upper_front"][2] += 4.0
    moved["hardpoints"]["upper_rear"][2] -= 3.0
    design = engine.load_design(moved)
    targets = [{"key": "anti_squat_pct", "of": "gain", "value": want.gains["anti_squat_pct"]},
               {"key": "rch_mm", "of": "design", "value": float(want.characteristics["rch_mm"][18])}]
    assert want.travel[18] == 0
    res = engine.solve_targets(design, targets, {"hp53.z": [-10, 10], "hp54.z": [-10, 10]})
    assert res.success, res.message
    assert res.changes["hp53.z"] == pytest.approx(-4.0, abs=1e-3)
    assert res.changes["hp54.z"] == pytest.approx(3.0, abs=1e-3)
    back = engine.load_design(res.design.to_dict())
    assert (back.suspension, back.axle, back.steered, back.options) == \
        ("double_wishbone", "rear", False, {"damper_on": "knuckle", "spring_on": "lower"})


@pytest.mark.parametrize("which,target,words", [
    ("standin", {"key": "ir_spring", "of": "design", "value": 1.0}, "front macpherson design has no design 'ir_spring'"),
    ("rear", {"key": "anti_dive_pct", "of": "gain", "value": 10.0}, "rear double_wishbone design has no gain"),
    ("rear", {"key": "anti_dive_tan", "of": "design", "value": 0.1}, "rear double_wishbone design has no design"),
    ("rear", {"key": "anti_lift_tan", "of": "gain", "value": 0.1}, "rear double_wishbone design has no gain"),
    ("front", {"key": "anti_squat_tan", "of": "gain", "value": 0.1}, "front double_wishbone design has no gain"),
])
def test_a_target_the_design_does_not_have_is_named(standin_raw, which, target, words):
    design = engine.load_design(standin_raw if which == "standin" else example(which))
    with pytest.raises(engine.DesignError, match=words):
        engine.solve_targets(design, [target], {"hp12.z": [-5, 5]})


def test_a_rear_axle_has_no_front_axle_anti_keys():
    """A rear axle's results, sensitivity tables and JSON hold anti-squat and none of the
    front axle's anti-dive / anti-lift (review item 15: the engine gave the slopes of a
    front axle's definition for a rear axle, the sheets hid them)."""
    rear = engine.load_design(example("rear"))
    front_axle = {"anti_dive_tan", "anti_lift_tan", "anti_dive_pct", "anti_lift_pct"}
    res = engine.vertical(rear)
    obj = res.to_dict()
    assert not front_axle & (set(obj["characteristics"]) | set(obj["gains"]))
    assert {"anti_squat_tan"} <= set(obj["characteristics"]) and "anti_squat_pct" in obj["gains"]
    sens = engine.sensitivity(rear)
    assert not front_axle & (set(sens.design) | set(sens.gains)) and "anti_squat_tan" in sens.design
    assert set(engine.vertical_keys(rear)) == set(res.characteristics)
