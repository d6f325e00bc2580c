"""Speed of the sensitivity table and of target solving (issue 9).  Prints figures; asserts nothing.

Run from the repository root:  python benchmarks/bench_sensitivity.py  [--quick]

Design: the stand-in vehicle (thesis_standin.json, synthetic) with the strut aligning point
hp36 added on the strut axis, so it has 9 hardpoints = 27 coordinates (+ static camber and
toe = 29 parameters); settings as in the file (51-point vertical sweeps).
1. one vertical sweep (engine.vertical, 51 points, every characteristic and the gains);
2. engine.sensitivity: the whole table, exact - 29 parameters x (16 characteristics at
   design, 12 gains, 14 roll coefficients, 9 steering-package values); ratio to (1), the
   target is <= 3 sweeps; and the vertical part alone (characteristics and gains);
3. the peer: central differences of full sweeps, 2 x 27 perturbed designs (+-0.01 mm on
   each hardpoint coordinate, built by load_design), solved one by one with
   engine.vertical as a script would, and all at once with engine.batch_vertical (the
   engine's vectorised batch, the strongest peer); ratio peer / sensitivity, and the
   largest relative difference between the two gain tables where the derivative is not
   ~0; and the peer of the whole table: each perturbed design's vertical, roll and
   steering runs, one by one;
4. engine.solve_targets for the recovery case of the tests: hp14 z moved by +5 mm, the
   original toe gain and bump-steer curve (travel -60, -30, 30, 60 mm) as targets, hp14.z
   free in +-20 mm; median time, evaluations, the coordinate's error.
Timing: time.perf_counter medians (21 rounds, the sweep and the sensitivity timed in turn
in each round and the ratio taken per round; peer 5; targets 5). BLAS threads default to
1 (see bench_engine.py).
"""
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
import importlib  # noqa: E402

import engine  # noqa: E402
from bench_engine import STANDIN, median_time  # noqa: E402

FD_STEP_MM = 0.01
sens = importlib.import_module("engine.sensitivity")   # the module (engine.sensitivity is the function)
CURVE = [-60.0, -30.0, 30.0, 60.0]


def interleaved(fns, rounds):
    """Each function timed in turn in every round (the machine's load changes slowly):
    (median time of each, median over rounds of each one's time / the first one's)."""
    for fn in fns:
        fn()
    times = []
    for _ in range(rounds):
        row = []
        for fn in fns:
            t0 = time.perf_counter()
            fn()
            row.append(time.perf_counter() - t0)
        times.append(row)
    times = np.array(times)
    return list(np.median(times, axis=0)), list(np.median(times[:, 1:] / times[:, :1], axis=0))


def with_hp36(raw):
    """The stand-in with hp36 on the strut axis, 60 mm above the top mount."""
    p7, p44 = np.array(raw["hardpoints"]["hp7"]), np.array(raw["hardpoints"]["hp44"])
    axis = (p7 - p44) / np.linalg.norm(p7 - p44)
    raw["hardpoints"]["hp36"] = [float(v) for v in p7 + 60.0 * axis]
    return raw


def perturbed(raw, names, h):
    out = []
    for name in names:
        code, axis = name.split(".")
        for sign in (1, -1):
            d = json.loads(json.dumps(raw))
            d["hardpoints"][code]["xyz".index(axis)] += sign * h
            out.append(d)
    return out


def central_differences(results, h):
    plus, minus = results[0::2], results[1::2]
    return {k: np.array([(a.gains[k] - b.gains[k]) / (2 * h) for a, b in zip(plus, minus)])
            for k in engine.results.GAIN_KEYS if k in plus[0].gains}  # the type's own gains


def largest_relative_difference(exact, fd, rows):
    worst = 0.0
    for k, ref in fd.items():
        got = np.asarray(exact[k])[rows]
        big = np.abs(ref) > 1e-4 * np.abs(ref).max()
        worst = max(worst, float(np.max(np.abs(got[big] - ref[big]) / np.abs(ref[big]))))
    return worst


