"""Speed benchmark of the kinematics engine (issues 2 and 11).  Prints figures; asserts nothing.

Run from the repository root:  python benchmarks/bench_engine.py  [--quick] [--baseline DIR]

Measured on the thesis stand-in vehicle (shared/reference/thesis_standin.json beside the clone,
synthetic, not CEVT data; settings: rebound -110 .. bump 80 mm in 50 steps, rack +-82.6 mm):
1. median wall time of one vertical sweep (52 points: 51 grid points and travel 0, every
   characteristic and the gains), without and with its JSON (``to_dict()``, what `suskin solve --json` and the workbook
   commands use);
2. the same for one steering sweep (41 points, mode "ground");
3. design-sweeps per second of the batch vertical solve for 1000 designs (the stand-in's
   primary hardpoints perturbed by N(0, 2 mm) per coordinate, fixed seed 2), without and
   with every result's ``to_dict()``;
3a. median wall time of the roll run (both wheels, +-3 deg in 20 steps, gains) and of the
   bump-steer map (5 rack positions x 51 travels), each as a ratio to the vertical sweep
   of item 1 timed in the same run;
4. the same vertical sweep done the thesis's way (ch. 2.7): per-step SLSQP minimisation of
   the squared slack variables subject to the 23 constraint equations, warm-started from the
   previous step (engine/global_coordinates.py), once with SLSQP's own finite-difference
   gradients (as Excel Solver's GRG differences the sheet) and once with exact gradients
   (the stronger peer); the peer solves positions only (no characteristics), so the ratio
   is conservative.  Ratio = peer / engine (vertical sweep with its JSON), each peer call
   timed beside a median of 11 engine sweeps, the median of those rounds' ratios.
--baseline DIR: items 1-3 also for the engine of another checkout DIR (e.g. a `git
   archive` of an older commit), each tree measured in its own fresh process, in turn
   (baseline, this, baseline, this, ...; five rounds, two with --quick): the figures are the
   medians over the rounds, the speed-ups the medians of each round's ratio baseline/this.
Timing: time.perf_counter, medians over repeated runs (engine 21, batch 5, peer 5 / 3).
BLAS threads default to 1 (OPENBLAS/OMP/MKL_NUM_THREADS, unless set in the environment):
on the shared 2-core machine, threaded BLAS inside scipy's solvers made the peer's times
swing by 10x from run to run; set the variables yourself to measure otherwise.
"""
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parents[1]
TREE = Path(os.environ.get("BENCH_ENGINE_TREE", HERE))   # the checkout whose engine is measured
sys.path.insert(0, str(TREE))
import numpy as np  # noqa: E402

import engine  # noqa: E402

STANDIN = HERE.parent / "shared" / "reference" / "thesis_standin.json"
if not STANDIN.exists():
    STANDIN = HERE / "templates" / "thesis_standin.json"
PRIMARY = ("hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp44")
#: the figures --baseline compares (seconds), in print order
COMPARED = ("vertical", "vertical_json", "steering", "steering_json", "batch", "batch_json")


def median_time(fn, repeats):
    fn()                                   # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def perturbed_designs(base, n, sd_mm=2.0, seed=2):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        d = json.loads(json.dumps(base))
        for c in PRIMARY:
            d["hardpoints"][c] = [float(v) for v in np.asarray(d["hardpoints"][c]) +
                                  rng.normal(scale=sd_mm, size=3)]
        out.append(engine.load_design(d))
    return out


def measure(quick=False):
    """Medians (s) of the engine figures (items 1-3a) of the engine imported here."""
    base = json.loads(STANDIN.read_text())
    design = engine.load_design(base)
    rep = 5 if quick else 21
    steer_design = engine.load_design({**base, "settings": {**base["settings"], "steps": 40}})
    designs = perturbed_designs(base, 100 if quick else 1000)
    brep = 2 if quick else 5
    out = {"vertical": median_time(lambda: engine.vertical(design), rep),
           "vertical_json": median_time(lambda: engine.vertical(design).to_dict(), rep),
           "steering": median_time(lambda: engine.steering(steer_design, mode="ground"), rep),
           "steering_json": median_time(lambda: engine.steering(steer_design, mode="ground").to_dict(), rep),
           "batch": median_time(lambda: engine.batch_vertical(designs), brep),
           "batch_json": median_time(lambda: [r.to_dict() for r in engine.batch_vertical(designs)], brep),
           "n_designs": len(designs),
           "n_stopped": sum(r.stopped is not None for r in engine.batch_vertical(designs)),
           "n_vertical": len(engine.vertical(design).travel),
           "n_steering": len(engine.steering(steer_design).travel)}
    if hasattr(engine, "roll"):
        out["roll"] = median_time(lambda: engine.roll(design), rep)
        out["n_roll"] = len(engine.roll(design).roll_deg)
    if hasattr(engine, "bump_steer_map"):
        out["map"] = median_time(lambda: engine.bump_steer_map(design), rep)
        res = engine.bump_steer_map(design)
        out["map_shape"] = [int(res.rack_mm.size), int(res.travel_mm.size)]
    return out


def measure_tree(tree, quick):
    """measure() of the engine in checkout ``tree``, in a fresh process."""
    env = {**os.environ, "BENCH_ENGINE_TREE": str(tree)}
    args = [sys.executable, __file__, "--measure-json"] + (["--quick"] if quick else [])
    done = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def paired_ratio(peer, ours, rounds, calls=11):
    """(median peer time, median of the rounds' ratios peer / ours): each round times one
    peer call and the median of ``calls`` calls of ours right beside it, so the ratio holds
    while the machine's load drifts."""
    peer(), ours()
    tp, ratios = [], []
    for _ in range(rounds):
        t0 = time.perf_counter()
        peer()
        tp.append(time.perf_counter() - t0)
        ratios.append(tp[-1] / median_time(ours, calls))
    return statistics.median(tp), statistics.median(ratios)


