"""Cascaded PID baseline of heading or pitch (like LSTS DUNE's attitude control).

Outer loop (angle -> rate reference), PI with the reference rate as feed-forward:
    rate_ref = clip(angle_d_dot + kp_angle e_a + ki_angle int e_a, +/-rate_max),  e_a = angle_d - angle
Inner loop (rate -> fin), PID on the rate error with the derivative on the measurement:
    e_r = rate_ref - rate
    delta = sgn(b) [ kp_rate e_r + ki_rate int e_r - kd_rate d(rate)/dt ]
sgn(b) is the sign of the fin effectiveness (negative for both fins: +rudder turns to port,
+elevator pitches nose down), so positive gains are stabilising. Anti-windup: the integral
is frozen while the fin saturates and clamped to |ki int e_r| <= i_max; the outer integral
likewise (frozen while the fin or the rate reference saturates, |ki_angle int| <= rate_i_max).
No model is used.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.gnc import clip
from lauv_msgs_py.core.schema import param

from .common import AxisModel, RefSample, angle_error, check_finite, check_positive


@dataclass(frozen=True)
class PidGains:
    """Cascaded PID gains of one axis."""

    kp_angle: float = param(0.8, "1/s, angle error -> rate reference")
    ki_angle: float = param(0.0, "1/s^2, angle error integral -> rate reference")
    rate_i_max: float = param(2.0, "deg/s, outer integral contribution limit", name="rate_i_max_deg_s", deg=True)
    kp_rate: float = param(1.5, "rad per rad/s, rate P gain")
    ki_rate: float = param(0.6, "rad per rad, rate integral gain")
    kd_rate: float = param(0.0, "rad per rad/s^2, rate derivative gain (on measurement)")
    i_max: float = param(10.0, "deg, integral contribution limit", name="i_max_deg", deg=True)
    rate_max: float = param(20.0, "deg/s, rate reference limit", name="rate_max_deg_s", deg=True)
    fin_max: float = math.radians(25.0)    # rad, fin command limit

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "kp_angle", "kp_rate", "i_max", "rate_max", "fin_max", "rate_i_max")
        check_positive(self, "ki_angle", "ki_rate", "kd_rate", allow_zero=True)


class PidLaw:
    """Cascaded P / PID controller; ``update(x, ref, dt) -> fin (rad)``.

    Explicit state: ``integral`` (rad/s * s), ``angle_integral`` (rad s), ``prev_rate`` (rad/s).
    """

    name = "pid"
    gains_type = PidGains

    def __init__(self, axis: str, gains: PidGains, params):
        self.gains = gains
        self.model = AxisModel(axis, params)   # only for the angle/rate selection and sgn(b)
        _, b = self.model.accel([0.0] * 6 + [1.2, 0, 0, 0, 0, 0])
        self.sign = -1.0 if b < 0 else 1.0
        self.integral = 0.0
        self.angle_integral = 0.0
        self.prev_rate = None

    def reset(self) -> None:
        self.integral = 0.0
        self.angle_integral = 0.0
        self.prev_rate = None

    def update(self, x, ref: RefSample, dt: float) -> float:
        g = self.gains
        m = self.model
        rate = m.rate(x)
        e_a = -angle_error(m.axis, m.angle(x), ref.value)
        raw_ref = ref.rate + g.kp_angle * e_a + g.ki_angle * self.angle_integral
        rate_ref = clip(raw_ref, g.rate_max)
        e_r = rate_ref - rate
        d = 0.0 if self.prev_rate is None or dt <= 0 else (rate - self.prev_rate) / dt
        self.prev_rate = rate
        u_noi = g.kp_rate * e_r - g.kd_rate * d
        delta = self.sign * (u_noi + g.ki_rate * self.integral)
        cmd = clip(delta, g.fin_max)
        if g.ki_angle > 0.0 and cmd == delta and rate_ref == raw_ref:
            self.angle_integral = clip(self.angle_integral + e_a * dt, g.rate_i_max / g.ki_angle)
        if g.ki_rate > 0.0:
            trial = clip(self.integral + e_r * dt, g.i_max / g.ki_rate)
            # integrate only if unsaturated or the new integral moves the command back inside
            if cmd == delta or abs(u_noi + g.ki_rate * trial) < abs(u_noi + g.ki_rate * self.integral):
                self.integral = trial
        return cmd
