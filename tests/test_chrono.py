"""Comparison with Project Chrono kinematic sweeps (shared/reference/chrono beside the clone).

Data: Chrono::Vehicle's MacPherson strut template (generic and BMW E90 hardpoints, public,
BSD-3) assembled at position level for parallel wheel-centre travel (*_bump.csv, rack 0),
rack travel with the WHEEL CENTRE z held at design (*_steer.csv) and a travel x rack grid
(*_grid.csv).  Chrono's frame is ISO 8855 (X fwd, Y left, Z up), metres, origin on the
chassis mid-plane at the axle (z = 0 is not ground); LEFT points given, right = mirror y;
static camber = toe = 0.  Every Chrono row converged to <= 7e-13 m.

Mapping (CSV -> CEVT codes, ISO mm): LCA_F=hp3, LCA_B=hp4, LCA_U=hp6, SPRING_C=hp7,
SPRING_U=hp44, TIEROD_U=hp12, TIEROD_C=hp14, SPINDLE=hp9.  Chrono's ``rack_link_y`` (m,
+ = rack towards the left wheel, ISO +Y) equals our ``rack_mm / 1000`` for both wheels.
The right wheel (R_ columns) is checked two ways: the mirrored (right-side) design at the
same rack, and the left design at the opposite rack, mirrored.

Compared per row and per wheel: wheel centre, outboard spin axis (Chrono's spindle +Y axis
points left on both sides, so outboard = L_spin on the left and -R_spin on the right),
lower ball joint, strut point on the upright, outer tie-rod point, spring length
|hp7-hp44|, camber (+ top outward) and toe (+ toe-in).  Tyre radius (E90 0.3186 m, generic
0.300 m) only moves the contact point, which Chrono does not report.
Tolerances: positions POS_TOL_MM, angles ANG_TOL_DEG (Chrono converged to 1e-12 m; its CSV
carries 1e-12 m / 1e-9 deg of resolution).
"""
import csv
from pathlib import Path

import numpy as np
import pytest

from engine import global_coordinates as gc

CHRONO = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "chrono"
if not CHRONO.exists():
    pytest.skip("shared/reference/chrono (beside the clone) not present", allow_module_level=True)
RADIUS_MM = {"generic": 300.0, "bmw_e90": 318.6}
CODES = {"LCA_F": "hp3", "LCA_B": "hp4", "LCA_U": "hp6", "SPRING_C": "hp7",
         "SPRING_U": "hp44", "TIEROD_U": "hp12", "TIEROD_C": "hp14", "SPINDLE": "hp9"}
POS_TOL_MM = 1e-6          # 1e-9 m
ANG_TOL_DEG = 1e-6
MIRROR = np.array([1.0, -1.0, 1.0])


def chrono_hardpoints(name, side="left"):
    """ISO mm hardpoints dict (primary codes only) of a Chrono model, either side."""
    rows = [l for l in (CHRONO / f"chrono_{name}_macpherson_hardpoints.csv").read_text()
            .splitlines() if l and not l.startswith("#")]
    pts = {}
    for r in csv.DictReader(rows):
        if r["name"] in CODES:
            p = 1000.0 * np.array([float(r["x"]), float(r["y"]), float(r["z"])])
            pts[CODES[r["name"]]] = p * (MIRROR if side == "right" else 1.0)
    return pts


def chrono_design(name, side="left"):
    """Design dict (DESIGN.md JSON schema, ISO frame, mm) of a Chrono model."""
    return {
        "frame": "iso",
        "hardpoints": {k: [float(c) for c in v] for k, v in chrono_hardpoints(name, side).items()},
        "settings": {"bump_mm": 100.0, "rebound_mm": -100.0, "steps": 40,
                     "rack_travel_mm": 60.0, "tyre_loaded_radius_mm": RADIUS_MM[name],
                     "wheelbase_mm": 2757.17 if name == "bmw_e90" else 2800.0,
                     "static_camber_deg": 0.0, "static_toe_deg": 0.0,
                     "tolerance": 1e-9},
    }


