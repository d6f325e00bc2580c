"""Errors the engine raises for a user's mistake (bad design or settings), and the one
number parser every input goes through (design JSON, Input sheet, template cells,
worksheet-function ranges)."""
import math
import re
import reprlib

#: A number given as text: optional sign, digits 0-9 with at most one decimal point,
#: optional exponent. No digit separators ("8_65.2"), no other digits ("６１.７"), no
#: words ("nan", "inf"); blanks around it are ignored.
PLAIN_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
QUOTE_LIMIT = 60
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother, _REPR.maxlist, _REPR.maxdict = 2, 30, 30, 4, 4
_HUGE = 10 ** 30             # an integer beyond this is named by its number of digits


class DesignError(ValueError):
    """A design or its settings cannot be solved as given.

    The message names the hardpoint code or setting and what is wrong, in words a
    suspension engineer can act on (no traceback is meant to be shown for it).
    """


def quoted(value, limit=QUOTE_LIMIT):
    """repr(value) for a one-line message (every message quotes a bad value this way): a
    long text cut to ``limit`` characters with "..." and its length; an integer too long
    to read as its number of digits; a list or table (however long or deeply nested) cut
    to a few items and ``limit`` characters."""
    if isinstance(value, str):
        return repr(value) if len(value) <= limit else f"{value[:limit]!r}... ({len(value)} characters)"
    if _huge(value):
        return f"an integer of about {int(abs(value).bit_length() * math.log10(2)) + 1} digits"
    if isinstance(value, (list, tuple, dict)) and any(map(_huge, value.values() if isinstance(value, dict) else value)):
        return f"a {type(value).__name__} with a huge integer"
    text = _REPR.repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _huge(value):
    return isinstance(value, int) and not isinstance(value, bool) and abs(value) > _HUGE


def finite_number(value, where):
    """float(value), or DesignError "<where> <value> is not a (finite) number".

    Real numbers (int, float, numpy) are taken as they are if finite. Text must be a
    plain decimal number (PLAIN_DECIMAL) and finite. Booleans, None and blank text are
    not numbers (Excel hands blanks over as None).
    """
    if isinstance(value, (bool, bytes, bytearray)) or value is None:
        raise DesignError(f"{where} {quoted(value)} is not a number")
    if isinstance(value, str):
        if PLAIN_DECIMAL.fullmatch(value.strip()):
            x = float(value)
        else:
            try:
                x = float(value)
            except ValueError:
                raise DesignError(f"{where} {quoted(value)} is not a number") from None
            if math.isfinite(x):
                raise DesignError(f"{where} {quoted(value)} is not a plain decimal number "
                                  "(digits 0-9, one decimal point, optional exponent)")
    else:
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise DesignError(f"{where} {quoted(value)} is not a number") from None
        except OverflowError:
            x = math.inf
    if not math.isfinite(x):
        raise DesignError(f"{where} {quoted(value)} is not a finite number")
    return x
