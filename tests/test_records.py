"""engine.records.record gives the same repr, equality and hashing as the methods
@dataclass generates, and keeps init, defaults, frozenness, fields() and replace()."""
from __future__ import annotations

import dataclasses
from dataclasses import FrozenInstanceError, field

import pytest

from engine.records import record


def twins(frozen: bool):
    """The same class made by @record and by @dataclass."""
    def body():
        class Point:
            """A test point."""
            x: float
            y: float = 0.0
            tags: list = field(default_factory=list)
            cache: dict | None = field(default=None, repr=False, compare=False)
        return Point
    return record(body(), frozen=frozen), dataclasses.dataclass(body(), frozen=frozen)


@pytest.mark.parametrize("frozen", [False, True])
def test_record_repr_and_equality_are_the_dataclass_ones(frozen):
    Rec, Dc = twins(frozen)
    cases = [((1.0,), {}), ((1.0, 2.5), {"tags": ["a"]}), ((1.0,), {"cache": {"k": 1}}), ((float("nan"),), {})]
    for args, kwargs in cases:
        r, d = Rec(*args, **kwargs), Dc(*args, **kwargs)
        assert repr(r) == repr(d)
        for args2, kwargs2 in cases:
            assert (r == Rec(*args2, **kwargs2)) == (d == Dc(*args2, **kwargs2))
            assert (r != Rec(*args2, **kwargs2)) == (d != Dc(*args2, **kwargs2))
    assert Rec(1.0, cache={"a": 1}) == Rec(1.0, cache={"b": 2})        # compare=False left out
    assert Rec(1.0) != Dc(1.0) and Rec(1.0).__eq__((1.0, 0.0, [])) is NotImplemented
    assert [f.name for f in dataclasses.fields(Rec)] == ["x", "y", "tags", "cache"]
    assert dataclasses.replace(Rec(1.0), y=4.0) == Rec(1.0, 4.0)
    assert Rec(1.0).tags is not Rec(1.0).tags                          # default_factory


def test_a_frozen_record_is_frozen_and_hashes_its_fields():
    Rec, Dc = twins(True)
    r = Rec(1.0, 2.0, ())
    with pytest.raises(FrozenInstanceError):
        r.x = 3.0
    with pytest.raises(FrozenInstanceError):
        del r.y
    assert hash(r) == hash(Rec(1.0, 2.0, (), cache={"x": 1})) == hash(Dc(1.0, 2.0, ()))
    assert len({r, Rec(1.0, 2.0, ()), Rec(1.0, 3.0, ())}) == 2


def test_a_mutable_record_is_unhashable_as_a_dataclass():
    Rec, _ = twins(False)
    r = Rec(1.0, tags=())           # every field hashable: only the class can refuse
    r.x = 2.0
    assert r == Rec(2.0, tags=())
    assert Rec.__hash__ is None
    with pytest.raises(TypeError, match="unhashable type: 'Point'"):
        hash(r)


def test_a_records_own_methods_are_kept_as_by_dataclass():
    for make in (record, dataclasses.dataclass):
        @make(frozen=True)
        class Tagged:
            name: str

            def __repr__(self):
                return f"<{self.name}>"

            def __eq__(self, other):
                return isinstance(other, Tagged) and other.name.lower() == self.name.lower()

            def __hash__(self):
                return hash(self.name.lower())

        assert repr(Tagged("A")) == "<A>" and Tagged("A") == Tagged("a") and len({Tagged("A"), Tagged("a")}) == 1

    hashes = []
    for make in (record, dataclasses.dataclass):
        @make(frozen=True)
        class OwnEq:            # an own __eq__ without __hash__: frozen, so hashed by its fields
            x: int

            def __eq__(self, other):
                return True

        assert OwnEq(1) == OwnEq(2)
        hashes.append(hash(OwnEq(1)))
    assert hashes[0] == hashes[1] == hash((1,))


def test_the_engines_and_addins_classes_are_records():
    """Every value class on a click's path is made by record (none compiles its own repr/eq)."""
    import addin.commands
    import engine
    from engine import results, settings
    from addin.sheets import kinds, spec
    for cls in (engine.Design, results.SweepResult, settings.Settings, kinds.RunKind, spec.SheetSpec,
                spec.Block, addin.commands.RunResult):
        assert dataclasses.is_dataclass(cls)
        assert cls.__repr__.__module__ == "engine.records", cls
