"""A node's parameter table, declared one way in every LAUV node (the ROS side of a node's
parameters; what the values mean lives in each package's ``core``).

A table maps ``name -> (default, description, range, read_only)``:

- ``default``: the value and its type (bool, int, float, str or a list of one of them); the
  defaults equal the node's file in ``config/`` (each node's tests check it);
- ``range``: None, or ``(lo, hi)`` inclusive, in the parameter's unit: a floating-point range
  for a float default, an integer range for an int default (bools and strings have none);
- ``read_only``: True for what is fixed at start (a restart changes it).

:func:`declare_table` declares every entry with its :func:`descriptor` and returns name -> value.
An override of the wrong type or outside the range raises :class:`ParameterError` naming the key,
which ``lauv_msgs_py.node_main`` turns into one line and exit code 2.
"""
from __future__ import annotations

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

from .core.errors import ParameterError

__all__ = ["descriptor", "declare_table", "range_text", "override"]


def _is_int(default) -> bool:
    return isinstance(default, int) and not isinstance(default, bool)


def descriptor(default, description: str, rng, read_only: bool) -> ParameterDescriptor:
    """The ParameterDescriptor of one table entry (range as ``(lo, hi)`` or None)."""
    d = ParameterDescriptor(description=description, read_only=bool(read_only))
    if rng is not None:
        lo, hi = rng
        if _is_int(default):
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        elif isinstance(default, float):
            d.floating_point_range = [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]
        else:
            raise TypeError(f"a range needs an int or float default, not {type(default).__name__}")
    return d


def range_text(rng) -> str:
    """``[lo, hi]`` of a table range, or ``none``."""
    return "none" if rng is None else f"[{rng[0]}, {rng[1]}]"


def override(node, name: str):
    """The value given for ``name`` at start (launch, ``--ros-args``, a params file), or None."""
    p = node._parameter_overrides.get(name)
    return p.value if p is not None else None


def declare_table(node, table: dict) -> dict:
    """Declare every entry of ``table`` on ``node``; return name -> value (module doc)."""
    out = {}
    for name, (default, desc, rng, ro) in table.items():
        try:
            out[name] = node.declare_parameter(name, default, descriptor(default, desc, rng, ro)).value
        except InvalidParameterValueException:          # outside the descriptor's range
            raise ParameterError(name, override(node, name), f"must be in {range_text(rng)}") from None
        except InvalidParameterTypeException:
            raise ParameterError(name, override(node, name),
                                 f"must be of type {type(default).__name__}") from None
    return out
