"""Worksheet-function call times, uncached (solve) and cached (look-up), as medians.

    python benchmarks/bench_udf.py [--repeat N]

The ranges are the Input sheet of a tool workbook filled from the bundled example
template, as Excel passes them to xlwings (2-D lists, numbers as floats). "uncached"
clears the cache before every call, so each call parses the ranges and solves the
vertical sweep; "cached" repeats the same call, as a recalculation does when no input
changed. The time xlwings and Excel spend passing the call across COM is not included
(it cannot be measured without Excel). No assertions: figures depend on the machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from addin import commands
from addin.excel import udf  # noqa: E402
from addin.templateio.template import read_template, sheet_grid  # noqa: E402
from addin.sheets.toolbook import HARDPOINTS_COL, HARDPOINTS_ROW, INPUT, SETTINGS, SETTINGS_ROW  # noqa: E402


def excel_ranges():
    """Input!F6:L27 and Input!A6:D21 of a tool workbook holding the example vehicle."""
    wb = commands.new_tool_workbook()
    commands.apply_template(wb, read_template(commands.EXAMPLE_TEMPLATE), "example")
    grid = sheet_grid(wb[INPUT])

    def floats(rows):
        return [[float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for v in row]
                for row in rows]

    hardpoints = [r[HARDPOINTS_COL - 1:HARDPOINTS_COL + 6] for r in grid[HARDPOINTS_ROW - 1:]
                  if any(v is not None for v in r[HARDPOINTS_COL - 1:HARDPOINTS_COL + 6])]
    settings = [r[0:4] for r in grid[SETTINGS_ROW - 1:SETTINGS_ROW + len(SETTINGS)]]
    return floats(hardpoints), floats(settings)


def median_ms(call, repeat: int, before=None) -> float:
    times = []
    for _ in range(repeat):
        if before:
            before()
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times)


def paired(a, b, repeat: int, before=None) -> tuple[float, float, float]:
    """Medians (ms) of a and b called in turn (a b a b ...), and the median of a/b per pair
    (pairing keeps the ratio meaningful while the machine's speed drifts)."""
    ta, tb = [], []
    for _ in range(repeat):
        for call, out in ((a, ta), (b, tb)):
            if before:
                before()
            start = time.perf_counter()
            call()
            out.append(time.perf_counter() - start)
    return (1000 * statistics.median(ta), 1000 * statistics.median(tb),
            statistics.median(x / y for x, y in zip(ta, tb)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200)
    args = parser.parse_args()
    hardpoints, settings = excel_ranges()
    calls = {
        "SK_CHAR camber_deg @ 25 mm": lambda: udf.SK_CHAR(hardpoints, settings, "camber_deg", 25.0),
        "SK_GAIN toe_deg": lambda: udf.SK_GAIN(hardpoints, settings, "toe_deg"),
        "SK_SWEEP all keys": lambda: udf.SK_SWEEP(hardpoints, settings, None),
    }
    print(f"median of {args.repeat} calls, ms")
    print(f"{'call':32s} {'uncached':>10s} {'cached':>10s} {'ratio':>8s}")
    for name, call in calls.items():
        cold = median_ms(call, max(args.repeat // 4, 5), before=udf.clear_cache)
        call()
        warm = median_ms(call, args.repeat)
        print(f"{name:32s} {cold:10.3f} {warm:10.4f} {cold / warm:8.0f}x")
    # the target of issue 11: SK_CHAR between steps, uncached, against one vertical sweep
    # (SK_SWEEP uncached: the same range parsing and one engine.vertical), in one run
    char, sweep, ratio = paired(calls["SK_CHAR camber_deg @ 25 mm"], calls["SK_SWEEP all keys"],
                                max(args.repeat // 2, 5), before=udf.clear_cache)
    print(f"SK_CHAR @ 25 mm (between steps) uncached {char:.3f} ms vs one vertical sweep "
          f"(SK_SWEEP uncached) {sweep:.3f} ms: ratio {ratio:.2f} (median of pairs)")


if __name__ == "__main__":
    main()
