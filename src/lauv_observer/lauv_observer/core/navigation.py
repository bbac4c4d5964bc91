"""Horizontal navigation: GPS fixes at the surface, dead reckoning below, water current estimate.

A linear Kalman filter on ``s = [x_n, y_e, c_n, c_e]`` (NED position, m; earth-frame water
current, m/s). Kinematics (Fossen 2021, eqs. 2.19 and 2.29, nu = nu_r + nu_c):

- no DVL:  p_dot = R(Theta) nu_r (model + rpm, rotated by the estimated attitude) + c
- DVL:     p_dot = R(Theta) v_dvl (bottom track is already over ground; adding c would count it twice)
- current: c_dot = w_c (random walk)

Measurements: a GPS fix observes p; a DVL sample observes the current as the difference between
ground and water-relative velocity, ``R v_dvl - R nu_r = c``. At the surface without DVL, c becomes
observable through successive fixes (cross-covariance of p and c). The covariance grows while
dead reckoning (velocity noise, heading error times speed, current uncertainty) and shrinks at a fix.
Fixes are gated (distance AND chi-square on the innovation); ``gps_reset_count`` consecutive
rejected fixes that agree with each other force a reset (the estimate, not the GPS, was wrong).

Consider states (Schmidt-Kalman filter; Schmidt 1966, Simon 2006 "Optimal State Estimation"
sec. 7.5, Groves 2013 ch. 3; the Kalman filter itself: Fossen 2021 ch. 13): the AHRS heading bias
b_psi (rad) and the DVL scale-factor error k (-), b = [b_psi, k], random constants of prior
covariance P_bb = diag(heading_bias_sigma^2, dvl_scale_sigma^2) (``NavigationParams``; both 0:
not modelled, the 4-state filter above exactly). The filter turns the body velocity by the
AHRS heading psi + b_psi and the DVL measures (1 + k) v, so its velocity is, to first order in b,
v_hat = v + b_psi J v + k v (J = [[0, -1], [1, 0]], a +90 deg turn), and the true kinematics are

    p_dot = v_hat - b_psi J v_hat - k v_hat

so the error e = s - s_hat (truth minus estimate) obeys e_{k+1} = F e_k + G b + w with
G[:2] = -dt [J v, v] (over ground; water-relative velocity: -dt [J v, 0], no DVL scale in it).
b is not estimated (a surface leg with 1 Hz GPS of 1.5 m observes b_psi only to a few tenths of
a degree after minutes, and the yaw estimate would need it too); only its effect is carried:

    P_xx' = F P_xx F^T + F P_xb G^T + G P_xb^T F^T + G P_bb G^T + Q
    P_xb' = F P_xb + G P_bb,     P_bb' = P_bb

On a straight leg of length L the cross-track sigma grows as L sigma_b (a random walk cannot do
that), and a fix after it shrinks P_xb with P_xx. A measurement z = H x + H_b b + v is used with
the Schmidt gain K = (P_xx H^T + P_xb H_b^T) S^-1, S = H P_xx H^T + H P_xb H_b^T + H_b P_xb^T H^T
+ H_b P_bb H_b^T + R, and the covariance of that gain (``_schmidt``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import NavigationParams
from .records import replace

_I2 = np.eye(2)
_I4 = np.eye(4)
_I4.setflags(write=False)


@dataclass(frozen=True)
class NavState:
    """Filter state: s = [x_n, y_e, c_n, c_e] (m, m, m/s, m/s) and its 4x4 covariance."""

    s: np.ndarray
    P: np.ndarray
    fixes_accepted: int = 0
    fixes_rejected: int = 0
    rejected_streak: tuple = ()   # recent rejected fixes (each (2,) NED), for the reset rule
    position_resets: int = 0      # resets by the gps_reset_count rule
    last_reset_jump_m: float = 0.0  # m, horizontal jump of the position at the latest reset
    P_xb: np.ndarray | None = None  # (4, 2) cross-covariance of s with b = [b_psi, k] (None: b not modelled)
    P_bb: np.ndarray | None = None  # (2, 2) covariance of b (rad^2, -), constant

    @property
    def heading_bias_var(self) -> float:
        """Variance of the considered AHRS heading bias, rad^2 (0 when not modelled)."""
        return 0.0 if self.P_bb is None else float(self.P_bb[0, 0])

    @property
    def position(self) -> np.ndarray:
        return self.s[:2].copy()

    @property
    def current(self) -> np.ndarray:
        return self.s[2:].copy()

    def current_body(self, R) -> np.ndarray:
        """The (horizontal) current estimate in the body frame, R^T [c_n, c_e, 0] (3,), m/s;
        R the body-to-NED rotation (Fossen 2021, eq. 2.29: nu_c = [R^T v_c, 0])."""
        return np.asarray(R).T @ np.array([self.s[2], self.s[3], 0.0])

    @classmethod
    def initial(cls, position_ne=(0.0, 0.0), params: NavigationParams | None = None) -> "NavState":
        p = params or NavigationParams()
        s = np.array([position_ne[0], position_ne[1], 0.0, 0.0], dtype=float)
        P = np.diag([p.initial_position_sigma_m ** 2] * 2 + [p.initial_current_sigma_mps ** 2] * 2)
        if p.heading_bias_sigma_rad == 0.0 and p.dvl_scale_sigma == 0.0:
            return cls(s=s, P=P)
        return cls(s=s, P=P, P_xb=np.zeros((4, 2)),
                   P_bb=np.diag([p.heading_bias_sigma_rad ** 2, p.dvl_scale_sigma ** 2]))


_F_CACHE: dict = {}


def _transition(dt: float, over_ground: bool) -> np.ndarray:
    """State transition of ``predict`` (4, 4): identity, plus dt I from current to position when
    the velocity is water-relative. Cached per (dt, over_ground), read-only."""
    key = (dt, over_ground)
    F = _F_CACHE.get(key)
    if F is None:
        F = np.eye(4)
        if not over_ground:
            F[:2, 2:] = dt * _I2
        F.setflags(write=False)
        if len(_F_CACHE) > 256:
            _F_CACHE.clear()
        _F_CACHE[key] = F
    return F


def predict(state: NavState, v_ned: np.ndarray, dt: float, p: NavigationParams,
            over_ground: bool, heading_var: float | None = None,
            heading_tau_s: float | None = None) -> NavState:
    """Propagate by ``dt`` (s) with horizontal velocity ``v_ned`` (2,), m/s.

    ``over_ground``: True when ``v_ned`` is a ground velocity (DVL), False when it is the model's
    water-relative velocity (then the current estimate is added and its uncertainty integrated).

    Position process noise per axis, m^2/s: q_p = q_vel + q_att, with
    q_vel = dvl_sigma^2 T_dvl (DVL white noise held over its period T_dvl = 0.2 s) or
    model_velocity_sigma^2 tau_model (the model's water-velocity error, correlated over tau_model);
    q_att = 2 |v|^2 sigma_psi^2 tau_psi: a heading error of variance sigma_psi^2 (rad^2), first
    order Markov with correlation time tau_psi (s), turns the velocity; its cross-track rate
    |v| delta_psi integrates to a random walk of that intensity. sigma_psi^2 = ``heading_var``
    and tau_psi = ``heading_tau_s`` when given (the estimator's propagated heading variance and
    its observer's slowest time constant), else attitude_sigma_rad^2 and tau_model / 2.
    With the consider states (``P_xb`` not None) their effect G b is added (module docstring).
    """
    if dt <= 0.0:
        return state
    v0, v1 = np.asarray(v_ned, dtype=float).tolist()[:2]
    F = _transition(dt, over_ground)
    s = F @ state.s
    s[0] = float(s[0]) + v0 * dt
    s[1] = float(s[1]) + v1 * dt
    speed = float(np.hypot(v0, v1))
    if over_ground:
        q_vel = p.dvl_sigma_mps ** 2 * 0.2   # DVL white noise integrated at ~5 Hz
    else:
        q_vel = p.model_velocity_sigma_mps ** 2 * p.model_velocity_tau_s
    var_psi = p.attitude_sigma_rad ** 2 if heading_var is None else float(heading_var)
    tau_psi = 0.5 * p.model_velocity_tau_s if heading_tau_s is None else float(heading_tau_s)
    q_att = 2.0 * speed * speed * var_psi * tau_psi
    qp = (q_vel + q_att) * dt
    qc = p.current_random_walk ** 2 * dt
    Q = _I4 * np.array([qp, qp, qc, qc])     # = np.diag (the zeros are +0.0), without its Python layer
    P = F @ state.P @ F.T + Q
    if state.P_xb is None:
        return replace(state, s=s, P=0.5 * (P + P.T))
    # consider states b = [b_psi, k] (module docstring): e' = F e + G b
    G = consider_input(v0, v1, dt, over_ground)
    FPxb = F @ state.P_xb
    GPbb = G @ state.P_bb
    P = P + FPxb @ G.T + G @ FPxb.T + GPbb @ G.T
    return replace(state, s=s, P=0.5 * (P + P.T), P_xb=FPxb + GPbb)


def position_yaw_cov(state: NavState) -> np.ndarray:
    """Covariance (2,) of the position error with the yaw error (both estimate minus truth; the
    yaw estimate follows the AHRS, so its error holds + b_psi): -P_xb[:2, 0] (rad m); zeros when
    b is not modelled."""
    return np.zeros(2) if state.P_xb is None else -state.P_xb[:2, 0]


def consider_input(v0: float, v1: float, dt: float, over_ground: bool) -> np.ndarray:
    """G (4, 2): how b = [b_psi, k] enters the error (truth minus estimate) of one
    dead-reckoning step of ``dt`` (s) with horizontal NED velocity (v0, v1) m/s: -dt [J v, v]
    in the position rows (J v = [-v1, v0], the velocity turned by +90 deg); no DVL scale in a
    water-relative velocity."""
    G = np.zeros((4, 2))
    G[0, 0], G[1, 0] = v1 * dt, -v0 * dt
    if over_ground:
        G[0, 1], G[1, 1] = -v0 * dt, -v1 * dt
    return G


def _schmidt(state: NavState, H: np.ndarray, Hb: np.ndarray | None, z: np.ndarray, R: np.ndarray,
             p: NavigationParams):
    """Schmidt-Kalman update of (s, P, P_xb) with z = H s + Hb b + v, v ~ N(0, R) (module
    docstring; Hb None: b not in z). The covariance is that of the (suboptimal for b, b not
    updated) gain K, in Joseph form: with A = I - K H,
    P_xx' = A P_xx A^T + K (R + Hb P_bb Hb^T) K^T - A P_xb Hb^T K^T - K Hb P_xb^T A^T,
    P_xb' = A P_xb - K Hb P_bb."""
    Pxx, Pxb, Pbb = state.P, state.P_xb, state.P_bb
    y = z - H @ state.s
    PHt = Pxx @ H.T
    if Hb is None:
        S = H @ PHt + R
        K = PHt @ np.linalg.inv(S)
        A = np.eye(4) - K @ H
        P = A @ Pxx @ A.T + K @ R @ K.T
        Pxb_new = A @ Pxb
    else:
        C = Pxb @ Hb.T                                   # cov(e_x, Hb b)
        S = H @ PHt + H @ C + C.T @ H.T + Hb @ Pbb @ Hb.T + R
        K = (PHt + C) @ np.linalg.inv(S)
        A = np.eye(4) - K @ H
        AC = A @ C @ K.T
        P = A @ Pxx @ A.T + K @ (R + Hb @ Pbb @ Hb.T) @ K.T - AC - AC.T
        Pxb_new = A @ Pxb - K @ Hb @ Pbb
    s = state.s + K @ y
    c = s[2:]
    n = float(np.hypot(c[0], c[1]))
    if n > p.current_max_mps:
        s[2:] = c * (p.current_max_mps / n)
    return s, 0.5 * (P + P.T), Pxb_new


def _kalman(state: NavState, H: np.ndarray, z: np.ndarray, R: np.ndarray, p: NavigationParams):
    y = z - H @ state.s
    S = H @ state.P @ H.T + R
    K = state.P @ H.T @ np.linalg.inv(S)
    s = state.s + K @ y
    IKH = np.eye(4) - K @ H
    P = IKH @ state.P @ IKH.T + K @ R @ K.T   # Joseph form
    c = s[2:]
    n = float(np.hypot(c[0], c[1]))
    if n > p.current_max_mps:
        s[2:] = c * (p.current_max_mps / n)
    return s, 0.5 * (P + P.T)


def gps_innovation(state: NavState, fix_ne: np.ndarray, p: NavigationParams):
    """Return (distance m, Mahalanobis d^2) of a fix against the predicted position."""
    y = np.asarray(fix_ne, dtype=float) - state.s[:2]
    S = state.P[:2, :2] + p.gps_sigma_m ** 2 * _I2
    return float(np.hypot(y[0], y[1])), float(y @ np.linalg.solve(S, y))


def update_gps(state: NavState, fix_ne, p: NavigationParams) -> tuple[NavState, bool]:
    """Correct with a GPS fix (2,) NED m; returns (new state, accepted).

    Rejected when the fix is more than ``gps_gate_m`` away AND its d^2 exceeds ``gps_chi2_gate``.
    ``gps_reset_count`` consecutive rejected fixes within ``gps_gate_m`` of each other reset the
    position to the latest of them (with GPS covariance): recovery from a wrong estimate,
    counted in ``position_resets`` with the jump |z - x_prior| in ``last_reset_jump_m``.
    """
    z = np.asarray(fix_ne, dtype=float)
    dist, d2 = gps_innovation(state, z, p)
    if dist > p.gps_gate_m and d2 > p.gps_chi2_gate:
        streak = state.rejected_streak + (z.copy(),)
        if len(streak) > 1 and np.hypot(*(streak[-1] - streak[-2])) > p.gps_gate_m:
            streak = (z.copy(),)
        if len(streak) >= p.gps_reset_count:
            s = state.s.copy()
            s[:2] = z
            P = state.P.copy()
            P[:2, :] = 0.0
            P[:, :2] = 0.0
            P[:2, :2] = p.gps_sigma_m ** 2 * _I2
            extra = {}
            if state.P_xb is not None:
                extra["P_xb"] = state.P_xb.copy()
                extra["P_xb"][:2, :] = 0.0
            return replace(state, s=s, P=P, rejected_streak=(), **extra,
                           fixes_rejected=state.fixes_rejected + 1,
                           position_resets=state.position_resets + 1,
                           last_reset_jump_m=float(np.hypot(*(z - state.s[:2])))), True
        return replace(state, rejected_streak=streak, fixes_rejected=state.fixes_rejected + 1), False
    H = np.hstack([_I2, np.zeros((2, 2))])
    if state.P_xb is not None:
        s, P, Pxb = _schmidt(state, H, None, z, p.gps_sigma_m ** 2 * _I2, p)
        return replace(state, s=s, P=P, P_xb=Pxb, rejected_streak=(),
                       fixes_accepted=state.fixes_accepted + 1), True
    s, P = _kalman(state, H, z, p.gps_sigma_m ** 2 * _I2, p)
    return replace(state, s=s, P=P, rejected_streak=(), fixes_accepted=state.fixes_accepted + 1), True


def update_current(state: NavState, v_ground_ned, v_water_ned, p: NavigationParams,
                   dt: float) -> NavState:
    """Current measurement c = v_ground - v_water (2,) each, m/s; noise from the model error.

    The measurement noise is the model's water-velocity error, correlated over
    ``model_velocity_tau_s``; with samples every ``dt`` its variance is scaled by tau/dt so a
    stream of samples is not over-trusted. With the consider states, z's error also holds
    b_psi J (v_g - v_w) + k v_g (both velocities turned by the biased heading, the ground one
    scaled by the DVL): H_b = [J (v_g - v_w), v_g].
    """
    vg = np.asarray(v_ground_ned, dtype=float)
    z = vg - np.asarray(v_water_ned, dtype=float)
    sig2 = (p.model_velocity_sigma_mps ** 2 + p.dvl_sigma_mps ** 2) * max(1.0, p.model_velocity_tau_s / max(dt, 1e-3))
    H = np.hstack([np.zeros((2, 2)), _I2])
    if state.P_xb is not None:
        Hb = np.array([[-z[1], vg[0]], [z[0], vg[1]]])
        s, P, Pxb = _schmidt(state, H, Hb, z, sig2 * _I2, p)
        return replace(state, s=s, P=P, P_xb=Pxb)
    s, P = _kalman(state, H, z, sig2 * _I2, p)
    return replace(state, s=s, P=P)
