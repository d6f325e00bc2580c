"""What a click imports (issue 11): every Excel button starts a fresh Python, so what the
headless commands and the button entry points import is part of every click.

The commands read, vertical, steering, plot and export (and solve) run, one after the
other, in one fresh interpreter; after each, the modules it loaded are checked: no scipy
(it belongs to the optimisation and cross-check code, engine/global_coordinates.py), no
xlwings for the headless commands, and numpy.ma (which np.unique drags in) not either.
The timing itself is a benchmark (benchmarks/bench_click.py), not a test.
"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "templates" / "example_template.xlsx"
STANDIN = ROOT / "templates" / "thesis_standin.json"

_SCRIPT = """
import json, sys
from addin import cli
report = {}
for argv in json.loads(sys.argv[1]):
    status = cli.main(argv)
    report[argv[0]] = [status, sorted(m for m in sys.modules if m.split(".")[0] in ("scipy", "xlwings")
                                      or m == "numpy.ma" or m.startswith("numpy.ma."))]
print(json.dumps(report))
"""


def test_commands_import_no_scipy_and_no_xlwings(tmp_path):
    tool, template = tmp_path / "tool.xlsx", tmp_path / "template.xlsx"
    shutil.copy(EXAMPLE, template)
    argvs = [["read", str(template), str(tool)], ["vertical", str(tool)], ["steering", str(tool)],
             ["plot", str(tool)], ["export", str(tool), str(template)],
             ["solve", str(STANDIN), "--analysis", "vertical"]]
    out = subprocess.run([sys.executable, "-c", _SCRIPT, json.dumps(argvs)], capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert list(report) == [a[0] for a in argvs]
    for command, (status, loaded) in report.items():
        assert status == 0, (command, out.stderr)
        assert loaded == [], f"suskin {command} imported {loaded}"


def test_button_entry_points_import_no_scipy():
    """The Excel buttons' module (addin.excel.entry, what RunPython imports) and the
    worksheet functions need xlwings, but not scipy."""
    code = ("import sys, addin.excel.entry, addin.excel.udf; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'scipy' or m.split('.')[:2] == ['numpy', 'ma']))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
