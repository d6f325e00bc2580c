"""Solver accuracy against physics: residuals, rigid distances, Jacobian, stops, batch."""
import itertools

import numpy as np
import pytest

import engine
from dw_designs import example
from engine.mechanisms.base import HOLDS
from engine.rotation import expmap

KNUCKLE = ("hp6", "hp9", "hp12", "hp20", "hp44", "hp46")


def _dist(p, a, b):
    return np.linalg.norm(np.asarray(p[a]) - np.asarray(p[b]), axis=-1)


def _line_distance(point, a, b):
    u = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    r = point - a
    return np.linalg.norm(r - (r * u).sum(1)[:, None] * u, axis=1)


def _check_mechanism(design, res):
    p0 = {c: np.asarray(v) for c, v in design.input_points.items()}
    pts = res.points
    assert res.residual_mm.max() <= 1e-9
    for a, b in itertools.combinations(KNUCKLE, 2):
        np.testing.assert_allclose(_dist(pts, a, b), _dist(p0, a, b), atol=1e-8, err_msg=f"{a}-{b}")
    for a, b in (("hp6", "hp3"), ("hp6", "hp4"), ("hp12", "hp14")):
        np.testing.assert_allclose(_dist(pts, a, b), _dist(p0, a, b), atol=1e-8, err_msg=f"{a}-{b}")
    # the strut axis (hp44 -> hp46, knuckle-fixed) passes through the top mount hp7
    assert _line_distance(pts["hp7"], pts["hp44"], pts["hp46"]).max() < 1e-8
    # chassis points never move
    for c in ("hp3", "hp4", "hp7"):
        np.testing.assert_allclose(pts[c], np.repeat(p0[c][None], len(res.travel), 0))


def test_vertical_sweep_keeps_every_constraint(standin_raw):
    d = engine.load_design(standin_raw)
    res = engine.vertical(d)
    s = d.settings
    assert res.stopped is None
    # the settings' grid (steps intervals from rebound to bump) plus the design position 0
    grid = np.linspace(s.rebound_mm, s.bump_mm, s.steps + 1)
    assert 0.0 not in grid   # -110..80 in 50 steps: 0 is not a grid point of the stand-in
    np.testing.assert_allclose(res.travel, np.sort(np.r_[grid, 0.0]))
    _check_mechanism(d, res)
    # the driver: wheel-centre z = design z + travel
    np.testing.assert_allclose(res.points["hp9"][:, 2] - d.input_points["hp9"][2], res.travel, atol=1e-9)


@pytest.mark.parametrize("mode", ["ground", "thesis"])
def test_steering_sweep_keeps_every_constraint(standin_raw, mode):
    d = engine.load_design(standin_raw)
    res = engine.steering(d, mode=mode)
    assert res.stopped is None and len(res.travel) == d.settings.steps + 1
    _check_mechanism(d, res)
    # rack moves the inner tie-rod point in y only (CEVT frame: y flips sign with ISO)
    hp14 = np.asarray(d.input_points["hp14"])
    np.testing.assert_allclose(res.points["hp14"] - hp14, np.outer(-res.travel, [0, 1, 0]), atol=1e-12)
    if mode == "ground":  # the tyre contact centre stays at ground height
        np.testing.assert_allclose(res.points["hp21"][:, 2], d.input_points["hp21"][2], atol=1e-9)
    else:  # the thesis holds the ball-joint height
        np.testing.assert_allclose(res.points["hp6"][:, 2], d.input_points["hp6"][2], atol=1e-9)


@pytest.mark.parametrize("suspension", ["macpherson", "double_wishbone"])
@pytest.mark.parametrize("hold,swept", list(itertools.product(HOLDS, ["travel", "rack"])))
def test_analytic_jacobian_matches_finite_differences(standin_raw, suspension, hold, swept):
    """Every mechanism's analytic Jacobian (MacPherson: the stand-in; double wishbone: the
    front example) at a pose off the solution, with the other driver off zero too."""
    d = engine.load_design(standin_raw if suspension == "macpherson" else example("front"))
    mech = d.mechanism.Mechanism([d], hold, swept, hold_mm=3.0, rack_mm=-4.0)
    R = expmap(np.array([[0.04, -0.03, 0.05]]))
    t = np.array([[2.0, -1.5, 8.0]])
    s = np.array([7.0])
    F, J, dFds = mech.evaluate(R, t, s)
    eps = 1e-6
    num = np.zeros((6, 6))
    for k in range(6):
        x = np.zeros(6)
        x[k] = eps
        Fp = mech.evaluate(expmap(x[None, :3]) @ R, t + x[None, 3:], s)[0]
        Fm = mech.evaluate(expmap(-x[None, :3]) @ R, t - x[None, 3:], s)[0]
        num[:, k] = (Fp - Fm)[0] / (2 * eps)
    np.testing.assert_allclose(J[0], num, atol=1e-6 * np.abs(num).max())
    ds = (mech.evaluate(R, t, s + eps)[0] - mech.evaluate(R, t, s - eps)[0])[0] / (2 * eps)
    np.testing.assert_allclose(dFds[0], ds, atol=1e-6)


