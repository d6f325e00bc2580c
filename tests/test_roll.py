"""Roll (opposite wheel travel) of both wheels of the axle, against physics (issue 8 s. 1).

Signs (ISO 8855): + roll = the body's left side up relative to the ground; the left wheel
travels -(T/2) tan(phi) relative to the body, the right one +(T/2) tan(phi).
"""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import engine
from planar import closed_form, contact_centre, instant_centre, line_intersection, planar_design, planar_raw
from test_solver import _check_mechanism

MIRROR = np.array([1.0, -1.0, 1.0])


def _mirror_raw(raw):
    return dict(raw, hardpoints={c: [x, -y, z] for c, (x, y, z) in raw["hardpoints"].items()})


@pytest.fixture(scope="module")
def standin():
    import json
    from conftest import STANDIN_PATH
    raw = json.loads(STANDIN_PATH.read_text())
    return raw, engine.load_design(raw), engine.roll(engine.load_design(raw))


@pytest.mark.parametrize("travel_at", ["wheel_centre", "contact_patch"])
def test_both_wheels_keep_every_constraint_and_travel_as_the_roll_says(standin_raw, travel_at):
    standin_raw["settings"]["travel_at"] = travel_at
    design = engine.load_design(standin_raw)
    res = engine.roll(design)
    assert res.success and res.stopped is None and res.message == "complete"
    assert res.residual_mm.max() <= design.settings.tolerance
    half_track = abs(design.points_iso["hp21"][1])            # T/2 at the contact centres
    np.testing.assert_allclose(res.travel_mm["left"], -half_track * np.tan(np.radians(res.roll_deg)), atol=1e-12)
    np.testing.assert_allclose(res.travel_mm["right"], -res.travel_mm["left"], atol=1e-12)
    held = "hp9" if travel_at == "wheel_centre" else "hp21"
    for side, wheel in zip(("left", "right"), (design, design.mirrored())):
        pts = res.points[side]
        _check_mechanism(wheel, SimpleNamespace(points=pts, residual_mm=res.residual_mm, travel=res.roll_deg))
        # the driver: the held point's height changes by the wheel's travel
        np.testing.assert_allclose(pts[held][:, 2] - wheel.input_points[held][2], res.travel_mm[side], atol=1e-9)
        assert np.all(pts["hp9"][:, 1] * wheel.side * (1 if design.frame == "iso" else -1) > 0)


def test_roll_signs_iso(standin):
    """+ roll: left side of the body up, so the left wheel droops relative to the body,
    the ground line falls to the left in body axes, and both wheels lean to the right."""
    _, design, res = standin
    c = res.characteristics
    pos = res.roll_deg > 0
    assert np.all(res.travel_mm["left"][pos] < 0) and np.all(res.travel_mm["right"][pos] > 0)
    left, right = res.points["left"]["hp21"], res.points["right"]["hp21"]
    assert np.all(left[pos, 2] < right[pos, 2])
    ground = np.degrees(np.arctan2(left[:, 2] - right[:, 2], np.abs(left[:, 1] - right[:, 1])))
    np.testing.assert_allclose(ground, -res.roll_deg, atol=0.05)       # the ground rolls by -phi
    # camber to the ground = camber to the body rotated with the ground line
    np.testing.assert_allclose(c["camber_ground_left_deg"] - c["camber_left_deg"], ground, atol=1e-3)
    np.testing.assert_allclose(c["camber_ground_right_deg"] - c["camber_right_deg"], -ground, atol=1e-3)
    # toe-in of the left wheel steers it right (ISO yaw -), of the right wheel left (+)
    np.testing.assert_allclose(c["steer_mean_deg"], (c["toe_right_deg"] - c["toe_left_deg"]) / 2, atol=1e-9)
    # the left wheel in roll is the vertical sweep's wheel at its rebound travel
    v = engine.vertical(design, travel_mm=res.travel_mm["left"])
    np.testing.assert_allclose(c["camber_left_deg"], v.characteristics["camber_deg"], atol=1e-9)
    np.testing.assert_allclose(c["toe_left_deg"], v.characteristics["toe_deg"], atol=1e-9)
    np.testing.assert_allclose(c["wc_x_left_mm"], v.characteristics["wc_x_mm"], atol=1e-9)


