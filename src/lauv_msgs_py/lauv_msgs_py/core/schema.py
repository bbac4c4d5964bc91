"""Node parameter schemas (pure, no rclpy): the one description of a node's parameters from
which the node declares them (:mod:`lauv_msgs_py.parameters`), ``lauv config dump`` prints
them and the launch layers start from them.

A *table* maps ``name -> (default, description, range, read_only)``:

- ``name``: the ROS parameter name; a dot nests it in a params file (``smc.lam`` is ``lam``
  under ``smc:``);
- ``default``: the value and its type (bool, int, float, str or a list of one of them);
- ``range``: None, or ``(lo, hi)`` inclusive, in the parameter's unit: a floating-point range
  for a float default, an integer range for an int default (bools and strings have none);
- ``read_only``: True for what is fixed at start (a restart changes it).

A dataclass may carry its own table in ``field(metadata=...)`` (:func:`param`): the parameter
name (a ``_deg`` name for a field kept in rad), description, range and read-only flag next to
the field; :func:`table_of` turns it into a table and :func:`build` turns name -> value back
into the validated (frozen) dataclass, converting degrees to radians.

``config/<node>.yaml`` holds OVERRIDES only: a node's effective parameters are its defaults
(:func:`defaults`) deep-merged with that file (:func:`merge`), printed by :func:`dump_text`.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping

import yaml

from .errors import ParameterError

__all__ = ["param", "table_of", "build", "defaults", "flatten", "nest", "merge", "check_value",
           "dump_text", "range_text", "to_deg", "META", "DEG"]

#: key of a dataclass field's metadata that holds its parameter entry (:func:`param`)
META = "lauv_param"
#: degrees -> radians (a field kept in rad whose parameter is in degrees)
DEG = math.pi / 180.0


def param(default, description: str, rng=None, *, read_only: bool = False, name: str | None = None,
          deg: bool = False):
    """A dataclass field with its parameter entry: ``default`` in the PARAMETER's unit (degrees
    when ``deg``; the field then holds ``radians(default)``), ``name`` the parameter name (None:
    the field's own name), ``rng`` its ``(lo, hi)`` in the parameter's unit or None."""
    value = default * DEG if deg else default
    entry = {"default": default, "description": description, "range": rng, "read_only": bool(read_only),
             "name": name, "deg": bool(deg)}
    if isinstance(value, list):
        return dataclasses.field(default_factory=lambda: list(value), metadata={META: entry})
    return dataclasses.field(default=value, metadata={META: entry})


def _entries(cls, plain: bool = False, skip: tuple = ()):
    """(field, parameter name, entry) of the :func:`param` fields of ``cls``; with ``plain``
    also of its other fields (but ``skip``), as entries of their own name and default."""
    for f in dataclasses.fields(cls):
        e = f.metadata.get(META)
        if e is None and plain and f.name not in skip and f.default is not dataclasses.MISSING:
            e = {"default": f.default, "description": "", "range": None, "read_only": False,
                 "name": None, "deg": False}
        if e is not None:
            yield f, (e["name"] or f.name), e


def to_deg(rad: float) -> float:
    """``rad`` in degrees, as the shortest decimal that converts back to exactly ``rad``
    (``radians(15.0) -> 15.0``, not ``14.999999999999998``) when there is one of <= 9 places."""
    d = rad / DEG
    r = round(d, 9)
    return r if r * DEG == rad else d


def table_of(obj, prefix: str = "", *, plain: bool = False, skip: tuple = ()) -> dict:
    """The table of the :func:`param` fields of a dataclass, names under ``prefix``: of the
    class (its field defaults) or of an instance (its values, radians back in degrees);
    ``plain``/``skip``: fields without an entry too, but ``skip`` (:func:`_entries`)."""
    out = {}
    cls = obj if isinstance(obj, type) else type(obj)
    for f, name, e in _entries(cls, plain, skip):
        d = e["default"]
        if not isinstance(obj, type):
            d = getattr(obj, f.name)
            d = to_deg(d) if e["deg"] else (list(d) if isinstance(d, tuple) else d)
        out[prefix + name] = (d, e["description"], e["range"], e["read_only"])
    return out


def range_text(rng) -> str:
    """``[lo, hi]`` of a table range, or ``none``."""
    return "none" if rng is None else f"[{rng[0]}, {rng[1]}]"


def _type_ok(default, value) -> bool:
    if isinstance(default, bool):
        return isinstance(value, bool)
    if isinstance(default, int):
        return isinstance(value, int) and not isinstance(value, bool)
    if isinstance(default, float):
        return isinstance(value, float)
    if isinstance(default, list):
        return isinstance(value, (list, tuple)) and all(_type_ok(default[0], v) for v in value) \
            if default else isinstance(value, (list, tuple))
    return isinstance(value, type(default))


def check_value(name: str, entry: tuple, value) -> None:
    """ParameterError naming ``name`` if ``value`` has not the type of the entry's default or
    is outside its range (what rclpy's descriptor checks at declaration)."""
    default, _, rng, _ = entry
    if not _type_ok(default, value):
        raise ParameterError(name, value, f"must be of type {type(default).__name__}")
    if rng is not None and not (rng[0] <= value <= rng[1]):
        raise ParameterError(name, value, f"must be in {range_text(rng)}")


def build(base, values: Mapping[str, Any], prefix: str = "", *, plain: bool = False, skip: tuple = (),
          **extra):
    """The dataclass ``base`` (a class, or an instance whose values are the defaults) from
    parameter values (``prefix + name -> value``; names not given keep the defaults), each
    checked against its entry (:func:`check_value`; an int is accepted for a float) and
    converted to the field's unit (degrees -> radians); ``extra`` gives further fields. A
    ParameterError the dataclass raises for a field (``__post_init__``) is renamed to the
    parameter. ``plain``/``skip`` as for :func:`table_of`."""
    cls = base if isinstance(base, type) else type(base)
    kw, names = dict(extra), {}
    for f, name, e in _entries(cls, plain, skip):
        key = prefix + name
        names[f.name] = key
        if key not in values:
            continue
        v = values[key]
        if isinstance(e["default"], float) and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        check_value(key, (e["default"], None, e["range"], None), v)
        kw[f.name] = v * DEG if e["deg"] else (list(v) if isinstance(v, tuple) else v)
    try:
        return cls(**kw) if isinstance(base, type) else dataclasses.replace(base, **kw)
    except ParameterError as exc:
        if exc.key in names:
            raise ParameterError(names[exc.key], values.get(names[exc.key], exc.value), exc.reason) from None
        raise


def defaults(table: Mapping[str, tuple]) -> dict:
    """name -> default of a table (lists copied)."""
    return {k: (list(v[0]) if isinstance(v[0], list) else v[0]) for k, v in table.items()}


def flatten(d: Mapping, prefix: str = "") -> dict:
    """Nested mappings (a params file's ``ros__parameters``) -> dotted names."""
    out = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def nest(flat: Mapping[str, Any]) -> dict:
    """Dotted names -> nested mappings (the layout of a params file)."""
    out: dict = {}
    for k, v in flat.items():
        *groups, leaf = k.split(".")
        d = out
        for g in groups:
            d = d.setdefault(g, {})
        d[leaf] = v
    return out


def merge(base: Mapping, over: Mapping) -> dict:
    """``base`` with ``over`` laid on it, nested mappings merged key by key (a dotted key of
    ``over`` is nested first)."""
    out = {k: (merge(v, {}) if isinstance(v, Mapping) else v) for k, v in base.items()}
    for k, v in nest(flatten(over)).items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out


def dump_text(node: str, table: Mapping[str, tuple], values: Mapping[str, Any] | None = None) -> str:
    """A ROS 2 params file (``node: ros__parameters: ...``) with every parameter of ``table``:
    ``values`` (flat or nested) laid on the defaults; each line's comment is the description,
    the range and ``read-only``."""
    flat = flatten(merge(nest(defaults(table)), values or {}))
    lines = [f"{node}:", "  ros__parameters:"]
    opened: list[str] = []
    for name, v in flat.items():
        *groups, leaf = name.split(".")
        common = 0
        while common < min(len(groups), len(opened)) and groups[common] == opened[common]:
            common += 1
        for i in range(common, len(groups)):
            lines.append("    " + "  " * i + f"{groups[i]}:")
        opened = groups
        text = yaml.safe_dump({leaf: v}, default_flow_style=True, width=10**6).strip()[1:-1]
        entry = table.get(name)
        note = ""
        if entry is not None:
            rng = "" if entry[2] is None else f" {range_text(entry[2])}"
            note = f"  # {entry[1]}{rng}{'; read-only' if entry[3] else ''}"
        lines.append("    " + "  " * len(groups) + text + note)
    return "\n".join(lines) + "\n"