def test_out_of_reach_stops_with_reason_and_keeps_converged_steps(standin_raw):
    standin_raw["settings"].update(bump_mm=600, rebound_mm=-600, steps=120)
    d = engine.load_design(standin_raw)
    res = engine.vertical(d)
    assert res.stopped is not None
    assert "bump" in res.stopped["reason"] and "rebound" in res.stopped["reason"]
    assert 0 < res.stopped["travel_mm"] < 600
    assert res.travel.max() <= res.stopped["travel_mm"] + 1e-9
    assert res.travel.max() > 200 and res.travel.min() < -200   # kept what converged
    assert np.all(np.diff(res.travel) == pytest.approx(10.0))   # contiguous steps
    _check_mechanism(d, res)
    assert res.to_dict()["stopped"] == res.stopped


def test_max_time_stops_the_sweep(standin_raw):
    standin_raw["settings"]["max_time_s"] = 1e-9
    res = engine.vertical(engine.load_design(standin_raw))
    assert res.stopped is not None and "max time" in res.stopped["reason"]


@pytest.mark.parametrize("rebound, bump, steps", [(-110.0, 80.0, 50), (-100.0, 80.0, 45), (-50.0, 70.0, 7)])
def test_vertical_grid_is_the_settings_grid_plus_the_design_position(standin_raw, rebound, bump, steps):
    standin_raw["settings"].update(rebound_mm=rebound, bump_mm=bump, steps=steps)
    res = engine.vertical(engine.load_design(standin_raw))
    grid = np.linspace(rebound, bump, steps + 1)
    on_grid = np.isclose(grid, 0.0, atol=1e-9).any()
    assert len(res.travel) == steps + (1 if on_grid else 2)
    assert np.count_nonzero(res.travel == 0.0) == 1 and np.all(np.diff(res.travel) > 0)
    for t in grid:   # every grid point of the settings is a row
        assert np.isclose(res.travel, t, atol=1e-9).any()
    # at 0 the wheel is at its design position
    i = int(np.flatnonzero(res.travel == 0.0)[0])
    np.testing.assert_allclose(res.points["hp9"][i], engine.load_design(standin_raw).input_points["hp9"],
                               atol=1e-9)


def test_steering_grid_holds_rack_zero_and_stays_symmetric(standin_raw):
    standin_raw["settings"]["steps"] = 7           # odd: 0 is not a grid point
    res = engine.steering(engine.load_design(standin_raw))
    assert len(res.travel) == 9 and res.travel[4] == 0.0
    np.testing.assert_allclose(res.travel, -res.travel[::-1])
    c = res.characteristics
    assert c["steer_left_deg"][4] == pytest.approx(0.0, abs=1e-9)
    assert c["steer_right_deg"][4] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(c["steer_outer_ideal_deg"][[0, -1]], c["steer_outer_ideal_deg"][[-1, 0]])


def test_iteration_limit_forces_subdivision_not_failure(standin_raw):
    # two Newton iterations per attempt are too few for the long first steps: the
    # solver must cut them and still reach every target
    standin_raw["settings"]["max_iterations"] = 2
    d = engine.load_design(standin_raw)
    res = engine.vertical(d)
    assert res.stopped is None and len(res.travel) == d.settings.steps + 2   # + travel 0
    assert res.residual_mm.max() <= d.settings.tolerance


def test_batch_gives_the_same_numbers_as_single_calls(standin_raw):
    rng = np.random.default_rng(7)
    designs = []
    for _ in range(5):
        raw = dict(standin_raw, hardpoints={c: list(np.asarray(v) + rng.normal(0, 4, 3))
                                            for c, v in standin_raw["hardpoints"].items()})
        designs.append(engine.load_design(raw))
    designs.append(designs[0].mirrored())
    batch = engine.batch_vertical(designs)
    for d, b in zip(designs, batch):
        one = engine.vertical(d)
        np.testing.assert_allclose(b.travel, one.travel)
        for k in one.characteristics:
            np.testing.assert_allclose(b.characteristics[k], one.characteristics[k], rtol=1e-9, atol=1e-9)
        for k in one.gains:
            assert b.gains[k] == pytest.approx(one.gains[k], rel=1e-9, abs=1e-9) if one.gains[k] is not None \
                else b.gains[k] is None


