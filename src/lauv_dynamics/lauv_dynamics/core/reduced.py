"""Reduced steering and diving models of the LAUV at a forward speed u (Healey & Lienard 1993).

The 6-DOF model (Fossen 2021, eqs. 2.25-2.55 / 6.x) split into two decoupled subsystems, with
surge speed ``u`` held constant, roll neglected (phi = p = 0) and the other subsystem at rest:

- steering: x = [v, r, psi] (m/s, rad/s, rad), input rudder delta_r (rad);
- diving:   x = [w, q, theta, z] (m/s, rad/s, rad, m down), input elevator delta_s (rad).

Both are written as mass matrix times acceleration = hydrodynamic + Coriolis + restoring + fin
force, with the same terms and signs as the full model of ``model.py``:

steering (origin at CB, r_g = [x_g, 0, z_g]):
    [m - Y_vdot, m x_g; m x_g, I_zz - N_rdot] [v_dot; r_dot] =
      [ (Y_v + Y_uv u) v + Y_vv|v|v + (Y_r + Y_ur u) r + Y_rr|r|r - (m - c_A X_udot) u r + Y_uudr u|u| dr ;
        (N_v + N_uv u) v + N_vv|v|v + (N_r + N_ur u) r + N_rr|r|r + c_A (Y_vdot - X_udot) u v
        - m x_g u r + N_uudr u|u| dr ]
    psi_dot = r
diving:
    [m - Z_wdot, -m x_g; -m x_g, I_yy - M_qdot] [w_dot; q_dot] =
      [ (Z_w + Z_uw u) w + Z_ww|w|w + (Z_q + Z_uq u) q + Z_qq|q|q + (m - c_A X_udot) u q
        + m z_g q^2 + (W - B) cos(theta) + Z_uuds u|u| ds ;
        (M_w + M_uw u) w + M_ww|w|w + (M_q + M_uq u) q + M_qq|q|q + c_A (X_udot - Z_wdot) u w
        - m z_g q w - m x_g u q - z_g W sin(theta) - x_g W cos(theta) + M_uuds u|u| ds ]
    theta_dot = q,  z_dot = -u sin(theta) + w cos(theta)

``c_A`` (argument ``added_mass_coriolis``, default ``ADDED_MASS_CORIOLIS``) switches the
added-mass Coriolis/centripetal terms C_A(nu) nu (Fossen 2021 eq. 6.43; the Munk moments
(Y_vdot - X_udot) u v and (X_udot - Z_wdot) u w). The default (on) equals what ``model.py`` uses
(C_A(nu_r) nu_r in full); a test compares these right-hand sides with ``model.nu_dot``. With the
Munk moment the steady full-rudder turn at 1.2 m/s is ~17 deg/s (PARAMETERS.md's 9.3 deg/s is
the figure without it).

API (all pure functions, inputs never mutated, float arrays returned):
- ``steering_accel(v, r, u, p) -> (f (2,), g (2,))`` with [v_dot, r_dot] = f + g * rudder;
- ``diving_accel(w, q, theta, u, p) -> (f (2,), g (2,))`` with [w_dot, q_dot] = f + g * elevator;
- ``steering_rhs(x, rudder, u, p) -> (3,)``, ``diving_rhs(x, elevator, u, p) -> (4,)``: nonlinear;
- ``steering_linear(p, u) -> LinearModel``, ``diving_linear(p, u) -> LinearModel``: the
  linearisation about v = r = psi = 0 (resp. w = q = theta = 0) x_dot = A x + B delta + d, where
  the constant d carries the net buoyancy (diving only).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: added-mass Coriolis terms included by default (must agree with model.py; a test checks)
ADDED_MASS_CORIOLIS = True

STEERING_STATES = ("v", "r", "psi")
DIVING_STATES = ("w", "q", "theta", "z")


@dataclass(frozen=True)
class LinearModel:
    """Affine linear reduced model x_dot = A x + B delta + d at forward speed u."""

    A: np.ndarray        # (n, n) state matrix, SI
    B: np.ndarray        # (n,) input vector, per rad of fin angle
    d: np.ndarray        # (n,) constant term (net buoyancy), SI
    u: float             # m/s, forward speed of the linearisation
    states: tuple        # state names, e.g. ("v", "r", "psi")


_MINV_CACHE: dict = {}


def _minv(p, which: str) -> np.ndarray:
    """Cached inverse of the steering/diving mass matrix of ``p`` (params are frozen)."""
    key = (id(p), which)
    hit = _MINV_CACHE.get(key)
    if hit is None or hit[0] is not p:
        m = steering_mass(p) if which == "s" else diving_mass(p)
        if len(_MINV_CACHE) > 256:
            _MINV_CACHE.clear()
        mi = np.linalg.inv(m)
        hit = (p, mi, tuple(float(a) for a in mi.ravel()))
        _MINV_CACHE[key] = hit
    return hit[1]


def _minv_floats(p, which: str):
    hit = _MINV_CACHE.get((id(p), which))
    if hit is None or hit[0] is not p:
        _minv(p, which)
        hit = _MINV_CACHE[(id(p), which)]
    return hit[2]


def _c_a(added_mass_coriolis) -> float:
    flag = ADDED_MASS_CORIOLIS if added_mass_coriolis is None else added_mass_coriolis
    return 1.0 if flag else 0.0


def steering_mass(p) -> np.ndarray:
    """Sway-yaw mass matrix M_RB + M_A (2, 2), kg and kg m^2 (Fossen 2021 eqs. 2.27, 2.31)."""
    return np.array([[p.m - p.Y_vdot, p.m * p.x_g],
                     [p.m * p.x_g, p.Izz - p.N_rdot]], dtype=float)


def diving_mass(p) -> np.ndarray:
    """Heave-pitch mass matrix M_RB + M_A (2, 2), kg and kg m^2."""
    return np.array([[p.m - p.Z_wdot, -p.m * p.x_g],
                     [-p.m * p.x_g, p.Iyy - p.M_qdot]], dtype=float)


def steering_accel(v: float, r: float, u: float, p, added_mass_coriolis=None):
    """[v_dot, r_dot] = f + g * rudder for the steering subsystem (see module docstring).

    v sway (m/s), r yaw rate (rad/s), u surge (m/s). Returns (f (2,), g (2,)).
    """
    f0, f1, g0, g1 = steering_accel_floats(v, r, u, p, added_mass_coriolis)
    return np.array([f0, f1]), np.array([g0, g1])


def steering_accel_floats(v: float, r: float, u: float, p, added_mass_coriolis=None) -> tuple:
    """``steering_accel`` as the four floats (f_v, f_r, g_v, g_r), for the small-system fast paths.

    The speed-dependent coefficients, e.g. (Y_v + Y_uv u) and (m - c_A X_udot) u, are the same
    products as in the module's equations, evaluated once per (params, u, c_A) (``_coefficients``)."""
    k = _coefficients(p, u, _c_a(added_mass_coriolis), "s")
    yv, yr, yc, nv, nr, nc, nx, Y_vv, Y_rr, N_vv, N_rr, a, b, c_, d, g0, g1 = k
    av, ar = abs(v), abs(r)
    Y = yv * v + Y_vv * av * v + yr * r + Y_rr * ar * r - yc * r
    N = nv * v + N_vv * av * v + nr * r + N_rr * ar * r + nc * v - nx * r
    return a * Y + b * N, c_ * Y + d * N, g0, g1


