"""Flat node parameters <-> gain dataclasses (no rclpy; the nodes declare what this lists).

Parameter names are ``<group>.<name>``: the group is ``reference``, a law name, ``depth`` or
``speed``; the name, unit, description and degree conversion of each gain are in its dataclass
field (:func:`lauv_msgs_py.core.schema.param`): angles and angular rates that the dataclasses
keep in rad / rad/s appear in degrees with a ``_deg`` / ``_deg_s`` / ``_deg_s2`` suffix, every
other gain is SI as in the dataclass. ``fin_max`` of every law is no parameter of its own: it
comes from the node parameter ``fin_max_deg``. The axis defaults are in :mod:`.gains`. A gains
dataclass field without an entry (a registered law's own dataclass) is a parameter of its own
name and unit.
"""
from __future__ import annotations

from lauv_msgs_py.core import schema

from .controller import AxisGains
from .depth import DepthGains
from .gains import default_heading_gains, default_pitch_gains
from .laws import law_names
from .speed import SpeedGains


#: gain fields that are no parameter of their own
_SKIP = ("fin_max",)


def _axis_defaults(axis: str) -> AxisGains:
    return default_heading_gains() if axis == "heading" else default_pitch_gains()


def _group_table(prefix: str, obj, what: str) -> dict:
    return {k: (float(d), f"{what}: {desc or 'unit in the name or SI'}", rng, ro)
            for k, (d, desc, rng, ro) in schema.table_of(obj, f"{prefix}.", plain=True, skip=_SKIP).items()}


def axis_param_table(axis: str) -> dict:
    """Table entries of the heading or pitch gains: ``reference.*`` and ``<law>.*``."""
    g = _axis_defaults(axis)
    out = _group_table("reference", g.reference, f"{axis} reference model")
    for name in law_names():
        out.update(_group_table(name, g.law(name), f"{axis} {name} gain"))
    return out


def axis_param_defaults(axis: str) -> dict:
    """Default flat parameters of the heading or pitch laws."""
    return schema.defaults(axis_param_table(axis))


def axis_gains_from(axis: str, values: dict, fin_max_rad: float) -> AxisGains:
    """AxisGains from flat parameter values (missing keys keep the defaults)."""
    g = _axis_defaults(axis)
    return AxisGains(schema.build(g.reference, values, "reference.", plain=True, skip=_SKIP),
                     {name: schema.build(g.law(name), values, f"{name}.", plain=True, skip=_SKIP,
                                         fin_max=fin_max_rad)
                      for name in law_names()})


def depth_param_table() -> dict:
    return _group_table("depth", DepthGains(), "depth loop gain")


def depth_param_defaults() -> dict:
    return schema.defaults(depth_param_table())


def depth_gains_from(values: dict) -> DepthGains:
    return schema.build(DepthGains(), values, "depth.", plain=True, skip=_SKIP)


def speed_param_table() -> dict:
    return _group_table("speed", SpeedGains(), "speed loop gain")


def speed_param_defaults() -> dict:
    return schema.defaults(speed_param_table())


def speed_gains_from(values: dict) -> SpeedGains:
    return schema.build(SpeedGains(), values, "speed.", plain=True, skip=_SKIP)
