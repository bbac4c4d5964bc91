"""Flat node parameters <-> gain dataclasses (no rclpy; the nodes declare what this lists).

Parameter names are ``<group>.<field>`` (nested mappings in ``config/lauv_*_controller.yaml``).
Angles and angular rates that the dataclasses keep in rad / rad/s appear in degrees with a
``_deg`` / ``_deg_s`` / ``_deg_s2`` suffix; every other gain is SI as in the dataclass.
``fin_max`` of every law comes from the node parameter ``fin_max_deg``.
"""
from __future__ import annotations

import math
from dataclasses import fields, replace

from lauv_msgs_py.core.errors import ParameterError

from .controller import AxisGains
from .depth import DepthGains
from .gains import default_heading_gains, default_pitch_gains
from .laws import law_names
from .speed import SpeedGains

#: dataclass field -> (parameter suffix, factor param -> field)
_DEG = {
    "rate_max": ("rate_max_deg_s", math.pi / 180.0),
    "accel_max": ("accel_max_deg_s2", math.pi / 180.0),
    "i_max": ("i_max_deg", math.pi / 180.0),
    "rate_i_max": ("rate_i_max_deg_s", math.pi / 180.0),
    "theta_i_max": ("theta_i_max_deg", math.pi / 180.0),
    "theta_max": ("theta_max_deg", math.pi / 180.0),
}
_SKIP = ("fin_max",)


def _group_params(prefix: str, obj) -> dict:
    out = {}
    for f in fields(obj):
        if f.name in _SKIP:
            continue
        v = float(getattr(obj, f.name))
        if f.name in _DEG:
            name, factor = _DEG[f.name]
            out[f"{prefix}.{name}"] = v / factor
        else:
            out[f"{prefix}.{f.name}"] = v
    return out


def _group_from(prefix: str, obj, values: dict, fin_max: float | None):
    kw = {}
    for f in fields(obj):
        if f.name in _SKIP:
            if fin_max is not None:
                kw[f.name] = fin_max
            continue
        name, factor = _DEG.get(f.name, (f.name, 1.0))
        key = f"{prefix}.{name}"
        if key in values:
            v = values[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParameterError(key, v, "must be a number")
            kw[f.name] = float(v) * factor
    try:
        return replace(obj, **kw)
    except ParameterError as e:
        name = _DEG.get(e.key, (e.key, 1.0))[0]
        raise ParameterError(f"{prefix}.{name}", e.value, e.reason) from None


def axis_param_defaults(axis: str) -> dict:
    """Default flat parameters of the heading or pitch laws (values of the YAML)."""
    g = default_heading_gains() if axis == "heading" else default_pitch_gains()
    out = {}
    out.update(_group_params("reference", g.reference))
    for name in law_names():
        out.update(_group_params(name, g.law(name)))
    return out


def axis_gains_from(axis: str, values: dict, fin_max_rad: float) -> AxisGains:
    """AxisGains from flat parameter values (missing keys keep the defaults)."""
    g = default_heading_gains() if axis == "heading" else default_pitch_gains()
    return AxisGains(_group_from("reference", g.reference, values, None),
                     {name: _group_from(name, g.law(name), values, fin_max_rad) for name in law_names()})


def depth_param_defaults() -> dict:
    return _group_params("depth", DepthGains())


def depth_gains_from(values: dict) -> DepthGains:
    return _group_from("depth", DepthGains(), values, None)


def speed_param_defaults() -> dict:
    return _group_params("speed", SpeedGains())


def speed_gains_from(values: dict) -> SpeedGains:
    return _group_from("speed", SpeedGains(), values, None)
