"""Click latency (issue 11): a whole `suskin vertical TOOL` process against the floor of the
same file work without our code.  Prints figures; asserts nothing.

    python benchmarks/bench_click.py [--runs N]

An Excel button starts a fresh Python for every click (xlwings RunPython), so process
start and imports are part of every click. Measured, each as a whole process (wall
time, time.perf_counter around subprocess.run), on the example tool workbook (the
bundled example template read into a fresh tool workbook):

* A: ``suskin vertical TOOL`` (python -m addin.cli), on a fresh copy of TOOL each run;
* B, the floor: ``python -c "import openpyxl; openpyxl.load_workbook(TOOL).save(OUT)"``
  (Python, numpy - which openpyxl imports - and openpyxl starting, loading and saving the
  same file);
* ``python -c "import engine"`` and ``python -c "import addin.cli"`` against ``python -c
  "pass"`` (the interpreter's own start).

A and B run in turn (A B A B ...), and the ratio A/B is the median of the pairs' ratios,
so a machine whose speed drifts during the run still gives a meaningful ratio. BLAS
threads default to 1 (OPENBLAS_NUM_THREADS / OMP_NUM_THREADS unless set), as for every
click on a shared machine. PYTHONDONTWRITEBYTECODE is removed for the measured processes:
a user's installed package runs from compiled bytecode (the warm-up run writes the
checkout's __pycache__), and compiling our modules anew in every process would measure
the shell, not the tool.
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "templates" / "example_template.xlsx"
# as a user's Python runs: bytecode caching on (pip compiles an installed package; a
# checkout writes __pycache__ on the first run), whatever this shell says
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
ENV.update(OPENBLAS_NUM_THREADS=os.environ.get("OPENBLAS_NUM_THREADS", "1"),
           OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"),
           PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


def wall(argv, cwd, before=None) -> float:
    """Seconds of one whole process (its start, imports and work)."""
    if before:
        before()
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    seconds = time.perf_counter() - start
    if done.returncode:
        raise SystemExit(f"{' '.join(map(str, argv))} failed: {done.stderr.decode()[-400:]}")
    return seconds


def paired(a, b, runs):
    """(median A, median B, median of A/B per pair) over runs pairs, after one warm-up each."""
    a(), b()
    ta, tb = [], []
    for _ in range(runs):
        ta.append(a())
        tb.append(b())
    return statistics.median(ta), statistics.median(tb), statistics.median(x / y for x, y in zip(ta, tb))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_args()
    py = sys.executable
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        tool, copy, out = work / "tool.xlsx", work / "run.xlsx", work / "out.xlsx"
        wall([py, "-m", "addin.cli", "read", str(EXAMPLE), str(tool)], work)
        click = lambda: wall([py, "-m", "addin.cli", "vertical", str(copy)], work,  # noqa: E731
                             before=lambda: shutil.copyfile(tool, copy))
        floor = lambda: wall([py, "-c", f"import openpyxl; openpyxl.load_workbook({str(tool)!r})"  # noqa: E731
                                        f".save({str(out)!r})"], work)
        a, b, ratio = paired(click, floor, args.runs)
        print(f"example tool workbook, {args.runs} pairs, wall time of whole processes (median)")
        print(f"suskin vertical TOOL                    : {a * 1e3:7.0f} ms")
        print(f"floor: openpyxl load + save of TOOL     : {b * 1e3:7.0f} ms")
        print(f"ratio click / floor (median of pairs)   : {ratio:7.2f}   (target <= 1.3)")
        for what in ("engine", "addin.cli"):
            imp, bare, _ = paired(lambda: wall([py, "-c", f"import {what}"], work),  # noqa: B023
                                  lambda: wall([py, "-c", "pass"], work), args.runs)
            print(f"import {what:10s} in a fresh Python     : {imp * 1e3:7.0f} ms "
                  f"({(imp - bare) * 1e3:.0f} ms over the bare interpreter's {bare * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
