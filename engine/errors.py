"""Errors the engine raises for a user's mistake (bad design or settings), and the one
number parser every input goes through (design JSON, Input sheet, template cells,
worksheet-function ranges)."""
import math
import re

#: A number given as text: optional sign, digits 0-9 with at most one decimal point,
#: optional exponent. No digit separators ("8_65.2"), no other digits ("６１.７"), no
#: words ("nan", "inf"); blanks around it are ignored.
PLAIN_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
QUOTE_LIMIT = 60


class DesignError(ValueError):
    """A design or its settings cannot be solved as given.

    The message names the hardpoint code or setting and what is wrong, in words a
    suspension engineer can act on (no traceback is meant to be shown for it).
    """


def quoted(value, limit=QUOTE_LIMIT):
    """repr(value) for a one-line message; a long text is cut to ``limit`` characters
    with "..." and its length."""
    text = value if isinstance(value, str) else repr(value)
    if len(text) <= limit:
        return repr(value)
    return f"{text[:limit]!r}... ({len(text)} characters)"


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
