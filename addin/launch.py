"""The ``suskin`` console command's entry point: one short process per command.

Python's cyclic garbage collector is paused from the start: loading the modules (numpy,
openpyxl, the engine and the sheets) makes some 10^5 objects, none of them garbage, and
the collector would scan them again and again while they load (~35 ms of every command,
measured by benchmarks/bench_click.py). ``addin.cli.run`` then moves them out of every
later scan (``gc.freeze``), turns the collector back on and runs the command with it
paused (``addin.cli.main``); the process ends right after.
"""
import gc


def main() -> None:
    gc.disable()
    from addin.cli import run
    run()
