"""The steering package (issue 8 s. 3): turning circle, Ackermann, rack gain, lock values,
and the kingpin offsets at the wheel centre. Closed forms and sign tests."""
import math

import numpy as np
import pytest

import engine
from engine import steering_package as sp
from engine.characteristics import kingpin, kingpin_offsets

L, TRACK = 2730.0, 1560.0


def _ideal_angles(radius):
    """Inner/outer angles (deg) of ideal Ackermann steering about a turn centre on the rear
    axle line, ``radius`` from the vehicle centre line."""
    return (math.degrees(math.atan2(L, radius - TRACK / 2)), math.degrees(math.atan2(L, radius + TRACK / 2)))


def test_ideal_ackermann_geometry_closed_form():
    radii = np.array([5000.0, 8000.0, 20000.0])
    inner, outer = np.array([_ideal_angles(r) for r in radii]).T
    np.testing.assert_allclose(sp.turning_radius_mm(inner, outer, L), radii, rtol=1e-12)
    np.testing.assert_allclose(sp.ideal_outer_deg(inner, TRACK, L), outer, atol=1e-12)
    np.testing.assert_allclose(sp.ackermann_pct(inner, outer, TRACK, L), 100.0, rtol=1e-9)
    np.testing.assert_allclose(sp.ackermann_radius_pct(inner, outer, radii, TRACK, L), 100.0, rtol=1e-9)
    # the outer front wheel's contact centre is at (L, R + t/2) from the turn centre
    np.testing.assert_allclose(sp.kerb_diameter_mm(radii, L, TRACK), 2 * np.hypot(L, radii + TRACK / 2))
    assert sp.kerb_diameter_mm(5000.0, L, TRACK, 205.0) == pytest.approx(2 * math.hypot(L, 5780.0) + 205.0)


def test_parallel_steer_closed_form_and_signs():
    delta = np.array([10.0, 25.0])
    radius = sp.turning_radius_mm(delta, delta, L)
    np.testing.assert_allclose(radius, L / np.tan(np.radians(delta)))     # both wheels' centre at L cot
    np.testing.assert_allclose(sp.ackermann_pct(delta, delta, TRACK, L), 0.0, atol=1e-12)
    np.testing.assert_allclose(sp.ackermann_radius_pct(delta, delta, radius, TRACK, L), 0.0, atol=1e-12)
    # parallel steer: the outer wheel steers more than ideal -> + Ackermann error
    assert np.all(delta - sp.ideal_outer_deg(delta, TRACK, L) > 0)
    # anti-Ackermann (outer steers more than inner) -> negative percentages
    assert sp.ackermann_pct(np.array([20.0]), np.array([22.0]), TRACK, L)[0] < 0


def test_straight_ahead_is_undefined():
    assert np.isnan(sp.turning_radius_mm(np.array([0.0, 5.0]), np.array([0.0, 0.0]), L)).all()
    assert np.isnan(sp.kerb_diameter_mm(sp.turning_radius_mm(np.array([0.0]), np.array([0.0]), L), L, TRACK)).all()
    assert sp.ideal_outer_deg(np.array([0.0]), TRACK, L)[0] == 0.0


def test_steering_ratio():
    assert sp.steering_ratio(-0.2, 50.0) == pytest.approx(360.0 / (50.0 * 0.2))
    assert sp.steering_ratio(0.2, None) is None and sp.steering_ratio(0.0, 50.0) is None


@pytest.fixture(scope="module")
def steered():
    import json
    from conftest import STANDIN_PATH
    raw = json.loads(STANDIN_PATH.read_text())
    raw["settings"].update(tyre_width_mm=225.0, rack_travel_per_rev_mm=52.0)
    design = engine.load_design(raw)
    return design, engine.steering(design)


