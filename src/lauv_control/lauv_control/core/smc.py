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
    delta = [ ... - d_hat ... ] / b_hat,    d_hat_dot = gamma phi sat(s / phi),   |d_hat| <= d_bound
(``common.adapt_disturbance``: V = P(s) + (d - d_hat)^2 / (2 gamma), P(s) = int_0^s phi sat(x/phi) dx,
V_dot = -k phi sat(s/phi)^2 <= 0 for constant d, Slotine & Li 1991 ch. 8). The estimate adapts
inside the layer (the gradient law gamma s) AND outside it at the bounded rate gamma phi: a
disturbance larger than k drives s out of the layer, and an estimate that adapted only inside
the layer would then stop, leaving an equilibrium outside it (a standing error of the order
(|d| - k) / lambda_i) with the fin far from its limit. The projection bound is derived from
the fin authority, d_bound = d_margin * |B1 - A10 B0 / A00| fin_max (``AxisModel.authority``:
the rate-equation disturbance that the full fin balances in steady state on the nominal
model), d_margin >= 1: |d_hat| = d_bound then means the equivalent control saturates the fin,
so the projection can never hold the estimate below a disturbance the fin could hold; the
margin covers the plant's fin effectiveness and the terms the steady-state count neglects
(k, lambda_i e, quadratic damping). Frozen while the fin is saturated.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.gnc import clip, sat
from lauv_msgs_py.core.schema import param

from .common import AxisModel, RefSample, adapt_disturbance, angle_error, check_finite, check_margin, check_positive


def switching_gain(F: float, eta: float, beta: float = 1.0, u_eq_max: float = 0.0) -> float:
    """Smallest k giving s s_dot <= -eta |s|: beta (F + eta) + (beta - 1) |u_eq| (rad/s^2)."""
    if beta < 1.0 or F < 0.0 or eta < 0.0:
        raise ValueError("need beta >= 1, F >= 0, eta >= 0")
    return beta * (F + eta) + (beta - 1.0) * abs(u_eq_max)


@dataclass(frozen=True)
class SmcGains:
    """SMC gains of one axis."""

    lam: float = param(1.0, "1/s, surface slope lambda")
    lam_i: float = param(0.2, "1/s^2, integral weight lambda_i (0 = no integral)")
    k: float = param(0.5, "rad/s^2, switching gain (>= beta (F + eta) + ...)")
    phi: float = param(0.1, "rad/s, boundary layer thickness")
    sigma_max: float = param(0.2, "rad/s, clamp of lambda_i * sigma (anti-windup)")
    int_rate_gate: float = param(0.02, "rad/s, integrate only while |reference rate| < this")
    int_band: float = param(0.1, "rad, integrate only while |e| < this (conditional integration)")
    fin_max: float = math.radians(25.0)   # rad, fin command limit
    gamma: float = param(10.0, "1/s, adaptation rate of the disturbance estimate, d_hat_dot = gamma s (0 = off)")
    d_margin: float = param(1.5, "-, |d_hat| <= d_margin * fin authority (common.AxisModel.authority)")

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "lam", "k", "phi", "sigma_max", "fin_max", "int_rate_gate", "int_band", "d_margin")
        check_positive(self, "lam_i", "gamma", allow_zero=True)
        check_margin(self.d_margin)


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
        self.d_hat = adapt_disturbance(self.d_hat, s, g.phi, g.gamma, g.d_margin * m.authority(x, g.fin_max), dt,
                                       saturated=cmd != delta)
        self.s = s
        m.advance(x, cmd, dt)
        return cmd