def chrono_rows(name, kind):
    with open(CHRONO / f"{name}_{kind}.csv") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def chrono_state(row, wheel):
    """Chrono quantities of one wheel ("L" or "R") in mm / deg, spin axis outboard."""
    v = lambda q: 1000.0 * np.array([row[f"{wheel}_{q}_{a}"] for a in "xyz"])  # noqa: E731
    spin = np.array([row[f"{wheel}_spin_{a}"] for a in "xyz"]) * (1.0 if wheel == "L" else -1.0)
    return {"hp9": v("wc"), "spin": spin, "hp6": v("lbj"), "hp44": v("strutU"),
            "hp12": v("troU"), "spring": 1000.0 * row[f"{wheel}_spring_len"],
            "camber": row[f"{wheel}_camber_deg"], "toe": row[f"{wheel}_toe_in_deg"]}


def our_state(P, hp7):
    """Same quantities from solved ISO points (dict code -> (3,)), outboard spin from hp20->hp9."""
    a = P["hp9"] - P["hp20"]
    a = a / np.linalg.norm(a)
    side = 1.0 if P["hp9"][1] > 0 else -1.0
    return {"hp9": P["hp9"], "spin": a, "hp6": P["hp6"], "hp44": P["hp44"], "hp12": P["hp12"],
            "spring": np.linalg.norm(hp7 - P["hp44"]),
            "camber": np.degrees(-np.arcsin(a[2])),
            "toe": np.degrees(np.arctan2(a[0], side * a[1]))}


def compare(ours, ref, where):
    """Largest deviation per quantity; asserts the tolerances with a message naming it."""
    worst = {}
    for k in ("hp9", "hp6", "hp44", "hp12"):
        worst[k] = float(np.max(np.abs(np.asarray(ours[k]) - ref[k])))
    worst["spin"] = float(np.max(np.abs(np.asarray(ours["spin"]) - ref["spin"])))
    worst["spring"] = abs(float(ours["spring"]) - ref["spring"])
    worst["camber"] = abs(float(ours["camber"]) - ref["camber"])
    worst["toe"] = abs(float(ours["toe"]) - ref["toe"])
    bad = {k: v for k, v in worst.items()
           if v > (ANG_TOL_DEG if k in ("camber", "toe") else
                   POS_TOL_MM / 100.0 if k == "spin" else POS_TOL_MM)}
    assert not bad, f"{where}: deviations from Chrono {bad}"
    return worst


# ---------------------------------------------------------------- the thesis formulation
# The global-coordinate formulation is itself checked against Chrono where it is regular
# (E90).  The generic model has its ball joint on the strut axis, which makes the thesis's
# equations 2.16-2.18 singular (test_global_coordinates.test_singular_design_is_refused).

@pytest.fixture(scope="module")
def e90_global():
    return {side: gc.GlobalModel(gc.derive_points(chrono_hardpoints("bmw_e90", side), 0.0, 0.0,
                                                  RADIUS_MM["bmw_e90"]))
            for side in ("left", "right")}


def _global_points(sw, i):
    return {c: sw.points[c][i] for c in gc.UNKNOWN_CODES}


@pytest.mark.parametrize("kind", ["bump", "steer", "grid"])
def test_global_formulation_matches_chrono_e90(e90_global, kind):
    rows = chrono_rows("bmw_e90", kind)
    for wheel, side in (("L", "left"), ("R", "right")):
        m = e90_global[side]
        hp7 = m.design["hp7"]
        racks = sorted({round(1000.0 * r["rack_link_y"], 9) for r in rows})
        for rack in racks:
            sel = [r for r in rows if abs(1000.0 * r["rack_link_y"] - rack) < 1e-6]
            dz = np.array([1000.0 * r[f"dz_cmd_{wheel}"] for r in sel])
            if kind == "steer":
                sw = m.rack_sweep(np.array([0.0, rack]) if rack else np.array([0.0]), "wc_z")
                i = len(sw.travel) - 1
                compare(our_state(_global_points(sw, i), hp7), chrono_state(sel[0], wheel),
                        f"global {side} steer rack {rack} mm")
                continue
            sw = m.sweep(np.unique(np.append(dz, 0.0)), "wc_z", rack_mm=rack)
            assert sw.stopped is None
            for r, t in zip(sel, dz):
                i = int(np.argmin(abs(sw.travel - t)))
                assert abs(sw.travel[i] - t) < 1e-9
                compare(our_state(_global_points(sw, i), hp7), chrono_state(r, wheel),
                        f"global {side} {kind} dz {t} mm rack {rack} mm")