_COEF_CACHE: dict = {}


def speed_coefficients(p, u: float, which: str, added_mass_coriolis=None) -> tuple:
    """The speed-dependent coefficient tuple of ``steering_accel_floats`` (``which`` "s") or
    ``diving_accel_floats`` ("d") at forward speed u (m/s), cached: for callers that evaluate the
    accelerations many times at one speed with the same operations (the observer's RK4)."""
    return _coefficients(p, u, _c_a(added_mass_coriolis), which)



def _coefficients(p, u, c: float, which: str) -> tuple:
    """Speed-dependent coefficients of ``steering_accel_floats`` ("s") / ``diving_accel_floats``
    ("d") at (p, u, c_A), cached (params are frozen): each is the sub-expression of the
    equations with the same operation order, so the accelerations keep their values."""
    key = (id(p), u, c, which)
    hit = _COEF_CACHE.get(key)
    if hit is not None and hit[0] is p:
        return hit[1]
    uu = u * abs(u)
    if which == "s":
        a, b, c_, d = _minv_floats(p, "s")
        k = (p.Y_v + p.Y_uv * u, p.Y_r + p.Y_ur * u, (p.m - c * p.X_udot) * u,
             p.N_v + p.N_uv * u, p.N_r + p.N_ur * u, c * (p.Y_vdot - p.X_udot) * u, p.m * p.x_g * u,
             p.Y_vv, p.Y_rr, p.N_vv, p.N_rr, a, b, c_, d,
             (a * p.Y_uudr + b * p.N_uudr) * uu, (c_ * p.Y_uudr + d * p.N_uudr) * uu)
    else:
        a, b, c_, d = _minv_floats(p, "d")
        k = (p.Z_w + p.Z_uw * u, p.Z_q + p.Z_uq * u, (p.m - c * p.X_udot) * u, p.m * p.z_g, p.W - p.B,
             p.M_w + p.M_uw * u, p.M_q + p.M_uq * u, c * (p.X_udot - p.Z_wdot) * u, p.m * p.x_g * u,
             p.z_g * p.W, p.x_g * p.W, p.Z_ww, p.Z_qq, p.M_ww, p.M_qq, a, b, c_, d,
             (a * p.Z_uuds + b * p.M_uuds) * uu, (c_ * p.Z_uuds + d * p.M_uuds) * uu)
    if len(_COEF_CACHE) > 64:
        _COEF_CACHE.clear()
    _COEF_CACHE[key] = (p, k)
    return k


