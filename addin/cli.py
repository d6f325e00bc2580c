"""``suskin``: the command line (entry point ``addin.launch:main``, which calls ``run``,
which calls ``main``).

    suskin run [TEMPLATE] -o RESULTS.xlsx [--sheet NAME] [--comment TEXT] [--steer-mode ground|thesis]
    suskin read TEMPLATE TOOL [--sheet NAME]
    suskin vertical TOOL [--comment TEXT]
    suskin steering TOOL [--comment TEXT] [--steer-mode ground|thesis]
    suskin roll TOOL [--comment TEXT]
    suskin map TOOL [--comment TEXT]
    suskin plot TOOL [--figure vertical|steering|roll|map] [--runs NAME ...] [--delete]
    suskin export TOOL TEMPLATE [--sheet NAME] [--comment TEXT]
    suskin sensitivity TOOL
    suskin targets TOOL [--comment TEXT]
    suskin apply TOOL RUN
    suskin solve DESIGN.json --analysis vertical|steering|roll|map|sensitivity [--steer-mode ...] --json
    suskin solve DESIGN.json --targets TARGETS.json --json

Exit status: 0 done; 2 bad input (one line on stderr naming the file, sheet, cell or
setting; nothing written). Progress and summaries go to stderr, ``solve --json`` prints
its JSON on stdout (targets that cannot all be met are a result, not an error: exit 0,
"success": false and the message in the JSON).
"""

from __future__ import annotations

import gc

if __name__ == "__main__":   # python -m addin.cli: start as the suskin command does (addin.launch)
    gc.disable()

import argparse
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np

import engine
from engine.results import collector_paused
from addin import commands
from addin.errors import WorkbookError
from addin.sheets.kinds import FIGURE_SHEETS as FIGURE_KINDS

EXIT_BAD_INPUT = 2


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _run_summary(run: commands.RunResult) -> str:
    end = "" if not run.stopped else f"; STOPPED: {run.stopped.get('reason')}"
    return f"{run.kind} run '{run.name}': {run.steps} steps in {run.seconds:.2f} s{end}"


def _cmd_run(args) -> None:
    start = time.perf_counter()
    runs = commands.run_command(args.template, args.output, args.comment, args.steer_mode,
                                _say, sheet=args.sheet)
    for run in runs:
        _say("  " + _run_summary(run))
    _say(f"done: {len(runs)} run{'' if len(runs) == 1 else 's'}, figures plotted, {args.output} written in "
         f"{time.perf_counter() - start:.1f} s")


def _cmd_read(args) -> None:
    table = commands.read_command(args.template, args.tool, args.sheet)
    _say(f"read {len(table.rows)} hardpoints from '{table.sheet}' into {args.tool}")


def _cmd_vertical(args) -> None:
    _say(_run_summary(commands.vertical_command(args.tool, args.comment)))


def _cmd_steering(args) -> None:
    _say(_run_summary(commands.steering_command(args.tool, args.comment, args.steer_mode)))


def _cmd_roll(args) -> None:
    _say(_run_summary(commands.roll_command(args.tool, args.comment)))


def _cmd_map(args) -> None:
    _say(_run_summary(commands.map_command(args.tool, args.comment)))


def _cmd_plot(args) -> None:
    runs = [] if args.delete else args.runs
    plotted = commands.plot_command(args.tool, runs, [args.figure] if args.figure else None)
    for kind, names in plotted.items():
        _say(f"{kind} figure: " + (", ".join(names) if names else
                                   "nothing plotted (set a run's Plot cell to 1, or pass --runs NAME ...)"))


def _cmd_export(args) -> None:
    done = commands.export_command(args.tool, args.template, args.comment, sheet=args.sheet)
    _say(f"exported {done.rows} hardpoints to '{done.sheet}' columns {done.first_column}.. "
         f"of {done.path}")


def _cmd_sensitivity(args) -> None:
    _say("sensitivity: " + commands.sensitivity_command(args.tool))


