"""Multiple sliding surface control (Won & Hedrick 1996; Green & Hedrick 1990) of heading or pitch.

One surface per level of the cascade angle -> rate -> fin:
    S1 = e + lambda_i sigma,  e = angle - angle_d,  sigma_dot = e          (angle level)
    rate_v = angle_d_dot - k1 S1 - eta1 sat(S1/phi1)   (clipped to +/-rate_max)
makes S1 attractive once rate follows rate_v (S1_dot = -k1 S1 - eta1 sat(S1/phi1) - ... + S2);
    S2 = rate - rate_v                                                       (rate level)
    delta = [ rate_v_dot - f_hat - k2 S2 - eta2 sat(S2/phi2) ] / b_hat       (fin)
gives S2 S2_dot <= -eta2 |S2| outside its layer for |model error| < eta2 (Slotine & Li 1991
ch. 7). MSS differentiates the virtual control analytically:
    rate_v_dot = angle_d_ddot - (k1 + eta1/phi1 [inside layer]) * (e_dot + lambda_i e)
(the "explosion of terms" that DSC, dsc.py, replaces by a filter). Anti-windup: sigma frozen
while the fin or the virtual rate saturates, the reference still moves (|angle_d_dot| >=
int_rate_gate) or the error is large (|e| >= int_band); |lambda_i sigma| <= sigma_max.
Disturbance adaptation at the rate level (``gamma`` > 0), as in smc.py: delta gets - d_hat / b_hat
and d_hat_dot = gamma phi2 sat(S2 / phi2), projected onto |d_hat| <= d_margin * fin authority and
frozen while the fin saturates (``common.adapt_disturbance``), from
V = P(S2) + (d - d_hat)^2 / (2 gamma), V_dot = -phi2 sat(S2/phi2) (k2 S2 + eta2 sat(S2/phi2)) <= 0
(Slotine & Li 1991, ch. 8). DSC shares it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.gnc import clip, sat
from lauv_msgs_py.core.schema import param

from .common import AxisModel, RefSample, adapt_disturbance, angle_error, check_finite, check_margin, check_positive


@dataclass(frozen=True)
class MssGains:
    """MSS gains of one axis (DSC: ``dsc.DscGains`` adds its filter time constant)."""

    k1: float = param(0.8, "1/s, angle surface gain")
    eta1: float = param(0.02, "rad/s, angle surface switching gain")
    phi1: float = param(0.05, "rad, angle surface boundary layer")
    lam_i: float = param(0.2, "1/s, integral weight in S1 (0 = none)")
    sigma_max: float = param(0.2, "rad, clamp of lambda_i * sigma")
    int_rate_gate: float = param(0.02, "rad/s, integrate only while |reference rate| < this")
    int_band: float = param(0.1, "rad, integrate only while |e| < this (conditional integration)")
    k2: float = param(3.0, "1/s, rate surface gain")
    eta2: float = param(0.3, "rad/s^2, rate surface switching gain")
    phi2: float = param(0.15, "rad/s, rate surface boundary layer")
    rate_max: float = param(20.0, "deg/s, virtual rate limit", name="rate_max_deg_s", deg=True)
    fin_max: float = math.radians(25.0)   # rad, fin command limit
    gamma: float = param(10.0, "1/s, adaptation rate of the disturbance estimate, d_hat_dot = gamma S2 (0 = off)")
    d_margin: float = param(1.5, "-, |d_hat| <= d_margin * fin authority (common.AxisModel.authority)")

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "k1", "phi1", "sigma_max", "k2", "phi2", "rate_max", "fin_max",
                       "int_rate_gate", "int_band", "d_margin")
        check_positive(self, "eta1", "eta2", "lam_i", "gamma", allow_zero=True)
        check_margin(self.d_margin)


class MssLaw:
    """Two-surface MSS controller; ``update(x, ref, dt) -> fin (rad)``.

    Explicit state: ``sigma`` (rad s), ``d_hat`` (rad/s^2), the axis model state, last surfaces ``S1``, ``S2``.
    """

    name = "mss"
    gains_type = MssGains

    def __init__(self, axis: str, gains: MssGains, params):
        self.gains = gains
        self.model = AxisModel(axis, params)
        self.sigma = 0.0
        self.d_hat = 0.0
        self.S1 = 0.0
        self.S2 = 0.0

    def reset(self) -> None:
        self.sigma = 0.0
        self.d_hat = 0.0
        self.S1 = self.S2 = 0.0
        self.model.reset()

    def _virtual_rate(self, x, ref: RefSample):
        """(rate_v, its analytic time derivative, whether it was clipped)."""
        g = self.gains
        m = self.model
        e = angle_error(m.axis, m.angle(x), ref.value)
        de = m.rate(x) - ref.rate
        S1 = e + g.lam_i * self.sigma
        dS1 = de + g.lam_i * e
        rv = ref.rate - g.k1 * S1 - g.eta1 * sat(S1 / g.phi1)
        slope = g.k1 + (g.eta1 / g.phi1 if abs(S1) < g.phi1 else 0.0)
        drv = ref.accel - slope * dS1
        rvc = clip(rv, g.rate_max)
        self.S1 = S1
        hold = rvc == rv and abs(ref.rate) < g.int_rate_gate and abs(e) < g.int_band
        return rvc, (drv if rvc == rv else 0.0), not hold, e

    def _fin(self, x, rv, drv, e, clipped, dt) -> float:
        g = self.gains
        m = self.model
        S2 = m.rate(x) - rv
        f, b = m.accel(x)
        delta = (drv - f - self.d_hat - g.k2 * S2 - g.eta2 * sat(S2 / g.phi2)) / b
        cmd = clip(delta, g.fin_max)
        if g.lam_i > 0.0 and cmd == delta and not clipped:
            self.sigma = clip(self.sigma + e * dt, g.sigma_max / g.lam_i)
        self.d_hat = adapt_disturbance(self.d_hat, S2, g.phi2, g.gamma, g.d_margin * m.authority(x, g.fin_max), dt,
                                       saturated=cmd != delta)
        self.S2 = S2
        m.advance(x, cmd, dt)
        return cmd

    def update(self, x, ref: RefSample, dt: float) -> float:
        rv, drv, clipped, e = self._virtual_rate(x, ref)
        return self._fin(x, rv, drv, e, clipped, dt)
