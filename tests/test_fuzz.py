"""Fuzz of the engine's entry points (issue 11, hardening): random designs and files.

Fixed seeds, a few hundred cases. Each case must end in a DesignError or a valid result,
never another exception or a numpy warning; a valid result's JSON has no NaN or
infinity, None only where docs/engine_api.md promises it, every step's residual within
the tolerance, and the points are finite.

Designs are the stand-in's JSON with some of its nodes replaced by random values (huge
and tiny numbers, huge integers, NaN/inf, texts, lists, tables, deep nesting, None,
booleans), keys removed or added; files are that JSON with random damage (NaN literals,
duplicate keys, byte-order marks, UTF-16, truncation, deep nesting, random bytes).
"""
import copy
import json
import math
import random
import warnings

import numpy as np
import pytest

import engine

# characteristics that may be None (docs/engine_api.md, "None in results")
MAY_BE_NONE = {"rch_mm", "anti_dive_tan", "anti_lift_tan", "ir", "scrub_mm", "trail_mm",
               "ackermann_pct", "steer_left_deg", "steer_right_deg", "steer_inner_deg",
               "steer_outer_deg", "steer_outer_ideal_deg", "ackermann_error_deg", "ackermann_radius_pct",
               "turning_radius_mm", "kerb_diameter_mm"}


def random_value(rng, depth=0):
    """A random JSON-ish value, often a nasty one."""
    kind = rng.randrange(16)
    if kind == 0:
        return rng.choice([0, 1, -1, 2 ** 63, -(2 ** 64), 10 ** 400, 10 ** 5000, 7])
    if kind == 1:
        return rng.choice([1e300, -1e300, 1e-300, 5e-324, 1e12, 1e20, 0.0, -0.0, 123.4])
    if kind == 2:
        return rng.choice([math.nan, math.inf, -math.inf])
    if kind == 3:
        return rng.choice(["", " ", "abc", "1e999", "nan", "12.5", "hp7", "x" * 5000, "8_65.2"])
    if kind == 4:
        return None
    if kind == 5:
        return rng.choice([True, False])
    if kind == 6 and depth < 3:
        return [random_value(rng, depth + 1) for _ in range(rng.randrange(5))]
    if kind == 7 and depth < 3:
        return {rng.choice(["hp7", "a", "", "steps", "knuckle"]): random_value(rng, depth + 1)
                for _ in range(rng.randrange(4))}
    if kind == 8:
        deep = []
        for _ in range(rng.choice([10, 200, 5000])):
            deep = [deep]
        return deep
    if kind == 9:
        return [rng.uniform(-3000, 3000) for _ in range(3)]
    return rng.uniform(-1e4, 1e4) * 10 ** rng.randrange(-3, 5)


