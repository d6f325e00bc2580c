"""``record``: a dataclass whose ``__repr__``, ``__eq__`` and ``__hash__`` are shared.

Python 3.11's ``@dataclass`` compiles every generated method from source text, class by
class (``__init__``, ``__repr__``, ``__eq__``, ``__hash__``, and ``__setattr__`` /
``__delattr__`` for a frozen class). Every Excel click is a fresh Python that defines the
~40 record classes of its path, so those compilations were half of our import time
(benchmarks/bench_click.py). ``record`` is ``dataclass`` with ``__init__`` (and the frozen
guards) still generated, and the other three methods taken from this module - the same
results as the generated ones:

* ``repr``: ``Name(field=value, ...)``, the fields in order, ``field(repr=False)`` left out;
* ``==``: instances of the same class compare their tuples of fields
  (``field(compare=False)`` left out); another class gives ``NotImplemented``;
* ``hash``: a frozen record hashes its tuple of fields; a mutable one is unhashable
  (``__hash__ = None``), as a dataclass with ``eq=True``;
* a class's own ``__repr__``, ``__eq__`` or ``__hash__`` is kept, as ``@dataclass`` keeps it.

Differences that do not matter here: only ``frozen=`` is taken (no ``order``, ``slots``,
``kw_only``; ``field(hash=...)`` is not read - the hash uses the compared fields), the
repr has no guard against a record that contains itself, and ``__dataclass_params__``
says ``repr=False, eq=False``.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import dataclass_transform


def _repr(self) -> str:
    shown = ", ".join(f"{name}={getattr(self, name)!r}" for name in type(self).__record_repr__)
    return f"{type(self).__qualname__}({shown})"


def _values(self) -> tuple:
    return tuple(getattr(self, name) for name in type(self).__record_compare__)


def _eq(self, other) -> bool:
    if other.__class__ is self.__class__:
        return _values(self) == _values(other)
    return NotImplemented


def _hash(self) -> int:
    return hash(_values(self))


@dataclass_transform()
def record(cls=None, /, *, frozen: bool = False):
    """``@record`` or ``@record(frozen=True)``: ``@dataclass`` / ``@dataclass(frozen=True)``
    with the shared ``__repr__``, ``__eq__`` and ``__hash__`` of this module."""
    def make(c):
        own = c.__dict__
        # a hash of the class's own (not the None Python sets beside an own __eq__) is kept,
        # as are an own __repr__ and __eq__ - as @dataclass keeps them
        own_hash = own.get("__hash__") is not None or ("__hash__" in own and "__eq__" not in own)
        if "__repr__" not in own:
            c.__repr__ = _repr
        if "__eq__" not in own:
            c.__eq__ = _eq
        if not own_hash:
            c.__hash__ = _hash if frozen else None
        c = dataclass(c, repr=False, eq=False, frozen=frozen)
        c.__record_repr__ = tuple(f.name for f in fields(c) if f.repr)
        c.__record_compare__ = tuple(f.name for f in fields(c) if f.compare)
        return c
    return make if cls is None else make(cls)