def test_chrono_data_is_what_the_readme_says():
    """Guards the mapping: design row = hardpoints; rack_link_y = -rack_cmd; mirror at 0."""
    for name in RADIUS_MM:
        pts = chrono_hardpoints(name)
        for kind in ("bump", "steer", "grid"):
            rows = chrono_rows(name, kind)
            for r in rows:
                assert r["rack_link_y"] == pytest.approx(-r["rack_cmd"], abs=1e-12)
                assert r["max_constraint_violation"] < 1e-11
            r0 = [r for r in rows if r["rack_cmd"] == 0 and r["dz_cmd_L"] == 0][0]
            ref = chrono_state(r0, "L")
            for code in ("hp9", "hp6", "hp44", "hp12"):
                assert np.allclose(ref[code], pts[code], atol=1e-6)
            refR = chrono_state(r0, "R")
            for code in ("hp9", "hp6", "hp44", "hp12"):
                assert np.allclose(refR[code], pts[code] * MIRROR, atol=1e-6)


# ---------------------------------------------------------------- the production engine
import engine  # noqa: E402

ENGINE_TOL = 1e-9          # engine settings tolerance (mm) used for these designs


@pytest.fixture(scope="module", params=[(n, s) for n in RADIUS_MM for s in ("left", "right")],
                ids=lambda p: f"{p[0]}-{p[1]}")
def chrono_case(request):
    name, side = request.param
    return name, side, engine.load_design(chrono_design(name, side))


def _engine_points(design, res):
    """res.points (input frame = ISO here) -> dict code -> (n, 3) mm."""
    assert design.frame == "iso"
    return {c: np.asarray(v, float) for c, v in res.points.items()}


def _check_rows(design, res, rows, wheel, key_of_row, where, mirror_rack=False):
    """Compare each Chrono row with the engine step whose swept value matches."""
    P = _engine_points(design, res)
    hp7 = np.asarray(design.points_iso["hp7"], float)
    values = np.asarray(res.travel, float)
    worst = {}
    for r in rows:
        v = key_of_row(r)
        i = np.flatnonzero(np.abs(values - v) < 1e-9)
        assert i.size == 1, f"{where}: engine has no step at {v} mm (stopped={res.stopped})"
        i = int(i[0])
        mine = our_state({c: P[c][i] for c in P}, hp7)
        if mirror_rack:     # left design solved at -rack, mirrored onto the right wheel
            mine = {k: (np.asarray(x) * MIRROR if k in ("hp9", "hp6", "hp44", "hp12", "spin") else
                        x) for k, x in mine.items()}
        w = compare(mine, chrono_state(r, wheel), f"{where} at {v:+g} mm")
        # the engine's own camber / toe characteristics (ISO signs) against Chrono's
        for k, col in (("camber_deg", "camber_deg"), ("toe_deg", "toe_in_deg")):
            ch_ = res.characteristics.get(k)
            if ch_ is not None:
                dev = abs(float(ch_[i]) - r[f"{wheel}_{col}"])
                assert dev < ANG_TOL_DEG, f"{where} at {v:+g} mm: engine {k} off by {dev:.3e} deg"
                w[k] = dev
        for k, x in w.items():
            worst[k] = max(worst.get(k, 0.0), x)
    return worst


def test_engine_bump_matches_chrono(chrono_case):
    name, side, design = chrono_case
    wheel = "L" if side == "left" else "R"
    rows = chrono_rows(name, "bump")
    res = engine.vertical(design)
    assert res.stopped is None, res.stopped
    assert np.max(res.residual_mm) <= ENGINE_TOL
    _check_rows(design, res, rows, wheel, lambda r: 1000.0 * r[f"dz_cmd_{wheel}"],
                f"{name} {side} bump")


def test_engine_steer_wheel_centre_held_matches_chrono(chrono_case):
    """Chrono holds the wheel-centre z during steering: engine.sweep(hold="wheel_centre")."""
    name, side, design = chrono_case
    wheel = "L" if side == "left" else "R"
    rows = chrono_rows(name, "steer")
    racks = np.unique([1000.0 * r["rack_link_y"] for r in rows])
    res = engine.sweep(design, travel_mm=0.0, rack_mm=racks, hold="wheel_centre")
    assert res.stopped is None, res.stopped
    assert np.max(res.residual_mm) <= ENGINE_TOL
    _check_rows(design, res, rows, wheel, lambda r: 1000.0 * r["rack_link_y"],
                f"{name} {side} steer")


