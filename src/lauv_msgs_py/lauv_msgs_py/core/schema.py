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
           "dump_text", "range_text", "META"]

#: key of a dataclass field's metadata that holds its parameter entry (:func:`param`)
META = "lauv_param"


def param(default, description: str, rng=None, *, read_only: bool = False, name: str | None = None,
          deg: bool = False):
    """A dataclass field with its parameter entry: ``default`` in the PARAMETER's unit (degrees
    when ``deg``; the field then holds ``radians(default)``), ``name`` the parameter name (None:
    the field's own name), ``rng`` its ``(lo, hi)`` in the parameter's unit or None."""
    value = math.radians(default) if deg else default
    entry = {"default": default, "description": description, "range": rng, "read_only": bool(read_only),
             "name": name, "deg": bool(deg)}
    if isinstance(value, list):
        return dataclasses.field(default_factory=lambda: list(value), metadata={META: entry})
    return dataclasses.field(default=value, metadata={META: entry})


def _entries(cls):
    for f in dataclasses.fields(cls):
        e = f.metadata.get(META)
        if e is not None:
            yield f, (e["name"] or f.name), e


def table_of(cls, prefix: str = "") -> dict:
    """The table of dataclass ``cls`` (its :func:`param` fields), names under ``prefix``."""
    return {prefix + name: (e["default"], e["description"], e["range"], e["read_only"])
            for _, name, e in _entries(cls)}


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


def build(cls, values: Mapping[str, Any], prefix: str = "", **extra):
    """``cls`` from parameter values (``prefix + name -> value``; missing names keep the
    defaults), each checked against its entry (:func:`check_value`) and converted to the field's
    unit (degrees -> radians); ``extra`` gives further fields. The dataclass's own checks
    (``__post_init__``) raising ParameterError for a field are renamed to the parameter."""
    kw, names = dict(extra), {}
    for f, name, e in _entries(cls):
        key = prefix + name
        names[f.name] = key
        if key not in values:
            continue
        v = values[key]
        check_value(key, (e["default"], None, e["range"], None), v)
        kw[f.name] = math.radians(v) if e["deg"] else (list(v) if isinstance(v, tuple) else v)
    try:
        return cls(**kw)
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