def test_mirror_symmetry_left_at_plus_phi_is_right_at_minus_phi(standin):
    raw, _, res = standin
    c = res.characteristics
    np.testing.assert_allclose(res.roll_deg, -res.roll_deg[::-1], atol=1e-12)
    for key in ("camber", "camber_ground", "toe"):
        np.testing.assert_allclose(c[f"{key}_left_deg"], c[f"{key}_right_deg"][::-1], atol=1e-9, err_msg=key)
    np.testing.assert_allclose(c["wc_x_left_mm"], c["wc_x_right_mm"][::-1], atol=1e-9)
    for key in ("rch_mm", "track_mm", "track_ground_mm"):                 # even in phi
        np.testing.assert_allclose(c[key], c[key][::-1], atol=1e-7, err_msg=key)
    for key in ("rc_y_mm", "steer_mean_deg"):                             # odd in phi
        np.testing.assert_allclose(c[key], -c[key][::-1], atol=1e-7, err_msg=key)
    for code, p in res.points["left"].items():
        np.testing.assert_allclose(p, res.points["right"][code][::-1] * MIRROR, atol=1e-9, err_msg=code)
    # modelling the right wheel instead is the same axle
    other = engine.roll(engine.load_design(_mirror_raw(raw)))
    for key, v in c.items():
        np.testing.assert_allclose(other.characteristics[key], v, atol=1e-7, err_msg=key)


@pytest.mark.parametrize("travel_at", ["wheel_centre", "contact_patch"])
def test_roll_centre_at_zero_roll_is_the_vertical_runs(standin_raw, travel_at):
    standin_raw["settings"]["travel_at"] = travel_at
    design = engine.load_design(standin_raw)
    res = engine.roll(design)
    zero = int(np.flatnonzero(res.roll_deg == 0)[0])
    rch = engine.vertical(design, travel_mm=[0.0]).characteristics["rch_mm"][0]
    assert res.characteristics["rch_mm"][zero] == pytest.approx(rch, abs=1e-9)
    assert res.characteristics["rc_y_mm"][zero] == pytest.approx(0.0, abs=1e-9)
    assert res.characteristics["track_ground_mm"][zero] == pytest.approx(2 * abs(design.points_iso["hp21"][1]))


def test_planar_roll_centre_is_the_classic_construction():
    """Front-view planar axle: each wheel's line from its contact centre through its
    instant centre (lower arm line x normal to the strut at the top mount); the two
    lines meet in the roll centre. Closed form, both wheels, every roll step."""
    res = engine.roll(planar_design(roll_deg=6.0, roll_steps=12))
    assert res.success
    c = res.characteristics
    half_track = contact_centre(*closed_form(0.0)[2:], 0.0)[0]
    for i, phi in enumerate(np.radians(res.roll_deg)):
        dz = half_track * math.tan(phi)
        tilt_l, b_l, wc_l = closed_form(-dz)
        tilt_r, b_r, wc_r = closed_form(dz)
        c_l, ic_l = contact_centre(wc_l, tilt_l), instant_centre(b_l)
        c_r, ic_r = contact_centre(wc_r, tilt_r) * [-1, 1], instant_centre(b_r) * [-1, 1]
        rc = line_intersection(c_l, ic_l - c_l, c_r, ic_r - c_r)
        ground_z = c_r[1] + (rc[0] - c_r[0]) * (c_l[1] - c_r[1]) / (c_l[0] - c_r[0])
        assert c["rc_y_mm"][i] == pytest.approx(rc[0], abs=1e-6)
        assert c["rch_mm"][i] == pytest.approx(rc[1] - ground_z, abs=1e-6)
        g = math.degrees(math.atan2(c_l[1] - c_r[1], c_l[0] - c_r[0]))
        assert c["camber_left_deg"][i] == pytest.approx(-math.degrees(tilt_l), abs=1e-9)
        assert c["camber_ground_left_deg"][i] == pytest.approx(-math.degrees(tilt_l) + g, abs=1e-9)
        assert c["camber_ground_right_deg"][i] == pytest.approx(-math.degrees(tilt_r) - g, abs=1e-9)
        assert c["track_ground_mm"][i] == pytest.approx(c_l[0] - c_r[0], abs=1e-8)
    # a planar axle with the tie rod parallel to the arm does not steer in roll
    np.testing.assert_allclose(c["steer_mean_deg"], 0.0, atol=1e-9)


