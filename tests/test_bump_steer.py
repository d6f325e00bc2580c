"""The bump-steer map (issue 8 s. 2): wheel travel x rack positions. Chrono's grid is
checked in test_chrono.test_bump_steer_map_matches_chrono_grid."""
import json
from types import SimpleNamespace

import numpy as np
import pytest

import engine
from test_solver import _check_mechanism


@pytest.mark.parametrize("travel_at", ["wheel_centre", "contact_patch"])
def test_every_grid_point_keeps_every_constraint(standin_raw, travel_at):
    standin_raw["settings"].update(travel_at=travel_at, steps=10)
    design = engine.load_design(standin_raw)
    s = design.settings
    res = engine.bump_steer_map(design)
    assert res.success and res.travel_at == travel_at
    np.testing.assert_allclose(res.rack_mm, [-82.6, -41.3, 0.0, 41.3, 82.6])
    # the vertical run's grid: steps intervals rebound..bump, and travel 0 (the design)
    grid = np.linspace(s.rebound_mm, s.bump_mm, s.steps + 1)
    np.testing.assert_allclose(res.travel_mm, np.sort(np.r_[grid, 0.0]))
    assert res.residual_mm.shape == (5, 12) and res.residual_mm.max() <= s.tolerance
    held = "hp9" if travel_at == "wheel_centre" else "hp21"
    p0 = design.input_points
    for i, rack in enumerate(res.rack_mm):
        pts = {c: p[i] for c, p in res.points.items()}
        _check_mechanism(design, SimpleNamespace(points=pts, residual_mm=res.residual_mm[i], travel=res.travel_mm))
        # the held point's height is the travel at every rack position (CEVT: y flips)
        np.testing.assert_allclose(pts[held][:, 2] - p0[held][2], res.travel_mm, atol=1e-9)
        np.testing.assert_allclose(pts["hp14"] - p0["hp14"], np.tile([0.0, -rack, 0.0], (len(res.travel_mm), 1)), atol=1e-12)


def test_centre_row_is_the_vertical_run_and_racks_steer_the_wheel(standin_raw):
    design = engine.load_design(standin_raw)
    res = engine.bump_steer_map(design, rack_mm=[-40.0, 0.0, 40.0])
    v = engine.vertical(design)
    for key in engine.MAP_KEYS:
        np.testing.assert_allclose(res.characteristics[key][1], v.characteristics[key], atol=1e-9, err_msg=key)
    # + rack (towards the left) pushes the left knuckle's rear steering arm (hp12 behind the
    # wheel centre) outboard: toe-in of the left wheel, toe-out at - rack
    assert np.all(res.characteristics["toe_deg"][2] > res.characteristics["toe_deg"][1])
    assert np.all(res.characteristics["toe_deg"][0] < res.characteristics["toe_deg"][1])


def test_to_dict_is_rack_by_travel(standin_raw):
    standin_raw["settings"]["steps"] = 4
    res = engine.bump_steer_map(engine.load_design(standin_raw), rack_mm="-20, 0, 20")
    d = json.loads(json.dumps(res.to_dict()))
    assert d["analysis"] == "map" and d["success"] is True and d["stopped"] is None
    assert d["rack_mm"] == [-20.0, 0.0, 20.0] and len(d["travel_mm"]) == 6   # 4 steps + 1, and 0
    assert set(d["characteristics"]) == set(engine.MAP_KEYS)
    for key, grid in d["characteristics"].items():
        assert len(grid) == 3 and all(len(row) == 6 for row in grid), key
        assert grid[1][2] == pytest.approx(float(res.characteristics[key][1, 2])), key
    assert len(d["points"]["hp9"]) == 3 and len(d["points"]["hp9"][0]) == 6 and len(d["points"]["hp9"][0][0]) == 3
    assert len(d["residual_mm"]) == 3


def test_unreachable_rack_position_stops_and_leaves_its_row_empty(standin_raw):
    standin_raw["settings"].update(rack_travel_mm=400.0, map_rack_mm=[0, 40, 300], steps=4)
    res = engine.bump_steer_map(engine.load_design(standin_raw))
    assert not res.success and res.stopped["rack_mm"] == 300.0
    assert "rack 300 mm" in res.message and "does not reach" in res.message
    assert np.isnan(res.characteristics["toe_deg"][2]).all()
    assert np.isfinite(res.characteristics["toe_deg"][:2]).all()
    d = res.to_dict()
    assert d["characteristics"]["toe_deg"][2] == [None] * 6 and d["points"]["hp9"][2][0] == [None] * 3
    json.dumps(d)


@pytest.mark.parametrize("value,words", [
    ([], "setting map_rack_mm is empty"), ("", "setting map_rack_mm is empty"),
    ([0, 90], "setting map_rack_mm: 90 mm is beyond the rack travel"),
    ([-82.7], "beyond the rack travel"), ([10, 10], "appears twice"), (["x"], "setting map_rack_mm: 'x'"),
    (list(range(30)), "at most"),
])
def test_bad_map_rack_setting_names_it(standin_raw, value, words):
    standin_raw["settings"]["map_rack_mm"] = value
    with pytest.raises(engine.DesignError, match=words):
        engine.load_design(standin_raw)


def test_bad_map_arguments_name_them(standin_raw):
    design = engine.load_design(standin_raw)
    with pytest.raises(engine.DesignError, match="^rack_mm: 100 mm is beyond"):
        engine.bump_steer_map(design, rack_mm=[0, 100])
    with pytest.raises(engine.DesignError, match="^rack_mm is empty"):
        engine.bump_steer_map(design, rack_mm=[])
    with pytest.raises(engine.DesignError, match="^travel_mm"):
        engine.bump_steer_map(design, travel_mm=[])
    with pytest.raises(engine.DesignError, match="^travel_mm"):
        engine.bump_steer_map(design, travel_mm=[0, float("nan")])
