"""What the fins can do: steady turns, holding moments and each law's disturbance margin.

Model figures from the nominal reduced models (lauv_dynamics.core.reduced: steering sway-yaw,
diving heave-pitch; Fossen 2021 sec. 7.5 and 7.6, nonlinear damping included), FRD/NED, SI:

- ``steady_turn(rudder)``: the (v, r) where the steering model's acceleration vanishes;
- ``turn_rudder(r)``: the rudder of the steady turn at yaw rate r;
- ``nomoto()``: first-order Nomoto gain K and time constant T = T1 + T2 - T3 of the linear
  steering model (Fossen 2021 sec. 7.2);
- ``holding_moment(axis, fin)``: the constant yaw (N) or pitch (M) moment that ``fin`` balances
  in steady state with the rate and the angle at zero (the force row of M acc = 0 fixes the sway
  or heave velocity, the moment row gives the moment);
- ``saturating_moment(axis)``: the holding moment of full fin, in the direction where it is
  smaller.

``disturbance_margin(law, axis)``: the largest constant moment, as a fraction of the saturating
moment, that a law holds in the in-process closed loop (``closedloop.run``, true-state feedback,
nominal plant and model): the angle held at 0 from t = 0 under the moment, and over the last
``window_s`` of ``duration_s`` the angle error within ``tol_deg`` and the fin inside its limit
by ``fin_margin_deg``; found by bisection on the fraction.
"""
from __future__ import annotations

import math

import numpy as np

from lauv_dynamics.core import reduced
from lauv_dynamics.core.model import Environment
from lauv_dynamics.core.params import VehicleParams

U_NOMINAL = 1.2   # m/s, the scenarios' surge speed

__all__ = ["steady_turn", "turn_rudder", "nomoto", "holding_moment", "saturating_moment",
           "holds", "disturbance_margin", "U_NOMINAL"]


def _default(p):
    return VehicleParams.default() if p is None else p


def steady_turn(rudder: float, p=None, u: float = U_NOMINAL) -> tuple[float, float]:
    """(v m/s, r rad/s) of the steady turn with ``rudder`` (rad)."""
    from scipy.optimize import fsolve

    p = _default(p)

    def res(z):
        f, g = reduced.steering_accel(z[0], z[1], u, p)
        return f + g * rudder
    v, r = fsolve(res, [0.1 * np.sign(rudder), -0.3 * np.sign(rudder)])
    return float(v), float(r)


def turn_rudder(r: float, p=None, u: float = U_NOMINAL) -> float:
    """Rudder (rad) of the steady turn at yaw rate ``r`` (rad/s)."""
    from scipy.optimize import fsolve

    p = _default(p)

    def res(z):
        f, g = reduced.steering_accel(z[0], r, u, p)
        return f + g * z[1]
    return float(fsolve(res, [0.0, -r])[1])


def nomoto(p=None, u: float = U_NOMINAL) -> tuple[float, float]:
    """First-order Nomoto K (rad/s per rad) and T (s) of the linear steering model."""
    lin = reduced.steering_linear(_default(p), u)
    A, B = lin.A, lin.B
    a11, a12, a21, a22 = A[0, 0], A[0, 1], A[1, 0], A[1, 1]
    den0 = a11 * a22 - a12 * a21
    num0 = a21 * B[0] - a11 * B[1]
    return num0 / den0, -(a11 + a22) / den0 - B[1] / num0


def holding_moment(axis: str, fin: float, p=None, u: float = U_NOMINAL) -> float:
    """Constant moment (N m; FRD N for ``heading``, M for ``pitch``) that ``fin`` (rad) balances
    in steady state with the rate and the angle at zero."""
    from scipy.optimize import brentq

    p = _default(p)
    if axis == "heading":
        mass, acc = reduced.steering_mass(p), lambda v: reduced.steering_accel(v, 0.0, u, p)
    elif axis == "pitch":
        mass, acc = reduced.diving_mass(p), lambda w: reduced.diving_accel(w, 0.0, 0.0, u, p)
    else:
        raise ValueError(f"axis must be heading or pitch, not {axis!r}")

    def forces(vel):
        f, g = acc(vel)
        return mass @ (f + g * fin)

    vel = brentq(lambda v: forces(v)[0], -2.0, 2.0)
    return float(-forces(vel)[1])


def saturating_moment(axis: str, p=None) -> float:
    """The holding moment of full fin in the direction where it is smaller (signed, N m)."""
    p = _default(p)
    return min((holding_moment(axis, s * p.fin_max_rad, p) for s in (1.0, -1.0)), key=abs)


def holds(law: str, axis: str, moment: float, p=None, duration_s: float = 40.0,
          window_s: float = 5.0, tol_deg: float = 0.2, fin_margin_deg: float = 0.5) -> dict:
    """One closed-loop run under a constant ``moment`` (N m) on ``axis``: whether the law holds it
    (module doc), with the last window's largest angle error (deg) and fin (deg)."""
    from . import closedloop as CL

    p = _default(p)
    tau = np.zeros(6)
    tau[5 if axis == "heading" else 4] = moment
    env = Environment(tau_disturbance=tau)
    if axis == "heading":
        res = CL.run(duration_s, p, p, law, heading=((0.0, 0.0),), depth=((0.0, 5.0),), env=env,
                     state=CL.initial_state(p, depth_m=5.0))
        col, ang = 0, 5
    else:
        res = CL.run(duration_s, p, p, law, pitch=((0.0, 0.0),), env=env,
                     state=CL.initial_state(p, depth_m=25.0))
        col, ang = 1, 4
    last = res.t >= res.t[-1] - window_s
    err = math.degrees(float(np.max(np.abs(res.x[last, ang]))))
    fin = math.degrees(float(np.max(np.abs(res.cmd[last, col]))))
    ok = bool(np.all(np.isfinite(res.x[last]))) and err <= tol_deg and \
        fin < math.degrees(p.fin_max_rad) - fin_margin_deg
    return {"held": ok, "error_deg": err, "fin_deg": fin}


def disturbance_margin(law: str, axis: str, p=None, hi: float = 1.2, resolution: float = 0.01,
                       **kw) -> dict:
    """The largest fraction of the saturating moment ``law`` holds on ``axis`` (bisection
    between 0 and ``hi`` to ``resolution``; module doc), and that moment in N m."""
    p = _default(p)
    m_sat = saturating_moment(axis, p)
    lo_f, hi_f = 0.0, hi
    if holds(law, axis, hi_f * m_sat, p, **kw)["held"]:
        lo_f = hi_f
    else:
        while hi_f - lo_f > resolution:
            mid = 0.5 * (lo_f + hi_f)
            if holds(law, axis, mid * m_sat, p, **kw)["held"]:
                lo_f = mid
            else:
                hi_f = mid
    return {"law": law, "axis": axis, "saturating_moment_n_m": abs(m_sat),
            "held_fraction": lo_f, "held_moment_n_m": abs(lo_f * m_sat)}
