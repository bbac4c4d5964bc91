"""LAUV propeller: thrust from rpm and advance speed (design eqs. 2.45-2.50).

    T = T_nn |n| n + T_nVa |n| Va,   n = rpm / 60 (rev/s),   Va = (1 - w) u_r      (eq. 2.49)

clipped to [0, thrust_max_n] (the law is fitted near the operating line; outside it the
propeller is not modelled as a brake). T_nn, T_nVa are fitted to the steady rpm/speed points
900 rpm ~ 1.0 m/s and 1150 rpm ~ 1.3 m/s, with the steady thrust balancing surge drag
-X_u u - X_uu u|u| (fit recorded in config/lauv.yaml). The thrust acts along body x on the
centre line (no moment).
"""
from __future__ import annotations

import math

import numpy as np

from .params import VehicleParams


_SCALAR_TYPES = (float, int, np.float64)


def _scalars(*values) -> bool:
    """True when every value is a plain scalar (the float paths below apply)."""
    for v in values:
        if type(v) not in _SCALAR_TYPES:
            return False
    return True


def _clip(x: float, lo: float, hi: float) -> float:
    """np.clip for one float (NaN stays NaN)."""
    return lo if x < lo else (hi if x > hi else float(x))


def thrust(rpm, u_water, p: VehicleParams):
    """Thrust (N, body +x) for propeller speed ``rpm`` and surge speed through the water (m/s)."""
    if _scalars(rpm, u_water):   # the same IEEE operations on floats, without numpy's dispatch
        n = float(rpm) / 60.0
        T = abs(n) * (p.T_nn * n + p.T_nVa * ((1.0 - p.wake_fraction) * float(u_water)))
        return _clip(T, 0.0, p.thrust_max_n)
    n = np.asarray(rpm, dtype=float) / 60.0
    va = (1.0 - p.wake_fraction) * np.asarray(u_water, dtype=float)
    T = np.abs(n) * (p.T_nn * n + p.T_nVa * va)
    T = np.clip(T, 0.0, p.thrust_max_n)
    return float(T) if T.ndim == 0 else T


def surge_drag(u_mps, p: VehicleParams):
    """Thrust (N) needed to hold steady surge u (straight, level): -X_u u - X_uu u|u|."""
    if _scalars(u_mps):
        u = float(u_mps)
        return -p.X_u * u - p.X_uu * u * abs(u)
    u = np.asarray(u_mps, dtype=float)
    d = -p.X_u * u - p.X_uu * u * np.abs(u)
    return float(d) if d.ndim == 0 else d


def steady_rpm(u_mps, p: VehicleParams):
    """rpm (>= 0, <= rpm_max) whose steady surge speed is ``u_mps`` (the steady speed map).

    Solves T_nn n^2 + T_nVa n (1-w) u = -X_u u - X_uu u|u| for n >= 0 (straight, level flight).
    """
    if _scalars(u_mps):
        u = float(u_mps)
        u = u if u >= 0.0 or u != u else 0.0
        need = min(surge_drag(u, p), p.thrust_max_n)
        b = p.T_nVa * (1.0 - p.wake_fraction) * u
        n = (-b + math.sqrt(b * b + 4.0 * p.T_nn * need)) / (2.0 * p.T_nn)
        return _clip(60.0 * n, 0.0, p.rpm_max)
    u = np.maximum(np.asarray(u_mps, dtype=float), 0.0)
    need = np.minimum(surge_drag(u, p), p.thrust_max_n)
    b = p.T_nVa * (1.0 - p.wake_fraction) * u
    n = (-b + np.sqrt(b * b + 4.0 * p.T_nn * need)) / (2.0 * p.T_nn)
    rpm = np.clip(60.0 * n, 0.0, p.rpm_max)
    return float(rpm) if rpm.ndim == 0 else rpm


def steady_speed(rpm, p: VehicleParams) -> float:
    """Steady surge speed (m/s) at a constant ``rpm`` (straight, level), by bisection."""
    lo, hi = 0.0, 10.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if thrust(rpm, mid, p) > surge_drag(mid, p):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
