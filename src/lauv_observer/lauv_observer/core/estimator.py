"""The LAUV state estimator: sliding-mode observers + navigation + bad-data handling.

Event-driven and pure: every method takes an ``EstimatorState`` and returns a NEW one.
Frames: NED earth, FRD body, ZYX Euler (Fossen 2021 ch. 2). Times in seconds (any epoch).

- ``command(s, t, rudder, elevator, rpm)``: the applied actuator COMMANDS (rad, rad, rpm);
- ``imu(s, t, euler, rates)``: AHRS attitude (phi, theta, psi) rad and gyro rates (p, q, r) rad/s;
- ``depth(s, t, z)``: depth m (down); ``dvl(s, t, v_frd)``: body velocity over ground m/s;
- ``gps(s, t, ne)``: horizontal NED position fix m;
- ``predict(s, t)``: model prediction to t (coasting when the sensors are silent);
- ``output(s)``: eta (6,), nu (6,) (ground velocity), pose and twist covariances 6x6 (NED/FRD).

Sub-observers (``smo``): steering [v, r, psi, d_r] from psi, diving [w, q, theta, z, d_q] from
(theta, z) (d_*: disturbance accelerations), roll [phi, p, d_p] (linear, from phi), surge u from the
rpm model with the turn's Coriolis speed loss (``surge_coupling``; optionally corrected by DVL minus
current, ``surge_gain``); the fins follow the
nominal servo model driven by the commands. Velocities inside are water-relative (nu_r).
Bad data (non-finite or out of range) is dropped and counted in ``dropped`` (per sensor; and
``imu_stamp``: IMU samples whose stamp is not after the last accepted IMU's, dt <= 0, which are
predicted to but not applied); a measurement is never allowed to turn the estimate non-finite
(a last guard rejects any such step).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lauv_dynamics.core import actuators as act
from lauv_dynamics.core import thruster
from lauv_dynamics.core.integrator import rk4_step_floats
from lauv_msgs_py.core.gnc import (DIVE_Q, DIVE_THETA, DIVE_W, ROLL_P, ROLL_PHI, STEER_PSI, STEER_R,
                                   STEER_V, euler_to_rotation, wrap_angle)

from . import navigation as navmod
from . import smo
from .params import ObserverParams
from .records import replace

SENSORS = ("imu", "depth", "dvl", "gps", "command")
#: keys of EstimatorState.dropped: the sensors, and imu_stamp (IMU not newer than the last accepted)
DROP_KEYS = SENSORS + ("imu_stamp",)
_SUM = np.add.reduce


@dataclass(frozen=True)
class EstimatorState:
    """Everything the estimator carries between events (arrays are never mutated)."""

    t: float                                # s, time of the estimate
    steer: np.ndarray                       # [v_r, r, psi, d_r] m/s, rad/s, rad, rad/s^2
    dive: np.ndarray                        # [w_r, q, theta, z, d_q] m/s, rad/s, rad, m, rad/s^2
    roll: np.ndarray                        # [phi, p, d] rad, rad/s, rad/s^2 (d: roll-moment disturbance)
    u: float                                # m/s, water-relative surge
    fins: np.ndarray                        # [rudder, elevator, rpm] actual (servo model)
    cmd: np.ndarray                         # [rudder, elevator, rpm] latest command
    nav: navmod.NavState
    t_imu: float = -math.inf                # s, stamp of the last accepted IMU sample
    t_depth: float = -math.inf
    t_dvl: float = -math.inf
    t_gps: float = -math.inf                # s, last ACCEPTED fix
    z_meas: float | None = None             # m, latest accepted depth
    v_dvl: np.ndarray | None = None         # (3,) m/s FRD, latest accepted DVL
    gyro: np.ndarray | None = None          # (3,) rad/s, latest accepted gyro
    dropped: dict = field(default_factory=lambda: {k: 0 for k in DROP_KEYS})
    coast_events: int = 0                   # IMU silences longer than imu_timeout_s
    e_filt: float = 0.0                     # rad, low-passed heading innovation (gain level)
    P_steer: np.ndarray | None = None       # error covariance of steer (None: initial)
    P_dive: np.ndarray | None = None        # error covariance of dive (None: initial)
    P_roll: np.ndarray | None = None        # error covariance of roll (None: initial)
    innov_filt: tuple = (0.0, 0.0, 0.0)     # rad, rad, m: low-passed roll, pitch, depth innovations
    bias_var: tuple = (0.0, 0.0, 0.0)       # rad^2, rad^2, m^2: their squared bias beyond noise
    adapt: np.ndarray | None = None         # (2,) adapted relative errors (rudder effectiveness, yaw damping)
    sens: np.ndarray | None = None          # (n, 2) sensitivity d steer / d adapt
    P_adapt: np.ndarray | None = None       # (2, 2) covariance of adapt
    e_floor: float = 0.0                    # rad, noise floor of e_filt (dead zone of the gain level)
    noise_var: float | None = None          # rad^2, estimated heading-noise variance (None: configured)
    e_last: float | None = None             # rad, previous heading innovation


def _all_finite(a: np.ndarray) -> bool:
    """np.all(np.isfinite(a)) for a small float array, on its floats."""
    return all(map(math.isfinite, a.ravel().tolist()))


def _any_above(a: np.ndarray, lim: float) -> bool:
    """np.any(np.abs(a) > lim) for a small float array, on its floats."""
    return any(abs(v) > lim for v in a.ravel().tolist())


def _pin(P, i: int, var: float) -> np.ndarray:
    """P with state i measured directly (variance var, uncorrelated): a new array."""
    P = np.array(P, dtype=float)
    P[i, :] = 0.0
    P[:, i] = 0.0
    P[i, i] = var
    return P


class Estimator:
    """Estimator for one vehicle model ``p`` (VehicleParams) and gains ``cfg`` (ObserverParams)."""

    def __init__(self, p, cfg: ObserverParams | None = None):
        self.p = p
        self.cfg = cfg or ObserverParams()
        # roll [phi, p, d]: the linearised roll equation (Fossen 2021, eq. 4.21 with the
        # metacentric restoring moment z_g W) and a constant roll-acceleration disturbance d,
        # which absorbs the roll moments the model lacks (the turn's sway and yaw coupling, the
        # fins); without it the estimate's steady state in a turn is not the measured roll
        m_roll = p.Ixx - p.K_pdot
        A = np.array([[0.0, 1.0, 0.0], [-p.z_g * p.W / m_roll, p.K_p / m_roll, 1.0], [0.0, 0.0, 0.0]])
        self._roll_L = smo.luenberger_gain(A, np.array([[1.0, 0.0, 0.0]]), self.cfg.roll_poles)[:, 0]
        A.setflags(write=False)
        self._roll_A = A            # the error dynamics of the roll covariance
        self._roll_L_floats = tuple(self._roll_L.tolist())
        self._design_cache: dict = {}
        self._guard_memo = None     # (arrays, their sums) of the last state ``_guard`` looked at
        c = self.cfg
        # s, correlation time of the heading error in the dead-reckoning noise: the slowest
        # time constant of the steering observer's error dynamics, 1 / min |pole|
        self._heading_tau_s = 1.0 / min(abs(float(v)) for v in c.steering.poles)
        # measurement-noise covariances of the corrections (constant: the config is frozen)
        self._R_heading = np.array([[c.heading_noise_rad ** 2]])
        self._R_dive = np.diag([c.pitch_noise_rad ** 2, c.depth_noise_m ** 2])
        self._R_heading.setflags(write=False)
        self._R_dive.setflags(write=False)

    # ---------------------------------------------------------------- construction
    def initial(self, t: float = 0.0, eta=None, u: float = 0.0) -> EstimatorState:
        """State at rest at ``eta`` (default the origin, heading north) at time t."""
        e = np.zeros(6) if eta is None else np.asarray(eta, dtype=float)
        return EstimatorState(
            t=float(t), steer=np.array([0.0, 0.0, e[5]] + [0.0] * (len(self.cfg.steering.poles) - 3)),
            dive=np.array([0.0, 0.0, e[4], e[2]] + [0.0] * (len(self.cfg.diving.poles) - 4)),
            roll=np.array([e[3], 0.0, 0.0]), u=float(u), fins=np.zeros(3), cmd=np.zeros(3),
            nav=navmod.NavState.initial(e[:2], self.cfg.navigation))

    # ---------------------------------------------------------------- helpers
    def _drop(self, s: EstimatorState, sensor: str) -> EstimatorState:
        d = dict(s.dropped)
        d[sensor] += 1
        return replace(s, dropped=d)

    def _fresh(self, s: EstimatorState, t_last: float, timeout: float, t: float | None = None) -> bool:
        return (s.t if t is None else t) - t_last <= timeout

    def _surge_dot(self, u: float, rpm: float, v: float = 0.0, r: float = 0.0, w: float = 0.0,
                   q: float = 0.0) -> float:
        """Surge acceleration (m/s^2): (m - X_udot) u_dot = X_u u + X_uu |u| u + T(rpm, u)
        [+ (m - Y_vdot) v r - (m - Z_wdot) w q with ``surge_coupling``].

        The coupling is the surge row of the rigid-body and added-mass Coriolis forces
        C_RB(nu) nu + C_A(nu_r) nu_r with diagonal added mass (Fossen 2021 Thm 3.2; design eqs.
        2.28, 2.32-2.33, as ``lauv_dynamics.core.model``; Prestero 2001's X_vr, X_wq):
        the speed a turn or a pitch manoeuvre costs. Without it the observer keeps the cruise
        speed through a saturated turn, and the steering model then over-predicts the yaw rate
        (nominal plant, 0 -> 90 deg turn: in the 0.5 deg / 0.2 deg/s band after 7.42 s instead of 3.58 s).
        """
        p = self.p
        T = thruster.thrust(rpm, u, p)
        X = p.X_u * u + p.X_uu * abs(u) * u + T
        if self.cfg.surge_coupling:
            X += (p.m - p.Y_vdot) * v * r - (p.m - p.Z_wdot) * w * q
        return X / (p.m - p.X_udot)

    def _roll_f(self, x):
        p = self.p
        m = p.Ixx - p.K_pdot
        return np.array([x[1], (p.K_p * x[1] + p.K_pp * abs(x[1]) * x[1]
                                - p.z_g * p.W * math.sin(x[0])) / m + x[2], 0.0])

    def _roll_f_floats(self, x) -> list:
        """``_roll_f`` on floats (the same operations): x = [phi, p, d] -> [phi_dot, p_dot, 0]."""
        p = self.p
        return [x[1], (p.K_p * x[1] + p.K_pp * abs(x[1]) * x[1] - p.z_g * p.W * math.sin(x[0]))
                / (p.Ixx - p.K_pdot) + x[2], 0.0]

    def _step_model(self, s: EstimatorState, dt: float, t_end: float | None = None) -> EstimatorState:
        """Open-loop model prediction over dt (s) with the latest commands; the new state's time
        is ``t_end`` if given, else s.t + dt.

        The small models are integrated on Python floats (``smo.steering_rk4_floats`` with or
        without the adapted parameters, ``smo.diving_rk4_floats``, ``rk4_step_floats`` of the roll
        model: the same operations as ``rk4_step`` of ``steering_f`` / ``diving_f`` / ``_roll_f``
        on arrays, so the same values). With adaptation the sensitivity follows
        sens += dt (A sens + Phi), A the steering linearisation at s.u, Phi
        ``smo.steering_regressor`` (explicit Euler).
        """
        p = self.p
        fins_l = act.actuator_step_floats(s.fins.tolist(), s.cmd.tolist(), dt, p)
        fins = np.array(fins_l)
        st0, dv0, rl0 = s.steer.tolist(), s.dive.tolist(), s.roll.tolist()
        u0 = s.u
        u = u0 + dt * self._surge_dot(u0, fins_l[2], st0[0], st0[1], dv0[0], dv0[1])
        phi, theta = rl0[0], dv0[2]
        sphi, cphi = math.sin(phi), math.cos(phi)
        cth = max(math.cos(theta), 0.1)
        n_s = len(st0)
        A_s = smo.linear_model("steering", u0, p, n_s)[0]
        extra = {}
        if not self.cfg.steering.adapt:
            steer = smo.steering_rk4_floats(st0, dt, fins_l[0], u0, dv0[1], sphi, cphi, cth, p)
        else:
            # adaptation: the steering model with the adapted parameters, and its sensitivity
            th = np.zeros(2) if s.adapt is None else s.adapt
            sens = np.zeros((n_s, 2)) if s.sens is None else s.sens
            steer = smo.steering_rk4_floats(st0, dt, fins_l[0], u0, dv0[1], sphi, cphi, cth, p, th)
            sens = sens + dt * (A_s @ sens + smo.steering_regressor_array(st0[1], fins_l[0], u0, p, n_s))
            extra = {"adapt": th, "sens": sens}
        steer[2] = wrap_angle(steer[2])
        steer = np.array(steer)
        dive = np.array(smo.diving_rk4_floats(dv0, dt, fins_l[1], u0, st0[0], st0[1], sphi, cphi, p))
        roll = np.array(rk4_step_floats(self._roll_f_floats, rl0, dt))
        return self._step_rest(s, dt, fins, u, steer, dive, roll, phi, theta, st0, dv0, t_end, A_s, extra)

    def _step_rest(self, s: EstimatorState, dt: float, fins, u, steer, dive, roll, phi, theta,
                   st0, dv0, t_end, A_s, extra) -> EstimatorState:
        """Navigation and covariance prediction of ``_step_model`` (st0, dv0: the old steer and
        dive states as lists; A_s the steering linearisation at s.u; ``extra``: further fields
        of the new state)."""
        p = self.p
        # horizontal velocity for navigation
        R = euler_to_rotation(phi, theta, st0[2])
        dvl_ok = s.v_dvl is not None and self._fresh(s, s.t_dvl, self.cfg.faults.dvl_timeout_s)
        Ps, Pd = self._covs(s)
        var_psi = self.cfg.heading_sigma_rad ** 2 + float(Ps[STEER_PSI, STEER_PSI])
        if dvl_ok:
            nav = navmod.predict(s.nav, (R @ s.v_dvl)[:2], dt, self.cfg.navigation, over_ground=True,
                                 heading_var=var_psi, heading_tau_s=self._heading_tau_s)
        else:
            v_w = R @ np.array([s.u, st0[0], dv0[0]])
            nav = navmod.predict(s.nav, v_w[:2], dt, self.cfg.navigation, over_ground=False,
                                 heading_var=var_psi, heading_tau_s=self._heading_tau_s)
        Fb = smo.steering_error_bounds(st0[0], st0[1], s.u, float(s.fins[0]), p,
                                       self.cfg.steering.model_error_rel, *self._adapted_rel(s))
        Ps = smo.propagate_covariance_bounds(Ps, A_s, "steering", dt, Fb, self.cfg.steering.model_noise_time_s)
        Pd = smo.propagate_covariance(Pd, smo.linear_model("diving", s.u, p, len(dive))[0], "diving", dt)
        Pr = smo.propagate_covariance(self._roll_cov(s), self._roll_A, "roll", dt)
        return replace(s, t=s.t + dt if t_end is None else t_end, fins=fins, u=u, steer=steer, dive=dive,
                       roll=roll, nav=nav, P_steer=Ps, P_dive=Pd, P_roll=Pr, **extra)

    def _adapted_rel(self, s: EstimatorState) -> tuple:
        """(rel_fin, rel_damp): remaining relative uncertainty of the adapted rudder effectiveness
        and yaw damping, sqrt(3 P_adapt_ii) (the uniform +-rel prior has variance rel^2 / 3),
        at most model_error_rel; (None, None) without adaptation (``smo.adapted_bounds`` on
        floats: the same values)."""
        gs = self.cfg.steering
        if not gs.adapt or s.P_adapt is None:
            return None, None
        rel = float(gs.model_error_rel)
        (p00, _), (_, p11) = s.P_adapt.tolist()
        d0 = math.sqrt(3.0 * (p00 if p00 >= 0.0 or p00 != p00 else 0.0))
        d1 = math.sqrt(3.0 * (p11 if p11 >= 0.0 or p11 != p11 else 0.0))
        # np.minimum(rel, d): NaN propagates
        return (d0 if d0 < rel or d0 != d0 else rel), (d1 if d1 < rel or d1 != d1 else rel)

    def _covs(self, s: EstimatorState):
        Ps = s.P_steer if s.P_steer is not None else smo.initial_covariance("steering", len(s.steer))
        Pd = s.P_dive if s.P_dive is not None else smo.initial_covariance("diving", len(s.dive))
        return Ps, Pd

    def _roll_cov(self, s: EstimatorState) -> np.ndarray:
        """Error covariance (3, 3) of roll [phi, p, d] (rad, rad/s, rad/s^2); initial if None."""
        return s.P_roll if s.P_roll is not None else smo.initial_covariance("roll", 3)

    def _roll_correct_cov(self, P: np.ndarray, dt: float) -> np.ndarray:
        """Roll error covariance after one AHRS roll sample: the fixed-gain injection
        x <- x + dt L (phi_meas - phi), phi_meas = phi + n, var(n) = pitch_noise_rad^2, so
        P <- M P M^T + dt^2 L L^T var(n), M = I - dt L C, C = [1, 0, 0]."""
        L = self._roll_L
        M = np.eye(3) - dt * np.outer(L, (1.0, 0.0, 0.0))
        return M @ P @ M.T + (dt * dt * self.cfg.pitch_noise_rad ** 2) * np.outer(L, L)

    def _innovation_bias(self, s: EstimatorState, innov, S, dt: float) -> tuple:
        """(low-passed innovations, squared bias beyond noise) of roll, pitch and depth.

        An innovation is nu = y - C x_hat = -(x - x_hat)_C + n: its mean is minus the bias of
        the estimate, which the propagated covariance (white process noise of a model taken
        as exact) does not hold. The mean is the first-order low pass b <- b + a (nu - b),
        a = dt / (tau + dt), tau = ``steering.innovation_tau_s``; from noise alone (innovation
        variance S = P + R, white) E[b^2] = S a / (2 - a), so the bias variance is
        max(0, b^2 - S a / (2 - a)) (rad^2, rad^2, m^2), added to the reported variances.
        tau = 0: no bias term.
        """
        tau = self.cfg.steering.innovation_tau_s
        if not tau > 0.0:
            return s.innov_filt, s.bias_var
        a = dt / (tau + dt)
        k = a / (2.0 - a)
        filt = tuple(b + a * (float(v) - b) for b, v in zip(s.innov_filt, innov))
        return filt, tuple(max(0.0, b * b - k * float(si)) for b, si in zip(filt, S))

    def predict(self, s: EstimatorState, t: float) -> EstimatorState:
        """Model prediction from s.t to t in steps of at most 0.02 s (no-op if t <= s.t).

        A gap longer than ``max_gap_s`` is not integrated beyond it (the clock jumped).
        """
        dt_total = min(float(t) - s.t, self.cfg.faults.max_gap_s)
        if not dt_total > 0.0:
            return s
        n = max(1, int(math.ceil(dt_total / 0.02 - 1e-9)))
        out = s
        for i in range(n):
            # the last step ends at t itself
            out = self._step_model(out, dt_total / n, float(t) if i == n - 1 else None)
        if s.t_imu > -math.inf and s.t - s.t_imu <= self.cfg.faults.imu_timeout_s < out.t - s.t_imu:
            out = replace(out, coast_events=out.coast_events + 1)
        return self._guard(s, out)

    def _guard(self, old: EstimatorState, new: EstimatorState, keep: dict | None = None) -> EstimatorState:
        """``new`` if the sum of its arrays and u is finite, else ``old`` at new's time (with the
        fields ``keep`` of new).

        The sum of each array is remembered for the arrays of the last guarded state (state arrays
        are never mutated), so an array carried over unchanged is not summed again; the total is
        the same sum in the same order."""
        add = _SUM   # = ndarray.sum, without its Python wrapper
        arrays = (new.steer, new.dive, new.roll, new.fins, new.nav.s, new.nav.P)
        memo = self._guard_memo
        if memo is None:
            sums = [add(a, None) for a in arrays]
        else:
            sums = [m_s if a is m_a else add(a, None) for a, m_a, m_s in zip(arrays, memo[0], memo[1])]
        self._guard_memo = (arrays, sums)
        total = sums[0] + sums[1] + sums[2] + sums[3] + sums[4] + sums[5] + new.u
        if math.isfinite(total):
            return new
        return replace(old, t=new.t) if keep is None else replace(old, t=new.t, **keep)

    # ---------------------------------------------------------------- events
    def command(self, s: EstimatorState, t: float, rudder=None, elevator=None, rpm=None) -> EstimatorState:
        """Latest actuator commands (rad, rad, rpm); None keeps the previous value."""
        s = self.predict(s, t)
        cmd = s.cmd.copy()
        for i, val in enumerate((rudder, elevator, rpm)):
            if val is None:
                continue
            if not math.isfinite(val):
                return self._drop(s, "command")
            cmd[i] = val
        return replace(s, cmd=cmd)

    def imu(self, s: EstimatorState, t: float, euler, rates=None) -> EstimatorState:
        """AHRS attitude (phi, theta, psi) rad, gyro (p, q, r) rad/s (optional)."""
        e = np.asarray(euler, dtype=float)
        w = None if rates is None else np.asarray(rates, dtype=float)
        fl = self.cfg.faults
        if e.shape != (3,) or not _all_finite(e) or abs(e[1]) > math.pi / 2:
            return self._drop(self.predict(s, t), "imu")
        if w is not None and (w.shape != (3,) or not _all_finite(w)
                              or _any_above(w, fl.max_abs_rate_rad_s)):
            if self.cfg.use_gyro:
                return self._drop(self.predict(s, t), "imu")
            w = None
        dt_meas = min(t - s.t_imu, 0.1) if s.t_imu > -math.inf else 0.02
        s = self.predict(s, t)
        if dt_meas <= 0.0:
            return self._drop(s, "imu_stamp")
        st_l = s.steer.tolist()
        e0 = wrap_angle(float(e[2]) - st_l[2])           # smo.steering_innovation, on floats
        gs = self.cfg.steering
        e_filt = s.e_filt
        e_floor = 0.0
        nvar = ((0.0 if gs.noise_tau_s > 0.0 else self.cfg.heading_noise_rad ** 2)
                if s.noise_var is None else s.noise_var)
        if gs.noise_tau_s > 0.0 and s.e_last is not None:
            b = dt_meas / (gs.noise_tau_s + dt_meas)
            nvar = nvar + b * (0.5 * (e0 - s.e_last) ** 2 - nvar)
        if gs.innovation_tau_s > 0.0:
            a = dt_meas / (gs.innovation_tau_s + dt_meas)
            e_filt = e_filt + a * (e0 - e_filt)
            e_floor = gs.deadzone_sigma * math.sqrt(nvar * a / (2.0 - a))
        st, dv = self._designs_at(st_l, s.dive.tolist(), s.fins.tolist(), s.u, e_filt, e_floor)
        z_meas = s.z_meas if self._fresh(s, s.t_depth, fl.depth_timeout_s) else None
        steer = smo.correct(st_l, (e0,), st, dt_meas)
        Ps, Pd = self._covs(s)
        changes = {}
        if gs.adapt and s.sens is not None:
            # parameters are updated only in the quasi-sliding regime (|filtered innovation| inside
            # the boundary layer): a large innovation is a state transient (start-up, reaching
            # phase, IMU return), not parameter information
            Cs = smo.C_STEERING_AUG(len(steer))
            Pa = smo.initial_adapt_covariance(gs.model_error_rel) if s.P_adapt is None else s.P_adapt
            R_e = Cs @ Ps @ Cs.T + self.cfg.heading_noise_rad ** 2
            e_psi = np.array([e0])
            th, Pa, dx, sens = smo.adapt_step(s.adapt, Pa, s.sens, e_psi, smo.secant_gain(e_psi, st), Cs,
                                              R_e, gs.model_error_rel, gs.adapt_random_walk, dt_meas,
                                              update=abs(e_filt) <= gs.boundary_layer[0])
            steer = steer + dx
            changes = {"adapt": th, "sens": sens, "P_adapt": Pa}
        steer[STEER_PSI] = wrap_angle(steer[STEER_PSI])
        dv_l = s.dive.tolist()
        e_dv = [float(e[1]) - dv_l[2], 0.0 if z_meas is None else z_meas - dv_l[3]]   # smo.diving_innovation
        dive = smo.correct(dv_l, e_dv, dv, dt_meas)
        r0, r1, r2 = s.roll.tolist()
        ev = wrap_angle(float(e[0]) - r0)
        l0, l1, l2 = self._roll_L_floats
        roll = np.array([r0 + dt_meas * l0 * ev, r1 + dt_meas * l1 * ev, r2 + dt_meas * l2 * ev])
        c = self.cfg
        Pr = self._roll_cov(s)
        filt, bias_var = self._innovation_bias(
            s, (ev, float(e_dv[0]), float(e_dv[1])),
            (Pr[0, 0] + c.pitch_noise_rad ** 2, Pd[2, 2] + c.pitch_noise_rad ** 2,
             Pd[3, 3] + c.depth_noise_m ** 2), dt_meas)
        Ps = smo.correct_covariance(Ps, st, smo.C_STEERING_AUG(len(steer)), self._R_heading, dt_meas)
        Pd = smo.correct_covariance(Pd, dv, smo.C_DIVING_AUG(len(dive)), self._R_dive, dt_meas,
                                    used=(True, z_meas is not None))
        Pr = self._roll_correct_cov(Pr, dt_meas)
        if self.cfg.use_gyro and w is not None:
            roll[ROLL_P], dive[DIVE_Q], steer[STEER_R] = w
            Ps, Pd = _pin(Ps, 1, c.gyro_noise_rad_s ** 2), _pin(Pd, 1, c.gyro_noise_rad_s ** 2)
            Pr = _pin(Pr, 1, c.gyro_noise_rad_s ** 2)
        changes.update(e_filt=e_filt, e_floor=e_floor, noise_var=nvar, e_last=e0)
        new = replace(s, steer=steer, dive=dive, roll=roll, t_imu=float(t), gyro=w, P_steer=Ps, P_dive=Pd,
                      P_roll=Pr, innov_filt=filt, bias_var=bias_var, **changes)
        # rejected: the innovation statistics and the adaptation step are kept (not the estimate)
        return self._guard(s, new, changes)

    def depth(self, s: EstimatorState, t: float, z: float) -> EstimatorState:
        """Depth (m, down). If the IMU is silent, the depth alone corrects the diving observer."""
        fl = self.cfg.faults
        s = self.predict(s, t)
        if not math.isfinite(z) or not (fl.min_depth_m <= z <= fl.max_depth_m):
            return self._drop(s, "depth")
        dt_meas = min(t - s.t_depth, 0.1) if s.t_depth > -math.inf else 0.02
        new = replace(s, z_meas=float(z), t_depth=float(t))
        if not self._fresh(s, s.t_imu, fl.imu_timeout_s) and dt_meas > 0.0:
            _, dv = self._designs(s)
            dive = smo.correct(s.dive, smo.diving_innovation(s.dive, None, z), dv, dt_meas)
            Pd = smo.correct_covariance(self._covs(s)[1], dv, smo.C_DIVING_AUG(len(dive)), self._R_dive,
                                        dt_meas, used=(False, True))
            new = replace(new, dive=dive, P_dive=Pd)
        return self._guard(s, new)

    def dvl(self, s: EstimatorState, t: float, v_frd) -> EstimatorState:
        """DVL bottom-track body velocity over ground (3,) FRD m/s."""
        v = np.asarray(v_frd, dtype=float)
        dt_meas = min(t - s.t_dvl, 1.0) if s.t_dvl > -math.inf else 0.2
        s = self.predict(s, t)
        if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(np.abs(v) > self.cfg.faults.max_abs_velocity_mps):
            return self._drop(s, "dvl")
        R = euler_to_rotation(s.roll[ROLL_PHI], s.dive[DIVE_THETA], s.steer[STEER_PSI])
        if s.t_dvl == -math.inf and s.t_imu > -math.inf:
            s = self._split_first_dvl(s, v, R)
        v_w = R @ np.array([s.u, s.steer[STEER_V], s.dive[DIVE_W]])
        nav = navmod.update_current(s.nav, (R @ v)[:2], v_w[:2], self.cfg.navigation, max(dt_meas, 1e-3))
        # surge: ground surge minus the current seen in the body frame
        c_body = nav.current_body(R)
        u = s.u + min(1.0, self.cfg.surge_gain * dt_meas) * (v[0] - c_body[0] - s.u)
        return self._guard(s, replace(s, nav=nav, v_dvl=v, t_dvl=float(t), u=u))

    def _split_first_dvl(self, s: EstimatorState, v, R) -> EstimatorState:
        """First DVL sample: its ground velocity v = nu_r + R^T v_c is shared between the
        water-relative velocity and the current by their prior variances (one Kalman step of
        that sum, per body axis): nu_r += k (v - R^T c - nu_r), k = P_nu / (P_nu + sigma_c^2),
        P_nu the sway / heave error variances of the observers (surge: ``velocity_sigma_mps``),
        sigma_c^2 the current's. The rest of the difference is the current's, taken by
        ``navigation.update_current``. A vehicle that starts at rest drifting in a current
        then keeps nu_r ~ 0 and finds the current (putting all of v into nu_r gave it a 0.5 m/s
        false sideslip whose Munk moment drove the yaw-rate estimate to 5 deg/s, true 0)."""
        Ps, Pd = self._covs(s)
        var_c = float(np.trace(s.nav.P[2:, 2:])) / 2.0
        c_body = s.nav.current_body(R)
        d = np.asarray(v, dtype=float) - c_body - np.array([s.u, s.steer[STEER_V], s.dive[DIVE_W]])
        k = np.array([self.cfg.velocity_sigma_mps ** 2, Ps[0, 0], Pd[0, 0]])
        k = k / (k + var_c)
        steer, dive = s.steer.copy(), s.dive.copy()
        steer[STEER_V] += k[1] * d[1]
        dive[DIVE_W] += k[2] * d[2]
        return replace(s, u=float(s.u + k[0] * d[0]), steer=steer, dive=dive)

    def gps(self, s: EstimatorState, t: float, ne) -> EstimatorState:
        """GPS fix, horizontal NED position (2,) m (only sent near the surface)."""
        z = np.asarray(ne, dtype=float)
        s = self.predict(s, t)
        if z.shape != (2,) or not np.all(np.isfinite(z)) or np.any(np.abs(z) > 1e7):
            return self._drop(s, "gps")
        nav, ok = navmod.update_gps(s.nav, z, self.cfg.navigation)
        new = replace(s, nav=nav, t_gps=float(t) if ok else s.t_gps)
        return self._guard(s, new)

    def warm_up(self, u_max_mps: float = 2.5) -> int:
        """Design the steering and diving gain families of every 0.05 m/s speed bin up to
        ``u_max_mps`` now (``smo.warm_up_designs``; the same gains as on first use); returns the
        number of designs. For real time: the estimate then never waits for a pole placement."""
        return (smo.warm_up_designs("steering", u_max_mps, self.p, self.cfg.steering)
                + smo.warm_up_designs("diving", u_max_mps, self.p, self.cfg.diving))

    # ---------------------------------------------------------------- output
    def _designs(self, s: EstimatorState):
        """(steering, diving) SmoDesign at the current speed estimate (re-designed per 0.05 m/s)."""
        return self._designs_at(s.steer.tolist(), s.dive.tolist(), s.fins.tolist(), s.u, s.e_filt, s.e_floor)

    def _designs_at(self, st: list, dv: list, fins: list, u: float, e_filt: float, e_floor: float):
        """``_designs`` of the state with steer ``st``, dive ``dv``, fins ``fins`` (lists), speed u
        and the gain level's innovation e_filt and floor e_floor (rad)."""
        c, p = self.cfg, self.p
        Fs = smo.steering_error_bound(st[0], st[1], u, fins[0], p, c.steering.model_error_rel)
        Fd = smo.diving_error_bound(dv[0], dv[1], dv[2], u, fins[1], p, c.diving.model_error_rel)
        lev = (max(0.0, abs(e_filt) - e_floor) / c.steering.innovation_layer[0]
               if c.steering.innovation_tau_s > 0.0 else None)
        return (smo.design_for_bound("steering", u, Fs, p, c.steering, lev),
                smo.design_for_bound("diving", u, Fd, p, c.diving))

    def mode(self, s: EstimatorState, fix_timeout_s: float = 3.0) -> str:
        """'gps' while fixes are being accepted, else 'dead_reckoning'."""
        return "gps" if s.t - s.t_gps <= fix_timeout_s else "dead_reckoning"

    def output(self, s: EstimatorState):
        """(eta (6,), nu (6,), pose covariance (6,6), twist covariance (6,6)); NED/FRD, SI.

        nu is the velocity over ground: the water-relative estimate plus the current estimate
        rotated into the body frame. Pitch, heading, q, r and depth variances are the propagated
        error covariances of the observers (``smo.propagate_covariance`` / ``correct_covariance``:
        they grow while coasting and shrink when data returns) plus the configured floors
        ``*_sigma``; roll likewise (the roll observer's covariance: ``PROCESS_NOISE["roll"]``,
        the AHRS roll noise ``pitch_noise_rad``) plus the ``coast_angle_growth`` random walk
        after ``imu_timeout_s``; p uses the floor plus the ``coast_rate_growth`` random walk.
        Roll, pitch and depth add the squared bias of their innovations (``_innovation_bias``:
        the model error the white process noise does not describe, e.g. the surface). With the
        navigation filter's AHRS heading-bias state (``navigation``), yaw is the AHRS-tracked
        heading minus its estimate b_psi_hat, its variance adds that estimate's error variance
        and the yaw-position covariance is ``navigation.position_yaw_cov``.
        """
        c = self.cfg
        fl = c.faults
        st, dv, rl, ns = s.steer.tolist(), s.dive.tolist(), s.roll.tolist(), s.nav.s.tolist()
        phi, theta, psi = rl[0], dv[2], st[2]
        b_psi = s.nav.heading_bias
        if b_psi != 0.0:   # the AHRS heading minus its estimated bias (navigation.py)
            psi = wrap_angle(psi - b_psi)
        eta = np.array([ns[0], ns[1], dv[3], phi, theta, psi])
        R = euler_to_rotation(phi, theta, psi)
        cb = s.nav.current_body(R).tolist()
        nu = np.array([s.u + cb[0], st[0] + cb[1], dv[0] + cb[2], rl[1], dv[1], st[1]])
        t_imu = max(0.0, s.t - s.t_imu - fl.imu_timeout_s) if s.t_imu > -math.inf else 1e3
        Ps, Pd = self._covs(s)
        NP = s.nav.P
        pose = np.zeros((6, 6))
        pose[:2, :2] = NP[:2, :2]
        bv = s.bias_var
        pose[2, 2] = c.depth_floor_sigma_m ** 2 + Pd[3, 3] + bv[2]
        att_var = fl.coast_angle_growth ** 2 * t_imu
        Pr = self._roll_cov(s)
        pose[3, 3] = c.pitch_sigma_rad ** 2 + Pr[0, 0] + att_var + bv[0]
        pose[4, 4] = c.pitch_sigma_rad ** 2 + Pd[2, 2] + bv[1]
        pose[5, 5] = c.heading_sigma_rad ** 2 + Ps[2, 2]
        if s.nav.P_bb is not None:   # the AHRS heading-bias estimate's error is in the yaw error (navigation.py)
            pose[5, 5] += s.nav.heading_bias_var
            pose[:2, 5] = pose[5, :2] = navmod.position_yaw_cov(s.nav)
        twist = np.zeros((6, 6))
        cur_var = (float(NP[2, 2]) + float(NP[3, 3])) / 2.0     # the trace of the current block
        twist[0, 0] = twist[1, 1] = twist[2, 2] = c.velocity_sigma_mps ** 2 + cur_var
        twist[3, 3] = c.rate_sigma_rad_s ** 2 + fl.coast_rate_growth ** 2 * t_imu
        twist[4, 4] = c.rate_sigma_rad_s ** 2 + Pd[1, 1]
        twist[5, 5] = c.rate_sigma_rad_s ** 2 + Ps[1, 1]
        return eta, nu, pose, twist
