"""Reference filter: a rate- and acceleration-limited second-order model (Fossen 2021 sec. 12.1.1)
with a saturation governor.

    v_cmd   = clip(omega / (2 zeta) * e, +/-rate_max),   e = setpoint - x_d (smallest signed angle
                                                           for heading)
    a_nom   = clip(2 zeta omega (v_cmd - x_d_dot), +/-accel_max)

Without the limits this is x_d_ddot + 2 zeta omega x_d_dot + omega^2 (x_d - setpoint) = 0.
It shapes setpoint steps into a smooth (x_d, x_d_dot, x_d_ddot) that the laws track; the
heading rate is limited to at most 30 deg/s (PARAMETERS.md; the default limits are derived
from what the rudder can turn at 1.2 m/s, gains.py).

Saturation governor (``governor_bandwidth`` = g > 0; a reference governor in the sense of
Fossen 2021 sec. 12.1, saturating elements driven by the actuator state): the fin authority
scales with the square of the speed through the water, so a reference whose limits hold at
the design speed asks a slower vehicle (or a weaker plant) for a turn it cannot make; x_d
would then run away from the vehicle and the laws would track a trajectory that no fin
angle can follow. The owner passes, with each update, the measured rate y_dot and
``push`` = sgn(b * fin) of the previous command if the fin was at its limit (0 otherwise;
b = the fin effectiveness of the rate equation): the direction in which the saturated fin
accelerates the axis. While the fin is saturated pushing along the reference's motion
(push = sgn(x_d_dot) = sigma), the reference may not spin up and its rate is pulled
towards the measured one:
    a_g     = clip(g (y_dot - x_d_dot), +/-accel_max)
    sigma x_d_ddot = min(sigma a_nom, 0, sigma a_g)
otherwise x_d_ddot = a_nom. So while saturated, |x_d_dot| does not grow, and if it exceeds
|y_dot| it decays towards it as a first-order lag of time constant 1/g (as fast as
accel_max allows): the lead of x_d over the measured angle stays bounded by its value at
the onset plus |x_d_dot - y_dot| / g at the onset (for a slowly varying y_dot), instead of
growing as the integral of the rate deficit. Deceleration (sigma a_nom < 0) is never held
back, so the approach to the setpoint and the absence of overshoot of x_d are those of the
plain filter. Off the limit the filter is the plain one: a vehicle that can follow never
sees the governor. Explicit state (x_d, x_d_dot); ``update`` returns a RefSample.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import clip, wrap_angle

from .common import RefSample, check_finite, check_positive

#: hard upper bound on any heading reference rate (PARAMETERS.md guidance limit)
HEADING_RATE_LIMIT = math.radians(30.0)


@dataclass(frozen=True)
class ReferenceGains:
    """Reference model parameters."""

    omega: float = 0.6                          # rad/s, natural frequency
    zeta: float = 1.0                           # -, damping ratio
    rate_max: float = math.radians(10.0)        # rad/s, reference rate limit
    accel_max: float = math.radians(5.0)        # rad/s^2, reference acceleration limit
    governor_bandwidth: float = 0.0             # 1/s, pull of x_d_dot to the measured rate while the fin saturates (0 = off)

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
        self.held = False   # the governor held the reference back in the last update

    @property
    def initialised(self) -> bool:
        return self.x is not None

    def reset(self, value: float, rate: float = 0.0) -> None:
        """Start from ``value`` (usually the measured angle) with ``rate``."""
        self.x = wrap_angle(value) if self.angle else float(value)
        self.v = clip(float(rate), self.gains.rate_max)
        self.held = False

    def update(self, setpoint: float, dt: float, rate: float | None = None, push: float = 0.0) -> RefSample:
        """Advance by dt (s) toward ``setpoint``; returns the new (value, rate, accel).

        ``rate``: the measured rate (rad/s) and ``push``: sgn(b * fin) of the previous command
        if it was at the fin limit, else 0 (module doc); the governor acts only with both."""
        g = self.gains
        if self.x is None:
            self.reset(setpoint)
        e = setpoint - self.x
        if self.angle:
            e = wrap_angle(e)
        v_cmd = clip(g.omega / (2.0 * g.zeta) * e, g.rate_max)
        a = clip(2.0 * g.zeta * g.omega * (v_cmd - self.v), g.accel_max)
        self.held = False
        if g.governor_bandwidth > 0.0 and rate is not None and push != 0.0 and push * self.v > 0.0:
            sigma = 1.0 if self.v > 0.0 else -1.0
            a_g = clip(g.governor_bandwidth * (float(rate) - self.v), g.accel_max)
            a_held = sigma * min(sigma * a, 0.0, sigma * a_g)
            self.held = a_held != a
            a = a_held
        self.v = clip(self.v + a * dt, g.rate_max)
        x = self.x + self.v * dt
        self.x = wrap_angle(x) if self.angle else x
        return RefSample(self.x, self.v, a)
