"""Default gains of the heading and pitch axes (equal to config/lauv_*_controller.yaml).

Every law not named here has its gains dataclass defaults on both axes.

Switching gain from the reachability condition (smc.py, Slotine & Li 1991 eq. 7.20): the fin
effectiveness of the +/-20 % plant lies within beta = 1.2 of the model, the disturbance moment
of scenario 4 (0.3 N m) is 0.14 rad/s^2 of yaw/pitch acceleration and the remaining model
error along the manoeuvres ~0.1 rad/s^2, so F ~ 0.25 rad/s^2; with |u_eq| <= 0.3 rad/s^2 and
eta = 0.1 rad/s^2: k >= 1.2 (0.25 + 0.1) + 0.2 * 0.3 = 0.48 -> k = 0.5 rad/s^2, phi = 0.1 rad/s
(inside-layer bandwidth k/phi = 5 1/s, below the 10 1/s fin servo).
PID: tuned so its nominal 90 deg heading settling time is within 10 % of SMC's (tests).
"""
from __future__ import annotations

import math

from .controller import AxisGains
from .pid import PidGains
from .reference import ReferenceGains


def default_heading_gains() -> AxisGains:
    """Heading gains: reference rate limit 10 deg/s (well inside the 17 deg/s full-rudder turn)."""
    return AxisGains(
        reference=ReferenceGains(omega=0.6, zeta=1.0, rate_max=math.radians(10.0),
                                 accel_max=math.radians(5.0)),
        laws={"pid": PidGains(kp_angle=0.8, ki_angle=0.0, kp_rate=3.0, ki_rate=2.0)},
    )


def default_pitch_gains() -> AxisGains:
    """Pitch gains: reference rate limit 10 deg/s."""
    return AxisGains(
        reference=ReferenceGains(omega=1.0, zeta=1.0, rate_max=math.radians(10.0),
                                 accel_max=math.radians(20.0)),
        laws={"pid": PidGains(kp_angle=1.2, ki_angle=0.1, kp_rate=3.0, ki_rate=2.0)},
    )