def test_coefficients_per_degree_are_the_secants_at_one_degree(standin_raw):
    res = engine.roll(engine.load_design(standin_raw), roll_deg=1.0, steps=2)   # steps -1, 0, +1 deg
    np.testing.assert_array_equal(res.roll_deg, [-1.0, 0.0, 1.0])
    c, g = res.characteristics, res.gains
    assert set(g) == set(engine.ROLL_GAIN_UNITS) == set(engine.ROLL_GAINS)
    assert engine.ROLL_GAINS["camber_ground_left_deg"].unit == "deg/deg"
    for key in engine.ROLL_KEYS:
        expected = c[key][2] - c[key][1] if key in ("rch_mm", "track_mm", "track_ground_mm") \
            else (c[key][2] - c[key][0]) / 2
        assert g[key] == pytest.approx(expected, abs=1e-9), key
    assert g["roll_steer_pct"] == pytest.approx(100 * g["steer_mean_deg"])
    # by symmetry the two wheels' roll camber are opposite
    assert g["camber_ground_left_deg"] == pytest.approx(-g["camber_ground_right_deg"])
    # the stand-in: toe-out in bump, toe-in in rebound -> both wheels steer right in + roll:
    # roll understeer for a front axle; and the body-roll camber is partly compensated
    assert g["roll_steer_pct"] < 0
    assert -1.0 < g["camber_ground_left_deg"] < 0


def test_zero_is_always_a_step_and_arguments_override_settings(standin_raw):
    res = engine.roll(engine.load_design(standin_raw), roll_deg=2.0, steps=3)
    np.testing.assert_allclose(res.roll_deg, [-2.0, -2 / 3, 0.0, 2 / 3, 2.0])
    assert np.count_nonzero(res.roll_deg == 0.0) == 1


def test_out_of_reach_stops_with_reason_and_keeps_what_converged():
    raw = planar_raw(roll_deg=15.0, roll_steps=30)
    for code in ("hp3", "hp4", "hp14"):                     # a short lower arm toggles
        raw["hardpoints"][code][1] = 620.0
    res = engine.roll(engine.load_design(raw))
    assert not res.success and "locks" in res.message and "left wheel" in res.message
    assert 0 < res.stopped["roll_deg"] < 15 and res.roll_deg.max() == res.stopped["roll_deg"]
    assert res.residual_mm.max() < 1e-6
    d = res.to_dict()
    assert d["stopped"]["roll_deg"] == res.stopped["roll_deg"] and d["success"] is False


def test_to_dict_carries_the_issue_keys_and_both_wheels(standin):
    _, _, res = standin
    d = res.to_dict()
    assert d["analysis"] == "roll" and d["success"] is True and d["travel_at"] == "wheel_centre"
    n = len(d["roll_deg"])
    assert n == 21 and len(d["travel_left_mm"]) == n and len(d["residual_mm"]) == n
    for key in ("rch_mm", "rc_y_mm", "camber_left_deg", "camber_right_deg", "camber_ground_left_deg",
                "camber_ground_right_deg", "toe_left_deg", "toe_right_deg", "track_mm"):
        assert len(d["characteristics"][key]) == n, key
    for key in list(d["characteristics"]) + list(d["gains"]):
        assert key in engine.CHARACTERISTICS or key in engine.ROLL_GAIN_UNITS, key
    assert set(d["points"]) == {"left", "right"}
    assert len(d["points"]["right"]["hp9"]) == n and len(d["points"]["right"]["hp9"][0]) == 3


@pytest.mark.parametrize("setting,value,words", [
    ("roll_deg", 0, "roll_deg"), ("roll_deg", -2, "roll_deg"), ("roll_deg", 15.5, "roll_deg"),
    ("roll_deg", "lots", "roll_deg"), ("roll_steps", 0, "roll_steps"), ("roll_steps", 2.5, "roll_steps"),
    ("roll_steps", 100000, "roll_steps"), ("travel_at", "hub", "travel_at"),
])
def test_bad_roll_settings_name_the_setting(standin_raw, setting, value, words):
    standin_raw["settings"][setting] = value
    with pytest.raises(engine.DesignError, match=f"setting {words}"):
        engine.load_design(standin_raw)


def test_bad_roll_arguments_name_the_argument(standin_raw):
    design = engine.load_design(standin_raw)
    with pytest.raises(engine.DesignError, match="^roll_deg"):
        engine.roll(design, roll_deg=20)
    with pytest.raises(engine.DesignError, match="^roll_steps"):
        engine.roll(design, steps=0)
