"""The engine's numbers stay what they were before the solver was restructured (issue 11).

tests/data/pinned_numbers.json holds to_dict() of fixed cases (tests/pinned_cases.py:
vertical and steering sweeps of the stand-in, both sides, chosen travels, at a rack
offset, stopped sweeps at a lock-up, general sweeps, batches of perturbed designs that
lock) as the engine of main at 06834c6, before issue 11's solver changes, computed them.
This is a regression pin, not an accuracy check: every value must agree to 1e-9 (absolute or relative), the
same steps must be solved and the same stop reported. The solved steps' residuals are
checked against the tolerance instead of pinned (they are round-off). Keys that later
features add to the results are not part of the pin.
"""
import json
import math
from pathlib import Path

import pytest

from pinned_cases import WITHOUT_POINTS, cases, solve

PINNED = json.loads((Path(__file__).parent / "data" / "pinned_numbers.json").read_text())
AGREE = 1e-9
TOLERANCE_MM = 1e-6   # the cases' largest tolerance setting


def _same(a, b, where):
    if isinstance(a, dict):   # keys added by later features (e.g. the steering package) are not pinned
        assert set(b) <= set(a), f"{where}: pinned keys missing: {sorted(set(b) - set(a))}"
        for k in b:
            _same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{where}: {len(a)} values, pinned {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        assert math.isclose(a, b, rel_tol=AGREE, abs_tol=AGREE), f"{where}: {a!r} != pinned {b!r}"
    else:
        assert a == b, f"{where}: {a!r} != pinned {b!r}"


@pytest.mark.parametrize("name", list(PINNED))
def test_numbers_are_the_pinned_ones(name):
    raw, how = cases()[name]
    got = solve(name, raw, how)
    pinned = PINNED[name]
    for r in got:
        assert max(r.pop("residual_mm"), default=0.0) <= TOLERANCE_MM
    _same(json.loads(json.dumps(got)), pinned, name)
    assert name not in WITHOUT_POINTS or "points" not in pinned[0]