def diving_accel(w: float, q: float, theta: float, u: float, p, added_mass_coriolis=None):
    """[w_dot, q_dot] = f + g * elevator for the diving subsystem (see module docstring).

    w heave (m/s), q pitch rate (rad/s), theta pitch (rad), u surge (m/s).
    """
    f0, f1, g0, g1 = diving_accel_floats(w, q, theta, u, p, added_mass_coriolis)
    return np.array([f0, f1]), np.array([g0, g1])


def diving_accel_floats(w: float, q: float, theta: float, u: float, p, added_mass_coriolis=None, *,
                        cos_theta=None, sin_theta=None) -> tuple:
    """``diving_accel`` as the four floats (f_w, f_q, g_w, g_q); ``cos_theta`` / ``sin_theta``:
    cos / sin of theta when the caller has them (the same values, not computed twice).
    Speed-dependent coefficients as in ``steering_accel_floats``."""
    cth = math.cos(theta) if cos_theta is None else cos_theta
    sth = math.sin(theta) if sin_theta is None else sin_theta
    k = _coefficients(p, u, _c_a(added_mass_coriolis), "d")
    zw, zq, zc, mzg, wb, mw, mq, mc, mx, zgW, xgW, Z_ww, Z_qq, M_ww, M_qq, a, b, c_, d, g0, g1 = k
    aw, aq = abs(w), abs(q)
    Z = zw * w + Z_ww * aw * w + zq * q + Z_qq * aq * q + zc * q + mzg * q * q + wb * cth
    M = (mw * w + M_ww * aw * w + mq * q + M_qq * aq * q + mc * w - mzg * q * w - mx * q
         - zgW * sth - xgW * cth)
    return a * Z + b * M, c_ * Z + d * M, g0, g1


def steering_rhs(x, rudder: float, u: float, p, added_mass_coriolis=None) -> np.ndarray:
    """Nonlinear steering right-hand side: x = [v, r, psi] -> x_dot (3,)."""
    v, r, _ = (float(a) for a in x)
    f, g = steering_accel(v, r, u, p, added_mass_coriolis)
    acc = f + g * float(rudder)
    return np.array([acc[0], acc[1], r])


def diving_rhs(x, elevator: float, u: float, p, added_mass_coriolis=None) -> np.ndarray:
    """Nonlinear diving right-hand side: x = [w, q, theta, z] -> x_dot (4,)."""
    w, q, theta, _ = (float(a) for a in x)
    f, g = diving_accel(w, q, theta, u, p, added_mass_coriolis)
    acc = f + g * float(elevator)
    return np.array([acc[0], acc[1], q, -u * math.sin(theta) + w * math.cos(theta)])


def steering_linear(p, u: float, added_mass_coriolis=None) -> LinearModel:
    """Linear steering model about v = r = 0 at speed u (Healey & Lienard 1993, eq. 3)."""
    c = _c_a(added_mass_coriolis)
    minv = np.linalg.inv(steering_mass(p))
    D = np.array([[p.Y_v + p.Y_uv * u, p.Y_r + p.Y_ur * u - (p.m - c * p.X_udot) * u],
                  [p.N_v + p.N_uv * u + c * (p.Y_vdot - p.X_udot) * u,
                   p.N_r + p.N_ur * u - p.m * p.x_g * u]])
    A = np.zeros((3, 3))
    A[:2, :2] = minv @ D
    A[2, 1] = 1.0
    B = np.zeros(3)
    B[:2] = minv @ np.array([p.Y_uudr, p.N_uudr]) * (u * abs(u))
    return LinearModel(A=A, B=B, d=np.zeros(3), u=float(u), states=STEERING_STATES)


def diving_linear(p, u: float, added_mass_coriolis=None) -> LinearModel:
    """Linear diving model about w = q = theta = 0 at speed u (Healey & Lienard 1993, eq. 5)."""
    c = _c_a(added_mass_coriolis)
    minv = np.linalg.inv(diving_mass(p))
    D = np.array([[p.Z_w + p.Z_uw * u, p.Z_q + p.Z_uq * u + (p.m - c * p.X_udot) * u, 0.0],
                  [p.M_w + p.M_uw * u + c * (p.X_udot - p.Z_wdot) * u,
                   p.M_q + p.M_uq * u - p.m * p.x_g * u, -p.z_g * p.W]])
    A = np.zeros((4, 4))
    A[:2, :3] = minv @ D
    A[2, 1] = 1.0
    A[3, 0] = 1.0
    A[3, 2] = -float(u)
    B = np.zeros(4)
    B[:2] = minv @ np.array([p.Z_uuds, p.M_uuds]) * (u * abs(u))
    d = np.zeros(4)
    d[:2] = minv @ np.array([p.W - p.B, -p.x_g * p.W])
    return LinearModel(A=A, B=B, d=d, u=float(u), states=DIVING_STATES)
