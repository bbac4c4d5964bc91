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

Bias states (aided navigation with sensor-bias states: Fossen 2021 ch. 13 (the Kalman filter,
aided INS), Groves 2013 ch. 3 (the Schmidt-Kalman filter) and
Farrell 2008 ch. 4 (Gauss-Markov bias models)): the AHRS heading bias b_psi (rad) and the DVL
scale-factor error k (-), b = [b_psi, k], of prior covariance
P_b0 = diag(heading_bias_sigma^2, dvl_scale_sigma^2) (``NavigationParams``; both sigmas 0: not
modelled, the 4-state filter above exactly). The filter turns the body velocity by the AHRS
heading psi + b_psi and the DVL measures (1 + k) v, so its velocity is, to first order in b,
v_m = v + b_psi J v + k v (J = [[0, -1], [1, 0]], a +90 deg turn); the position is propagated with
the corrected velocity v_m - b_psi_hat J v_m - k_hat v_m, and the error e = s - s_hat (truth
minus estimate) obeys e_{k+1} = F e_k + G b~_k + w, b~ = b - b_hat, with
G[:2] = -dt [J v, v] (over ground; water-relative velocity: -dt [J v, 0], no DVL scale in it).
b is a first-order Gauss-Markov process b_{k+1} = phi b_k + w_b, phi = exp(-dt / tau),
var(w_b) = (1 - phi^2) P_b0 (tau = ``bias_correlation_time_s``; 0: random constants, phi = 1):

    P_xx' = F P_xx F^T + F P_xb G^T + G P_xb^T F^T + G P_bb G^T + Q
    P_xb' = (F P_xb + G P_bb) phi,     P_bb' = phi^2 P_bb + (1 - phi^2) P_b0,     b_hat' = phi b_hat