def peer_figures(design, quick, vres):
    """The thesis-method peer (finite-difference, exact gradients): its medians and its
    ratios to the vertical sweep with to_dict(), timed in turn; and the largest difference
    of its positions from the engine's (they must solve the same thing)."""
    from engine import global_coordinates as gc   # scipy: only the peer needs it
    s = design.settings
    model = gc.GlobalModel(design.points_iso)
    peer_fd = lambda: model.thesis_vertical(s.rebound_mm, s.bump_mm, s.steps,  # noqa: E731
                                            analytic_gradients=False)
    peer_ex = lambda: model.thesis_vertical(s.rebound_mm, s.bump_mm, s.steps)  # noqa: E731
    ours = lambda: engine.vertical(design).to_dict()  # noqa: E731
    fd = paired_ratio(peer_fd, ours, 2 if quick else 5)
    ex = paired_ratio(peer_ex, ours, 3 if quick else 9)
    pr = peer_ex()
    # the engine's grid is the peer's linspace(rebound, bump, steps + 1) plus travel 0
    on_peer = np.isclose(vres.travel[:, None], np.linspace(s.rebound_mm, s.bump_mm, s.steps + 1)).any(1)
    P = {c: np.asarray(p, float)[on_peer] for c, p in vres.points.items()}
    conv = gc.cevt_to_iso if design.frame == "cevt" else np.asarray
    dev = max(float(np.max(np.abs(conv(P[c]) - pr.points[c])))
              for c in ("hp6", "hp9", "hp12", "hp44", "hp20") if c in P)
    return fd, ex, dev, float(np.max(pr.residual_mm))


def main(quick=False, baseline=None):
    base = json.loads(STANDIN.read_text())
    design = engine.load_design(base)
    if baseline:
        rounds = 2 if quick else 5
        runs = {"baseline": [], "this": []}
        for _ in range(rounds):
            runs["baseline"].append(measure_tree(baseline, quick))
            runs["this"].append(measure_tree(TREE, quick))
        fig = {k: {key: statistics.median(r[key] for r in v) for key in v[0] if isinstance(v[0][key], float)}
               | {key: val for key, val in v[0].items() if not isinstance(val, float)} for k, v in runs.items()}
        f = fig["this"]
    else:
        f = measure(quick)
    fd, ex, dev, peer_res = peer_figures(design, quick, engine.vertical(design))

    print(f"stand-in vehicle (synthetic, thesis_standin.json); numpy {np.__version__}; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"vertical sweep, {f['n_vertical']} points, all characteristics : median "
          f"{f['vertical'] * 1e3:8.3f} ms, with to_dict() {f['vertical_json'] * 1e3:8.3f} ms")
    print(f"steering sweep, {f['n_steering']} points, mode ground          : median "
          f"{f['steering'] * 1e3:8.3f} ms, with to_dict() {f['steering_json'] * 1e3:8.3f} ms")
    if "roll" in f:
        print(f"roll run, {f['n_roll']} steps x 2 wheels, coefficients   : median {f['roll'] * 1e3:8.3f} ms "
              f"= {f['roll'] / f['vertical']:5.2f} x vertical")
    if "map" in f:
        print(f"bump-steer map, {f['map_shape'][0]} racks x {f['map_shape'][1]} travels             : median "
              f"{f['map'] * 1e3:8.3f} ms = {f['map'] / f['vertical']:5.2f} x vertical")
    n = f["n_designs"]
    print(f"batch vertical (engine.batch_vertical), {n} designs  : median {f['batch']:8.3f} s "
          f"= {n / f['batch']:6.0f} design-sweeps/s; with to_dict() {f['batch_json']:8.3f} s "
          f"= {n / f['batch_json']:6.0f}/s ({f['n_stopped']} stopped early)")
    for name, (t, ratio) in (("finite-difference gradients", fd), ("exact gradients", ex)):
        print(f"thesis peer (SLSQP, {name:27s}) : median {t * 1e3:8.1f} ms; ratio peer / vertical "
              f"sweep with to_dict(), timed in turn: {ratio:6.0f}x")
    print(f"peer vs engine positions: max |difference| {dev:.2e} mm; peer max residual {peer_res:.1e} mm")
    if baseline:
        b = fig["baseline"]
        print(f"\nagainst the baseline engine of {baseline} (fresh processes in turn, medians of "
              f"{len(runs['this'])} rounds):")
        for key in COMPARED:
            pairs = statistics.median(x[key] / y[key] for x, y in zip(runs["baseline"], runs["this"]))
            print(f"  {key:14s} baseline {b[key] * 1e3:9.3f} ms   this {f[key] * 1e3:9.3f} ms   "
                  f"speed-up {pairs:5.2f}x (median of the rounds' ratios)")
        print(f"  thesis peer (finite differences) / baseline vertical with to_dict: "
              f"{fd[0] / b['vertical_json']:.0f}x (peer and baseline not timed in turn)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--baseline", type=Path, help="another checkout to compare against")
    parser.add_argument("--measure-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure_json:
        print(json.dumps(measure(args.quick)))
    else:
        main(args.quick, args.baseline)
