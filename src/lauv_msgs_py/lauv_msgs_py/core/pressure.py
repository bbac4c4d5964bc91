"""Hydrostatic pressure <-> depth for the pressure (depth) sensor, sensor_msgs/FluidPressure.

``p = p_atm + rho g d`` (absolute pressure, Pa; depth ``d`` in m, positive down; hydrostatics with
constant density). The default density is 1000 kg/m^3: the water the
simulated vehicle lives in (config/lauv.yaml, PARAMETERS.md: the LAUV coefficients were derived
with rho = 1000), so simulated pressure and the plant agree. A real sensor in sea water wants
rho = 1025: set it in the node's parameters, on the producing and the consuming side alike.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConversionError, ParameterError
from .schema import param


@dataclass(frozen=True)
class PressureParams:
    """Constants of the hydrostatic depth model."""

    rho: float = param(1000.0, "water density for pressure <-> depth, kg/m^3 (sensors and observer alike)",
                       (500.0, 2000.0), read_only=True, name="water_density")
    g: float = 9.81          # gravity, m/s^2
    p_atm: float = param(101325.0, "atmospheric pressure at the surface, Pa (sensors and observer alike)",
                         (0.0, 2.0e5), read_only=True, name="atmospheric_pressure_pa")

    def __post_init__(self):
        for key, lo, hi in (("rho", 500.0, 2000.0), ("g", 1.0, 20.0), ("p_atm", 0.0, 2.0e5)):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise ParameterError(key, value, "must be a number")
            if not math.isfinite(value) or not (lo <= value <= hi):
                raise ParameterError(key, value, f"must be finite and in [{lo}, {hi}]")
            object.__setattr__(self, key, float(value))

    @property
    def pa_per_m(self) -> float:
        """Pressure gradient ``rho g``, Pa per metre of depth."""
        return self.rho * self.g


DEFAULT_PRESSURE = PressureParams()


def _finite(x, name):
    arr = np.array(x, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ConversionError(f"{name}: non-finite value {x!r}")
    return arr


def pressure_from_depth(depth_m, params: PressureParams = DEFAULT_PRESSURE):
    """Absolute pressure, Pa, at depth ``depth_m`` (m, positive down; scalar or array)."""
    if isinstance(depth_m, float):          # a scalar (np.float64 too): the same operations on floats
        if not math.isfinite(depth_m):
            raise ConversionError(f"depth_m: non-finite value {depth_m!r}")
        return float(params.p_atm + params.pa_per_m * float(depth_m))
    d = _finite(depth_m, "depth_m")
    p = params.p_atm + params.pa_per_m * d
    return float(p) if p.ndim == 0 else p


def depth_from_pressure(pressure_pa, params: PressureParams = DEFAULT_PRESSURE):
    """Depth, m positive down, from absolute pressure ``pressure_pa`` (Pa, > 0; scalar or array)."""
    if isinstance(pressure_pa, float):      # a scalar (np.float64 too): the same operations on floats
        if not math.isfinite(pressure_pa):
            raise ConversionError(f"pressure_pa: non-finite value {pressure_pa!r}")
        if not pressure_pa > 0.0:
            raise ConversionError(f"pressure_pa: absolute pressure must be > 0 Pa, got {pressure_pa!r}")
        return float((float(pressure_pa) - params.p_atm) / params.pa_per_m)
    p = _finite(pressure_pa, "pressure_pa")
    if np.any(p <= 0.0):
        raise ConversionError(f"pressure_pa: absolute pressure must be > 0 Pa, got {pressure_pa!r}")
    d = (p - params.p_atm) / params.pa_per_m
    return float(d) if d.ndim == 0 else d


def pressure_variance_from_depth_variance(var_m2, params: PressureParams = DEFAULT_PRESSURE) -> float:
    """Depth variance, m^2 -> pressure variance, Pa^2 (linear map, ``(rho g)^2``)."""
    v = float(_finite(var_m2, "variance"))
    if v < 0.0:
        raise ConversionError(f"variance: must be >= 0, got {var_m2!r}")
    return v * params.pa_per_m ** 2


def depth_variance_from_pressure_variance(var_pa2, params: PressureParams = DEFAULT_PRESSURE) -> float:
    """Pressure variance, Pa^2 -> depth variance, m^2."""
    v = float(_finite(var_pa2, "variance"))
    if v < 0.0:
        raise ConversionError(f"variance: must be >= 0, got {var_pa2!r}")
    return v / params.pa_per_m ** 2
