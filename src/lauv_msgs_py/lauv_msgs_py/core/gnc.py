"""GNC primitives, one home: rotation R_b^n, skew matrix, angle wrapping, saturation and clipping,
and the layout of the state vectors (index constants).

Conventions (Fossen 2021, ch. 2; docs/frames.md): earth frame NED, body frame FRD, ZYX Euler
angles Theta = (phi, theta, psi) (roll, pitch, yaw, rad). The 6-DOF state is
x = [eta, nu] (12,), eta = [n, e, d, phi, theta, psi] (m, rad), nu = [u, v, w, p, q, r]
(m/s, rad/s, FRD). The reduced models (``lauv_dynamics.core.reduced``, Healey & Lienard 1993)
use steer = [v, r, psi] and dive = [w, q, theta, z]; the observer appends a disturbance
acceleration to each (steer = [v, r, psi, d_r], dive = [w, q, theta, z, d_q]) and keeps
roll = [phi, p, d].
"""
from __future__ import annotations

import math

import numpy as np

# --- state layout: indices into x = [eta, nu] (12,) --------------------------------------------
X_N, X_E, X_D, X_PHI, X_THETA, X_PSI = range(6)          # eta: position NED (m), Euler angles (rad)
X_U, X_V, X_W, X_P, X_Q, X_R = range(6, 12)              # nu: body velocity FRD (m/s), rates (rad/s)
ETA = slice(0, 6)
NU = slice(6, 12)
POS = slice(0, 3)        # eta[POS] = (n, e, d)
ATT = slice(3, 6)        # eta[ATT] = (phi, theta, psi); also nu[ATT] = (p, q, r)
LIN = slice(0, 3)        # nu[LIN] = (u, v, w)
# indices into the reduced states
STEER_V, STEER_R, STEER_PSI = range(3)                   # steer = [v, r, psi] (m/s, rad/s, rad)
STEER_D = 3                                              # the observer's yaw disturbance d_r (rad/s^2)
DIVE_W, DIVE_Q, DIVE_THETA, DIVE_Z = range(4)            # dive = [w, q, theta, z] (m/s, rad/s, rad, m)
DIVE_D = 4                                               # the observer's pitch disturbance d_q (rad/s^2)
ROLL_PHI, ROLL_P, ROLL_D = range(3)                      # roll = [phi, p, d] (the observer's roll state)


def wrap_angle(angle):
    """Smallest signed angle: map any real angle (rad) to [-pi, pi) (Fossen's ``ssa``)."""
    if type(angle) is float or type(angle) is np.float64:
        # a scalar: Python's float % is the same IEEE operation as numpy's remainder
        return float((angle + math.pi) % (2.0 * math.pi) - math.pi)
    a = np.asarray(angle, dtype=float)
    out = (a + np.pi) % (2.0 * np.pi) - np.pi
    return float(out) if out.ndim == 0 else out


def rotation_entries(phi: float, theta: float, psi: float) -> tuple:
    """The nine entries of ``R_b^n(Theta)`` row by row, floats (Fossen 2021, eq. 2.18)."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return (cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,
            spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,
            -sth, cth * sphi, cth * cphi)


def euler_to_rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """``R_b^n(Theta)`` for ZYX Euler angles, rad (Fossen 2021, eq. 2.18)."""
    return np.array(rotation_entries(phi, theta, psi)).reshape(3, 3)


def skew(a) -> np.ndarray:
    """S(a) (3, 3) with S(a) b = a x b (Fossen 2021, eq. 2.10)."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def sat(x):
    """Unit saturation sat(x) = min(max(x, -1), 1) (boundary layer, Slotine & Li 1991 eq. 7.21).

    A float gives a float (the control laws' scalar path); an array gives an array.
    """
    if isinstance(x, float):
        return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)
    return np.minimum(np.maximum(x, -1.0), 1.0)   # = np.clip, without its dispatch layers


def clip(x: float, lim: float) -> float:
    """Symmetric clip of a float to [-lim, lim] (lim >= 0)."""
    return -lim if x < -lim else (lim if x > lim else x)


def clamp(x: float, lo: float, hi: float) -> float:
    """Clip of a float to [lo, hi] (lo <= hi)."""
    return lo if x < lo else (hi if x > hi else x)
