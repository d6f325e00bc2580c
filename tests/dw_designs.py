"""Double-wishbone designs for the tests: the bundled examples, Project Chrono's public
hardpoint sets (BSD-3, shared/reference/chrono beside the clone) and planar cases.

Chrono CSV names -> role names of the design JSON: LCA_F/LCA_B/LCA_U lower wishbone
front/rear pivot and ball joint, UCA_* the upper wishbone, SPINDLE the wheel centre,
TIEROD_U/TIEROD_C tie rod outer/inner, SPRING_A/SPRING_C and SHOCK_A/SHOCK_C the lower
(on the lower wishbone) and upper (chassis) ends of spring and damper. Chrono's frame is
ISO, metres, z = 0 near wheel-centre height (not ground); left wheel.
"""
import copy
import itertools
import csv
import json
from pathlib import Path

import numpy as np

from engine.mechanisms.double_wishbone import CARRIED_CODES

ROOT = Path(__file__).resolve().parents[1]
CHRONO = ROOT.parent / "shared" / "reference" / "chrono"
FRONT = ROOT / "templates" / "front_double_wishbone.json"
REAR = ROOT / "templates" / "rear_double_wishbone.json"
ROLE = {"LCA_F": "lower_front", "LCA_B": "lower_rear", "LCA_U": "lower_ball", "UCA_F": "upper_front",
        "UCA_B": "upper_rear", "UCA_U": "upper_ball", "TIEROD_C": "tierod_inner", "TIEROD_U": "tierod_outer",
        "SPRING_C": "spring_upper", "SPRING_A": "spring_lower", "SHOCK_C": "damper_upper",
        "SHOCK_A": "damper_lower", "SPINDLE": "wheel_centre"}
#: the links of the mechanism: (knuckle or wishbone end, chassis or rack end)
LINKS = (("hp6", "hp3"), ("hp6", "hp4"), ("hp56", "hp53"), ("hp56", "hp54"), ("hp12", "hp14"))
KNUCKLE = ("hp6", "hp56", "hp9", "hp12", "hp20")
CHASSIS = ("hp3", "hp4", "hp53", "hp54", "hp57", "hp61")
#: the points a carried point keeps its distances to, per body
BODY_POINTS = {"lower_wishbone": ("hp3", "hp4", "hp6"), "upper_wishbone": ("hp53", "hp54", "hp56"),
               "knuckle": KNUCKLE}
SETTINGS = {"bump_mm": 80.0, "rebound_mm": -90.0, "steps": 34, "rack_travel_mm": 50.0,
            "tyre_loaded_radius_mm": 470.0, "wheelbase_mm": 3300.0, "static_camber_deg": 0.0,
            "static_toe_deg": 0.0}


def example(which="front"):
    """The bundled example design JSON (front: Chrono generic; rear: synthetic) as a dict."""
    return json.loads((FRONT if which == "front" else REAR).read_text())


def chrono(name="hmmwv_front", **extra):
    """Design dict (ISO, mm, role names) of a Chrono double-wishbone hardpoint set, or None
    when shared/reference/chrono is not beside the clone."""
    path = CHRONO / f"chrono_{name}_double_wishbone_hardpoints.csv"
    if not path.exists():
        return None
    rows = [line for line in path.read_text().splitlines() if line and not line.startswith("#")]
    hps = {ROLE[r["name"]]: [1000.0 * float(r[k]) for k in "xyz"] for r in csv.DictReader(rows)}
    return {"frame": "iso", "suspension": "double_wishbone", "hardpoints": hps,
            "settings": dict(SETTINGS), **extra}


def planar(upper_length, upper_slope=0.0, lower_slope=0.0, **extra):
    """A planar front-view double wishbone (ISO, left wheel, ground z = 0): both pivot
    axes parallel to X, the tie rod parallel to the lower wishbone in front view and of its
    length (pivot on the lower pivot axis), so every point moves in a plane x = const and
    the knuckle does not steer. Lower wishbone 400 mm long; slopes dz/dy (outboard)."""
    lower_in = np.array([0.0, 300.0, 180.0])
    lower_ball = lower_in + 400.0 * np.array([0.0, 1.0, lower_slope]) / np.hypot(1.0, lower_slope)
    upper_ball = np.array([0.0, 680.0, 480.0])
    upper_in = upper_ball - upper_length * np.array([0.0, 1.0, upper_slope]) / np.hypot(1.0, upper_slope)
    hps = {"lower_front": lower_in + [150, 0, 0], "lower_rear": lower_in - [150, 0, 0], "lower_ball": lower_ball,
           "upper_front": upper_in + [120, 0, 0], "upper_rear": upper_in - [120, 0, 0], "upper_ball": upper_ball,
           "tierod_inner": lower_in - [140, 0, 0], "tierod_outer": lower_ball - [140, 0, 0],
           "wheel_centre": [0.0, 760.0, 320.0],
           "spring_lower": lower_in + 0.7 * (lower_ball - lower_in), "spring_upper": [0.0, 560.0, 560.0],
           "damper_lower": lower_in + 0.75 * (lower_ball - lower_in), "damper_upper": [0.0, 580.0, 600.0]}
    settings = dict(SETTINGS, tyre_loaded_radius_mm=320.0)
    return {"frame": "iso", "suspension": "double_wishbone", "settings": settings,
            "hardpoints": {k: [float(c) for c in v] for k, v in hps.items()}, **extra}


def mirrored(raw):
    """The same design on the other side of the car (y flipped in the input frame)."""
    out = copy.deepcopy(raw)
    out["hardpoints"] = {c: [x, -y, z] for c, (x, y, z) in raw["hardpoints"].items()}
    return out


def dist(p, a, b):
    return np.linalg.norm(np.asarray(p[a], float) - np.asarray(p[b], float), axis=-1)


def check_links(design, pts):
    """Every link, the rigid knuckle and the carried spring/damper ends on their bodies, at
    every step of one wheel's solved points (pts: code -> (n, 3); the lengths are the
    design's, so the mirrored wheel of a roll run is checked the same way)."""
    p0 = design.input_points
    for a, b in list(LINKS) + list(itertools.combinations(KNUCKLE, 2)):
        np.testing.assert_allclose(dist(pts, a, b), dist(p0, a, b), atol=1e-8, err_msg=f"{a}-{b}")
    for code in CARRIED_CODES:
        for other in BODY_POINTS[design.bodies[code]]:
            np.testing.assert_allclose(dist(pts, code, other), dist(p0, code, other), atol=1e-8,
                                       err_msg=f"{code}-{other} on {design.bodies[code]}")


def check_mechanism(design, res):
    """Residual, the links (check_links) and the fixed chassis points of a solved sweep."""
    p0 = design.input_points
    n = len(res.travel)
    assert n > 0 and res.residual_mm.max() <= 1e-9
    check_links(design, res.points)
    for c in CHASSIS:
        np.testing.assert_allclose(res.points[c], np.repeat(np.asarray(p0[c])[None], n, 0), atol=0)


def front_view_ic(pts, i):
    """Instant centre (y, z) of step i by the classic construction: the intersection of the
    lower (hp3 -> hp6) and upper (hp53 -> hp56) wishbone lines in front view."""
    a1, b1 = pts["hp3"][i, 1:], pts["hp6"][i, 1:]
    a2, b2 = pts["hp53"][i, 1:], pts["hp56"][i, 1:]
    M = np.column_stack([b1 - a1, a2 - b2])
    k = np.linalg.solve(M, a2 - a1)
    return a1 + k[0] * (b1 - a1)
