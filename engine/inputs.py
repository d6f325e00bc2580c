"""One validation pass over a raw design before it is parsed (engine.load_design).

Every entry point comes through ``load_design``: ``suskin solve`` (a design-JSON file),
the workbook commands and Excel buttons (Input's cells as a dict), the worksheet
functions (their ranges as a dict) and the Python API (dicts, batches). So the checks
here are the structural ones every source needs before any number is used: the file
(size, encoding, JSON without NaN/Infinity literals or duplicate keys), the shape (a
table where a table belongs, [x, y, z] lists, strings where names belong, no derived
point given) and the size of every setting's number (no integer too large for float(),
no text too long to be one). Value rules (a setting's range, a coordinate's text and
range) stay with the fields' own parsers (engine.settings, engine.design with
``within`` below, engine.errors.finite_number). Every refusal is a DesignError naming
the file, key, hardpoint or setting.

Numbers with a limit go through ``within`` and ``travels`` here - a design's
coordinates, the engine functions' own number arguments (a sweep's ``travel_mm`` and
``rack_mm``, the map's travels, a curve target's travels): each value by the Numbers
rule (engine.errors.finite_number), within a limit, at most so many.
"""
import codecs
import json
import math
from pathlib import Path

import numpy as np

from .errors import DesignError, finite_number, quoted
from .settings import MAX_TRAVEL_MM, MAX_TRAVELS

MAX_FILE_BYTES = 1_000_000          # a design JSON is a few kB
MAX_HARDPOINTS = 200
MAX_NAME_CHARS = 40                 # hardpoint codes, body and frame names
MAX_TEXT_CHARS = 100                # a number given as text
MAX_COORDINATE_MM = 10_000.0        # |x|, |y|, |z| in the design's frame
MAX_LIST_SETTING = 1000             # values of a setting given as a list
_MAX_SETTING_INT = 10 ** 15         # an integer setting beyond this is refused before float()


def read_json_file(path, what="design"):
    """The JSON at ``path`` (a design, or another JSON input: ``what``), or DesignError
    "<what> file <path> ..." naming the fault."""
    path = Path(path)
    where = f"{what} file {path}"
    if not path.exists():
        raise DesignError(f"{where} does not exist")
    if path.is_dir():
        raise DesignError(f"{where} is a folder, not a {what} JSON file")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise DesignError(f"{where} is {size / 1e6:.1f} MB: a {what} JSON is at most "
                              f"{MAX_FILE_BYTES / 1e6:g} MB")
        data = path.read_bytes()
    except OSError as exc:
        raise DesignError(f"{where} cannot be read ({exc.strerror or exc})") from None
    if not data.strip():
        raise DesignError(f"{where} is empty")
    if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)) or data[:2].count(0):
        raise DesignError(f"{where} is UTF-16 text: save it as UTF-8")
    if data.startswith(codecs.BOM_UTF8):
        raise DesignError(f"{where} starts with a byte-order mark: save it as UTF-8 without BOM")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DesignError(f"{where} is not UTF-8 text (byte {exc.start})") from None
    try:
        raw = json.loads(text, object_pairs_hook=_table, parse_constant=_constant)
    except json.JSONDecodeError as exc:
        raise DesignError(f"{where} is not readable JSON: {exc}") from None
    except RecursionError:
        raise DesignError(f"{where} is nested too deeply to be a {what}") from None
    except ValueError as exc:      # an integer of more digits than Python converts
        what_ = "has an integer of more than 4300 digits" if "digits" in str(exc) else f"is not readable JSON: {exc}"
        raise DesignError(f"{where} {what_}") from None
    except DesignError as exc:
        raise DesignError(f"{where}: {exc}") from None
    return raw


def _table(pairs):
    """A JSON object as a dict; a key given twice is refused (json would keep the last)."""
    out = {}
    for key, value in pairs:
        if key in out:
            raise DesignError(f"key {quoted(key)} appears twice in one table (keep one)")
        out[key] = value
    return out


def _constant(name):
    raise DesignError(f"{name} is not a number (JSON has no NaN or Infinity)")


