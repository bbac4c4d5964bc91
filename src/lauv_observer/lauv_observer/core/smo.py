"""Sliding-mode observer for the LAUV steering and diving subsystems.

Slotine, Hedrick & Misawa (1987), "On sliding observers for nonlinear systems" (J. Dyn. Sys.
Meas. Control 109), in the practical form of Slotine & Li (1991, sec. 7.2 boundary layers)::

    x_hat_dot = f(x_hat, u_cmd) + L e + K sat(e / Phi),     e = y - C x_hat

- ``f``: the reduced nonlinear model of ``lauv_dynamics.core.reduced`` driven by the applied fin
  COMMANDS passed through the nominal servo model (the observer never sees the true fins),
  with the Euler kinematics of the other subsystem's estimates (Fossen 2021, eq. 2.41);
- states: steering x = [v, r, psi, d_r], diving x = [w, q, theta, z, d_q]; d_r, d_q are
  constant-acceleration disturbances (r_dot += d_r, q_dot += d_q) that absorb slowly varying
  model error (the +-20 % plant of scenario 2); with 3 / 4 poles they are left out;
- ``L``: a Luenberger gain placing eig(A - L C) of the linearisation at ``poles``;
- ``K sat(e/Phi)``: the switching term. Outside the boundary layer |e| > Phi it is the bounded
  discontinuous injection +-K that forces e onto the sliding surface e = 0 in finite time
  despite model error smaller than K; on the surface the equivalent injection makes the
  unmeasured states (rate, sway / heave) converge at the rate K_i / K_y, independently of the
  model error that is matched by the switching.

Why the boundary layer. With a pure sign(e) the injection flips between +K and -K at every
sample once e reaches zero: the measured estimate chatters by K dt, and that chatter is
integrated into the unmeasured states (the rate gets the +-K_r kicks, the sway the +-K_v
kicks), so their estimates are sheared into a high-frequency saw-tooth about the truth whose
amplitude depends on the sample time and on the sign of the measurement noise, not on its
size; a single noisy sample costs a full +-K. Replacing sign(e) by sat(e/Phi) makes the
injection continuous: inside |e| < Phi it is the linear high gain K/Phi (total gain
L_s = L + K/Phi, placed at ``sliding_poles``), which low-pass filters the noise instead of
shearing the state estimates, at the price of a residual error of order Phi instead of exact
sliding. Outside the layer the injection saturates at K, so outliers and large initial errors
cannot kick the rate estimates harder than K (robustness a linear observer of the same small-
error gain lacks).

Discretisation (measurement period dt): predict with RK4 of f (lauv_dynamics integrator), then inject
``x += dt (L e + K sat(e/Phi))`` with e the innovation of the new measurement.

Gains are re-designed per 0.05 m/s of estimated speed on the linearisation of
``reduced.steering_linear`` / ``diving_linear`` (augmented with the disturbance states).

Observability: the rank of [C; C A; ...; C A^(n-1)] of the linearisation is checked
(``observability_rank``) for steering with y = psi and diving with y = (theta, z), with and
without the disturbance states (tests/test_observer_core.py).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.signal import place_poles

from lauv_dynamics.core import reduced
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.frames import wrap_angle

from .params import SmoGains

#: output matrices: steering y = psi of x = [v, r, psi]; diving y = (theta, z) of x = [w, q, theta, z]
C_STEERING = np.array([[0.0, 0.0, 1.0]])
C_DIVING = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def augment(A, C, row: int):
    """Append a constant disturbance acceleration d to state ``row`` (x_dot[row] += d, d_dot = 0)."""
    n = A.shape[0]
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[row, n] = 1.0
    Ca = np.hstack([C, np.zeros((C.shape[0], 1))])
    return Aa, Ca


def observability_matrix(A, C) -> np.ndarray:
    """O = [C; C A; ...; C A^(n-1)] of the pair (A, C) (Kalman rank test)."""
    A = np.asarray(A, dtype=float)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    blocks, M = [], C
    for _ in range(A.shape[0]):
        blocks.append(M)
        M = M @ A
    return np.vstack(blocks)


def observability_rank(A, C) -> int:
    """Numerical rank of the observability matrix (full rank n = observable)."""
    return int(np.linalg.matrix_rank(observability_matrix(A, C)))


def sat(x):
    """Saturation function sat(x) = clip(x, -1, 1) (Slotine & Li 1991, eq. 7.21)."""
    return np.clip(x, -1.0, 1.0)


def luenberger_gain(A, C, poles) -> np.ndarray:
    """Gain L (n, m) with eig(A - L C) = poles (pole placement on the dual pair (A', C'))."""
    A = np.asarray(A, dtype=float)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if observability_rank(A, C) < A.shape[0]:
        raise ParameterError("poles", tuple(poles), "the linearisation is not observable")
    return place_poles(A.T, C.T, np.asarray(poles, dtype=float)).gain_matrix.T


@dataclass(frozen=True)
class SmoDesign:
    """Designed gains of one subsystem at one forward speed."""

    L: np.ndarray      # (n, m) Luenberger gain, 1/s per output unit
    K: np.ndarray      # (n, m) switching gain, state units / s
    phi: np.ndarray    # (m,) boundary layer half-widths, output units
    u: float           # m/s, forward speed of the design


def design(A, C, gains: SmoGains, u: float) -> SmoDesign:
    """L from ``gains.poles``; K = scale * Phi (L_s - L) with L_s from ``gains.sliding_poles``."""
    L = luenberger_gain(A, C, gains.poles)
    Ls = luenberger_gain(A, C, gains.sliding_poles)
    phi = np.asarray(gains.boundary_layer, dtype=float)
    K = gains.switching_scale * (Ls - L) * phi[None, :]
    return SmoDesign(L=L, K=K, phi=phi, u=float(u))


def injection(e, d: SmoDesign) -> np.ndarray:
    """Correction L e + K sat(e / Phi), state units / s; e (m,) innovation."""
    e = np.asarray(e, dtype=float)
    return d.L @ e + d.K @ sat(e / d.phi)


_U_QUANTUM = 0.05   # m/s: gains are re-designed when the speed estimate moves by this much


@lru_cache(maxsize=256)
def _design_cached(kind: str, u_q: float, p, gains: SmoGains) -> SmoDesign:
    lin = reduced.steering_linear(p, u_q) if kind == "steering" else reduced.diving_linear(p, u_q)
    C = C_STEERING if kind == "steering" else C_DIVING
    A = lin.A
    if len(gains.poles) == A.shape[0] + 1:
        A, C = augment(A, C, 1)
    return design(A, C, gains, u_q)


def quantise_speed(u: float) -> float:
    """Speed rounded to the 0.05 m/s grid the gains are designed on (>= 0)."""
    return round(max(0.0, float(u)) / _U_QUANTUM) * _U_QUANTUM


def design_at(kind: str, u: float, p, gains: SmoGains) -> SmoDesign:
    """Gains of ``kind`` ('steering' or 'diving') at the speed u rounded to 0.05 m/s (cached)."""
    return _design_cached(kind, quantise_speed(u), p, gains)


def steering_f(x, rudder: float, u: float, q: float, phi: float, theta: float, p) -> np.ndarray:
    """Steering prediction [v_dot, r_dot, psi_dot] (m/s^2, rad/s^2, rad/s).

    Dynamics from ``reduced.steering_accel``; heading kinematics with the estimated roll, pitch
    and pitch rate, psi_dot = (q sin phi + r cos phi) / cos theta (Fossen 2021, eq. 2.41).
    """
    v, r = x[0], x[1]
    f, g = reduced.steering_accel(v, r, u, p)
    acc = f + g * rudder
    psi_dot = (q * np.sin(phi) + r * np.cos(phi)) / max(np.cos(theta), 0.1)
    if len(x) == 4:
        return np.array([acc[0], acc[1] + x[3], psi_dot, 0.0])
    return np.array([acc[0], acc[1], psi_dot])


def diving_f(x, elevator: float, u: float, v: float, r: float, phi: float, p) -> np.ndarray:
    """Diving prediction [w_dot, q_dot, theta_dot, z_dot] (m/s^2, rad/s^2, rad/s, m/s).

    Dynamics from ``reduced.diving_accel``; kinematics theta_dot = q cos phi - r sin phi and
    z_dot = -u sin theta + v cos theta sin phi + w cos theta cos phi (Fossen 2021, eqs. 2.19, 2.41);
    ``u, v, w`` water-relative (the irrotational current here is horizontal).
    """
    w, q, theta = x[0], x[1], x[2]
    f, g = reduced.diving_accel(w, q, theta, u, p)
    acc = f + g * elevator
    ct = np.cos(theta)
    out = [acc[0], acc[1], q * np.cos(phi) - r * np.sin(phi),
           -u * np.sin(theta) + v * ct * np.sin(phi) + w * ct * np.cos(phi)]
    if len(x) == 5:
        out[1] += x[4]
        out.append(0.0)
    return np.array(out)


def steering_innovation(x, psi_meas: float) -> np.ndarray:
    """Heading innovation (1,), wrapped to [-pi, pi) so it is continuous across +-180 deg."""
    return np.array([wrap_angle(psi_meas - x[2])])


def diving_innovation(x, theta_meas: float | None, z_meas: float | None) -> np.ndarray:
    """Innovation (theta, z); a missing measurement contributes zero."""
    return np.array([0.0 if theta_meas is None else theta_meas - x[2],
                     0.0 if z_meas is None else z_meas - x[3]])


def correct(x, e, d: SmoDesign, dt: float) -> np.ndarray:
    """Injection step x + dt (L e + K sat(e/Phi)) (new array)."""
    return np.asarray(x, dtype=float) + dt * injection(e, d)
