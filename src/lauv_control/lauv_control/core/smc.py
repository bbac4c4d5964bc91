"""Sliding mode control of heading or pitch (Slotine & Li 1991 ch. 7; Healey & Lienard 1993).

Rate dynamics of the axis (nominal reduced model, ``common.AxisModel``):
    rate_dot = f(x) + b * delta,    e = angle - angle_d (smallest signed angle for heading)
Surface on the tracking error, with an optional integral term (sigma_dot = e):
    s = e_dot + lambda e + lambda_i sigma
Control = equivalent control of the nominal model + switching term in a boundary layer:
    delta = [ angle_d_ddot - f_hat - lambda e_dot - lambda_i e - k sat(s / phi) ] / b_hat
so that with the true f = f_hat + df, b = b_hat (1 + db):
    s_dot = -k sat(s/phi) + df + db * b_hat * delta ... (exactly: s_dot = -k sat + Delta)
Reachability s s_dot <= -eta |s| outside the layer (|s| > phi) holds when
    k >= F + eta                                   (b known; |df| <= F)
    k >= beta (F + eta) + (beta - 1) |u_eq|        (b within [b_hat/beta, b_hat*beta],
                                                     Slotine & Li 1991 eq. 7.20; u_eq = b_hat delta_eq)
``switching_gain(F, eta, beta, u_eq_max)`` evaluates that bound; the YAML gain ``k`` is chosen
from it for F = the model error of the +/-20 % plant (see docs and tests). Inside the layer the
loop is linear with bandwidth k/phi, below the fin servo bandwidth (10 rad/s). The fin command
is saturated to +/-fin_max; the integral is frozen while the fin is saturated (anti-windup)
or the reference is still moving (|angle_d_dot| >= int_rate_gate: the tracking lag of a turn
would wind it up, to be unwound slowly after) or the error is large (|e| >= int_band), and
clamped to |lambda_i sigma| <= sigma_max.

Disturbance adaptation (``gamma`` > 0): the slowly varying part of the model error and of an
external moment, d (rad/s^2 on the rate equation), is estimated and cancelled,
    delta = [ ... - d_hat ... ] / b_hat,    d_hat_dot = gamma s    (|d_hat| <= d_max),
the Lyapunov design V = s^2 / 2 + (d - d_hat)^2 / (2 gamma), V_dot = -k s sat(s/phi) <= 0 for
constant d (Slotine & Li 1991, ch. 8: adaptation driven by the sliding variable s). The
integral of e only removes an offset of the angle; a disturbance that changes (the 0.3 N m,
60 s pitch and yaw moment of the ``*_all`` scenarios) left a steady pitch error of 0.69-0.83
deg and 6.6-8.4 % overshoot in the pitch steps (smc, mss, dsc), against 0.04-0.06 deg and none
with gamma = 10; heading 0.61-0.74 deg against 0.04-0.05 (true-state closed loop,
tests/test_control_closed_loop.py). Adapted only inside the boundary layer
(|s| < phi) and while the fin is not saturated: outside, s is the reaching phase (an initial
error, a step), not the disturbance, and integrating it would wind d_hat up.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.gnc import clip, sat

from .common import AxisModel, RefSample, angle_error, check_finite, check_positive


def switching_gain(F: float, eta: float, beta: float = 1.0, u_eq_max: float = 0.0) -> float:
    """Smallest k giving s s_dot <= -eta |s|: beta (F + eta) + (beta - 1) |u_eq| (rad/s^2)."""
    if beta < 1.0 or F < 0.0 or eta < 0.0:
        raise ValueError("need beta >= 1, F >= 0, eta >= 0")
    return beta * (F + eta) + (beta - 1.0) * abs(u_eq_max)


@dataclass(frozen=True)
class SmcGains:
    """SMC gains of one axis."""

    lam: float = 1.0            # 1/s, surface slope lambda
    lam_i: float = 0.2          # 1/s^2, integral weight lambda_i (0 = no integral)
    k: float = 0.5              # rad/s^2, switching gain (>= beta (F + eta) + ...)
    phi: float = 0.1            # rad/s, boundary layer thickness
    sigma_max: float = 0.2      # rad/s, clamp of lambda_i * sigma (anti-windup)
    int_rate_gate: float = 0.02  # rad/s, integrate only while |reference rate| < this
    int_band: float = 0.1       # rad, integrate only while |e| < this (conditional integration)
    fin_max: float = math.radians(25.0)   # rad, fin command limit
    gamma: float = 10.0         # 1/s, adaptation rate of the disturbance estimate, d_hat_dot = gamma s (0 = off)
    d_max: float = math.radians(30.0)  # rad/s^2, clamp of |d_hat|

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "lam", "k", "phi", "sigma_max", "fin_max", "int_rate_gate", "int_band", "d_max")
        check_positive(self, "lam_i", "gamma", allow_zero=True)


class SmcLaw:
    """Integral sliding mode controller; ``update(x, ref, dt) -> fin (rad)``.

    Explicit state: ``sigma`` (integral of e, rad s), ``d_hat`` (rad/s^2), the axis model state, and the last
    surface value ``s`` / equivalent control ``delta_eq`` (diagnostics, for the tests).
    """

    name = "smc"
    gains_type = SmcGains

    def __init__(self, axis: str, gains: SmcGains, params):
        self.gains = gains
        self.model = AxisModel(axis, params)
        self.sigma = 0.0
        self.s = 0.0
        self.delta_eq = 0.0
        self.d_hat = 0.0

    def reset(self) -> None:
        self.sigma = 0.0
        self.d_hat = 0.0
        self.s = 0.0
        self.model.reset()

    def update(self, x, ref: RefSample, dt: float) -> float:
        g = self.gains
        m = self.model
        e = angle_error(m.axis, m.angle(x), ref.value)
        de = m.rate(x) - ref.rate
        s = de + g.lam * e + g.lam_i * self.sigma
        f, b = m.accel(x)
        self.delta_eq = (ref.accel - f - self.d_hat - g.lam * de - g.lam_i * e) / b
        delta = self.delta_eq - g.k * sat(s / g.phi) / b
        cmd = clip(delta, g.fin_max)
        if g.lam_i > 0.0 and cmd == delta and abs(ref.rate) < g.int_rate_gate and abs(e) < g.int_band:
            self.sigma = clip(self.sigma + e * dt, g.sigma_max / g.lam_i)
        if g.gamma > 0.0 and cmd == delta and abs(s) < g.phi:
            self.d_hat = clip(self.d_hat + g.gamma * s * dt, g.d_max)
        self.s = s
        m.advance(x, cmd, dt)
        return cmd