def test_steering_run_carries_the_package(steered):
    design, res = steered
    c, s = res.characteristics, design.settings
    steered_ = c["steer_outer_deg"] > 1e-3
    ti, to = np.radians(c["steer_inner_deg"][steered_]), np.radians(c["steer_outer_deg"][steered_])
    radius = L * (1 / np.tan(ti) + 1 / np.tan(to)) / 2
    np.testing.assert_allclose(c["turning_radius_mm"][steered_], radius, rtol=1e-12)
    ground_track = 2 * abs(design.points_iso["hp21"][1])
    np.testing.assert_allclose(c["kerb_diameter_mm"][steered_],
                               2 * np.hypot(L, radius + ground_track / 2) + 225.0, rtol=1e-12)
    track = 2 * abs(design.points_iso["hp9"][1])
    ideal_o = np.arctan(1 / (1 / np.tan(ti) + track / L))
    np.testing.assert_allclose(c["ackermann_error_deg"][steered_], np.degrees(to - ideal_o), atol=1e-9)
    i_r, o_r = np.arctan(L / (radius - track / 2)), np.arctan(L / (radius + track / 2))
    np.testing.assert_allclose(c["ackermann_radius_pct"][steered_], (ti - to) / (i_r - o_r) * 100, rtol=1e-9)
    centre = np.flatnonzero(res.travel == 0)
    assert np.isnan(c["turning_radius_mm"][centre]).all() and np.isnan(c["kerb_diameter_mm"][centre]).all()
    assert res.to_dict()["characteristics"]["turning_radius_mm"][int(centre[0])] is None
    # the stand-in is between parallel steer and ideal Ackermann at full lock
    assert 0 < c["ackermann_radius_pct"][0] < 100 and c["ackermann_error_deg"][0] > 0
    for key in engine.STEERING_KEYS:
        assert key in c and key in engine.CHARACTERISTICS


def test_rack_gain_is_the_mean_steer_rate_at_centre(steered):
    """Exact rate from the mechanism's tangent vs a central difference of solved poses;
    + rack (to the left) steers the stand-in right (tie rods behind the wheel centre)."""
    design, res = steered
    gain = res.summary["rack_gain_deg_per_mm"]
    h = 0.01
    sw = engine.sweep(design, travel_mm=0.0, rack_mm=np.array([-h, h]), hold="ground")
    toe = sw.characteristics["toe_deg"]
    # the left wheel's yaw is -toe; the right wheel (mirror at -rack) has the same rate
    assert gain == pytest.approx(-(toe[1] - toe[0]) / (2 * h), rel=1e-6)
    assert gain < 0
    small = np.flatnonzero(res.travel > 0)[0]
    mean = (res.characteristics["steer_left_deg"][small] + res.characteristics["steer_right_deg"][small]) / 2
    assert np.sign(mean) == np.sign(gain)
    assert res.summary["steering_ratio"] == pytest.approx(360.0 / (52.0 * abs(gain)))
    thesis = engine.steering(design, mode="thesis").summary["rack_gain_deg_per_mm"]
    assert thesis == pytest.approx(gain, rel=0.05) and thesis != gain      # another constraint set


def test_lock_values_are_the_full_rack_ends(steered):
    design, res = steered
    summary, c = res.summary, res.characteristics
    assert set(summary) == set(engine.STEERING_SUMMARY)
    T = design.settings.rack_travel_mm
    assert summary["left_lock_rack_mm"] == -T and summary["right_lock_rack_mm"] == T   # rack gain < 0
    for turn, i in (("left", 0), ("right", -1)):
        assert summary[f"{turn}_lock_inner_deg"] == pytest.approx(c["steer_inner_deg"][i])
        assert summary[f"{turn}_lock_outer_deg"] == pytest.approx(c["steer_outer_deg"][i])
        assert summary[f"{turn}_lock_radius_mm"] == pytest.approx(c["turning_radius_mm"][i])
        assert summary[f"{turn}_lock_kerb_diameter_mm"] == pytest.approx(c["kerb_diameter_mm"][i])
    mean_left_lock = (c["steer_left_deg"][0] + c["steer_right_deg"][0]) / 2
    assert mean_left_lock > 0                     # the left lock turns the car left
    # about 39 / 33 deg at full lock on a 2.73 m wheelbase: R 3.8 m, a car's 11 m kerb to kerb
    assert 3500 < summary["left_lock_radius_mm"] < 4000
    assert 10000 < summary["left_lock_kerb_diameter_mm"] < 12000
    assert res.to_dict()["summary"]["steering_ratio"] == pytest.approx(summary["steering_ratio"])


def test_lock_not_reached_is_none(standin_raw):
    standin_raw["settings"]["max_time_s"] = 1e-9
    res = engine.steering(engine.load_design(standin_raw))
    assert not res.success
    assert res.summary["left_lock_inner_deg"] is None and res.summary["right_lock_radius_mm"] is None
    assert res.summary["steering_ratio"] is None


