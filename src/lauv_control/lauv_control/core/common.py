"""Shared pieces of the control laws: reference samples, validation, axis models.

State convention of every law: ``estimate`` is the 12-vector x = [eta (6), nu (6)]
(NED earth frame, FRD body frame, ZYX Euler angles; Fossen 2021 eq. 2.3). Commands are fin
angles in rad (positive rudder turns to port, positive elevator pitches nose down).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields


from lauv_dynamics.core import reduced
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import X_PHI, X_PSI, X_Q, X_R, X_THETA, X_U, X_V, X_W, clip, sat, wrap_angle

HEADING = "heading"
PITCH = "pitch"
AXES = (HEADING, PITCH)

#: speed range (m/s) used to evaluate the nominal model from the measured surge speed
U_MODEL_MIN = 0.5
U_MODEL_MAX = 2.0


@dataclass(frozen=True)
class RefSample:
    """Reference at one instant: value (rad), its rate (rad/s) and acceleration (rad/s^2)."""

    value: float
    rate: float = 0.0
    accel: float = 0.0


def check_positive(obj, *names, allow_zero: bool = False) -> None:
    """Raise ParameterError unless each named field of ``obj`` is finite and > 0 (>= 0)."""
    for n in names:
        v = getattr(obj, n)
        ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
        if not ok:
            raise ParameterError(n, v, "must be finite and " + (">= 0" if allow_zero else "> 0"))


def check_finite(obj) -> None:
    """Raise ParameterError if any float field of ``obj`` is not finite."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, float) and not math.isfinite(v):
            raise ParameterError(f.name, v, "must be finite")


def check_margin(d_margin: float) -> None:
    """Raise ParameterError unless the disturbance-bound margin ``d_margin`` is >= 1 (a bound
    below the fin authority would hold the estimate short of a disturbance the fin can hold)."""
    if not d_margin >= 1.0:
        raise ParameterError("d_margin", d_margin, "must be >= 1")


def angle_error(axis: str, value: float, ref: float) -> float:
    """Tracking error value - ref (rad); the smallest signed angle for heading."""
    d = value - ref
    return wrap_angle(d) if axis == HEADING else d


def check_axis(axis: str) -> str:
    if axis not in AXES:
        raise ParameterError("axis", axis, f"must be one of {AXES}")
    return axis


