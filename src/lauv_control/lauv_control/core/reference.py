"""Reference filter: a rate- and acceleration-limited second-order model (Fossen 2021 sec. 12.1.1)
with a saturation governor.

    v_cmd   = clip(omega / (2 zeta) * e, +/-rate_max),   e = setpoint - x_d (smallest signed angle
                                                           for heading)
    a_nom   = clip(2 zeta omega (v_cmd - x_d_dot), +/-accel_max)

Without the limits this is x_d_ddot + 2 zeta omega x_d_dot + omega^2 (x_d - setpoint) = 0.
It shapes setpoint steps into a smooth (x_d, x_d_dot, x_d_ddot) that the laws track; the
heading rate is limited to at most 30 deg/s (PARAMETERS.md; the default limits are derived
from what the rudder can turn at 1.2 m/s, gains.py).

Saturation governor (``governor_bandwidth`` g > 0, 0 = off; a reference model with a
saturating element driven by the actuator, Fossen 2021 ch. 12): limits chosen for the design
speed ask a slower vehicle or a weaker plant (the fin authority scales with the square of the
speed through the water) for a turn it cannot make; x_d would then run away from the vehicle
and every law would track a trajectory that no fin angle can follow. The owner passes with
each update the measured rate y_dot and the fin use of the previous command,
``fin_use`` = sgn(b) fin / fin_max in [-1, 1] (b: the fin effectiveness of the rate equation,
so fin_use = +1 is the full fin accelerating the axis positively). With sigma = sgn(x_d_dot),
the filter keeps a spin-up cap c (rad/s^2, along sigma) and moves it at the bounded jerk
j = g accel_max:
    fin at its limit along the motion (sigma fin_use >= 1):  c <- max(min(0, sigma a_g), c - j dt)
    otherwise:                                              c <- min(accel_max, c + j dt)
    a_g = clip(g (y_dot - x_d_dot), +/-accel_max),   x_d_ddot = sigma min(sigma a_nom, c)
So within 1/g s of the fin reaching its limit the reference stops spinning up, and from
then on while the fin stays there its rate is pulled down to the measured one as a first-order
lag of time constant 1/g: the lead of x_d over the vehicle stays of the order of what it was
at the onset plus |x_d_dot - y_dot| / g, instead of growing as the integral of the rate
deficit. The fin then stays at its limit while the vehicle turns as fast as it can (the turn
is as fast as without the governor). Every change of c is a ramp, never a step: the
equivalent control of a law that feeds x_d_ddot forward (a fin step x_d_ddot / b otherwise)
stays continuous, so the fin does not cycle between its limit and the value one step lower.
Deceleration (sigma a_nom < c) is never held back, so the approach to the setpoint and
the absence of overshoot of x_d are those of the plain filter; with c = accel_max (the fin
inside its limit for accel_max / j s) the filter is the plain one, and a vehicle that can
follow never meets the governor. Explicit state (x_d, x_d_dot, c); ``update`` returns a
RefSample.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import clip, wrap_angle
from lauv_msgs_py.core.schema import param

from .common import RefSample, check_finite, check_positive

#: hard upper bound on any heading reference rate (PARAMETERS.md guidance limit)
HEADING_RATE_LIMIT = math.radians(30.0)


@dataclass(frozen=True)
class ReferenceGains:
    """Reference model parameters."""

    omega: float = param(0.6, "rad/s, natural frequency")
    zeta: float = param(1.0, "-, damping ratio")
    rate_max: float = param(10.0, "deg/s, reference rate limit", name="rate_max_deg_s", deg=True)
    accel_max: float = param(5.0, "deg/s^2, reference acceleration limit", name="accel_max_deg_s2", deg=True)
    governor_bandwidth: float = param(0.0, "1/s, saturation governor bandwidth g: with the fin at its "
                                      "limit along the turn the spin-up is held and x_d_dot pulled to "
                                      "the measured rate (0 = off)", (0.0, 100.0))

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "omega", "zeta", "rate_max", "accel_max")
        check_positive(self, "governor_bandwidth", allow_zero=True)
        if self.rate_max > HEADING_RATE_LIMIT + 1e-12:
            raise ParameterError("rate_max", self.rate_max, "must be <= 30 deg/s")


class ReferenceFilter:
    """Second-order rate/accel limited reference; ``angle=True`` wraps errors and output."""

    def __init__(self, gains: ReferenceGains, angle: bool = False):
        self.gains = gains
        self.angle = angle
        self.x = None       # rad, filtered reference (None until reset)
        self.v = 0.0        # rad/s
        self.spin_cap = gains.accel_max   # rad/s^2, governor cap c on the spin-up acceleration
        self.held = False   # the cap limited the last update's acceleration

    @property
    def initialised(self) -> bool:
        return self.x is not None

    def reset(self, value: float, rate: float = 0.0) -> None:
        """Start from ``value`` (usually the measured angle) with ``rate``."""
        self.x = wrap_angle(value) if self.angle else float(value)
        self.v = clip(float(rate), self.gains.rate_max)
        self.spin_cap = self.gains.accel_max
        self.held = False

    def update(self, setpoint: float, dt: float, rate: float | None = None, fin_use: float = 0.0) -> RefSample:
        """Advance by dt (s) toward ``setpoint``; returns the new (value, rate, accel).

        ``rate``: the measured rate (rad/s), ``fin_use``: sgn(b) fin / fin_max of the previous
        command (module doc); without ``rate`` (or with g = 0) the plain filter."""
        g = self.gains
        if self.x is None:
            self.reset(setpoint)
        e = setpoint - self.x
        if self.angle:
            e = wrap_angle(e)
        v_cmd = clip(g.omega / (2.0 * g.zeta) * e, g.rate_max)
        a = clip(2.0 * g.zeta * g.omega * (v_cmd - self.v), g.accel_max)
        self.held = False
        if g.governor_bandwidth > 0.0 and rate is not None and self.v != 0.0:
            sigma = 1.0 if self.v > 0.0 else -1.0
            jerk_dt = g.governor_bandwidth * g.accel_max * dt
            if sigma * float(fin_use) >= 1.0 - 1e-9:
                a_g = clip(g.governor_bandwidth * (float(rate) - self.v), g.accel_max)
                self.spin_cap = max(min(0.0, sigma * a_g), self.spin_cap - jerk_dt)
            else:
                self.spin_cap = min(g.accel_max, self.spin_cap + jerk_dt)
            if sigma * a > self.spin_cap:
                a = sigma * self.spin_cap
                self.held = True
        else:
            self.spin_cap = g.accel_max
        self.v = clip(self.v + a * dt, g.rate_max)
        x = self.x + self.v * dt
        self.x = wrap_angle(x) if self.angle else x
        return RefSample(self.x, self.v, a)