def test_general_sweep_grid_point_is_path_independent(standin_raw):
    """Travel then rack, or rack then travel: the mechanism lands in the same pose."""
    d = engine.load_design(standin_raw)
    a = engine.sweep(d, travel_mm=np.array([-40.0, 0.0, 30.0]), rack_mm=25.0)
    b = engine.sweep(d, travel_mm=30.0, rack_mm=np.array([-10.0, 0.0, 25.0]))
    for code in ("hp6", "hp9", "hp12", "hp20", "hp44"):
        np.testing.assert_allclose(a.points[code][2], b.points[code][2], atol=1e-8)
    assert max(a.residual_mm.max(), b.residual_mm.max()) <= 1e-9
    with pytest.raises(engine.DesignError):
        engine.sweep(d, travel_mm=np.array([0.0, 1.0]), rack_mm=np.array([0.0, 1.0]))


def test_coarse_and_fine_steps_land_on_the_same_branch(standin_raw):
    """Perturbed designs swept far enough to lock: 50 steps and 400 steps must agree at
    every common travel (a wrong assembly branch would show up as a jump here)."""
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(8):
        raw = dict(standin_raw, hardpoints={c: list(np.asarray(v) + rng.normal(0, 12, 3))
                                            for c, v in standin_raw["hardpoints"].items()})
        raw["settings"] = dict(standin_raw["settings"], rebound_mm=-250, bump_mm=250, rack_travel_mm=95)
        coarse = engine.load_design(raw)
        fine = engine.load_design(dict(raw, settings=dict(raw["settings"], steps=400)))
        for run in (engine.vertical, lambda d: engine.steering(d, "ground"), lambda d: engine.steering(d, "thesis")):
            a, b = run(coarse), run(fine)
            index = {round(x, 6): j for j, x in enumerate(b.travel)}
            for j, x in enumerate(a.travel):
                k = index.get(round(x, 6))
                assert k is not None, "coarse run reached a travel the fine run did not"
                np.testing.assert_allclose(a.points["hp9"][j], b.points["hp9"][k], atol=1e-6)
                np.testing.assert_allclose(a.points["hp6"][j], b.points["hp6"][k], atol=1e-6)
                checked += 1
    assert checked > 500


def test_vertical_at_chosen_travels_matches_the_sweep(standin_raw):
    d = engine.load_design(standin_raw)
    sweep = engine.vertical(d)
    picks = [sweep.travel[40], sweep.travel[3], sweep.travel[17]]   # any order
    at = engine.vertical(d, travel_mm=picks)
    np.testing.assert_allclose(at.travel, picks)
    for k, v in sweep.characteristics.items():
        np.testing.assert_allclose(at.characteristics[k], v[[40, 3, 17]], rtol=1e-9, atol=1e-9, err_msg=k)
    assert at.gains == pytest.approx(sweep.gains)


def test_vertical_travel_at_contact_patch_holds_the_contact_centre(standin_raw):
    """travel_at = contact_patch: travel is the tyre contact centre's height change (Lotus
    SHARK, ADAMS/Car); the same mechanism, so the same pose at the same wheel-centre height."""
    wc = engine.vertical(engine.load_design(standin_raw))
    standin_raw["settings"]["travel_at"] = "contact_patch"
    d = engine.load_design(standin_raw)
    res = engine.vertical(d)
    assert res.stopped is None and res.to_dict()["travel_at"] == "contact_patch"
    _check_mechanism(d, res)
    np.testing.assert_allclose(res.points["hp21"][:, 2] - d.input_points["hp21"][2], res.travel, atol=1e-9)
    # the contact centre moves less than the wheel centre as camber builds up: not the same steps
    assert not np.allclose(res.points["hp9"][:, 2], wc.points["hp9"][:, 2], atol=1e-3)
    # ... but the same poses: at the wheel-centre heights this run reached, the wheel-centre run agrees
    again = engine.vertical(engine.load_design(dict(standin_raw, settings=dict(standin_raw["settings"],
                                                                                 travel_at="wheel_centre"))),
                            travel_mm=res.points["hp9"][:, 2] - d.input_points["hp9"][2])
    for key in ("camber_deg", "toe_deg", "kpi_deg", "rch_mm"):
        np.testing.assert_allclose(again.characteristics[key], res.characteristics[key], atol=1e-7, err_msg=key)
    with pytest.raises(engine.DesignError, match="travel_at"):
        engine.batch_vertical([d, engine.load_design(dict(standin_raw, settings=dict(standin_raw["settings"],
                                                                                    travel_at="wheel_centre")))])
