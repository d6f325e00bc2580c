"""Errors the engine raises for a user's mistake (bad design or settings)."""
import math


class DesignError(ValueError):
    """A design or its settings cannot be solved as given.

    The message names the hardpoint code or setting and what is wrong, in words a
    suspension engineer can act on (no traceback is meant to be shown for it).
    """


def finite_number(value, where):
    """float(value), or DesignError "<where> <value> is not a (finite) number".

    Booleans, None and blank strings are not numbers (Excel hands blanks over as None).
    """
    if isinstance(value, bool) or value is None or isinstance(value, str) and not value.strip():
        raise DesignError(f"{where} {value!r} is not a number")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise DesignError(f"{where} {value!r} is not a number") from None
    if not math.isfinite(x):
        raise DesignError(f"{where} {value!r} is not a finite number")
    return x