def nodes(obj, path=()):
    """Every (path, value) inside a nested dict/list, down to six levels."""
    yield path, obj
    if len(path) >= 6:
        return
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from nodes(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from nodes(v, path + (i,))


def mutated(base, rng):
    raw = copy.deepcopy(base)
    for _ in range(rng.randrange(1, 4)):
        paths = [p for p, _ in nodes(raw) if p]
        if not paths:
            break
        path = rng.choice(paths)
        parent = raw
        for key in path[:-1]:
            parent = parent[key]
        action = rng.randrange(10)
        if action == 0 and isinstance(parent, dict):
            del parent[path[-1]]
        elif action == 1 and isinstance(parent, dict):
            parent[rng.choice(["hp20", "hp21", "hp99", "bodies", "suspension", "frame", "tolerance",
                               "cog_height_mm"])] = random_value(rng)
        elif action == 2 and isinstance(parent, list):
            parent[path[-1]] = parent[path[-1]] * rng.choice([1e300, -1.0, 1e-9, 2.0, 100.0]) \
                if isinstance(parent[path[-1]], (int, float)) and not isinstance(parent[path[-1]], bool) \
                else random_value(rng)
        else:
            parent[path[-1]] = random_value(rng)
    return raw


def plausible(base, rng):
    """A design that should load: hardpoints moved at random (up to large moves), settings
    drawn from their legal ranges - the solver's stress cases (stops, toggles, far travel)."""
    raw = copy.deepcopy(base)
    sd = rng.choice([1.0, 10.0, 50.0, 150.0])
    for code, xyz in raw["hardpoints"].items():
        raw["hardpoints"][code] = [v + rng.gauss(0, sd) for v in xyz]
    s = raw["settings"]
    s.update(steps=rng.randrange(1, 16), bump_mm=rng.uniform(1, 250), rebound_mm=-rng.uniform(1, 250),
             rack_travel_mm=rng.uniform(0, 150), tolerance=10 ** rng.uniform(-10, -3),
             max_iterations=rng.randrange(1, 60), tyre_loaded_radius_mm=rng.uniform(1, 2000),
             static_camber_deg=rng.uniform(-10, 10), static_toe_deg=rng.uniform(-5, 5))
    if rng.random() < 0.3:
        s.update(cog_height_mm=rng.uniform(100, 2000), brake_front_fraction=rng.random(),
                 drive_front_fraction=rng.random())
    return raw


def check_result(res, design):
    out = res.to_dict()
    text = json.dumps(out, allow_nan=False)          # no NaN / inf anywhere
    assert json.loads(text) == json.loads(json.dumps(out))
    assert isinstance(out["success"], bool) and isinstance(out["message"], str)
    assert out["success"] == (out["stopped"] is None)
    x = out["travel_mm" if res.analysis == "vertical" else "rack_mm"]
    assert None not in x and len(x) == len(out["residual_mm"])
    assert None not in out["residual_mm"]
    assert max(out["residual_mm"], default=0.0) <= design.settings.tolerance
    for code, pts in out["points"].items():
        assert all(v is not None for p in pts for v in p), code
    for key, values in out["characteristics"].items():
        assert len(values) == len(x)
        if key not in MAY_BE_NONE:
            assert None not in values, key


def solve_all(design):
    check_result(engine.vertical(design), design)
    check_result(engine.steering(design, "ground"), design)


@pytest.fixture(scope="module")
def base(request):
    from conftest import STANDIN_PATH
    raw = json.loads(STANDIN_PATH.read_text())
    raw["settings"]["steps"] = 20      # keeps every solve short
    return raw


def test_random_designs(base):
    rng = random.Random(11)
    outcomes = {"refused": 0, "solved": 0}
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # a numpy RuntimeWarning fails the case
        for case in range(200):
            raw = mutated(base, rng) if case % 2 else plausible(base, rng)
            try:
                design = engine.load_design(raw)
            except engine.DesignError as exc:
                assert str(exc) and "\n" not in str(exc) and len(str(exc)) < 400, (case, str(exc))
                outcomes["refused"] += 1
                continue
            try:
                solve_all(design)
            except engine.DesignError:
                outcomes["refused"] += 1
                continue
            outcomes["solved"] += 1
    assert outcomes["solved"] > 80 and outcomes["refused"] > 70, outcomes


def test_random_engine_arguments(base):
    """The public functions' own arguments: travels, racks, holds, modes."""
    design = engine.load_design(base)
    rng = random.Random(12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for case in range(100):
            arg = rng.choice([random_value(rng), [random_value(rng) for _ in range(rng.randrange(4))],
                              [rng.uniform(-600, 600) for _ in range(rng.randrange(1, 6))]])
            calls = [lambda: engine.vertical(design, travel_mm=arg),
                     lambda: engine.vertical(design, rack_mm=arg),
                     lambda: engine.sweep(design, travel_mm=arg, rack_mm=0.0),
                     lambda: engine.sweep(design, travel_mm=0.0, rack_mm=arg, hold=rng.choice(engine.sweeps.HOLDS)),
                     lambda: engine.steering(design, mode=arg),
                     lambda: engine.batch_vertical([design, design], travel_mm=arg)]
            call = rng.choice(calls)
            try:
                res = call()
            except engine.DesignError as exc:
                assert "\n" not in str(exc) and len(str(exc)) < 400, str(exc)
                continue
            for r in res if isinstance(res, list) else [res]:
                out = r.to_dict()
                json.dumps(out, allow_nan=False)
                assert max(out["residual_mm"], default=0.0) <= design.settings.tolerance


def damaged_files(base, rng):
    text = json.dumps(base)
    yield "nan", text.replace("-110", "NaN", 1).encode()
    yield "infinity", text.replace("80", "-Infinity", 1).encode()
    yield "duplicate", text.replace('"hp7": ', '"hp7": [1, 2, 3], "hp7": ', 1).encode()
    yield "bom", b"\xef\xbb\xbf" + text.encode()
    yield "utf16", text.encode("utf-16")
    yield "utf16le", text.encode("utf-16-le")
    yield "empty", b""
    yield "blank", b"   \n"
    yield "deep", b"[" * 100000 + b"]" * 100000
    yield "huge int", text.replace("2730", "1" * 5000, 1).encode()
    yield "several MB", (text[:-1] + ', "padding": "' + "x" * 3_000_000 + '"}').encode()
    yield "list", b"[1, 2, 3]"
    yield "string", b'"design"'
    for i in range(60):
        data = bytearray(text.encode())
        for _ in range(rng.randrange(1, 6)):
            pos = rng.randrange(len(data))
            action = rng.randrange(3)
            if action == 0:
                data[pos] = rng.randrange(256)
            elif action == 1:
                del data[pos:pos + rng.randrange(1, 50)]
            else:
                data[pos:pos] = rng.choice([b"{", b"[", b'"', b",", b"1e999", b"\x00", b"\xff"])
        yield f"random {i}", bytes(data)


def test_damaged_files(base, tmp_path):
    rng = random.Random(13)
    path = tmp_path / "design.json"
    refused = set()
    for name, data in damaged_files(base, rng):
        path.write_bytes(data)
        try:
            design = engine.load_design(path)
        except engine.DesignError as exc:
            assert str(exc).startswith(f"design file {path}") or "hardpoint" in str(exc) \
                or "setting" in str(exc) or "frame" in str(exc) or "design" in str(exc), (name, str(exc))
            assert "\n" not in str(exc) and len(str(exc)) < 400, (name, str(exc))
            refused.add(name)
            continue
        solve_all(design)
    must = {"nan", "infinity", "duplicate", "bom", "utf16", "utf16le", "empty", "blank", "deep",
            "huge int", "several MB", "list", "string"}
    assert must <= refused, must - refused
    path.unlink()
    with pytest.raises(engine.DesignError, match="is a folder"):
        engine.load_design(tmp_path)