def check_design(raw, derived_codes=(), aliases=None):
    """Refuse a raw design dict whose structure or numbers no parser should see.

    derived_codes: the codes the engine derives itself (given ones are refused, also under
    a role name of ``aliases``: role name -> code).
    """
    aliases = aliases or {}
    if not isinstance(raw, dict):
        raise DesignError(f"a design must be a table with 'hardpoints' and 'settings', not {_kind(raw)}")
    for key in ("frame", "suspension"):
        if key in raw and not _name(raw[key]):
            raise DesignError(f"{key}: expected a name, got {quoted(raw[key])}")
    hps = raw.get("hardpoints")
    if hps is not None and not isinstance(hps, dict):
        raise DesignError(f"hardpoints: expected a table of code: [x, y, z], not {_kind(hps)}")
    for key in ("settings", "bodies"):
        if raw.get(key) is not None and not isinstance(raw[key], dict):
            raise DesignError(f"{key}: expected a table of name: value, not {_kind(raw[key])}")
    if hps:
        if len(hps) > MAX_HARDPOINTS:
            raise DesignError(f"hardpoints: {len(hps)} of them, at most {MAX_HARDPOINTS}")
        for code, xyz in hps.items():
            if not _name(code):
                raise DesignError(f"hardpoints: {quoted(code)} is not a hardpoint code")
            if aliases.get(code, code) in derived_codes:
                raise DesignError(f"hardpoint {code} is derived by the engine from the other points and "
                                  "the settings (README, Conventions): remove it from the design")
            if xyz is not None and (not isinstance(xyz, (list, tuple)) or len(xyz) != 3):
                raise DesignError(f"hardpoint {code}: expected [x, y, z], got {quoted(xyz)}")
    for name, v in (raw.get("settings") or {}).items():
        if not _name(name):
            raise DesignError(f"settings: {quoted(name)} is not a setting name")
        if isinstance(v, (list, tuple)):            # a list setting (map_rack_mm)
            if len(v) > MAX_LIST_SETTING:
                raise DesignError(f"setting {name}: {len(v)} values, at most {MAX_LIST_SETTING}")
            for i, x in enumerate(v):
                _size(x, f"setting {name}[{i}]")
        else:
            _size(v, f"setting {name}")
    for code, body in (raw.get("bodies") or {}).items():
        if not _name(code) or not _name(body):
            raise DesignError(f"bodies: {quoted(code)}: {quoted(body)} is not a hardpoint code and a body name")


def _kind(value):
    return {list: "a list", tuple: "a list", str: "a text"}.get(type(value), quoted(value))


def _name(value):
    return isinstance(value, str) and 0 < len(value) <= MAX_NAME_CHARS


def _size(value, where):
    """Refuse a setting's integer too large to be meant (before float() overflows), a
    non-finite float or a long text; finite floats are left to the setting's parser
    (which knows its range)."""
    if isinstance(value, bool) or value is None:
        return                                    # the field's parser names these
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not math.isfinite(value):
            raise DesignError(f"{where} {quoted(value)} is not a finite number")
        if isinstance(value, int) and abs(value) > _MAX_SETTING_INT:
            raise DesignError(f"{where} {quoted(value)} is beyond +-{_MAX_SETTING_INT:g}")
    elif isinstance(value, str):
        if len(value) > MAX_TEXT_CHARS:
            raise DesignError(f"{where} {quoted(value)} is a text of {len(value)} characters, not a number")
    else:
        raise DesignError(f"{where} {quoted(value)} is not a number")


def within(value, where, limit, unit="mm", why=""):
    """float(value) by the Numbers rule (engine.errors.finite_number), within +-limit;
    else DesignError "<where> <value> is beyond +-<limit> <unit><why>". ``where`` names
    the value ("rack_mm:", "hardpoint hp7: y =")."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > limit:   # before float() overflows
        raise DesignError(f"{where} {quoted(value)} is beyond +-{limit:g} {unit}{why}")
    x = finite_number(value, where)
    if abs(x) > limit:
        raise DesignError(f"{where} {x:g} is beyond +-{limit:g} {unit}{why}")
    return x


def travels(name, values, limit=MAX_TRAVEL_MM, count=MAX_TRAVELS, unit="mm"):
    """The travels (or rack positions) given as argument ``name``: a non-empty 1-D list
    (or array, or one number) of at most ``count`` values, each a number by the Numbers
    rule (engine.errors.finite_number: a plain decimal text is one, "1_0" or "nan" is not)
    within +-limit; a (k,) float array, else DesignError naming ``name`` and the index
    ("travel_mm[1] = nan is not a finite number")."""
    if values is None or isinstance(values, (str, bytes, bytearray, dict, bool)):
        raise DesignError(f"{name}: expected a list of numbers ({unit}), got {quoted(values)}")
    fast = isinstance(values, np.ndarray) and values.dtype.kind in "iuf"
    items = np.atleast_1d(values if fast else np.asarray(values, dtype=object))
    if items.ndim != 1 or not items.size:
        raise DesignError(f"{name}: expected a non-empty list of numbers ({unit})")
    if items.size > count:
        raise DesignError(f"{name}: {items.size} values, at most {count}")
    x = items.astype(float) if fast else np.array([finite_number(v, f"{name}[{i}] =")
                                                   for i, v in enumerate(items.tolist())])
    bad = np.flatnonzero(~np.isfinite(x) | (np.abs(x) > limit))
    if bad.size:
        i = int(bad[0])
        finite_number(x[i], f"{name}[{i}] =")          # NaN or infinity: named as such
        raise DesignError(f"{name}[{i}] = {x[i]:g} is beyond +-{limit:g} {unit}")
    return x
