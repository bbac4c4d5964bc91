"""Reference filter: a rate- and acceleration-limited second-order model (Fossen 2021 sec. 12.1.1).

    v_cmd   = clip(omega / (2 zeta) * e, +/-rate_max),   e = setpoint - x_d (smallest signed angle
                                                           for heading)
    x_d_ddot = clip(2 zeta omega (v_cmd - x_d_dot), +/-accel_max)

Without the limits this is x_d_ddot + 2 zeta omega x_d_dot + omega^2 (x_d - setpoint) = 0.
It shapes setpoint steps into a smooth (x_d, x_d_dot, x_d_ddot) that the laws track; the
heading rate is limited to at most 30 deg/s (PARAMETERS.md; the default limits are derived
from what the rudder can turn at 1.2 m/s, gains.py). Explicit state (x_d, x_d_dot); ``update`` returns a RefSample.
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

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "omega", "zeta", "rate_max", "accel_max")
        if self.rate_max > HEADING_RATE_LIMIT + 1e-12:
            raise ParameterError("rate_max", self.rate_max, "must be <= 30 deg/s")


class ReferenceFilter:
    """Second-order rate/accel limited reference; ``angle=True`` wraps errors and output."""

    def __init__(self, gains: ReferenceGains, angle: bool = False):
        self.gains = gains
        self.angle = angle
        self.x = None       # rad, filtered reference (None until reset)
        self.v = 0.0        # rad/s

    @property
    def initialised(self) -> bool:
        return self.x is not None

    def reset(self, value: float, rate: float = 0.0) -> None:
        """Start from ``value`` (usually the measured angle) with ``rate``."""
        self.x = wrap_angle(value) if self.angle else float(value)
        self.v = clip(float(rate), self.gains.rate_max)

    def update(self, setpoint: float, dt: float) -> RefSample:
        """Advance by dt (s) toward ``setpoint``; returns the new (value, rate, accel)."""
        g = self.gains
        if self.x is None:
            self.reset(setpoint)
        e = setpoint - self.x
        if self.angle:
            e = wrap_angle(e)
        v_cmd = clip(g.omega / (2.0 * g.zeta) * e, g.rate_max)
        a = clip(2.0 * g.zeta * g.omega * (v_cmd - self.v), g.accel_max)
        self.v = clip(self.v + a * dt, g.rate_max)
        x = self.x + self.v * dt
        self.x = wrap_angle(x) if self.angle else x
        return RefSample(self.x, self.v, a)
