"""A node's parameters, declared, read and changed one way in every LAUV node (the ROS side of
a node's parameters; the tables and what the values mean live in each package's ``core``).

A table (:mod:`lauv_msgs_py.core.schema`) maps ``name -> (default, description, range,
read_only)``. :func:`declare_table` declares every entry with its :func:`descriptor` and returns
name -> value; an override of the wrong type or outside the range raises
:class:`ParameterError` naming the key, which ``lauv_msgs_py.node_main`` turns into one line and
exit code 2. :func:`on_set_validated` is the runtime side (nav2's pattern): a change is checked
as a whole, with every other current value, and applied only if it is valid.
"""
from __future__ import annotations

from typing import Any, Callable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

from .core.errors import ParameterError
from .core.schema import range_text

__all__ = ["descriptor", "declare_table", "range_text", "override", "values", "on_set_validated"]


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


def values(node, table: dict) -> dict:
    """name -> the node's current value of every parameter of ``table``."""
    return {n: node.get_parameter(n).value for n in table}


def on_set_validated(node, table: dict, validate: Callable[[dict], Any],
                     apply: Callable[[dict, Any, tuple], None]) -> Callable:
    """Register the node's runtime-change callback: the current values of ``table`` with the
    changed ones laid on them go to ``validate(values)``, which returns what it built (gains,
    a policy, ...) or raises ParameterError, TypeError or ValueError (the change is then refused
    with that reason and nothing is applied); if it returns, ``apply(values, built, changed)``
    runs (``changed``: the names of ``table`` the request sets, in its order) and the change is
    accepted. Names outside ``table`` (``use_sim_time``) are left to rclpy."""
    def callback(params) -> SetParametersResult:
        vals = values(node, table)
        changed = tuple(p.name for p in params if p.name in vals)
        for p in params:
            if p.name in vals:
                vals[p.name] = p.value
        try:
            built = validate(vals)
        except (ParameterError, TypeError, ValueError) as e:
            return SetParametersResult(successful=False, reason=str(e))
        apply(vals, built, changed)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)
    return callback
