"""The double wishbone against an independent formulation: global coordinates of the
knuckle points and of the carried spring/damper ends, solved with scipy.

Unknowns (ISO, mm): hp6, hp56, hp12, hp9, hp20 and the lower ends of damper (hp94) and
spring (hp60) - 21 coordinates, no rotation parameters. Equations, all distances:
  5 links           |hp6-hp3|, |hp6-hp4|, |hp56-hp53|, |hp56-hp54|, |hp12-(hp14 + rack y)|
  10 rigid knuckle  the 6 distances among hp6, hp56, hp12, hp9; hp20 to all four (one more
                    than needed: hp20 may lie in the plane of three of them, as in Chrono's
                    HMMWV, where three distances leave it ill-conditioned)
  6-7 carried       hp94 and hp60 each to the points of its body (a wishbone's two pivots
                    and ball joint, or hp6, hp56, hp9, hp12 on the knuckle)
  1 driver          hp9 z = design + travel (vertical), or hp6 z held (steering, "thesis")
each as (|a - b|^2 - L^2) / (2 L), solved by scipy.optimize.least_squares step by step
from the design position (continuation picks the assembly branch, as in a CAD model).
The engine's rigid-knuckle solution must agree in every point, and its installation
ratios with the finite difference of the globally solved damper and spring lengths.
"""
import numpy as np
import pytest
from scipy.optimize import least_squares

import engine
from dw_designs import chrono, example
from engine.frames import to_iso

UNKNOWN = ("hp6", "hp56", "hp12", "hp9", "hp20", "hp94", "hp60")
LINKS = (("hp6", "hp3"), ("hp6", "hp4"), ("hp56", "hp53"), ("hp56", "hp54"), ("hp12", "hp14"))
RIGID = (("hp6", "hp56"), ("hp6", "hp12"), ("hp6", "hp9"), ("hp56", "hp12"), ("hp56", "hp9"),
         ("hp12", "hp9"), ("hp20", "hp6"), ("hp20", "hp56"), ("hp20", "hp9"), ("hp20", "hp12"))
CARRIED_TO = {"lower_wishbone": ("hp3", "hp4", "hp6"), "upper_wishbone": ("hp53", "hp54", "hp56"),
              "knuckle": ("hp6", "hp56", "hp9", "hp12")}
POS_TOL_MM = 1e-7


class GlobalModel:
    """The global-coordinate model of one design (see the module doc)."""

    def __init__(self, design):
        self.p0 = {c: np.array(v, float) for c, v in design.points_iso.items()}
        pairs = list(LINKS) + list(RIGID)
        for code in ("hp94", "hp60"):
            pairs += [(code, other) for other in CARRIED_TO[design.bodies[code]]]
        self.pairs = pairs
        self.length = np.array([np.linalg.norm(self.p0[a] - self.p0[b]) for a, b in pairs])

    def points(self, x, rack):
        p = dict(self.p0)
        p.update({c: x[3 * i:3 * i + 3] for i, c in enumerate(UNKNOWN)})
        p["hp14"] = self.p0["hp14"] + [0.0, rack, 0.0]
        return p

    def residual(self, x, driver, rack):
        p = self.points(x, rack)
        d = np.array([np.sum((p[a] - p[b]) ** 2) for a, b in self.pairs])
        code, z = driver
        return np.r_[(d - self.length ** 2) / (2 * self.length), p[code][2] - z]

    def solve(self, driver_code, driver_z, racks):
        """Positions (dict code -> (n, 3)) along paired driver heights and rack values,
        each step started from the previous one (both lists start at the design)."""
        x = np.concatenate([self.p0[c] for c in UNKNOWN])
        out = []
        for z, rack in zip(driver_z, racks):
            sol = least_squares(self.residual, x, args=((driver_code, z), rack), method="lm",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15)
            assert np.abs(sol.fun).max() < 1e-9
            x = sol.x
            out.append(self.points(x, rack))
        return {c: np.array([p[c] for p in out]) for c in out[0]}


def _outward(values):
    """Indices of values (containing 0) ordered outward from 0: up, then down."""
    order = np.argsort(values)
    zero = int(np.flatnonzero(values[order] == 0)[0])
    return list(order[zero:]), list(order[zero::-1])


def _engine_iso(design, res, code):
    return to_iso(res.points[code], design.frame)


BODIES = {"rear example (damper on knuckle, spring on lower)": ("knuckle", "lower_wishbone"),
          "hmmwv (damper on lower, spring on upper)": ("lower_wishbone", "upper_wishbone")}


def _designs():
    out = {"rear example (damper on knuckle, spring on lower)": example("rear")}
    hmmwv = chrono("hmmwv_front", damper_on="lower", spring_on="upper")
    if hmmwv is not None:
        s = engine.load_design(hmmwv).points_iso
        # the spring's lower end moved onto the upper wishbone, 40 mm below the wishbone's
        # plane (in it, three distances would fix it only to first order)
        hmmwv["hardpoints"]["spring_lower"] = list(0.2 * (s["hp53"] + s["hp54"]) + 0.6 * s["hp56"] - [0, 0, 40])
        out["hmmwv (damper on lower, spring on upper)"] = hmmwv
    return out


@pytest.mark.parametrize("name", list(_designs()))
def test_vertical_sweep_agrees_with_the_global_formulation(name):
    d = engine.load_design(_designs()[name])
    res = engine.vertical(d)
    model = GlobalModel(d)
    z0 = d.points_iso["hp9"][2]
    for branch in _outward(res.travel):
        glob = model.solve("hp9", z0 + res.travel[branch], np.zeros(len(branch)))
        for code in UNKNOWN:
            np.testing.assert_allclose(_engine_iso(d, res, code)[branch], glob[code], atol=POS_TOL_MM,
                                       err_msg=code)
    # installation ratios: wheel travel / compression of the globally solved lengths
    h = 1e-3
    glob = model.solve("hp9", z0 + np.array([0.0, h]), [0.0, 0.0])
    glob_down = model.solve("hp9", z0 + np.array([0.0, -h]), [0.0, 0.0])
    mid = int(np.flatnonzero(res.travel == 0)[0])
    for key, lower, upper in (("ir", "hp94", "hp57"), ("ir_spring", "hp60", "hp61")):
        length = lambda g: np.linalg.norm(g[lower][1] - g[upper][1])  # noqa: E731
        ir = -2 * h / (length(glob) - length(glob_down))
        assert res.characteristics[key][mid] == pytest.approx(ir, rel=1e-6), key
    # each case has its damper and spring on the bodies its name says
    assert (d.bodies["hp94"], d.bodies["hp60"]) == BODIES[name]


def test_steering_sweep_agrees_with_the_global_formulation():
    """Steering, thesis mode (lower ball-joint height held), on the steered front example."""
    d = engine.load_design(example("front"))
    res = engine.steering(d, mode="thesis")
    model = GlobalModel(d)
    z6 = d.points_iso["hp6"][2]
    for branch in _outward(res.travel):
        glob = model.solve("hp6", np.full(len(branch), z6), res.travel[branch])
        for code in UNKNOWN:
            np.testing.assert_allclose(_engine_iso(d, res, code)[branch], glob[code], atol=POS_TOL_MM,
                                       err_msg=code)
