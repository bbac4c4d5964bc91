"""Depth outer loop: depth setpoint -> pitch reference limited to +/-15 deg.

NED, z positive down. To go deeper (z < z_d) the vehicle must pitch nose DOWN (theta < 0),
since z_dot = -u sin(theta) + w cos(theta). Vertical line-of-sight guidance with integral
trim (Fossen 2021 sec. 12.4 applied in the vertical plane):
    e_z = z - z_d
    theta_ref = clip( atan(e_z / Delta) + kd z_dot + c_a atan2(w, u) + theta_i,  +/-theta_max )
    theta_i   = ki int e_z dt   (frozen while theta_ref saturates; |theta_i| <= theta_i_max)
atan2(w, u) is the angle of attack: with it (c_a = 1) the pitch reference is the flight-path
angle the LOS asks for plus the angle of attack, so the vehicle does not have to integrate
its way to the trim; off by default: at the surface w reacts to pitch and the term becomes a
positive feedback. The integral trims the rest of the steady pitch needed against the net buoyancy (B - W = 1 N). The
output feeds the selected pitch law through its reference filter. Explicit state: theta_i.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import X_D, X_THETA, X_U, X_W, clip
from lauv_msgs_py.core.schema import param

from .common import check_finite, check_positive

PITCH_REF_LIMIT = math.radians(15.0)


@dataclass(frozen=True)
class DepthGains:
    """Depth loop gains."""

    lookahead_m: float = param(4.0, "m, LOS lookahead distance Delta")
    kd: float = param(0.2, "rad per m/s, damping on z_dot")
    ki: float = param(0.01, "rad/(m s), integral gain")
    theta_i_max: float = param(5.0, "deg, integral trim limit", name="theta_i_max_deg", deg=True)
    theta_max: float = param(15.0, "deg, pitch reference limit (<= 15 deg; PITCH_REF_LIMIT)", name="theta_max_deg", deg=True)
    aoa_feedforward: float = param(0.0, "-, weight c_a of the angle of attack term")

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "lookahead_m", "theta_i_max", "theta_max")
        check_positive(self, "kd", "ki", "aoa_feedforward", allow_zero=True)
        if self.theta_max > PITCH_REF_LIMIT + 1e-12:
            raise ParameterError("theta_max", self.theta_max, "must be <= 15 deg")


class DepthLoop:
    """``update(x, depth_ref_m, dt) -> theta_ref (rad)``; explicit state ``theta_i`` (rad)."""

    def __init__(self, gains: DepthGains):
        self.gains = gains
        self.theta_i = 0.0

    def reset(self) -> None:
        self.theta_i = 0.0

    def update(self, x, depth_ref_m: float, dt: float) -> float:
        g = self.gains
        z = float(x[X_D])
        theta, u, w = float(x[X_THETA]), float(x[X_U]), float(x[X_W])
        z_dot = -u * math.sin(theta) + w * math.cos(theta)
        e_z = z - depth_ref_m
        raw = (math.atan(e_z / g.lookahead_m) + g.kd * z_dot
               + g.aoa_feedforward * math.atan2(w, max(u, 0.1)))
        out = raw + self.theta_i
        ref = clip(out, g.theta_max)
        if g.ki > 0.0 and (ref == out or (out > 0) != (e_z > 0)):
            self.theta_i = clip(self.theta_i + g.ki * e_z * dt, g.theta_i_max)
        return ref
