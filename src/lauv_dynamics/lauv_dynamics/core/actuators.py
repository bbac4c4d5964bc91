"""Actuator dynamics: fin servos (angle + rate limit, first-order lag) and propeller rpm lag.

actual/command = [rudder_rad, elevator_rad, rpm]. One step of length dt:
- fins: the command is saturated to +/-fin_max_rad, the first-order response
  a + (1 - exp(-dt/T_fin)) (c - a) is rate-limited to fin_rate_max_rad_s * dt, the result
  saturated again;
- propeller: command saturated to [0, rpm_max], first-order lag with prop_time_constant_s.
Sign convention: +rudder turns to port; +elevator pitches nose down; rpm >= 0 forward.
"""
from __future__ import annotations

import math

import numpy as np

from lauv_msgs_py.core.gnc import clamp

from .params import VehicleParams


def saturate_command(command, p: VehicleParams) -> np.ndarray:
    """Command (3,) clipped to the actuator ranges: fins +/-fin_max_rad, rpm [0, rpm_max]."""
    c = np.array(command, dtype=float)
    c[..., 0:2] = np.clip(c[..., 0:2], -p.fin_max_rad, p.fin_max_rad)
    c[..., 2] = np.clip(c[..., 2], 0.0, p.rpm_max)
    return c


def actuator_step(actual, command, dt: float, p: VehicleParams) -> np.ndarray:
    """New actual actuator positions (3,) (or (N, 3)) after dt (s); inputs not mutated."""
    a = np.asarray(actual, dtype=float)
    c = saturate_command(command, p)
    kf = 1.0 - math.exp(-dt / p.fin_time_constant_s)
    kp = 1.0 - math.exp(-dt / p.prop_time_constant_s)
    out = np.empty(np.broadcast(a, c).shape)
    step = kf * (c[..., 0:2] - a[..., 0:2])
    lim = p.fin_rate_max_rad_s * dt
    out[..., 0:2] = np.clip(a[..., 0:2] + np.clip(step, -lim, lim), -p.fin_max_rad, p.fin_max_rad)
    out[..., 2] = np.clip(a[..., 2] + kp * (c[..., 2] - a[..., 2]), 0.0, p.rpm_max)
    return out


def actuator_step_scalar(actual, command, dt: float, p: VehicleParams) -> np.ndarray:
    """:func:`actuator_step` for one vehicle, on floats (same arithmetic, less overhead)."""
    return np.array(actuator_step_floats(actual, command, dt, p))


def actuator_step_floats(actual, command, dt: float, p: VehicleParams) -> list:
    """:func:`actuator_step` for one vehicle as a list of 3 floats (same arithmetic)."""
    ar, ae, an = actual
    cr, ce, cn = command
    ar, ae, an, cr, ce, cn = float(ar), float(ae), float(an), float(cr), float(ce), float(cn)
    fm, lim = p.fin_max_rad, p.fin_rate_max_rad_s * dt
    kf = 1.0 - math.exp(-dt / p.fin_time_constant_s)
    kp = 1.0 - math.exp(-dt / p.prop_time_constant_s)
    clip = clamp
    return [clip(ar + clip(kf * (clip(cr, -fm, fm) - ar), -lim, lim), -fm, fm),
            clip(ae + clip(kf * (clip(ce, -fm, fm) - ae), -lim, lim), -fm, fm),
            clip(an + kp * (clip(cn, 0.0, p.rpm_max) - an), 0.0, p.rpm_max)]