def test_engine_steer_right_wheel_is_mirrored_left_at_opposite_rack():
    for name in RADIUS_MM:
        design = engine.load_design(chrono_design(name, "left"))
        rows = chrono_rows(name, "steer")
        racks = np.unique([-1000.0 * r["rack_link_y"] for r in rows])
        res = engine.sweep(design, travel_mm=0.0, rack_mm=racks, hold="wheel_centre")
        P = _engine_points(design, res)
        hp7 = np.asarray(design.points_iso["hp7"], float)
        for r in rows:
            i = int(np.argmin(np.abs(res.travel + 1000.0 * r["rack_link_y"])))
            assert abs(res.travel[i] + 1000.0 * r["rack_link_y"]) < 1e-9
            Q = {c: P[c][i] * MIRROR for c in P}
            compare(our_state(Q, hp7 * MIRROR), chrono_state(r, "R"),
                    f"{name} right via mirrored left, rack {1000 * r['rack_link_y']:+g} mm")


@pytest.mark.parametrize("order", ["travel_at_fixed_rack", "rack_at_fixed_travel"])
def test_engine_grid_matches_chrono(chrono_case, order):
    name, side, design = chrono_case
    wheel = "L" if side == "left" else "R"
    rows = chrono_rows(name, "grid")
    dzs = np.unique([1000.0 * r[f"dz_cmd_{wheel}"] for r in rows])
    racks = np.unique([1000.0 * r["rack_link_y"] for r in rows])
    if order == "travel_at_fixed_rack":
        for rack in racks:
            sel = [r for r in rows if abs(1000.0 * r["rack_link_y"] - rack) < 1e-9]
            res = engine.sweep(design, travel_mm=dzs, rack_mm=rack, hold="wheel_centre")
            assert res.stopped is None, res.stopped
            _check_rows(design, res, sel, wheel, lambda r: 1000.0 * r[f"dz_cmd_{wheel}"],
                        f"{name} {side} grid rack {rack:+g} mm")
    else:
        for dz in dzs:
            sel = [r for r in rows if abs(1000.0 * r[f"dz_cmd_{wheel}"] - dz) < 1e-9]
            res = engine.sweep(design, travel_mm=dz, rack_mm=racks, hold="wheel_centre")
            assert res.stopped is None, res.stopped
            _check_rows(design, res, sel, wheel, lambda r: 1000.0 * r["rack_link_y"],
                        f"{name} {side} grid dz {dz:+g} mm")


def test_bump_steer_map_matches_chrono_grid(chrono_case):
    """engine.bump_steer_map on Chrono's travel x rack grid: every grid point, every
    position, camber and toe within 1e-6 mm / deg of Chrono's assembly."""
    name, side, design = chrono_case
    wheel = "L" if side == "left" else "R"
    rows = chrono_rows(name, "grid")
    dzs = np.unique([1000.0 * r[f"dz_cmd_{wheel}"] for r in rows])
    racks = np.unique([1000.0 * r["rack_link_y"] for r in rows])
    res = engine.bump_steer_map(design, travel_mm=dzs, rack_mm=racks)
    assert res.success, res.message
    assert np.nanmax(res.residual_mm) <= ENGINE_TOL
    hp7 = np.asarray(design.points_iso["hp7"], float)
    assert len(rows) == res.travel_mm.size * res.rack_mm.size
    for r in rows:
        i = int(np.flatnonzero(np.abs(res.rack_mm - 1000.0 * r["rack_link_y"]) < 1e-9)[0])
        j = int(np.flatnonzero(np.abs(res.travel_mm - 1000.0 * r[f"dz_cmd_{wheel}"]) < 1e-9)[0])
        where = f"{name} {side} map rack {res.rack_mm[i]:+g} travel {res.travel_mm[j]:+g}"
        compare(our_state({c: p[i, j] for c, p in res.points.items()}, hp7), chrono_state(r, wheel), where)
        for key, col in (("camber_deg", "camber_deg"), ("toe_deg", "toe_in_deg")):
            dev = abs(res.characteristics[key][i, j] - r[f"{wheel}_{col}"])
            assert dev < ANG_TOL_DEG, f"{where}: {key} off by {dev:.3e} deg"
