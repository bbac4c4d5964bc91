"""Speed loop: propeller rpm = steady speed map + PI on the surge error.

    rpm = clip( steady_rpm(u_d) + kp (u_d - u) + ki int (u_d - u) dt,  [0, rpm_max] )
``steady_rpm`` (lauv_dynamics.core.thruster) inverts the steady thrust = surge drag balance
(design eq. 2.49), so the PI only trims model error and currents. Anti-windup: the integral
is frozen while the command saturates and is clamped to |ki int| <= i_max_rpm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lauv_dynamics.core.thruster import steady_rpm, steady_speed, surge_drag, thrust
from lauv_msgs_py.core.gnc import X_U, clip
from lauv_msgs_py.core.schema import param

from .common import check_finite, check_positive


@dataclass(frozen=True)
class SpeedGains:
    """Speed loop gains."""

    kp: float = param(300.0, "rpm per m/s")
    ki: float = param(60.0, "rpm per m")
    i_max_rpm: float = param(400.0, "rpm, integral contribution limit")

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "i_max_rpm")
        check_positive(self, "kp", "ki", allow_zero=True)


class SpeedController:
    """``update(x, speed_ref_mps, dt) -> rpm``; explicit state ``integral`` (m)."""

    def __init__(self, gains: SpeedGains, params):
        self.gains = gains
        self.p = params
        self.integral = 0.0

    def reset(self) -> None:
        self.integral = 0.0

    def update(self, x, speed_ref_mps: float, dt: float) -> float:
        g = self.gains
        if speed_ref_mps <= 0.0:
            self.integral = 0.0
            return 0.0
        e = speed_ref_mps - float(x[X_U])
        ff = float(steady_rpm(speed_ref_mps, self.p))
        raw = ff + g.kp * e + g.ki * self.integral
        cmd = min(max(raw, 0.0), self.p.rpm_max)
        if g.ki > 0.0 and (cmd == raw or (raw > cmd) != (e > 0)):
            lim = g.i_max_rpm / g.ki
            self.integral = clip(self.integral + e * dt, lim)
        return cmd



class SurgeModel:
    """Water-relative surge speed estimate from the propeller command (nominal surge equation).

        (m - X_udot) u_w_dot = T(rpm, u_w) + X_u u_w + X_uu |u_w| u_w      (design eqs. 2.49, 2.25)
    integrated with the commanded rpm (first-order propeller lag as in the plant servo). The
    heading and pitch laws evaluate their reduced models at this speed: a horizontal current
    changes the speed over ground (what odometry measures) but not the speed through the
    water that the fin forces and the damping depend on. Explicit state: u_w (m/s), rpm (rpm).
    """

    def __init__(self, params, u0_mps: float | None = None):
        self.p = params
        self.u_w = u0_mps
        self.rpm = None

    @property
    def initialised(self) -> bool:
        return self.u_w is not None

    def reset(self, u0_mps: float, rpm0: float | None = None) -> None:
        self.u_w = float(u0_mps)
        self.rpm = float(steady_rpm(u0_mps, self.p)) if rpm0 is None else float(rpm0)

    def update(self, rpm_cmd: float, dt: float) -> float:
        """Advance by dt with the commanded rpm; returns u_w (m/s)."""
        p = self.p
        if self.u_w is None:
            self.reset(float(steady_speed(rpm_cmd, p)), rpm_cmd)
        cmd = min(max(float(rpm_cmd), 0.0), p.rpm_max)
        self.rpm += (1.0 - math.exp(-dt / p.prop_time_constant_s)) * (cmd - self.rpm)
        u = self.u_w
        acc = (thrust(self.rpm, u, p) - surge_drag(u, p)) / (p.m - p.X_udot)
        self.u_w = max(0.0, u + dt * acc)
        return self.u_w
