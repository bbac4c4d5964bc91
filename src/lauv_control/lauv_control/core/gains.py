"""Default gains of the heading and pitch axes (the controllers' declared defaults).

Every law not named here has its gains dataclass defaults on both axes.

Switching gain from the reachability condition (smc.py, Slotine & Li 1991 eq. 7.20): the fin
effectiveness of the +/-20 % plant lies within beta = 1.2 of the model, the disturbance moment
of scenario 4 (0.3 N m) is 0.14 rad/s^2 of yaw/pitch acceleration and the remaining model
error along the manoeuvres ~0.1 rad/s^2, so F ~ 0.25 rad/s^2; with |u_eq| <= 0.3 rad/s^2 and
eta = 0.1 rad/s^2: k >= 1.2 (0.25 + 0.1) + 0.2 * 0.3 = 0.48 -> k = 0.5 rad/s^2, phi = 0.1 rad/s
(inside-layer bandwidth k/phi = 5 1/s, below the 10 1/s fin servo).
Disturbance bound: |d_hat| <= d_margin * fin authority (common.AxisModel.authority), d_margin
= 1.5 >= 1.2 (fin effectiveness of the +/-20 % plant) plus the terms the steady-state count
leaves out (k, lambda_i e).

Heading reference filter, from the turn authority of the nominal plant at u = 1.2 m/s
(reduced.steering_accel, steady turn r_dot = v_dot = 0): full rudder (25 deg) turns it at
r_max = 17.4 deg/s, and a steady turn at r needs delta_ss(r) (13 deg/s: 17.2 deg); the linear
model's Nomoto constants are K = 1.0 (rad/s per rad) and T = T1 + T2 - T3 = 0.66 s.
- rate_max = 13 deg/s = 0.75 r_max: a quarter of the turn authority stays for a fin
  effectiveness up to 20 % below the model's, the disturbance and the model error;
- accel_max = 6 deg/s^2: at the end of the spin-up, the Nomoto rudder
  delta_ss(rate_max) + T accel_max / K = 17.2 + 4.0 = 21.2 deg = 0.85 fin_max (15 % in reserve);
  each switch of x_d_ddot between 0 and +/-accel_max appears in the equivalent control as a
  fin step accel_max / |b| (2.3 deg), which bounds the rudder total variation a turn adds;
- omega = 1.5 rad/s, zeta = 1: no overshoot of x_d; the linear tail below
  2 zeta rate_max / omega = 17 deg closes with the double pole at -omega, so x_d itself
  reaches 2 % of a 90 deg step about 8.7 s after it;
- governor_bandwidth g = 2 zeta omega = 3 1/s (reference.py): these limits hold at the design
  speed, but the full-rudder turn rate falls roughly as u^2 (at 1.0 m/s through the water the
  nominal plant turns at most 12.4 deg/s, at 0.88 m/s 9.7 deg/s, both below rate_max), and a
  horizontal current moves the speed through the water away from the speed over ground that
  the speed loop holds. While the rudder is at its limit along the turn the governor stops the
  reference's spin-up within 1/g = 0.33 s and pulls its rate to the measured yaw rate with the
  filter's own rate-loop bandwidth 2 zeta omega; the cap moves at the jerk g accel_max
  = 18 deg/s^3, i.e. at most 0.36 deg/s^2 per 50 Hz period, a fin change of
  0.36 / |b| deg (0.14 deg at 1.2 m/s) in the equivalent control; the same for every law.
The pitch reference keeps the plain filter (governor_bandwidth 0).
PID: tuned so its nominal 90 deg heading settling time is within 10 % of SMC's (tests).
"""
from __future__ import annotations

import math

from .controller import AxisGains
from .pid import PidGains
from .reference import ReferenceGains


def default_heading_gains() -> AxisGains:
    """Heading gains: reference 13 deg/s, 6 deg/s^2 from the turn authority, saturation governor (module doc)."""
    return AxisGains(
        reference=ReferenceGains(omega=1.5, zeta=1.0, rate_max=math.radians(13.0),
                                 accel_max=math.radians(6.0), governor_bandwidth=3.0),
        laws={"pid": PidGains(kp_angle=0.8, ki_angle=0.0, kp_rate=3.0, ki_rate=2.0)},
    )


def default_pitch_gains() -> AxisGains:
    """Pitch gains: reference rate limit 10 deg/s."""
    return AxisGains(
        reference=ReferenceGains(omega=1.0, zeta=1.0, rate_max=math.radians(10.0),
                                 accel_max=math.radians(20.0)),
        laws={"pid": PidGains(kp_angle=1.2, ki_angle=0.1, kp_rate=3.0, ki_rate=2.0)},
    )