def _cmd_targets(args) -> None:
    outcome = commands.targets_command(args.tool, args.comment)
    _say(f"targets: {outcome.summary}. Input unchanged: suskin apply {args.tool} '{outcome.name}' copies it")


def _cmd_apply(args) -> None:
    name, changes = commands.apply_command(args.tool, args.run)
    _say(f"apply: proposal '{name}' into Input: " + ("; ".join(changes) if changes else
                                                     "nothing to change, Input already holds it"))


def _solve_summary(analysis, res) -> str:
    if analysis == "targets":
        moved = ", ".join(f"{name} {offset:+.3f}" for name, offset in res.changes.items())
        return f"targets: {res.message}; moved {moved}"
    if analysis == "sensitivity":
        sizes = ", ".join(f"{len(table)} {of}" for of, table in res.tables.items())
        return (f"sensitivity: {len(res.coordinates)} coordinates x ({sizes})"
                f"{'' if res.success else '; ' + res.message}")
    solved = int(np.isfinite(res.residual_mm).sum())
    stopped = f", stopped: {res.message}" if res.stopped else ""
    return f"{analysis}: {solved} {'grid points' if analysis == 'map' else 'steps'} solved{stopped}"


def _cmd_solve(args) -> None:
    if (args.analysis is None) == (args.targets is None):
        raise WorkbookError("give exactly one of --analysis vertical|steering|roll|map|sensitivity and "
                            "--targets TARGETS.json")
    analysis = args.analysis or "targets"
    analyses = {"vertical": engine.vertical, "roll": engine.roll, "map": engine.bump_steer_map,
                "steering": lambda d: engine.steering(d, mode=args.steer_mode or "ground"),
                "sensitivity": lambda d: engine.sensitivity(d, steer_mode=args.steer_mode or "ground")}
    try:
        design = engine.load_design(args.design)
        if analysis == "targets":
            try:
                res = engine.solve_targets(design, *engine.targets.read_problem(args.targets))
            except engine.DesignError as exc:
                raise WorkbookError(f"{args.targets}: {exc}") from None
        else:
            res = analyses[analysis](design)
    except engine.DesignError as exc:
        raise WorkbookError(f"{args.design}: {exc}") from None
    if args.json:
        print(json.dumps(res.to_dict()))
    _say(_solve_summary(analysis, res) + ("" if args.json else " (add --json for the results)"))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="suskin", description="Suspension kinematics (MacPherson strut, double wishbone) on CEVT "
                                   "template workbooks.")
    sub = parser.add_subparsers(dest="command", required=True)

    def comment(p):
        p.add_argument("--comment", default="", help="comment shown with the run / export")

    def template_sheet(p):
        p.add_argument("--sheet", metavar="NAME",
                       help="the template's hardpoint sheet (default: 'HP list Front MacP Current', else "
                            "the one 'HP list Front|Rear DW Current' sheet)")

    def steer_mode(p):
        p.add_argument("--steer-mode", choices=commands.STEER_MODES, default=None,
                       help="ground: contact centre held at ground height; thesis: the "
                            "thesis's constraint set (default: Input's steer_mode, ground)")

    p = sub.add_parser("run", help="read + vertical + steering + roll + map + figures into a new workbook")
    p.add_argument("template", nargs="?", type=Path,
                   help="CEVT template (default: the bundled synthetic example)")
    p.add_argument("-o", "--output", type=Path, required=True, help="results workbook (.xlsx)")
    template_sheet(p)
    comment(p)
    steer_mode(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("read", help="template hardpoints into the tool workbook's Input")
    p.add_argument("template", type=Path)
    p.add_argument("tool", type=Path, help="tool workbook (created if it does not exist)")
    template_sheet(p)
    p.set_defaults(func=_cmd_read)

    for name, func, help_text in (("vertical", _cmd_vertical, "vertical (wheel travel) run"),
                                  ("steering", _cmd_steering, "steering (rack travel) run"),
                                  ("roll", _cmd_roll, "roll (both wheels, opposite travel) run"),
                                  ("map", _cmd_map, "bump-steer map (wheel travel x rack positions)")):
        p = sub.add_parser(name, help=help_text + " of Input's design onto a new run sheet")
        p.add_argument("tool", type=Path)
        comment(p)
        if name == "steering":
            steer_mode(p)
        p.set_defaults(func=func)

    p = sub.add_parser("plot", help="redraw the figure sheets for the flagged runs")
    p.add_argument("tool", type=Path)
    p.add_argument("--runs", nargs="+", metavar="NAME",
                   help="plot exactly these runs (sets the Plot flags), e.g. '13 05 01 v'")
    p.add_argument("--figure", choices=tuple(FIGURE_KINDS),
                   help="redraw only this figure sheet (default: all, or those listing --runs)")
    p.add_argument("--delete", action="store_true",
                   help="clear the Plot flags and figures (of --figure, else of all)")
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("export", help="Input hardpoints into the template's next free columns")
    p.add_argument("tool", type=Path)
    p.add_argument("template", type=Path)
    template_sheet(p)
    comment(p)
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("sensitivity", help="the Sensitivity sheet: d(characteristic, gain)/d(coordinate) "
                                           "of Input's design, tolerance spread")
    p.add_argument("tool", type=Path)
    p.set_defaults(func=_cmd_sensitivity)

    p = sub.add_parser("targets", help="solve the Targets sheet for Input's design onto a new proposal sheet "
                                       "(Input is not changed)")
    p.add_argument("tool", type=Path)
    comment(p)
    p.set_defaults(func=_cmd_targets)

    p = sub.add_parser("apply", help="copy a proposal sheet's hardpoints into Input")
    p.add_argument("tool", type=Path)
    p.add_argument("run", help="the proposal sheet, e.g. '13 05 01 t'")
    p.set_defaults(func=_cmd_apply)

    p = sub.add_parser("solve", help="solve a design JSON file (no workbook)")
    p.add_argument("design", type=Path)
    p.add_argument("--analysis", choices=("vertical", "steering", "roll", "map", "sensitivity"),
                   help="vertical (wheel travel), steering (rack travel), roll (both wheels, "
                        "opposite travel), map (bump steer: wheel travel x rack positions) or "
                        "sensitivity (d(characteristic, gain)/d(coordinate), tolerance stack)")
    p.add_argument("--targets", type=Path, metavar="TARGETS.json",
                   help="solve for targets: {\"targets\": [...], \"free\": {...}, \"options\": {...}}")
    steer_mode(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.set_defaults(func=_cmd_solve)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one ``suskin`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    main_thread = threading.current_thread() is threading.main_thread()
    if main_thread:
        # a terminated command unwinds (its temporary file is removed) instead of vanishing
        previous = signal.signal(signal.SIGTERM, _terminated)
    try:
        # a command makes ~10^5 objects (openpyxl's cells point to their sheet and back);
        # the cyclic collector would rescan the loaded workbook again and again (~10 % of
        # a click); what a command leaves is collected after it, or freed at exit
        with collector_paused():
            args.func(args)
    except WorkbookError as exc:
        _say(f"suskin {args.command}: error: {' '.join(str(exc).splitlines())}")
        return EXIT_BAD_INPUT
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    return 0


def _terminated(signum, _frame) -> None:
    raise SystemExit(128 + signum)


def run() -> None:
    """The ``suskin`` console command: main(), then end the process at once.

    Every file is written and closed when main() returns; tearing the interpreter down
    (freeing the loaded workbook's objects and every module one by one) would add tens
    of ms to each command, so the process exits without it (os._exit, after flushing the
    output), as other command-line tools do for the same reason.

    The modules loaded so far are moved out of the cyclic collector's scans (they stay
    to the end) and the collector is on again (addin.launch pauses it while they load)."""
    gc.freeze()
    gc.enable()
    status = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


if __name__ == "__main__":
    run()
