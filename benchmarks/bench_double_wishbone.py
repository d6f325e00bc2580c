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
Timing: time.perf_counter, medians over repeated runs (21 single sweeps, 5 batches).
BLAS threads default to 1 as in bench_engine.py.
"""
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
import engine  # noqa: E402
from benchmarks.bench_engine import median_time  # noqa: E402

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


def main(quick=False):
    rep, rep_batch, n_batch = (5, 2, 50) if quick else (21, 5, 200)
    rows = []
    for name, file_name in CASES.items():
        vertical = engine.load_design(raw_design(file_name, 50))
        t_v = median_time(lambda: engine.vertical(vertical), rep)
        steered = engine.load_design(raw_design(file_name, 40))
        t_s = median_time(lambda: engine.steering(steered), rep) if steered.steered else None
        batch = perturbed(raw_design(file_name, 50), n_batch)
        t_b = median_time(lambda: engine.batch_vertical(batch), rep_batch)
        stopped = sum(r.stopped is not None for r in engine.batch_vertical(batch))
        rows.append((name, t_v, t_s, t_b, stopped))
    ref = rows[0]
    print(f"numpy {np.__version__}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; "
          f"medians of {rep} sweeps / {rep_batch} batches of {n_batch}")
    for name, t_v, t_s, t_b, stopped in rows:
        ratio = "" if name == ref[0] else f"  (x{t_v / ref[1]:.2f} MacPherson)"
        print(f"{name:40s} vertical 51 pts : {t_v * 1e3:7.3f} ms{ratio}")
        if t_s is not None:
            ratio = "" if name == ref[0] else f"  (x{t_s / ref[2]:.2f} MacPherson)"
            print(f"{'':40s} steering 41 pts : {t_s * 1e3:7.3f} ms{ratio}")
        ratio = "" if name == ref[0] else f"  (x{t_b / ref[3]:.2f} MacPherson)"
        print(f"{'':40s} batch of {n_batch}    : {t_b:7.3f} s = {n_batch / t_b:6.0f} design-sweeps/s"
              f"{ratio}; {stopped} stopped early")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
