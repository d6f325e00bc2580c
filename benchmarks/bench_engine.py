"""Speed benchmark of the kinematics engine (issue 2).  Prints figures; asserts nothing.

Run from the repository root:  python benchmarks/bench_engine.py  [--quick]

Measured on the thesis stand-in vehicle (shared/reference/thesis_standin.json beside the clone,
synthetic, not CEVT data; settings: rebound -110 .. bump 80 mm in 50 steps, rack +-82.6 mm):
1. median wall time of one vertical sweep (51 points, every characteristic and the gains);
2. median wall time of one steering sweep (41 points, mode "ground");
3. design-sweeps per second of the batch vertical solve for 1000 designs (the stand-in's
   primary hardpoints perturbed by N(0, 2 mm) per coordinate, fixed seed 2);
3a. median wall time of the roll run (both wheels, +-3 deg in 20 steps, gains) and of the
   bump-steer map (5 rack positions x 51 travels), each as a ratio to the vertical sweep
   of item 1 timed in the same run;
4. the same vertical sweep done the thesis's way (ch. 2.7): per-step SLSQP minimisation of
   the squared slack variables subject to the 23 constraint equations, warm-started from the
   previous step (engine/global_coordinates.py), once with SLSQP's own finite-difference
   gradients (as Excel Solver's GRG differences the sheet) and once with exact gradients
   (the stronger peer); the peer solves positions only (no characteristics), so the ratio
   is conservative.  Ratio = peer / engine.
Timing: time.perf_counter, medians over repeated runs (engine 21, batch 5, peer 5 / 3).
BLAS threads default to 1 (OPENBLAS/OMP/MKL_NUM_THREADS, unless set in the environment):
on the shared 2-core machine, threaded BLAS inside scipy's solvers made the peer's times
swing by 10x from run to run; set the variables yourself to measure otherwise.
"""
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
import engine  # noqa: E402
from engine import global_coordinates as gc  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STANDIN = ROOT.parent / "shared" / "reference" / "thesis_standin.json"
if not STANDIN.exists():
    STANDIN = ROOT / "templates" / "thesis_standin.json"
PRIMARY = ("hp3", "hp4", "hp6", "hp7", "hp9", "hp12", "hp14", "hp44")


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


def batch_function():
    for name in ("batch_vertical", "vertical_batch", "batch"):
        if hasattr(engine, name):
            return name, getattr(engine, name)
    raise SystemExit("engine has no batch vertical function (looked for batch_vertical, "
                     "vertical_batch, batch)")


def main(quick=False):
    base = json.loads(STANDIN.read_text())
    design = engine.load_design(base)
    s = design.settings
    rep = 5 if quick else 21

    vres = engine.vertical(design)
    n_v = len(vres.travel)
    t_vert = median_time(lambda: engine.vertical(design), rep)
    steer_design = engine.load_design({**base, "settings": {**base["settings"], "steps": 40}})
    sres = engine.steering(steer_design, mode="ground")
    n_s = len(sres.to_dict()["rack_mm"])
    t_steer = median_time(lambda: engine.steering(steer_design, mode="ground"), rep)

    rres = engine.roll(design)
    t_roll = median_time(lambda: engine.roll(design), rep)
    mres = engine.bump_steer_map(design)
    t_map = median_time(lambda: engine.bump_steer_map(design), rep)

    name, batch = batch_function()
    n_designs = 100 if quick else 1000
    designs = perturbed_designs(base, n_designs)
    t_batch = median_time(lambda: batch(designs), 2 if quick else 5)
    n_stopped = sum(r.stopped is not None for r in batch(designs))

    model = gc.GlobalModel(design.points_iso)
    peer_fd = lambda: model.thesis_vertical(s.rebound_mm, s.bump_mm, s.steps,  # noqa: E731
                                            analytic_gradients=False)
    peer_ex = lambda: model.thesis_vertical(s.rebound_mm, s.bump_mm, s.steps)  # noqa: E731
    t_peer_fd = median_time(peer_fd, 1 if quick else 3)
    t_peer_ex = median_time(peer_ex, 2 if quick else 5)
    # the peer must solve the same positions, or the comparison is meaningless
    pr = peer_ex()
    P = vres.points
    conv = gc.cevt_to_iso if design.frame == "cevt" else np.asarray
    dev = max(float(np.max(np.abs(conv(np.asarray(P[c], float)) - pr.points[c])))
              for c in ("hp6", "hp9", "hp12", "hp44", "hp20") if c in P)

    print(f"stand-in vehicle (synthetic, thesis_standin.json); numpy {np.__version__}; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"vertical sweep, {n_v} points, all characteristics : median {t_vert * 1e3:8.3f} ms "
          f"({rep} runs)")
    print(f"steering sweep, {n_s} points, mode ground          : median {t_steer * 1e3:8.3f} ms "
          f"({rep} runs)")
    print(f"roll run, {len(rres.roll_deg)} steps x 2 wheels, coefficients   : median {t_roll * 1e3:8.3f} ms "
          f"= {t_roll / t_vert:5.2f} x vertical")
    print(f"bump-steer map, {mres.rack_mm.size} racks x {mres.travel_mm.size} travels             : median "
          f"{t_map * 1e3:8.3f} ms = {t_map / t_vert:5.2f} x vertical")
    print(f"batch vertical (engine.{name}), {n_designs} designs  : median {t_batch:8.3f} s  "
          f"= {n_designs / t_batch:8.0f} design-sweeps/s ({n_stopped} stopped early)")
    print(f"thesis peer (SLSQP, finite-difference gradients)  : median {t_peer_fd * 1e3:8.1f} ms "
          f"ratio peer/engine {t_peer_fd / t_vert:8.0f}x")
    print(f"thesis peer (SLSQP, exact gradients)              : median {t_peer_ex * 1e3:8.1f} ms "
          f"ratio peer/engine {t_peer_ex / t_vert:8.0f}x")
    print(f"peer vs engine positions: max |difference| {dev:.2e} mm; "
          f"peer max residual {np.max(pr.residual_mm):.1e} mm")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