On a straight leg of length L (tau = 0) the cross-track sigma grows as L sigma_b (a random walk
cannot do that). A measurement z = H s + H_b b + v is used on the joint covariance
[[P, P_xb], [P_xb^T, P_bb]] (``_bias_update``): GPS fixes (H_b = 0) estimate b through P_xb,
which the heading changes of a surface leg make observable; the DVL current pseudo-measurement (H_b =
[J (v_g - v_w), v_g]) treats b as a consider (Schmidt) parameter: its gain's b rows are 0, as its
model-velocity error, correlated over 20 s, would otherwise be taken as information on b. The
estimator's yaw output is the AHRS-tracked heading minus b_psi_hat, its variance plus P_bb[0, 0].
"""
from __future__ import annotations

import math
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
    b: np.ndarray | None = None     # (2,) estimate of b = [b_psi rad, k -] (None: b not modelled)
    P_xb: np.ndarray | None = None  # (4, 2) cross-covariance of the errors of s and b
    P_bb: np.ndarray | None = None  # (2, 2) error covariance of b (rad^2, -)

    @property
    def heading_bias(self) -> float:
        """Estimated AHRS heading bias b_psi, rad (0 when not modelled)."""
        return 0.0 if self.b is None else float(self.b[0])

    @property
    def heading_bias_var(self) -> float:
        """Error variance of the AHRS heading bias estimate, rad^2 (0 when not modelled)."""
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
        return cls(s=s, P=P, b=np.zeros(2), P_xb=np.zeros((4, 2)), P_bb=_prior_bb(p))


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
    its observer's slowest time constant), else dr_heading_sigma_rad^2 and tau_model / 2.
    With the bias states (``P_xb`` not None) the velocity is corrected by b_hat and G b~ is
    carried in the covariance (module docstring).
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
    var_psi = p.dr_heading_sigma_rad ** 2 if heading_var is None else float(heading_var)
    tau_psi = 0.5 * p.model_velocity_tau_s if heading_tau_s is None else float(heading_tau_s)
    q_att = 2.0 * speed * speed * var_psi * tau_psi
    qp = (q_vel + q_att) * dt
    qc = p.current_random_walk ** 2 * dt
    Q = _I4 * np.array([qp, qp, qc, qc])     # = np.diag (the zeros are +0.0), without its Python layer
    P = F @ state.P @ F.T + Q
    if state.P_xb is None:
        return replace(state, s=s, P=0.5 * (P + P.T))
    # bias states b = [b_psi, k] (module docstring): the velocity corrected by b_hat,
    # v - b_psi J v - k v, and the error e' = F e + G b~
    b_psi, k = state.b.tolist()
    k = k if over_ground else 0.0
    s[0] = float(s[0]) + (b_psi * v1 - k * v0) * dt
    s[1] = float(s[1]) + (-b_psi * v0 - k * v1) * dt
    G = bias_input(v0, v1, dt, over_ground)
    FPxb = F @ state.P_xb
    GPbb = G @ state.P_bb
    P = P + FPxb @ G.T + G @ FPxb.T + GPbb @ G.T
    if p.bias_correlation_time_s > 0.0:
        # first-order Gauss-Markov b: b' = phi b + w, phi = exp(-dt / tau), var(w) = (1 - phi^2) P_b0
        phi = math.exp(-dt / p.bias_correlation_time_s)
        Pbb = phi * phi * state.P_bb + (1.0 - phi * phi) * _prior_bb(p)
        return replace(state, s=s, P=0.5 * (P + P.T), P_xb=(FPxb + GPbb) * phi, P_bb=Pbb, b=state.b * phi)
    return replace(state, s=s, P=0.5 * (P + P.T), P_xb=FPxb + GPbb)


def _prior_bb(p: NavigationParams) -> np.ndarray:
    """P_b0 = diag(heading_bias_sigma^2, dvl_scale_sigma^2): the prior (and stationary) covariance of b."""
    return np.diag([p.heading_bias_sigma_rad ** 2, p.dvl_scale_sigma ** 2])


def position_yaw_cov(state: NavState) -> np.ndarray:
    """Covariance (2,) of the position error with the yaw error (both estimate minus truth; the
    yaw output is the AHRS-tracked heading minus b_psi_hat, so its error holds b_psi - b_psi_hat):
    -P_xb[:2, 0] (rad m); zeros when b is not modelled."""
    return np.zeros(2) if state.P_xb is None else -state.P_xb[:2, 0]


def bias_input(v0: float, v1: float, dt: float, over_ground: bool) -> np.ndarray:
    """G (4, 2): how b = [b_psi, k] enters the error (truth minus estimate) of one
    dead-reckoning step of ``dt`` (s) with horizontal NED velocity (v0, v1) m/s: -dt [J v, v]
    in the position rows (J v = [-v1, v0], the velocity turned by +90 deg); no DVL scale in a
    water-relative velocity."""
    G = np.zeros((4, 2))
    G[0, 0], G[1, 0] = v1 * dt, -v0 * dt
    if over_ground:
        G[0, 1], G[1, 1] = -v0 * dt, -v1 * dt
    return G


def _bias_update(state: NavState, H: np.ndarray, Hb: np.ndarray | None, z: np.ndarray, R: np.ndarray,
                 p: NavigationParams, estimate_b: bool) -> NavState:
    """Kalman update of the state [s, b] with z = H s + Hb b + v, v ~ N(0, R) (module docstring;
    Hb None: b not in z), on the joint covariance [[P, P_xb], [P_xb^T, P_bb]] in Joseph form
    P' = A P A^T + K R K^T, A = I - K [H, Hb], K = P [H, Hb]^T S^-1 (Fossen 2021 ch. 13), the
    prediction H s + Hb b_hat. ``estimate_b`` False: the Schmidt filter, the b rows of K set to
    0 (b and P_bb unchanged, the s rows of K and the covariance that of this gain)."""
    Hb = np.zeros((H.shape[0], 2)) if Hb is None else Hb
    Pf = np.block([[state.P, state.P_xb], [state.P_xb.T, state.P_bb]])
    Hf = np.hstack([H, Hb])
    y = z - H @ state.s - Hb @ state.b
    PHt = Pf @ Hf.T
    K = PHt @ np.linalg.inv(Hf @ PHt + R)
    if not estimate_b:
        K[4:, :] = 0.0
    A = np.eye(6) - K @ Hf
    Pf = A @ Pf @ A.T + K @ R @ K.T
    Pf = 0.5 * (Pf + Pf.T)
    dx = K @ y
    s = state.s + dx[:4]
    c = s[2:]
    n = float(np.hypot(c[0], c[1]))
    if n > p.current_max_mps:
        s[2:] = c * (p.current_max_mps / n)
    b = state.b + dx[4:] if estimate_b else state.b
    return replace(state, s=s, P=Pf[:4, :4], P_xb=Pf[:4, 4:],
                   P_bb=Pf[4:, 4:] if estimate_b else state.P_bb, b=b)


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
    if state.P_xb is not None:   # the fixes estimate b (module docstring)
        new = _bias_update(state, H, None, z, p.gps_sigma_m ** 2 * _I2, p, estimate_b=True)
        return replace(new, rejected_streak=(), fixes_accepted=state.fixes_accepted + 1), True
    s, P = _kalman(state, H, z, p.gps_sigma_m ** 2 * _I2, p)
    return replace(state, s=s, P=P, rejected_streak=(), fixes_accepted=state.fixes_accepted + 1), True


def update_current(state: NavState, v_ground_ned, v_water_ned, p: NavigationParams,
                   dt: float) -> NavState:
    """Current measurement c = v_ground - v_water (2,) each, m/s; noise from the model error.

    The measurement noise is the model's water-velocity error, correlated over
    ``model_velocity_tau_s``; with samples every ``dt`` its variance is scaled by tau/dt so a
    stream of samples is not over-trusted. With the bias states, z's error also holds
    b_psi J (v_g - v_w) + k v_g (both velocities turned by the biased heading, the ground one
    scaled by the DVL): H_b = [J (v_g - v_w), v_g].
    """
    vg = np.asarray(v_ground_ned, dtype=float)
    z = vg - np.asarray(v_water_ned, dtype=float)
    sig2 = (p.model_velocity_sigma_mps ** 2 + p.dvl_sigma_mps ** 2) * max(1.0, p.model_velocity_tau_s / max(dt, 1e-3))
    H = np.hstack([np.zeros((2, 2)), _I2])
    if state.P_xb is not None:
        Hb = np.array([[-z[1], vg[0]], [z[0], vg[1]]])
        return _bias_update(state, H, Hb, z, sig2 * _I2, p, estimate_b=False)
    s, P = _kalman(state, H, z, sig2 * _I2, p)
    return replace(state, s=s, P=P)
