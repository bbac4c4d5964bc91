"""``replace`` for the estimator's frozen state records, without ``dataclasses.replace``'s cost.

``dataclasses.replace(obj, **changes)`` re-runs the generated ``__init__`` with every field
(a ``getattr`` and a frozen ``object.__setattr__`` per field), for each of the records an event
writes (``EstimatorState`` and its per-subsystem records). For a plain dataclass (every field in
``__init__``, no ``__post_init__``, no ``__slots__``) the result of ``replace`` is the old
instance dictionary updated with the changes, which is what this does; any other class, or an
unknown field name, goes to ``dataclasses.replace`` (same result, same errors).
"""
from __future__ import annotations

import dataclasses

__all__ = ["replace"]

_FAST: dict = {}   # class -> frozenset of field names (fast path) or None (dataclasses.replace)


def _fast_fields(cls):
    table = getattr(cls, "__dataclass_fields__", None)
    if table is None or hasattr(cls, "__post_init__") or "__slots__" in cls.__dict__:
        return None
    names = []
    for f in table.values():
        kind = getattr(f, "_field_type", None)
        if kind is dataclasses._FIELD_CLASSVAR:
            continue
        if kind is not dataclasses._FIELD or not f.init:   # InitVar or init=False: the slow path
            return None
        names.append(f.name)
    return frozenset(names)


def replace(obj, /, **changes):
    """A new record equal to ``obj`` with ``changes`` applied (``dataclasses.replace`` semantics)."""
    cls = type(obj)
    try:
        names = _FAST[cls]
    except KeyError:
        names = _FAST[cls] = _fast_fields(cls)
    if names is None or not names.issuperset(changes):
        return dataclasses.replace(obj, **changes)
    new = object.__new__(cls)
    d = new.__dict__
    d.update(obj.__dict__)
    d.update(changes)
    return new
