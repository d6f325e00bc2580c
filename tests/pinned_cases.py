"""The pinned cases, and how tests/data/pinned_numbers.json was written from them.

    python tests/pinned_cases.py     # writes tests/data/pinned_numbers.json

The stored file was made with the engine of main at 06834c6 (main before issue 11's
solver changes were merged into it; it is re-made from main's engine when main changes
the engine's behaviour on purpose, e.g. travel 0 added to every grid) and is what tests/test_pinned_numbers.py compares against: a regression pin (the solver
may be restructured, its numbers may not move by more than 1e-9), not an accuracy check -
accuracy is checked against physics elsewhere (residuals, link lengths, the independent
global-coordinate formulation, Project Chrono). Do not regenerate it to make a failing
pin pass.
"""
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import engine  # noqa: E402

STANDIN = HERE.parent / "templates" / "thesis_standin.json"
OUT = HERE / "data" / "pinned_numbers.json"


def standin(**settings):
    raw = json.loads(STANDIN.read_text())
    raw["settings"].update(settings)
    return raw


def mirrored_iso(raw):
    """The same suspension as a RIGHT wheel given in ISO (CEVT -> ISO, then y mirrored)."""
    pts = {c: [-v[0], v[1], v[2]] for c, v in raw["hardpoints"].items()}
    return dict(raw, frame="iso", hardpoints=pts)


def perturbed(raw, seed, count, sd_mm, **settings):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        d = dict(raw, hardpoints={c: [float(x) for x in np.asarray(v) + rng.normal(0, sd_mm, 3)]
                                  for c, v in raw["hardpoints"].items()})
        d["settings"] = dict(raw["settings"], **settings)
        out.append(d)
    return out


def cases():
    """name -> (design dict(s), how to solve) ; the test runs the same table."""
    base = standin()
    return {
        "vertical": (base, lambda d: engine.vertical(d)),
        "vertical_travels": (base, lambda d: engine.vertical(d, travel_mm=[40, -3, 17.5, -110, 0, 80, 2.5, -0.25])),
        "vertical_rack": (base, lambda d: engine.vertical(d, rack_mm=20.0)),
        "vertical_right_iso": (mirrored_iso(base), lambda d: engine.vertical(d)),
        "vertical_stop": (standin(bump_mm=600, rebound_mm=-600, steps=120), lambda d: engine.vertical(d)),
        "vertical_fine": (standin(steps=400, tolerance=1e-9), lambda d: engine.vertical(d)),
        "steering_ground": (base, lambda d: engine.steering(d, "ground")),
        "steering_thesis": (base, lambda d: engine.steering(d, "thesis")),
        "steering_right_iso": (mirrored_iso(base), lambda d: engine.steering(d, "ground")),
        "steering_stop": (standin(rack_travel_mm=160, steps=64), lambda d: engine.steering(d, "ground")),
        "sweep_rack": (base, lambda d: engine.sweep(d, travel_mm=30.0, rack_mm=np.linspace(-40, 40, 9),
                                                    hold="ground")),
        "sweep_travel": (base, lambda d: engine.sweep(d, travel_mm=np.linspace(-50, 50, 11), rack_mm=25.0)),
        "batch_locking": (perturbed(base, 5, 8, 12.0, rebound_mm=-450, bump_mm=450, steps=90),
                          lambda ds: engine.batch_vertical(ds)),
        "batch_small": (perturbed(base, 2, 6, 2.0), lambda ds: engine.batch_vertical(ds)),
        "steering_locking": (perturbed(base, 5, 8, 12.0, rebound_mm=-250, bump_mm=250, rack_travel_mm=95),
                             lambda ds: [engine.steering(d, m) for d in ds for m in ("ground", "thesis")]),
    }


#: cases stored without their points (to keep the file small): characteristics, gains,
#: travels and stop information only
WITHOUT_POINTS = ("vertical_fine", "batch_locking", "batch_small", "steering_locking")


def solve(name, raw, how):
    """The case's to_dict() (a list of them for a batch), as the pin stores it."""
    designs = [engine.load_design(r) for r in raw] if isinstance(raw, list) else engine.load_design(raw)
    res = how(designs)
    out = [r.to_dict() for r in res] if isinstance(res, list) else [res.to_dict()]
    for r in out:
        if name in WITHOUT_POINTS:
            r.pop("points")
    return out


def main():
    out = {name: solve(name, raw, how) for name, (raw, how) in cases().items()}
    for results in out.values():
        for r in results:
            r.pop("residual_mm")  # round-off: the test checks residual <= tolerance instead
    OUT.write_text(json.dumps(out, separators=(",", ":")) + "\n")
    print(f"wrote {OUT} ({OUT.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()