class AxisModel:
    """Nominal rate dynamics of one axis: rate_dot = f + b * fin (Healey & Lienard 1993).

    heading: r_dot from ``reduced.steering_accel(v, r, u)``; pitch: q_dot from
    ``reduced.diving_accel(w, q, theta, u)``. ``u`` is the surge speed through the water,
    ``water_speed`` (set by the owner from ``speed.SurgeModel``), or if unknown the measured
    surge speed; clipped to [U_MODEL_MIN, U_MODEL_MAX] m/s.
    Heading: the sway velocity relative to the WATER is not measured (DVL/odometry give the
    velocity over ground, which a horizontal current biases by up to its full speed), and the
    Munk moment makes r_dot very sensitive to it. It is estimated from the measured yaw rate
    by a Luenberger observer on the nominal sway-yaw model (v_hat, r_hat; output r):
        [v_hat, r_hat]_dot = f(v_hat, r) + g fin + L (r - r_hat)
    with L placing the linearised error poles at ``observer_omega`` (critically damped), so
    model error shows up in v_hat in the way that keeps the predicted r_dot consistent with
    the measured r (off by default: ``observer_omega=None`` gives the open-loop model).
    Pitch: the heave velocity through the water from the depth rate, which a horizontal current
    does not change (z_dot = -u_r sin(theta) + v sin(phi) cos(theta) + w_r cos(phi) cos(theta)):
        w_r = (z_dot + u_w sin(theta) - v sin(phi) cos(theta)) / (cos(phi) cos(theta))
    with z_dot from the measured velocity and u_w the water speed; the measured body w itself
    contains the current's component R^T v_c, which pitch modulates (a positive feedback through
    the Munk moment if used as is).
    Explicit state: ``vel`` = v_hat (m/s), ``rate_hat`` (rad/s), heading only.

    Fin authority (``authority(x, fin_max)``, rad/s^2): the constant disturbance d on the rate
    equation that the full fin balances in steady state at zero rate, on the nominal model
    linearised at the model speed u (``reduced.steering_linear`` / ``diving_linear``, states
    [v, r] or [w, q]; velocity row 0, rate row 1):
        0 = A00 vel + B0 fin,   0 = A10 vel + B1 fin + d   =>   |d| = |B1 - A10 B0 / A00| fin_max
    (the sway/heave the fin itself induces, ``vel``, adds its moment to the fin's own). A larger
    |d| cannot be held at any angle; the disturbance estimate of the sliding-mode laws is
    projected onto a multiple of it (``adapt_disturbance``).
    """

    def __init__(self, axis: str, params, observer_omega: float | None = None):
        self.axis = check_axis(axis)
        self.p = params
        self.vel = 0.0
        self.rate_hat = None
        self.water_speed = None     # m/s, surge through the water if known
        self.L = (0.0, 0.0)
        self._authority: dict = {}  # model speed (m/s, 0.01 steps) -> authority per rad of fin
        if self.axis == HEADING and observer_omega:
            A = reduced.steering_linear(params, 1.2).A
            a11, a12, a21, a22 = A[0, 0], A[0, 1], A[1, 0], A[1, 1]
            w = observer_omega
            l2 = a11 + a22 + 2.0 * w
            l1 = a12 - (a11 * (a22 - l2) - w * w) / a21
            self.L = (float(l1), float(l2))

    def reset(self) -> None:
        self.vel = 0.0
        self.rate_hat = None

    def authority(self, x, fin_max: float) -> float:
        """Steady-state fin authority (rad/s^2) at the model speed of x (see class doc)."""
        u = round(self.speed(x), 2)
        per_rad = self._authority.get(u)
        if per_rad is None:
            lin = (reduced.steering_linear if self.axis == HEADING else reduced.diving_linear)(self.p, u)
            A, B = lin.A, lin.B
            per_rad = abs(float(B[1] - A[1, 0] * B[0] / A[0, 0]))
            self._authority[u] = per_rad
        return per_rad * fin_max

    def speed(self, x) -> float:
        u = float(x[X_U]) if self.water_speed is None else self.water_speed
        return min(max(u, U_MODEL_MIN), U_MODEL_MAX)

    def angle(self, x) -> float:
        return float(x[X_PSI] if self.axis == HEADING else x[X_THETA])

    def rate(self, x) -> float:
        return float(x[X_R] if self.axis == HEADING else x[X_Q])

    def _accel(self, x):
        """(f_0, f_1, g_0, g_1) of the reduced model at x (``reduced.*_accel_floats``)."""
        u = self.speed(x)
        if self.axis == HEADING:
            return reduced.steering_accel_floats(self.vel, float(x[X_R]), u, self.p)
        return reduced.diving_accel_floats(self.heave(x, u), float(x[X_Q]), float(x[X_THETA]), u, self.p)

    @staticmethod
    def heave(x, u_w: float) -> float:
        """Heave velocity through the water w_r (m/s) from the depth rate (see class doc)."""
        phi, theta = float(x[X_PHI]), float(x[X_THETA])
        cphi, sphi, cth, sth = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        u, v, w = float(x[X_U]), float(x[X_V]), float(x[X_W])
        z_dot = -sth * u + cth * sphi * v + cth * cphi * w
        return (z_dot + u_w * sth - v * sphi * cth) / max(cphi * cth, 0.1)

    def accel(self, x):
        """(f, b) of rate_dot = f + b * fin at the estimate x (rad/s^2, rad/s^2 per rad)."""
        _, f1, _, g1 = self._accel(x)
        return float(f1), float(g1)

    def advance(self, x, fin: float, dt: float) -> None:
        """Observer step over dt with the applied rudder (heading only)."""
        if self.axis != HEADING:
            return
        r = float(x[X_R])
        if self.rate_hat is None:
            self.rate_hat = r
        f0, f1, g0, g1 = self._accel(x)
        innov = r - self.rate_hat
        self.vel = float(min(max(self.vel + dt * (f0 + g0 * fin + self.L[0] * innov), -1.0), 1.0))
        self.rate_hat = self.rate_hat + dt * (f1 + g1 * fin + self.L[1] * innov)


def adapt_disturbance(d_hat: float, s: float, phi: float, gamma: float, d_bound: float, dt: float,
                      saturated: bool) -> float:
    """One step of d_hat_dot = Proj(gamma phi sat(s / phi)), |d_hat| <= d_bound (rad/s^2).

    Surface dynamics s_dot = -k sat(s/phi) + (d - d_hat) (+ -c s for MSS/DSC, c >= 0) for a
    constant d. With the Lyapunov function (Slotine & Li 1991 ch. 8, boundary-layer form)
        V = P(s) + (d - d_hat)^2 / (2 gamma),   P(s) = int_0^s phi sat(x/phi) dx
          (= s^2/2 inside the layer, phi |s| - phi^2/2 outside)
        V_dot = phi sat(s/phi) s_dot - (d - d_hat) d_hat_dot / gamma = -k phi sat(s/phi)^2 <= 0,
    so sat(s/phi) -> 0 (Barbalat): no equilibrium outside the layer. Inside the layer this is the
    gradient law d_hat_dot = gamma s; outside, the rate is bounded by gamma phi, which bounds the
    estimate's excursion during a reaching phase (|d - d_hat|^2 <= 2 gamma V(0)). Projection onto
    |d_hat| <= d_bound (a box: clip after the step, Ioannou & Sun 1996 sec. 8.5) never increases V
    while |d| <= d_bound. Frozen while the fin saturates (the applied fin is not the designed one
    and the V_dot argument does not hold).
    """
    if gamma <= 0.0 or saturated:
        return d_hat
    return clip(d_hat + gamma * phi * sat(s / phi) * dt, d_bound)
