"""Speed of the double wishbone against the MacPherson in the same run.  Prints figures;
asserts nothing.

Run from the repository root:  python benchmarks/bench_double_wishbone.py  [--quick]

MacPherson: the thesis stand-in vehicle (templates/thesis_standin.json, synthetic).
Double wishbone: the bundled front example (templates/front_double_wishbone.json, Project
Chrono's generic hardpoints, BSD-3) and rear example (rear_double_wishbone.json,
synthetic, toe link). Every design gets the same grid: 50 steps (51 points) of vertical
travel, and for the steered ones a 40-step (41-point) steering sweep, mode "ground".
Lines: median wall time of one vertical sweep (every characteristic and the gains), one
steering sweep, and a batch of 200 vertical sweeps (the design's hardpoints perturbed by
N(0, 2 mm), seed 2), each with the ratio double wishbone / MacPherson.
Timing: time.perf_counter, medians over repeated rounds (21 single sweeps, 5 batches); in
each round every case is timed once, in turn, so a busy moment of the shared machine
falls on all of them, and the ratio is the median of the per-round ratios.
BLAS threads default to 1 as in bench_engine.py.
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
import engine  # noqa: E402

TEMPLATES = Path(__file__).resolve().parents[1] / "templates"
CASES = {"MacPherson, stand-in": "thesis_standin.json",
         "double wishbone front (Chrono generic)": "front_double_wishbone.json",
         "double wishbone rear (synthetic)": "rear_double_wishbone.json"}


def raw_design(file_name, steps):
    raw = json.loads((TEMPLATES / file_name).read_text())
    raw["settings"]["steps"] = steps
    return raw


def perturbed(raw, n, sd_mm=2.0, seed=2):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        d = json.loads(json.dumps(raw))
        d["hardpoints"] = {c: [float(v) for v in np.asarray(p) + rng.normal(scale=sd_mm, size=3)]
                           for c, p in d["hardpoints"].items()}
        out.append(engine.load_design(d))
    return out


def interleaved(fns, repeats):
    """Wall times (repeats, len(fns)) of each fn, the fns timed in turn within each repeat,
    so that the machine's load falls on all of them alike (one warm-up round first)."""
    for fn in fns:
        fn()
    times = np.empty((repeats, len(fns)))
    for r in range(repeats):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            times[r, k] = time.perf_counter() - t0
    return times


def main(quick=False):
    rep, rep_batch, n_batch = (5, 2, 50) if quick else (21, 5, 200)
    vertical = {n: engine.load_design(raw_design(f, 50)) for n, f in CASES.items()}
    steered = {n: engine.load_design(raw_design(f, 40)) for n, f in CASES.items()}
    steered = {n: d for n, d in steered.items() if d.steered}
    batches = {n: perturbed(raw_design(f, 50), n_batch) for n, f in CASES.items()}
    figures = {
        "vertical 51 pts": interleaved([lambda d=d: engine.vertical(d) for d in vertical.values()], rep),
        "steering 41 pts": interleaved([lambda d=d: engine.steering(d) for d in steered.values()], rep),
        f"batch of {n_batch}": interleaved([lambda b=b: engine.batch_vertical(b) for b in batches.values()],
                                           rep_batch)}
    names = {"vertical 51 pts": list(vertical), "steering 41 pts": list(steered),
             f"batch of {n_batch}": list(batches)}
    print(f"numpy {np.__version__}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; "
          f"medians of {rep} sweeps / {rep_batch} batches of {n_batch}, the cases timed in turn; "
          "ratio = median over the rounds of (case / MacPherson in the same round)")
    for what, times in figures.items():
        for k, name in enumerate(names[what]):
            med = float(np.median(times[:, k]))
            line = f"{what:16s} {name:40s}: {med * 1e3:8.3f} ms"
            if what.startswith("batch"):
                line += f" = {n_batch / med:6.0f} design-sweeps/s"
            if k:
                line += f"   x{float(np.median(times[:, k] / times[:, 0])):.2f} MacPherson"
            print(line)
    stopped = {n: sum(r.stopped is not None for r in engine.batch_vertical(b)) for n, b in batches.items()}
    print("stopped early in the batches: " + ", ".join(f"{n} {k}" for n, k in stopped.items()))


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
