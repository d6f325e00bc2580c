"""Mirror symmetry, frame independence, a closed-form planar case, and the stand-in's
sanity check against the thesis's published numbers."""
import math

import numpy as np
import pytest

import engine
from engine.frames import to_iso
from planar import T, closed_form, contact_centre, instant_centre, planar_design


def _mirror_raw(raw):
    return dict(raw, hardpoints={c: [x, -y, z] for c, (x, y, z) in raw["hardpoints"].items()})


def test_mirrored_design_gives_identical_vertical_characteristics(standin_raw):
    left = engine.vertical(engine.load_design(standin_raw))
    right = engine.vertical(engine.load_design(_mirror_raw(standin_raw)))
    for k, v in left.characteristics.items():
        np.testing.assert_allclose(right.characteristics[k], v, rtol=1e-9, atol=1e-9, err_msg=k)
    for k, v in left.gains.items():
        if v is not None:
            assert right.gains[k] == pytest.approx(v, rel=1e-9, abs=1e-9), k
    # mirrored points: y flips, x and z stay
    np.testing.assert_allclose(right.points["hp12"] * [1, -1, 1], left.points["hp12"], atol=1e-9)


@pytest.mark.parametrize("mode", ["ground", "thesis"])
def test_mirrored_design_is_the_same_car_in_steering(standin_raw, mode):
    """Modelling the right wheel instead of the left must not change the car: the same
    steer angles at the same rack travel; the modelled wheel's own angles at -rack."""
    left = engine.steering(engine.load_design(standin_raw), mode)
    right = engine.steering(engine.load_design(_mirror_raw(standin_raw)), mode)
    for k in ("steer_left_deg", "steer_right_deg", "steer_inner_deg", "steer_outer_deg", "ackermann_pct"):
        np.testing.assert_allclose(right.characteristics[k], left.characteristics[k], rtol=1e-9, atol=1e-9,
                                   err_msg=k)
    for k in ("camber_deg", "toe_deg", "kpi_deg", "caster_deg", "arm_angle_deg", "track_mm"):
        np.testing.assert_allclose(right.characteristics[k], left.characteristics[k][::-1], rtol=1e-9,
                                   atol=1e-9, err_msg=k)


def test_input_frame_does_not_change_results(standin_raw):
    iso_raw = dict(standin_raw, frame="iso",
                   hardpoints={c: list(to_iso(v, "cevt")) for c, v in standin_raw["hardpoints"].items()})
    a = engine.vertical(engine.load_design(standin_raw))
    b = engine.vertical(engine.load_design(iso_raw))
    for k, v in a.characteristics.items():
        np.testing.assert_allclose(b.characteristics[k], v, rtol=1e-9, atol=1e-9, err_msg=k)
    np.testing.assert_allclose(b.points["hp9"], a.points["hp9"] * [-1, -1, 1], atol=1e-9)


def test_origin_does_not_change_results(standin_raw):
    """Nothing assumes z = 0 is the ground or x = 0 the axle (y = 0 stays the centre plane)."""
    shifted = dict(standin_raw, hardpoints={c: [x + 1234.5, y, z - 321.0]
                                            for c, (x, y, z) in standin_raw["hardpoints"].items()})
    a = engine.vertical(engine.load_design(standin_raw))
    b = engine.vertical(engine.load_design(shifted))
    for k, v in a.characteristics.items():
        np.testing.assert_allclose(b.characteristics[k], v, rtol=1e-8, atol=1e-8, err_msg=k)


# ---------------------------------------------------------------- closed form
def test_planar_case_matches_closed_form():
    res = engine.vertical(planar_design())
    assert res.stopped is None
    c = res.characteristics
    np.testing.assert_allclose(c["toe_deg"], 0.0, atol=1e-9)        # no bump steer
    np.testing.assert_allclose(c["caster_deg"], 0.0, atol=1e-9)
    np.testing.assert_allclose(c["wc_x_mm"], 0.0, atol=1e-9)
    np.testing.assert_allclose(c["anti_dive_tan"], 0.0, atol=1e-9)  # side-view IC at infinity
    for i, dz in enumerate(res.travel):
        phi, b, wc = closed_form(dz)
        # camber + top outward: a rotation about +X tips the top of the left wheel inward
        assert c["camber_deg"][i] == pytest.approx(-math.degrees(phi), abs=1e-9)
        assert c["track_mm"][i] == pytest.approx(2 * wc[0], abs=1e-8)
        assert c["kpi_deg"][i] == pytest.approx(math.degrees(math.atan2(b[0] - T[0], T[1] - b[1])), abs=1e-9)
        # roll centre by the classic construction: the line from the contact centre
        # through the instant centre, at the centre plane y = 0
        ic = instant_centre(b)
        contact = contact_centre(wc, phi)
        assert c["track_ground_mm"][i] == pytest.approx(2 * contact[0], abs=1e-8)
        z_rc = contact[1] + (0.0 - contact[0]) * (ic[1] - contact[1]) / (ic[0] - contact[0])
        assert c["rch_mm"][i] == pytest.approx(z_rc - contact[1], abs=1e-6)


# ---------------------------------------------------------------- stand-in sanity
def test_standin_lands_near_the_published_numbers(standin_raw):
    """A sanity check against reference/thesis_published.md (not a tolerance to tune to)."""
    d = engine.load_design(standin_raw)
    g = engine.vertical(d).gains
    published = {"camber_deg": -14.50, "toe_deg": -6.68, "track_mm": 86.8, "rch_mm": -2377,
                 "kpi_deg": 26.57, "caster_deg": 11.22, "anti_dive_tan": 0.070}
    for k, v in published.items():
        assert g[k] == pytest.approx(v, rel=0.05), k
    assert g["wc_x_mm"] == pytest.approx(5.69, rel=0.05)   # + forward here; published rearward-positive -5.69
    st = engine.steering(d).characteristics
    assert st["steer_inner_deg"].max() == pytest.approx(39.0, abs=1.0)
    assert st["steer_outer_deg"].max() == pytest.approx(33.0, abs=1.0)
    assert 14.3 < st["kpi_deg"].min() and st["kpi_deg"].max() < 14.8
    assert 5.4 < st["caster_deg"].min() and st["caster_deg"].max() < 5.8
