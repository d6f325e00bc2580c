"""Design model: frames, sides, derived points, and every bad input of issue 2 item 7."""
import math

import numpy as np
import pytest

import engine
from engine.characteristics import wheel_angles
from engine.frames import from_iso, to_iso


def test_cevt_iso_round_trip(standin_raw):
    cevt = engine.load_design(standin_raw)
    iso_raw = dict(standin_raw, frame="iso",
                   hardpoints={c: list(to_iso(v, "cevt")) for c, v in standin_raw["hardpoints"].items()})
    iso = engine.load_design(iso_raw)
    for code in cevt.points_iso:
        np.testing.assert_allclose(cevt.points_iso[code], iso.points_iso[code], atol=1e-12)
    xyz = np.array(standin_raw["hardpoints"]["hp7"])
    np.testing.assert_allclose(from_iso(to_iso(xyz, "cevt"), "cevt"), xyz)
    assert cevt.input_points["hp7"] == pytest.approx(tuple(xyz))
    # CEVT: X rearward, Y right -> ISO X forward, Y left; the front-left wheel has ISO y > 0
    assert cevt.side == 1 and cevt.points_iso["hp9"][1] > 0


@pytest.mark.parametrize("mirror", [False, True])
def test_derived_points_reproduce_static_angles(standin_raw, mirror):
    if mirror:
        standin_raw["hardpoints"] = {c: [x, -y, z] for c, (x, y, z) in standin_raw["hardpoints"].items()}
    d = engine.load_design(standin_raw)
    p, s = d.points_iso, d.settings
    axis = (p["hp9"] - p["hp20"]) / np.linalg.norm(p["hp9"] - p["hp20"])
    camber, toe = wheel_angles(d.side, axis[None])
    assert camber[0] == pytest.approx(s.static_camber_deg, abs=1e-12)
    assert toe[0] == pytest.approx(s.static_toe_deg, abs=1e-12)
    assert np.linalg.norm(p["hp9"] - p["hp20"]) == pytest.approx(100.0)
    # hp20 is inboard: closer to the centre plane than the wheel centre
    assert abs(p["hp20"][1]) < abs(p["hp9"][1])
    # hp21: loaded radius from the wheel centre, in the wheel plane, straight below in that plane
    c = p["hp21"] - p["hp9"]
    assert np.linalg.norm(c) == pytest.approx(s.tyre_loaded_radius_mm)
    assert abs(c @ axis) < 1e-9
    assert abs(c[0] / np.linalg.norm(c)) < 1e-9 + abs(math.sin(math.radians(s.static_toe_deg)))
    assert d.side == (-1 if mirror else 1)
    np.testing.assert_allclose(p["hp46"], p["hp44"] + 0.1 * (p["hp7"] - p["hp44"]))


def _expect_error(raw, *words):
    with pytest.raises(engine.DesignError) as err:
        engine.load_design(raw)
    for w in words:
        assert w in str(err.value), str(err.value)


def test_missing_code(standin_raw):
    del standin_raw["hardpoints"]["hp12"]
    _expect_error(standin_raw, "hp12", "missing")


@pytest.mark.parametrize("bad", ["abc", None, float("nan"), float("inf"), True, ""])
def test_bad_coordinate(standin_raw, bad):
    standin_raw["hardpoints"]["hp7"] = [61.7, bad, 865.2]
    if bad is None:
        _expect_error(standin_raw, "hp7", "y")
    else:
        _expect_error(standin_raw, "hp7", "y", "number")


def test_wrong_shape(standin_raw):
    standin_raw["hardpoints"]["hp6"] = [1.0, 2.0]
    _expect_error(standin_raw, "hp6", "[x, y, z]")


def test_coincident_bushes(standin_raw):
    standin_raw["hardpoints"]["hp4"] = list(standin_raw["hardpoints"]["hp3"])
    _expect_error(standin_raw, "hp3", "hp4", "coincid")


@pytest.mark.parametrize("a,b,what", [("hp12", "hp14", "tie rod"), ("hp6", "hp3", "lower arm"),
                                      ("hp44", "hp7", "strut")])
def test_zero_length_links(standin_raw, a, b, what):
    standin_raw["hardpoints"][a] = list(standin_raw["hardpoints"][b])
    _expect_error(standin_raw, "zero-length", what)


def test_strut_axis_misses_top_mount(standin_raw):
    hp = standin_raw["hardpoints"]
    hp7, hp44 = np.array(hp["hp7"]), np.array(hp["hp44"])
    hp["hp36"] = list(hp7 + 0.2 * (hp7 - hp44) + np.array([0.0, 15.0, 0.0]))
    _expect_error(standin_raw, "hp44", "strut axis", "top mount")
    hp["hp36"] = list(hp7 + 0.2 * (hp7 - hp44))
    assert "hp36" in engine.load_design(standin_raw).points_iso