def main(quick=False):
    raw = with_hp36(json.loads(STANDIN.read_text()))
    design = engine.load_design(raw)
    rep = 5 if quick else 21
    res = engine.sensitivity(design)
    names = [c for c in res.coordinates if c.startswith("hp")]
    names_all = res.coordinates
    (t_sweep, t_sens, t_vert_part), (r_sens, r_vert_part) = interleaved(
        [lambda: engine.vertical(design), lambda: engine.sensitivity(design),
         lambda: sens.design_and_gains(design, sens.TravelMotion(design, names_all, sens.GAIN_TRAVELS_MM))], rep)

    def serial():
        return [engine.vertical(engine.load_design(d)) for d in perturbed(raw, names, FD_STEP_MM)]

    def batch():
        return engine.batch_vertical([engine.load_design(d) for d in perturbed(raw, names, FD_STEP_MM)])
    def whole():
        return [(engine.vertical(d), engine.roll(d), engine.steering(d))
                for d in map(engine.load_design, perturbed(raw, names, FD_STEP_MM))]
    t_serial = median_time(serial, 2 if quick else 5)
    t_whole = median_time(whole, 1 if quick else 3)
    t_batch = median_time(batch, 2 if quick else 5)
    rows = [res.coordinates.index(n) for n in names]
    diff = largest_relative_difference(res.gains, central_differences(batch(), FD_STEP_MM), rows)

    moved = json.loads(json.dumps(raw))
    moved["hardpoints"]["hp14"][2] += 5.0
    start = engine.load_design(moved)
    want = engine.vertical(design, travel_mm=CURVE)
    targets = [{"key": "toe_deg", "of": "gain", "value": want.gains["toe_deg"]},
               {"key": "toe_deg", "of": "curve", "travel_mm": CURVE,
                "value": want.characteristics["toe_deg"].tolist()}]
    solve = lambda: engine.solve_targets(start, targets, {"hp14.z": [-20, 20]})  # noqa: E731
    t_solve = median_time(solve, 2 if quick else 5)
    sol = solve()

    n = len(res.coordinates)
    print(f"stand-in + hp36: {len(names)} coordinates + 2 settings = {n} parameters; numpy {np.__version__}; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"one vertical sweep (51 points)                 : median {t_sweep * 1e3:8.2f} ms")
    size = " + ".join(str(len(t)) for t in res.tables.values())
    print(f"engine.sensitivity, whole table ({n} x ({size}))  : median {t_sens * 1e3:8.2f} ms "
          f"= {r_sens:5.2f} vertical sweeps (target <= 3; median of per-round ratios)")
    print(f"  its vertical part (characteristics and gains)  : median {t_vert_part * 1e3:8.2f} ms "
          f"= {r_vert_part:5.2f} vertical sweeps")
    print(f"peer: 2 x {len(names)} perturbed sweeps, one by one  : median {t_serial * 1e3:8.1f} ms "
          f"= {t_serial / t_sens:6.1f}x the sensitivity")
    print(f"peer: 2 x {len(names)} perturbed sweeps, batch_vertical : median {t_batch * 1e3:8.1f} ms "
          f"= {t_batch / t_sens:6.1f}x the sensitivity")
    print(f"peer of the whole table: 2 x {len(names)} x (vertical, roll, steering) : median {t_whole * 1e3:8.1f} ms "
          f"= {t_whole / t_sens:6.1f}x the sensitivity")
    print(f"exact vs central differences (h = {FD_STEP_MM} mm), gains: largest relative difference "
          f"{diff:.1e}")
    print(f"target solve, recovery of hp14 z (+5 mm)       : median {t_solve * 1e3:8.1f} ms, "
          f"{sol.evaluations} evaluations, success {sol.success}, "
          f"hp14.z error {abs(sol.changes['hp14.z'] + 5.0):.1e} mm")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