def test_kingpin_offsets_closed_form_signs_left_and_right():
    for side in (1, -1):
        # axis: top inboard (KPI) and rearward (caster); wheel centre outboard of it
        hp6 = np.array([[0.0, side * 700.0, 150.0]])
        hp7 = np.array([[-50.0, side * 600.0, 850.0]])
        wc = np.array([[5.0, side * 780.0, 330.0]])
        ground = np.array([[10.0, side * 790.0, 0.0]])
        out = kingpin_offsets(side, hp6, hp7, wc, ground)
        at_wc = np.array([-50 * 180 / 700, side * (700 - 100 * 180 / 700)])   # axis at z = 330
        assert out["kingpin_offset_wc_mm"][0] == pytest.approx(780 - side * at_wc[1])
        assert out["kingpin_offset_wc_mm"][0] > 0                            # axis inboard of the wheel centre
        assert out["hub_trail_mm"][0] == pytest.approx(at_wc[0] - 5.0)
        assert out["hub_trail_mm"][0] < 0                                    # axis point behind the wheel centre
        _, caster, _, trail = kingpin(side, hp6, hp7, ground)
        # side view: perpendicular distance = castor offset at ground x cos(caster)
        assert out["mechanical_trail_mm"][0] == pytest.approx(trail[0] * math.cos(math.radians(caster[0])))
        # the same with the axis points swapped (direction of the axis does not matter)
        assert kingpin_offsets(side, hp7, hp6, wc, ground)["mechanical_trail_mm"][0] == \
            pytest.approx(out["mechanical_trail_mm"][0])


def test_vertical_run_has_the_new_static_characteristics(standin_raw):
    res = engine.vertical(engine.load_design(standin_raw))
    c = res.characteristics
    for key in ("kingpin_offset_wc_mm", "hub_trail_mm", "mechanical_trail_mm", "track_ground_mm"):
        assert key in engine.VERTICAL_KEYS and np.isfinite(c[key]).all()
    np.testing.assert_allclose(c["mechanical_trail_mm"], c["trail_mm"] * np.cos(np.radians(c["caster_deg"])),
                               rtol=1e-9)
    # the stand-in: positive caster puts the axis ahead of the contact centre at the ground
    assert np.all(c["trail_mm"] > 0) and np.all(c["mechanical_trail_mm"] > 0)
    assert np.all(c["kingpin_offset_wc_mm"] > 0)
    assert engine.CHARACTERISTICS["trail_mm"].label == "Caster offset at ground"


def test_steering_range_arguments_override_the_settings(standin_raw):
    """engine.steering(rack_travel_mm=, steps=) sweeps -T..+T in `steps` intervals without
    rebuilding the design, so the settings' map racks (beyond T) are no obstacle; the
    poses are those of the general sweep, the locks those at +-T; bad ranges are refused
    as the settings are (review item 1)."""
    standin_raw["settings"]["map_rack_mm"] = [-40.0, 0.0, 40.0]
    design = engine.load_design(standin_raw)
    res = engine.steering(design, rack_travel_mm=12.345, steps=1)
    assert res.travel.tolist() == [-12.345, 0.0, 12.345]
    held = engine.sweep(design, rack_mm=np.array([12.345]), hold="ground")
    for key in ("camber_deg", "toe_deg", "kpi_deg"):
        assert res.characteristics[key][2] == pytest.approx(held.characteristics[key][0], abs=1e-9)
    assert {res.summary["left_lock_rack_mm"], res.summary["right_lock_rack_mm"]} == {-12.345, 12.345}
    full = engine.steering(design)
    assert res.summary["rack_gain_deg_per_mm"] == pytest.approx(full.summary["rack_gain_deg_per_mm"], rel=1e-12)
    for kwargs, message in (({"rack_travel_mm": -1.0}, "rack_travel_mm: -1 must not be negative"),
                            ({"rack_travel_mm": 600.0}, "rack_travel_mm: 600 is more than the limit of 500 mm"),
                            ({"steps": 0}, "steps: 0 must be at least 1"),
                            ({"steps": 2.5}, "steps: 2.5 is not a whole number"),
                            ({"rack_travel_mm": "abc"}, "rack_travel_mm: 'abc' is not a number")):
        with pytest.raises(engine.DesignError, match=message):
            engine.steering(design, **kwargs)