def test_wheel_centre_on_centre_plane(standin_raw):
    standin_raw["hardpoints"]["hp9"][1] = 0.0
    _expect_error(standin_raw, "hp9", "y = 0")


@pytest.mark.parametrize("name,value,words", [
    ("tyre_loaded_radius_mm", 0, ["tyre_loaded_radius_mm", "greater than 0"]),
    ("tyre_loaded_radius_mm", -5, ["tyre_loaded_radius_mm"]),
    ("steps", 0, ["steps", "at least 1"]),
    ("steps", 2.5, ["steps", "whole number"]),
    ("bump_mm", -110, ["bump_mm", "greater than rebound_mm"]),
    ("rack_travel_mm", -1, ["rack_travel_mm", "negative"]),
    ("tolerance", 0, ["tolerance"]),
    ("max_iterations", 0, ["max_iterations"]),
    ("max_time_s", 0, ["max_time_s"]),
    ("wheelbase_mm", "long", ["wheelbase_mm", "not a number"]),
    ("brake_front_fraction", 1.5, ["brake_front_fraction"]),
])
def test_bad_settings(standin_raw, name, value, words):
    standin_raw["settings"][name] = value
    _expect_error(standin_raw, *words)


def test_missing_and_unknown_settings(standin_raw):
    raw = dict(standin_raw, settings=dict(standin_raw["settings"]))
    del raw["settings"]["wheelbase_mm"]
    _expect_error(raw, "wheelbase_mm", "missing")
    standin_raw["settings"]["bump"] = 80
    _expect_error(standin_raw, "unknown setting", "bump")


def test_bad_frame_and_files(standin_raw, tmp_path):
    standin_raw["frame"] = "sae"
    _expect_error(standin_raw, "frame")
    with pytest.raises(engine.DesignError, match="does not exist"):
        engine.load_design(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(engine.DesignError, match="not readable JSON"):
        engine.load_design(bad)


def test_bad_steer_mode(standin_raw):
    with pytest.raises(engine.DesignError, match="steering mode"):
        engine.steering(engine.load_design(standin_raw), mode="sideways")


def test_suspension_type(standin_raw):
    """The type is named in the design; MacPherson is the default; an unknown one is refused."""
    assert engine.load_design(standin_raw).suspension == "macpherson"
    standin_raw["suspension"] = "macpherson"
    assert engine.load_design(standin_raw).mechanism.NAME == "macpherson"
    standin_raw["suspension"] = "trailing_arm"
    with pytest.raises(engine.DesignError, match="suspension 'trailing_arm' is not one of macpherson"):
        engine.load_design(standin_raw)


def test_every_mechanism_module_has_the_whole_contract():
    """What sweeps, characteristics and design.py take from a suspension type's module."""
    from engine.mechanisms import MECHANISMS, base
    roles = {"kingpin_lower", "kingpin_upper", "damper_lower", "damper_upper", "tierod_outer",
             "tierod_inner", "wheel_centre"}
    assert set(MECHANISMS) == {"macpherson", "double_wishbone"}
    for name, module in MECHANISMS.items():
        assert module.NAME == name
        assert set(module.ROLES) in (roles, roles | {"spring_lower", "spring_upper"})
        assert issubclass(module.Mechanism, base.RigidKnuckle)
        assert {"hp9", "hp20", "hp21"} <= set(module.HARDPOINT_NAMES)
        assert set(module.REQUIRED_CODES) <= set(module.HARDPOINT_NAMES)
        assert set(module.ROLES.values()) <= set(module.HARDPOINT_NAMES)
        own = set(module.KNUCKLE_CODES) | set(module.CHASSIS_CODES) | {module.RACK_CODE}
        assert own | set(module.CARRIED_CODES) <= set(module.HARDPOINT_NAMES)
        assert set(module.ALIASES.values()) <= set(module.HARDPOINT_NAMES)
        for body, (front, rear, ball) in module.ARMS.items():
            assert body in module.BODIES and {front, rear} <= set(module.CHASSIS_CODES)
            assert ball in module.KNUCKLE_CODES
        bodies = module.default_bodies(module.options({}))
        assert set(bodies.values()) <= set(module.BODIES) and own <= set(bodies)
        for fn in ("check_geometry", "derive", "move_body_point"):
            assert callable(getattr(module, fn))
