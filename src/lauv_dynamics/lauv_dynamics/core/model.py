"""6-DOF LAUV equations of motion (design source ch. 2; Fossen 2021 ch. 2-6, 10).

    eta_dot = J(eta) nu                                                   (eq. 2.6)
    M_RB nu_dot + M_A nu_r_dot + C_RB(nu) nu + C_A(nu_r) nu_r
                + D(nu_r) nu_r + g(eta) = tau + tau_d                     (eqs. 2.25-2.55)
    nu_r = nu - nu_c,  nu_c = [R^T v_c, 0, 0, 0]                          (eqs. 2.29, 2.62-2.65)

NED earth frame, FRD body frame with origin at the centre of buoyancy (CB), r_G = [x_g, y_g,
z_g]. State x = [eta (6), nu (6)]; actuators = [rudder_rad, elevator_rad, rpm] (ACTUAL
positions after the servo, see actuators.py). M = M_RB + M_A is constant, so nu_dot is
M^-1 times the right-hand side. The ocean current v_c is irrotational and constant in NED
during an evaluation, so nu_c_dot = -omega x (R^T v_c) (Fossen 2021, Property 10.1 setting); a
slowly varying (Gauss-Markov) current is held constant over each step and its own rate is
neglected in nu_c_dot.

Terms (each a small function below, also usable alone):
- C_RB(nu), C_A(nu_r): Fossen 2021 Theorem 3.2 / design eqs. 2.28, 2.32-2.33, the form
  C = [[0, -S(M11 v1 + M12 v2)], [-S(M11 v1 + M12 v2), -S(M21 v1 + M22 v2)]], which is
  skew-symmetric for every argument, so nu^T C nu = 0 exactly (the energy test relies on it).
- damping: linear + quadratic diagonal and the cross terms Y_r, Z_q, M_w, N_v, Y_r|r|, ...
- lift (body + fin, speed scaled): Y_uv u v, Y_ur u r, ... (times u_r).
- fins (eq. 2.51): Y = Y_uudr u|u| delta_r, N = N_uudr u|u| delta_r, Z/M likewise with delta_s.
  Sign: +rudder -> N < 0 -> turns to PORT; +elevator -> M < 0 -> NOSE DOWN.
- thruster (eqs. 2.45-2.50): see thruster.py; along body x, on the centre line (no moment;
  propeller torque is neglected).
- restoring g(eta) (eq. 2.40) with the surface model: the hull is N_SECTIONS equal slices of a
  cylinder of diameter d along body x (length L); a slice at x is at depth z - x sin(theta) and
  contributes (B / N) f(depth), f the submerged fraction of a circular section whose centre is at
  that depth (waterline across the circle; roll and the slant of the slice are neglected). So
  B_eff = (B / N) sum f_i and the centre of buoyancy moves to x_b = sum x_i f_i / sum f_i along
  the body axis: a bow that rises out of the water loses buoyancy and pitches back (waterplane
  stiffness). Fully submerged (every slice deeper than d/2): B_eff = B at the CB; out of the water
  B_eff = 0, so a vehicle that leaves the water only feels its weight and falls back: it never
  flies. With B - W = 1 N the stopped LAUV floats level with its CB at z = 0.0716 m
  (``floating_depth``), 3.4 mm of hull above water; waterplane stiffness there about 580 N/m in
  heave and 55 N m/rad in pitch (vs z_G W = 1.77 N m/rad), which keeps the LAUV level when it
  runs at the surface.

Pitch singularity: J_2 has 1/cos(theta). The LAUV never gets near +/-90 deg (pitch
restoring z_G W, pitch references <= 15 deg); if |cos(theta)| < 1e-6 the model RAISES
``GimbalLockError`` (a ValueError) rather than returning inf (the simulator then logs the
last good state and exits non-zero).

One source of truth for two evaluation modes: ``_derivative`` is written on components, so
it runs on Python floats (one vehicle, ~10 us: ``state_derivative``) or on (N,) arrays
(``state_derivative_batch`` over (N, 12) states for N vehicles at once).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.core.gnc import clamp, euler_to_rotation, skew

from .params import VehicleParams, added_mass, mass_matrix, rigid_body_mass

COS_THETA_MIN = 1e-6
N_SECTIONS = 10      # hull slices of the surface buoyancy model


class GimbalLockError(LauvValueError):
    """Pitch reached +/-90 deg, where the ZYX Euler kinematics J_2(eta) is singular."""


def _ro(a, shape, name) -> np.ndarray:
    arr = np.array(a, dtype=float).reshape(shape)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, a, "must be finite")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Environment:
    """What the water does to the vehicle during one evaluation.

    current_ned: (3,) m/s, earth-frame (NED) current velocity, the direction the water flows TO.
    tau_disturbance: (6,) body-frame generalised force [X, Y, Z, K, M, N] (N, N m), added to tau.
    """

    current_ned: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m/s, NED
    tau_disturbance: np.ndarray = field(default_factory=lambda: np.zeros(6))  # N, N m, FRD

    def __post_init__(self):
        object.__setattr__(self, "current_ned", _ro(self.current_ned, (3,), "current_ned"))
        object.__setattr__(self, "tau_disturbance", _ro(self.tau_disturbance, (6,), "tau_disturbance"))

    @classmethod
    def calm(cls) -> "Environment":
        """No current, no disturbance (one shared instance: it is frozen and read-only)."""
        if cls is not Environment:
            return cls()
        global _CALM
        if _CALM is None:
            _CALM = cls()
        return _CALM


_CALM = None


@dataclass(frozen=True)
class Terms:
    """Switches for the model terms (all on by default; tests switch some off)."""

    coriolis: bool = True      # C_RB(nu) nu + C_A(nu_r) nu_r
    damping: bool = True       # linear + quadratic damping incl. cross terms
    lift: bool = True          # body + fin lift times u_r
    restoring: bool = True     # g(eta)
    surface: bool = True       # buoyancy falls with the emerged hull fraction
    fins: bool = True          # fin forces times u_r |u_r|
    thrust: bool = True        # propeller thrust
    current: bool = True       # nu_r = nu - nu_c
    disturbance: bool = True   # tau_d


ALL_TERMS = Terms()


#: the VehicleParams fields ``_derivative`` reads, in the order of ``_Consts.p_values``
_P_NAMES = ('B', 'Ixx', 'Iyy', 'Izz', 'K_p', 'K_pp', 'M_q', 'M_qq', 'M_uq', 'M_uuds', 'M_uw',
            'M_w', 'M_ww', 'N_r', 'N_rr', 'N_ur', 'N_uudr', 'N_uv', 'N_v', 'N_vv', 'T_nVa', 'T_nn',
            'W', 'X_u', 'X_uu', 'Y_r', 'Y_rr', 'Y_ur', 'Y_uudr', 'Y_uv', 'Y_v', 'Y_vv', 'Z_q',
            'Z_qq', 'Z_uq', 'Z_uuds', 'Z_uw', 'Z_w', 'Z_ww', 'm', 'thrust_max_n', 'x_g', 'y_g',
            'z_g')


class _Consts:
    """Per-VehicleParams constants of the evaluation (cached on the params instance)."""

    def __init__(self, p: VehicleParams):
        self.p = p
        Minv = np.linalg.inv(mass_matrix(p))
        Minv[np.abs(Minv) < 1e-15 * np.abs(Minv).max()] = 0.0
        self.Minv = Minv
        self.minv_rows = tuple(
            tuple((j, float(Minv[i, j])) for j in range(6) if Minv[i, j] != 0.0) for i in range(6))
        A = np.diag(added_mass(p))
        self.A = tuple(float(a) for a in A)
        self.r_hull = 0.5 * p.diameter
        self.half_length = 0.5 * p.length
        xs = (np.arange(N_SECTIONS) + 0.5) / N_SECTIONS * p.length - 0.5 * p.length
        self.x_sections = tuple(float(v) for v in xs)
        self.x_sections_arr = xs
        self.one_minus_w = 1.0 - p.wake_fraction
        self.p_values = tuple(getattr(p, n) for n in _P_NAMES)


def consts(p: VehicleParams) -> _Consts:
    """Cached constants (M^-1 etc.) of ``p``; the params are frozen, so the cache stays valid."""
    c = p.__dict__.get("_lauv_consts")
    if c is None:
        c = _Consts(p)
        object.__setattr__(p, "_lauv_consts", c)
    return c


class _ScalarLib:
    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    sqrt = staticmethod(math.sqrt)
    acos = staticmethod(math.acos)

    clip = staticmethod(clamp)

    @staticmethod
    def check_pitch(cth):
        if abs(cth) < COS_THETA_MIN:
            raise GimbalLockError(f"pitch at +/-90 deg (cos theta = {cth:.3g}): Euler kinematics singular")

    @staticmethod
    def submerged(z, r):
        if z >= r:
            return 1.0
        if z <= -r:
            return 0.0
        s = z / r
        return (math.acos(-s) + s * math.sqrt(1.0 - s * s)) / math.pi


    @staticmethod
    def buoyancy(K, z, sth):
        p = K.p
        r = K.r_hull
        half = K.half_length * abs(sth)
        if z - half >= r:
            return p.B, 0.0
        if z + half <= -r:
            return 0.0, 0.0
        sub = _ScalarLib.submerged
        fs = [sub(z - xi * sth, r) for xi in K.x_sections]
        tot = sum(fs)
        if tot <= 0.0:
            return 0.0, 0.0
        return p.B * tot / N_SECTIONS, sum(xi * fi for xi, fi in zip(K.x_sections, fs)) / tot


class _ArrayLib:
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    sqrt = staticmethod(np.sqrt)
    acos = staticmethod(np.arccos)
    clip = staticmethod(np.clip)

    @staticmethod
    def check_pitch(cth):
        if np.any(np.abs(cth) < COS_THETA_MIN):
            raise GimbalLockError("pitch at +/-90 deg for some vehicle: Euler kinematics singular")

    @staticmethod
    def submerged(z, r):
        s = np.clip(z / r, -1.0, 1.0)
        return (np.arccos(-s) + s * np.sqrt(1.0 - s * s)) / np.pi

    @staticmethod
    def buoyancy(K, z, sth):
        zs = np.asarray(z)[..., None] - K.x_sections_arr * np.asarray(sth)[..., None]
        f = _ArrayLib.submerged(zs, K.r_hull)
        tot = f.sum(axis=-1)
        xb = (f * K.x_sections_arr).sum(axis=-1) / np.where(tot > 0.0, tot, 1.0)
        return K.p.B * tot / N_SECTIONS, xb


def _derivative(K: _Consts, L, x, act, vc, td, terms: Terms):
    """Components of x_dot from components of x (floats or (N,) arrays); see module doc."""
    # the parameters as locals (``_Consts.p_values``, in the order of ``_P_NAMES``)
    (p_B, p_Ixx, p_Iyy, p_Izz, p_K_p, p_K_pp, p_M_q, p_M_qq, p_M_uq, p_M_uuds, p_M_uw, p_M_w,
     p_M_ww, p_N_r, p_N_rr, p_N_ur, p_N_uudr, p_N_uv, p_N_v, p_N_vv, p_T_nVa, p_T_nn, p_W, p_X_u,
     p_X_uu, p_Y_r, p_Y_rr, p_Y_ur, p_Y_uudr, p_Y_uv, p_Y_v, p_Y_vv, p_Z_q, p_Z_qq, p_Z_uq,
     p_Z_uuds, p_Z_uw, p_Z_w, p_Z_ww, p_m, p_thrust_max_n, p_x_g, p_y_g, p_z_g) = K.p_values
    _, _, z, phi, theta, psi, u, v, w, pp, q, r = x
    dr, ds, rpm = act
    cphi, sphi = L.cos(phi), L.sin(phi)
    cth, sth = L.cos(theta), L.sin(theta)
    cpsi, spsi = L.cos(psi), L.sin(psi)
    L.check_pitch(cth)
    # R_b^n (eq. 2.18)
    R00 = cpsi * cth
    R01 = -spsi * cphi + cpsi * sth * sphi
    R02 = spsi * sphi + cpsi * cphi * sth
    R10 = spsi * cth
    R11 = cpsi * cphi + sphi * sth * spsi
    R12 = -cpsi * sphi + sth * spsi * cphi
    R20 = -sth
    R21 = cth * sphi
    R22 = cth * cphi
    # kinematics (eq. 2.6)
    xd = R00 * u + R01 * v + R02 * w
    yd = R10 * u + R11 * v + R12 * w
    zd = R20 * u + R21 * v + R22 * w
    qs_rc = q * sphi + r * cphi
    phid = pp + qs_rc * sth / cth
    thetad = q * cphi - r * sphi
    psid = qs_rc / cth
    # relative velocity (eq. 2.29): nu_c = [R^T v_c, 0]
    if terms.current and vc is not None:
        cn, ce, cd = vc
        uc = R00 * cn + R10 * ce + R20 * cd
        vcb = R01 * cn + R11 * ce + R21 * cd
        wc = R02 * cn + R12 * ce + R22 * cd
        ur, vr, wr = u - uc, v - vcb, w - wc
    else:
        uc = vcb = wc = 0.0
        ur, vr, wr = u, v, w
    F0 = F1 = F2 = F3 = F4 = F5 = 0.0
    # the cross products a x b = (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0) written out
    if terms.coriolis:
        # C_RB(nu) nu (eq. 2.28): a1 = m (v1 + v2 x r_g), a2 = m r_g x v1 + I_o v2
        m, xg, yg, zg = p_m, p_x_g, p_y_g, p_z_g
        b0, b1, b2 = (q * zg - r * yg, r * xg - pp * zg,
                      pp * yg - q * xg)   # pp,q,r x xg,yg,zg
        a10, a11, a12 = m * (u + b0), m * (v + b1), m * (w + b2)
        g0, g1, g2 = (yg * w - zg * v, zg * u - xg * w,
                      xg * v - yg * u)   # xg,yg,zg x u,v,w
        a20, a21, a22 = m * g0 + p_Ixx * pp, m * g1 + p_Iyy * q, m * g2 + p_Izz * r
        c0, c1, c2 = (q * a12 - r * a11, r * a10 - pp * a12,
                      pp * a11 - q * a10)   # pp,q,r x a10,a11,a12
        d0, d1, d2 = (v * a12 - w * a11, w * a10 - u * a12,
                      u * a11 - v * a10)   # u,v,w x a10,a11,a12
        e0, e1, e2 = (q * a22 - r * a21, r * a20 - pp * a22,
                      pp * a21 - q * a20)   # pp,q,r x a20,a21,a22
        # C_A(nu_r) nu_r (eqs. 2.32-2.33), diagonal M_A
        A = K.A
        f10, f11, f12 = A[0] * ur, A[1] * vr, A[2] * wr
        f20, f21, f22 = A[3] * pp, A[4] * q, A[5] * r
        h0, h1, h2 = (q * f12 - r * f11, r * f10 - pp * f12,
                      pp * f11 - q * f10)   # pp,q,r x f10,f11,f12
        k0, k1, k2 = (vr * f12 - wr * f11, wr * f10 - ur * f12,
                      ur * f11 - vr * f10)   # ur,vr,wr x f10,f11,f12
        l0, l1, l2 = (q * f22 - r * f21, r * f20 - pp * f22,
                      pp * f21 - q * f20)   # pp,q,r x f20,f21,f22
        F0 -= c0 + h0
        F1 -= c1 + h1
        F2 -= c2 + h2
        F3 -= d0 + e0 + k0 + l0
        F4 -= d1 + e1 + k1 + l1
        F5 -= d2 + e2 + k2 + l2
        if terms.current and vc is not None:
            # + M_A nu_c_dot, nu_c_dot = -omega x (R^T v_c) for a constant NED current
            n0, n1, n2 = (q * wc - r * vcb, r * uc - pp * wc,
                          pp * vcb - q * uc)   # pp,q,r x uc,vcb,wc
            F0 -= A[0] * n0
            F1 -= A[1] * n1
            F2 -= A[2] * n2
    if terms.damping:
        au, av, aw, ap, aq, ar = abs(ur), abs(vr), abs(wr), abs(pp), abs(q), abs(r)
        F0 += (p_X_u + p_X_uu * au) * ur
        F1 += (p_Y_v + p_Y_vv * av) * vr + (p_Y_r + p_Y_rr * ar) * r
        F2 += (p_Z_w + p_Z_ww * aw) * wr + (p_Z_q + p_Z_qq * aq) * q
        F3 += (p_K_p + p_K_pp * ap) * pp
        F4 += (p_M_q + p_M_qq * aq) * q + (p_M_w + p_M_ww * aw) * wr
        F5 += (p_N_r + p_N_rr * ar) * r + (p_N_v + p_N_vv * av) * vr
    if terms.lift:
        F1 += ur * (p_Y_uv * vr + p_Y_ur * r)
        F2 += ur * (p_Z_uw * wr + p_Z_uq * q)
        F4 += ur * (p_M_uw * wr + p_M_uq * q)
        F5 += ur * (p_N_uv * vr + p_N_ur * r)
    if terms.fins:
        uu = ur * abs(ur)
        F1 += p_Y_uudr * uu * dr
        F5 += p_N_uudr * uu * dr
        F2 += p_Z_uuds * uu * ds
        F4 += p_M_uuds * uu * ds
    if terms.thrust:
        n = rpm / 60.0
        T = abs(n) * (p_T_nn * n + p_T_nVa * K.one_minus_w * ur)
        F0 += L.clip(T, 0.0, p_thrust_max_n)
    if terms.restoring:
        # eq. 2.40 with r_b = [x_b, 0, 0] and B_eff from the surface model
        Be, xb = L.buoyancy(K, z, sth) if terms.surface else (p_B, 0.0)
        WB = p_W - Be
        W = p_W
        xm = p_x_g * W - xb * Be
        F0 -= WB * sth
        F1 += WB * cth * sphi
        F2 += WB * cth * cphi
        F3 -= -p_y_g * W * cth * cphi + p_z_g * W * cth * sphi
        F4 -= p_z_g * W * sth + xm * cth * cphi
        F5 -= -xm * cth * sphi - p_y_g * W * sth
    if terms.disturbance and td is not None:
        F0 += td[0]
        F1 += td[1]
        F2 += td[2]
        F3 += td[3]
        F4 += td[4]
        F5 += td[5]
    F = (F0, F1, F2, F3, F4, F5)
    nd = []
    for row in K.minv_rows:
        s = 0.0
        for j, mij in row:
            s = s + mij * F[j]
        nd.append(s)
    return [xd, yd, zd, phid, thetad, psid, *nd]


def _env_parts(env: Environment | None):
    """(current as a list or None if zero, disturbance as a list or None if zero); cached on the
    (frozen, read-only) environment."""
    if env is None:
        return None, None
    parts = env.__dict__.get("_lauv_parts")
    if parts is None:
        vc = env.current_ned
        td = env.tau_disturbance
        parts = (vc.tolist() if vc.any() else None), (td.tolist() if td.any() else None)
        object.__setattr__(env, "_lauv_parts", parts)
    return parts


def environment_parts(current_ned, tau_disturbance):
    """``_env_parts(Environment(current_ned, tau_disturbance))`` without the Environment: (current
    (3,) list or None if zero, disturbance (6,) list or None if zero); the same check
    (ParameterError naming the field if a value is not finite)."""
    vc = np.asarray(current_ned, dtype=float).reshape(3).tolist()
    td = np.asarray(tau_disturbance, dtype=float).reshape(6).tolist()
    if not all(map(math.isfinite, vc)):
        raise ParameterError("current_ned", current_ned, "must be finite")
    if not all(map(math.isfinite, td)):
        raise ParameterError("tau_disturbance", tau_disturbance, "must be finite")
    return (vc if any(vc) else None), (td if any(td) else None)


def state_derivative(x, actuators, p: VehicleParams, env: Environment | None = None,
                     terms: Terms = ALL_TERMS) -> np.ndarray:
    """x_dot (12,) of one vehicle: x = [eta, nu] (NED/FRD), actuators = [rudder_rad, elevator_rad, rpm]."""
    vc, td = _env_parts(env)
    out = _derivative(consts(p), _ScalarLib, np.asarray(x, dtype=float).tolist(),
                      np.asarray(actuators, dtype=float).tolist(), vc, td, terms)
    return np.array(out)


def nu_dot(eta, nu, actuators, p: VehicleParams, env: Environment | None = None,
           terms: Terms = ALL_TERMS) -> np.ndarray:
    """Body acceleration nu_dot (6,) (FRD, m/s^2 and rad/s^2) from the equations of motion."""
    x = np.concatenate([np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)])
    return state_derivative(x, actuators, p, env, terms)[6:]


def state_derivative_batch(X, actuators, p: VehicleParams, env: Environment | None = None,
                           terms: Terms = ALL_TERMS) -> np.ndarray:
    """x_dot for N vehicles at once: X (N, 12), actuators (N, 3) (or (3,) shared) -> (N, 12).

    Same equations as :func:`state_derivative` (same code), vectorised over the first axis;
    the environment is shared by all vehicles.
    """
    X = np.asarray(X, dtype=float)
    U = np.broadcast_to(np.asarray(actuators, dtype=float), (X.shape[0], 3))
    vc, td = _env_parts(env)
    out = _derivative(consts(p), _ArrayLib, [X[:, i] for i in range(12)],
                      [U[:, i] for i in range(3)], vc, td, terms)
    return np.stack([np.broadcast_to(o, X.shape[:1]) for o in out], axis=1)


# --- the individual terms, as matrices (for tests, the reduced models and documentation) ------

def coriolis_from_mass(M, nu) -> np.ndarray:
    """C(nu) of a symmetric mass matrix M, skew-symmetric form (Fossen 2021 Thm 3.2; eq. 2.28/2.33)."""
    M = np.asarray(M, dtype=float)
    nu = np.asarray(nu, dtype=float)
    a1 = M[:3, :3] @ nu[:3] + M[:3, 3:] @ nu[3:]
    a2 = M[3:, :3] @ nu[:3] + M[3:, 3:] @ nu[3:]
    C = np.zeros((6, 6))
    C[:3, 3:] = -skew(a1)
    C[3:, :3] = -skew(a1)
    C[3:, 3:] = -skew(a2)
    return C


def coriolis_rb(p: VehicleParams, nu) -> np.ndarray:
    """C_RB(nu), (6, 6), about CB with r_G (design eq. 2.28)."""
    return coriolis_from_mass(rigid_body_mass(p), nu)


def coriolis_added(p: VehicleParams, nu_r) -> np.ndarray:
    """C_A(nu_r), (6, 6), of the diagonal M_A (design eqs. 2.32-2.33)."""
    return coriolis_from_mass(added_mass(p), nu_r)


def damping_force(p: VehicleParams, nu_r) -> np.ndarray:
    """-D(nu_r) nu_r (6,): linear, quadratic and cross damping terms (force ON the vehicle)."""
    x = np.zeros(12)
    x[6:] = nu_r
    return _term(p, x, np.zeros(3), Terms(coriolis=False, lift=False, restoring=False, fins=False,
                                          thrust=False, current=False, disturbance=False))


def lift_force(p: VehicleParams, nu_r) -> np.ndarray:
    """Body + fin lift (6,), speed scaled: Y_uv u v + Y_ur u r, Z_uw u w + Z_uq u q, M.., N.. (u = u_r)."""
    x = np.zeros(12)
    x[6:] = nu_r
    return _term(p, x, np.zeros(3), Terms(coriolis=False, damping=False, restoring=False, fins=False,
                                          thrust=False, current=False, disturbance=False))


def fin_force(p: VehicleParams, u_r: float, rudder_rad: float, elevator_rad: float) -> np.ndarray:
    """Fin forces (6,) scaled by u_r |u_r| (design eq. 2.51): [0, Y_uudr d_r, Z_uuds d_s, 0, M_uuds d_s, N_uudr d_r] u|u|."""
    uu = u_r * abs(u_r)
    return np.array([0.0, p.Y_uudr * uu * rudder_rad, p.Z_uuds * uu * elevator_rad, 0.0,
                     p.M_uuds * uu * elevator_rad, p.N_uudr * uu * rudder_rad])


def restoring_force(p: VehicleParams, eta) -> np.ndarray:
    """g(eta) (6,) (eq. 2.40) with the surface buoyancy model; appears as +g on the left side."""
    x = np.zeros(12)
    x[:6] = eta
    return -_term(p, x, np.zeros(3), Terms(coriolis=False, damping=False, lift=False, fins=False,
                                           thrust=False, current=False, disturbance=False))


def _term(p, x, act, terms) -> np.ndarray:
    """M times nu_dot for the selected terms: the generalised force they produce."""
    return mass_matrix(p) @ state_derivative(x, act, p, None, terms)[6:]


def jacobian(eta) -> np.ndarray:
    """J(eta) = blockdiag(R_b^n, T(Theta)) (6, 6) (eq. 2.6); raises GimbalLockError at +/-90 deg."""
    phi, theta = eta[3], eta[4]
    cth = math.cos(theta)
    if abs(cth) < COS_THETA_MIN:
        raise GimbalLockError("pitch at +/-90 deg: T(Theta) singular")
    cphi, sphi, tth = math.cos(phi), math.sin(phi), math.tan(theta)
    J = np.zeros((6, 6))
    J[:3, :3] = euler_to_rotation(eta[3], eta[4], eta[5])
    J[3:, 3:] = [[1.0, sphi * tth, cphi * tth], [0.0, cphi, -sphi], [0.0, sphi / cth, cphi / cth]]
    return J


def submerged_fraction(z_m: float, p: VehicleParams) -> float:
    """Submerged fraction of one circular hull section whose centre is at depth z_m (m)."""
    return _ScalarLib.submerged(float(z_m), 0.5 * p.diameter)


def buoyancy(p: VehicleParams, z_m: float, theta_rad: float = 0.0) -> tuple[float, float]:
    """(B_eff (N), x_b (m) along body x) of the sliced hull, CB at depth z_m, pitch theta_rad."""
    return _ScalarLib.buoyancy(consts(p), float(z_m), math.sin(theta_rad))


def floating_depth(p: VehicleParams) -> float:
    """Depth (m) of the CB where B * f(z) = W, by bisection; the stopped vehicle floats there."""
    if p.B <= p.W:
        raise ParameterError("B", p.B, "not positively buoyant: the vehicle does not float")
    r = 0.5 * p.diameter
    lo, hi = -r, r
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if p.B * submerged_fraction(mid, p) > p.W:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def kinetic_energy(p: VehicleParams, nu) -> float:
    """0.5 nu^T M nu (J), M = M_RB + M_A."""
    nu = np.asarray(nu, dtype=float)
    return 0.5 * float(nu @ mass_matrix(p) @ nu)
