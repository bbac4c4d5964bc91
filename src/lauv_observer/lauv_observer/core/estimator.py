"""The LAUV state estimator: sliding-mode observers + navigation + bad-data handling.

Event-driven and pure: every method takes an ``EstimatorState`` and returns a NEW one; the state is
one frozen record per subsystem (``SteeringState``, ``DivingState``, ``RollState``, ``ActuatorState``,
``SensorLatch``, ``InnovationBias``, ``Health``; the navigation's ``NavState``), their vectors laid
out by the index constants of ``lauv_msgs_py.core.gnc`` (``STEER_*``, ``DIVE_*``, ``ROLL_*``).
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
Bad data (non-finite or out of range) is dropped and counted in ``health.dropped`` (per sensor; and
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
from lauv_msgs_py.core.gnc import (DIVE_Q, DIVE_THETA, DIVE_W, DIVE_Z, ROLL_D, ROLL_P, ROLL_PHI, STEER_PSI, STEER_R,
                                   STEER_V, X_D, X_PHI, X_PSI, X_THETA, euler_to_rotation, wrap_angle)

from . import navigation as navmod
from . import smo
from .params import ObserverParams
from .records import replace

SENSORS = ("imu", "depth", "dvl", "gps", "command")
#: keys of Health.dropped: the sensors, and imu_stamp (IMU not newer than the last accepted)
DROP_KEYS = SENSORS + ("imu_stamp",)
_SUM = np.add.reduce


@dataclass(frozen=True)
class SteeringState:
    """The steering observer [v_r, r, psi, d_r] with its gain-level statistics and adaptation.

    Index constants ``lauv_msgs_py.core.gnc.STEER_*``; FRD body, NED heading.
    """

    x: np.ndarray                           # [v_r, r, psi, d_r] m/s, rad/s, rad, rad/s^2 (d_r: yaw disturbance)
    P: np.ndarray | None = None             # error covariance of x, units of x squared (None: initial)
    e_filt: float = 0.0                     # rad, low-passed heading innovation (gain level)
    e_floor: float = 0.0                    # rad, noise floor of e_filt (dead zone of the gain level)
    noise_var: float | None = None          # rad^2, estimated heading-noise variance (None: configured)
    e_last: float | None = None             # rad, previous heading innovation
    adapt: np.ndarray | None = None         # (2,) -, adapted relative errors (rudder effectiveness, yaw damping)
    sens: np.ndarray | None = None          # (n, 2) sensitivity d x / d adapt, units of x
    P_adapt: np.ndarray | None = None       # (2, 2) -, covariance of adapt


@dataclass(frozen=True)
class DivingState:
    """The diving observer [w_r, q, theta, z, d_q] (``gnc.DIVE_*``; FRD body, NED depth)."""

    x: np.ndarray                           # [w_r, q, theta, z, d_q] m/s, rad/s, rad, m, rad/s^2 (d_q: pitch disturbance)
    P: np.ndarray | None = None             # error covariance of x, units of x squared (None: initial)


@dataclass(frozen=True)
class RollState:
    """The roll observer [phi, p, d] (``gnc.ROLL_*``; ZYX roll, FRD rate)."""

    x: np.ndarray                           # [phi, p, d] rad, rad/s, rad/s^2 (d: roll-moment disturbance)
    P: np.ndarray | None = None             # error covariance of x, units of x squared (None: initial)


@dataclass(frozen=True)
class ActuatorState:
    """The servo-model fins and the rpm-driven surge."""

    u: float                                # m/s, water-relative surge (FRD x), driven by the rpm model
    fins: np.ndarray                        # [rudder, elevator, rpm] rad, rad, rpm: actual (servo model)
    cmd: np.ndarray                         # [rudder, elevator, rpm] rad, rad, rpm: latest command


@dataclass(frozen=True)
class SensorLatch:
    """The last accepted sample of each sensor and its stamp."""

    t_imu: float = -math.inf                # s, stamp of the last accepted IMU sample
    t_depth: float = -math.inf              # s, stamp of the last accepted depth
    t_dvl: float = -math.inf                # s, stamp of the last accepted DVL sample
    t_gps: float = -math.inf                # s, stamp of the last ACCEPTED fix
    z_meas: float | None = None             # m (NED down), latest accepted depth
    v_dvl: np.ndarray | None = None         # (3,) m/s FRD, latest accepted DVL (over ground)
    gyro: np.ndarray | None = None          # (3,) rad/s FRD, latest accepted gyro (p, q, r)


@dataclass(frozen=True)
class InnovationBias:
    """Innovation-bias bookkeeping of roll, pitch and depth (``Estimator._innovation_bias``)."""

    filt: tuple = (0.0, 0.0, 0.0)           # rad, rad, m: low-passed roll, pitch, depth innovations
    var: tuple = (0.0, 0.0, 0.0)            # rad^2, rad^2, m^2: their squared bias beyond noise


@dataclass(frozen=True)
class Health:
    """Counters of rejected data and coasting."""

    dropped: dict = field(default_factory=lambda: {k: 0 for k in DROP_KEYS})  # DROP_KEYS -> count
    coast_events: int = 0                   # IMU silences longer than imu_timeout_s


@dataclass(frozen=True)
class EstimatorState:
    """Everything the estimator carries between events, one record per subsystem (records and
    their arrays are never mutated)."""

    t: float                                # s, time of the estimate
    steering: SteeringState
    diving: DivingState
    rolling: RollState
    actuators: ActuatorState
    nav: navmod.NavState
    sensors: SensorLatch = SensorLatch()
    innovation: InnovationBias = InnovationBias()
    health: Health = field(default_factory=Health)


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
            t=float(t),
            steering=SteeringState(np.array([0.0, 0.0, e[X_PSI]] + [0.0] * (len(self.cfg.steering.poles) - 3))),
            diving=DivingState(np.array([0.0, 0.0, e[X_THETA], e[X_D]] + [0.0] * (len(self.cfg.diving.poles) - 4))),
            rolling=RollState(np.array([e[X_PHI], 0.0, 0.0])),
            actuators=ActuatorState(u=float(u), fins=np.zeros(3), cmd=np.zeros(3)),
            nav=navmod.NavState.initial(e[:2], self.cfg.navigation))

    # ---------------------------------------------------------------- helpers
    def _drop(self, s: EstimatorState, sensor: str) -> EstimatorState:
        d = dict(s.health.dropped)
        d[sensor] += 1
        return replace(s, health=replace(s.health, dropped=d))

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
        ph, pr, d = x[ROLL_PHI], x[ROLL_P], x[ROLL_D]
        return np.array([pr, (p.K_p * pr + p.K_pp * abs(pr) * pr - p.z_g * p.W * math.sin(ph)) / m + d, 0.0])

    def _roll_f_floats(self, x) -> list:
        """``_roll_f`` on floats (the same operations): x = [phi, p, d] -> [phi_dot, p_dot, 0]."""
        p = self.p
        ph, pr, d = x[ROLL_PHI], x[ROLL_P], x[ROLL_D]
        return [pr, (p.K_p * pr + p.K_pp * abs(pr) * pr - p.z_g * p.W * math.sin(ph)) / (p.Ixx - p.K_pdot) + d, 0.0]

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
        a0, sg = s.actuators, s.steering
        fins_l = act.actuator_step_floats(a0.fins.tolist(), a0.cmd.tolist(), dt, p)
        fins = np.array(fins_l)
        st0, dv0, rl0 = sg.x.tolist(), s.diving.x.tolist(), s.rolling.x.tolist()
        u0 = a0.u
        u = u0 + dt * self._surge_dot(u0, fins_l[2], st0[STEER_V], st0[STEER_R], dv0[DIVE_W], dv0[DIVE_Q])
        phi, theta = rl0[ROLL_PHI], dv0[DIVE_THETA]
        sphi, cphi = math.sin(phi), math.cos(phi)
        cth = max(math.cos(theta), 0.1)
        n_s = len(st0)
        A_s = smo.linear_model("steering", u0, p, n_s)[0]
        extra = {}
        if not self.cfg.steering.adapt:
            steer = smo.steering_rk4_floats(st0, dt, fins_l[0], u0, dv0[DIVE_Q], sphi, cphi, cth, p)
        else:
            # adaptation: the steering model with the adapted parameters, and its sensitivity
            th = np.zeros(2) if sg.adapt is None else sg.adapt
            sens = np.zeros((n_s, 2)) if sg.sens is None else sg.sens
            steer = smo.steering_rk4_floats(st0, dt, fins_l[0], u0, dv0[DIVE_Q], sphi, cphi, cth, p, th)
            sens = sens + dt * (A_s @ sens + smo.steering_regressor_array(st0[STEER_R], fins_l[0], u0, p, n_s))
            extra = {"adapt": th, "sens": sens}
        steer[STEER_PSI] = wrap_angle(steer[STEER_PSI])
        steer = np.array(steer)
        dive = np.array(smo.diving_rk4_floats(dv0, dt, fins_l[1], u0, st0[STEER_V], st0[STEER_R], sphi, cphi, p))
        roll = np.array(rk4_step_floats(self._roll_f_floats, rl0, dt))
        return self._step_rest(s, dt, fins, u, steer, dive, roll, phi, theta, st0, dv0, t_end, A_s, extra)

    def _step_rest(self, s: EstimatorState, dt: float, fins, u, steer, dive, roll, phi, theta,
                   st0, dv0, t_end, A_s, extra) -> EstimatorState:
        """Navigation and covariance prediction of ``_step_model`` (st0, dv0: the old steer and
        dive states as lists; A_s the steering linearisation at the old u; ``extra``: further
        fields of the new steering state)."""
        p = self.p
        a0, sn = s.actuators, s.sensors
        # horizontal velocity for navigation
        R = euler_to_rotation(phi, theta, st0[STEER_PSI])
        dvl_ok = sn.v_dvl is not None and self._fresh(s, sn.t_dvl, self.cfg.faults.dvl_timeout_s)
        Ps, Pd = self._covs(s)
        var_psi = self.cfg.heading_sigma_rad ** 2 + float(Ps[STEER_PSI, STEER_PSI])
        if dvl_ok:
            nav = navmod.predict(s.nav, (R @ sn.v_dvl)[:2], dt, self.cfg.navigation, over_ground=True,
                                 heading_var=var_psi, heading_tau_s=self._heading_tau_s)
        else:
            v_w = R @ np.array([a0.u, st0[STEER_V], dv0[DIVE_W]])
            nav = navmod.predict(s.nav, v_w[:2], dt, self.cfg.navigation, over_ground=False,
                                 heading_var=var_psi, heading_tau_s=self._heading_tau_s)
        Fb = smo.steering_error_bounds(st0[STEER_V], st0[STEER_R], a0.u, float(a0.fins[0]), p,
                                       self.cfg.steering.model_error_rel, *self._adapted_rel(s))
        Ps = smo.propagate_covariance_bounds(Ps, A_s, "steering", dt, Fb, self.cfg.steering.model_noise_time_s)
        Pd = smo.propagate_covariance(Pd, smo.linear_model("diving", a0.u, p, len(dive))[0], "diving", dt)
        Pr = smo.propagate_covariance(self._roll_cov(s), self._roll_A, "roll", dt)
        return replace(s, t=s.t + dt if t_end is None else t_end,
                       actuators=replace(a0, fins=fins, u=u), steering=replace(s.steering, x=steer, P=Ps, **extra),
                       diving=DivingState(dive, Pd), rolling=RollState(roll, Pr), nav=nav)

    def _adapted_rel(self, s: EstimatorState) -> tuple:
        """(rel_fin, rel_damp): remaining relative uncertainty of the adapted rudder effectiveness
        and yaw damping, sqrt(3 P_adapt_ii) (the uniform +-rel prior has variance rel^2 / 3),
        at most model_error_rel; (None, None) without adaptation (``smo.adapted_bounds`` on
        floats: the same values)."""
        gs = self.cfg.steering
        P_adapt = s.steering.P_adapt
        if not gs.adapt or P_adapt is None:
            return None, None
        rel = float(gs.model_error_rel)
        (p00, _), (_, p11) = P_adapt.tolist()
        d0 = math.sqrt(3.0 * (p00 if p00 >= 0.0 or p00 != p00 else 0.0))
        d1 = math.sqrt(3.0 * (p11 if p11 >= 0.0 or p11 != p11 else 0.0))
        # np.minimum(rel, d): NaN propagates
        return (d0 if d0 < rel or d0 != d0 else rel), (d1 if d1 < rel or d1 != d1 else rel)

    def _covs(self, s: EstimatorState):
        """(steering, diving) error covariances; the initial ones where None."""
        sg, dg = s.steering, s.diving
        Ps = sg.P if sg.P is not None else smo.initial_covariance("steering", len(sg.x))
        Pd = dg.P if dg.P is not None else smo.initial_covariance("diving", len(dg.x))
        return Ps, Pd

    def _roll_cov(self, s: EstimatorState) -> np.ndarray:
        """Error covariance (3, 3) of roll [phi, p, d] (rad, rad/s, rad/s^2); initial if None."""
        P = s.rolling.P
        return P if P is not None else smo.initial_covariance("roll", 3)

    def _roll_correct_cov(self, P: np.ndarray, dt: float) -> np.ndarray:
        """Roll error covariance after one AHRS roll sample: the fixed-gain injection
        x <- x + dt L (phi_meas - phi), phi_meas = phi + n, var(n) = pitch_noise_rad^2, so
        P <- M P M^T + dt^2 L L^T var(n), M = I - dt L C, C = [1, 0, 0]."""
        L = self._roll_L
        M = np.eye(3) - dt * np.outer(L, (1.0, 0.0, 0.0))
        return M @ P @ M.T + (dt * dt * self.cfg.pitch_noise_rad ** 2) * np.outer(L, L)

    def _innovation_bias(self, s: EstimatorState, innov, S, dt: float) -> tuple:
        """(low-passed innovations, squared bias beyond noise) of roll, pitch and depth
        (the fields of ``InnovationBias``).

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
            return s.innovation.filt, s.innovation.var
        a = dt / (tau + dt)
        k = a / (2.0 - a)
        filt = tuple(b + a * (float(v) - b) for b, v in zip(s.innovation.filt, innov))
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
        t_imu = s.sensors.t_imu
        if t_imu > -math.inf and s.t - t_imu <= self.cfg.faults.imu_timeout_s < out.t - t_imu:
            out = replace(out, health=replace(out.health, coast_events=out.health.coast_events + 1))
        return self._guard(s, out)

    def _guard(self, old: EstimatorState, new: EstimatorState, keep: dict | None = None) -> EstimatorState:
        """``new`` if the sum of its arrays and u is finite, else ``old`` at new's time (with the
        SteeringState fields ``keep`` of new).

        The sum of each array is remembered for the arrays of the last guarded state (state arrays
        are never mutated), so an array carried over unchanged is not summed again; the total is
        the same sum in the same order."""
        add = _SUM   # = ndarray.sum, without its Python wrapper
        arrays = (new.steering.x, new.diving.x, new.rolling.x, new.actuators.fins, new.nav.s, new.nav.P)
        memo = self._guard_memo
        if memo is None:
            sums = [add(a, None) for a in arrays]
        else:
            sums = [m_s if a is m_a else add(a, None) for a, m_a, m_s in zip(arrays, memo[0], memo[1])]
        self._guard_memo = (arrays, sums)
        total = sums[0] + sums[1] + sums[2] + sums[3] + sums[4] + sums[5] + new.actuators.u
        if math.isfinite(total):
            return new
        return replace(old, t=new.t) if keep is None else replace(old, t=new.t,
                                                                  steering=replace(old.steering, **keep))

    # ---------------------------------------------------------------- events
    def command(self, s: EstimatorState, t: float, rudder=None, elevator=None, rpm=None) -> EstimatorState:
        """Latest actuator commands (rad, rad, rpm); None keeps the previous value."""
        s = self.predict(s, t)
        cmd = s.actuators.cmd.copy()
        for i, val in enumerate((rudder, elevator, rpm)):
            if val is None:
                continue
            if not math.isfinite(val):
                return self._drop(s, "command")
            cmd[i] = val
        return replace(s, actuators=replace(s.actuators, cmd=cmd))

    def _heading_statistics(self, sg: SteeringState, e0: float, dt: float) -> tuple:
        """(e_filt, e_floor, noise_var) after the heading innovation e0 (rad) of a sample dt (s)
        after the last: the heading-noise variance estimate nv <- nv + b (0.5 (e0 - e_last)^2 - nv),
        b = dt / (noise_tau_s + dt) (the configured heading_noise_rad^2 while noise_tau_s = 0);
        the gain level's low-passed innovation e_filt <- e_filt + a (e0 - e_filt),
        a = dt / (innovation_tau_s + dt), and its noise floor deadzone_sigma sqrt(nv a / (2 - a))
        (rad, rad, rad^2; e_filt kept and floor 0 while innovation_tau_s = 0)."""
        gs = self.cfg.steering
        e_filt = sg.e_filt
        e_floor = 0.0
        nvar = ((0.0 if gs.noise_tau_s > 0.0 else self.cfg.heading_noise_rad ** 2)
                if sg.noise_var is None else sg.noise_var)
        if gs.noise_tau_s > 0.0 and sg.e_last is not None:
            b = dt / (gs.noise_tau_s + dt)
            nvar = nvar + b * (0.5 * (e0 - sg.e_last) ** 2 - nvar)
        if gs.innovation_tau_s > 0.0:
            a = dt / (gs.innovation_tau_s + dt)
            e_filt = e_filt + a * (e0 - e_filt)
            e_floor = gs.deadzone_sigma * math.sqrt(nvar * a / (2.0 - a))
        return e_filt, e_floor, nvar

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
        t_imu = s.sensors.t_imu
        dt_meas = min(t - t_imu, 0.1) if t_imu > -math.inf else 0.02
        s = self.predict(s, t)
        if dt_meas <= 0.0:
            return self._drop(s, "imu_stamp")
        sg = s.steering
        st_l = sg.x.tolist()
        e0 = wrap_angle(float(e[2]) - st_l[STEER_PSI])   # smo.steering_innovation, on floats
        gs = self.cfg.steering
        e_filt, e_floor, nvar = self._heading_statistics(sg, e0, dt_meas)
        a0 = s.actuators
        st, dv = self._designs_at(st_l, s.diving.x.tolist(), a0.fins.tolist(), a0.u, e_filt, e_floor)
        z_meas = s.sensors.z_meas if self._fresh(s, s.sensors.t_depth, fl.depth_timeout_s) else None
        steer = smo.correct(st_l, (e0,), st, dt_meas)
        Ps, Pd = self._covs(s)
        changes = {}
        if gs.adapt and sg.sens is not None:
            # parameters are updated only in the quasi-sliding regime (|filtered innovation| inside
            # the boundary layer): a large innovation is a state transient (start-up, reaching
            # phase, IMU return), not parameter information
            Cs = smo.C_STEERING_AUG(len(steer))
            Pa = smo.initial_adapt_covariance(gs.model_error_rel) if sg.P_adapt is None else sg.P_adapt
            R_e = Cs @ Ps @ Cs.T + self.cfg.heading_noise_rad ** 2
            e_psi = np.array([e0])
            th, Pa, dx, sens = smo.adapt_step(sg.adapt, Pa, sg.sens, e_psi, smo.secant_gain(e_psi, st), Cs,
                                              R_e, gs.model_error_rel, gs.adapt_random_walk, dt_meas,
                                              update=abs(e_filt) <= gs.boundary_layer_rad)
            steer = steer + dx
            changes = {"adapt": th, "sens": sens, "P_adapt": Pa}
        steer[STEER_PSI] = wrap_angle(steer[STEER_PSI])
        dv_l = s.diving.x.tolist()
        e_dv = [float(e[1]) - dv_l[DIVE_THETA],
                0.0 if z_meas is None else z_meas - dv_l[DIVE_Z]]           # smo.diving_innovation
        dive = smo.correct(dv_l, e_dv, dv, dt_meas)
        r0, r1, r2 = s.rolling.x.tolist()                                    # [phi, p, d]
        ev = wrap_angle(float(e[0]) - r0)
        l0, l1, l2 = self._roll_L_floats
        roll = np.array([r0 + dt_meas * l0 * ev, r1 + dt_meas * l1 * ev, r2 + dt_meas * l2 * ev])
        c = self.cfg
        Pr = self._roll_cov(s)
        bias = InnovationBias(*self._innovation_bias(
            s, (ev, float(e_dv[0]), float(e_dv[1])),
            (Pr[ROLL_PHI, ROLL_PHI] + c.pitch_noise_rad ** 2, Pd[DIVE_THETA, DIVE_THETA] + c.pitch_noise_rad ** 2,
             Pd[DIVE_Z, DIVE_Z] + c.depth_noise_m ** 2), dt_meas))
        Ps = smo.correct_covariance(Ps, st, smo.C_STEERING_AUG(len(steer)), self._R_heading, dt_meas)
        Pd = smo.correct_covariance(Pd, dv, smo.C_DIVING_AUG(len(dive)), self._R_dive, dt_meas,
                                    used=(True, z_meas is not None))
        Pr = self._roll_correct_cov(Pr, dt_meas)
        if self.cfg.use_gyro and w is not None:
            roll[ROLL_P], dive[DIVE_Q], steer[STEER_R] = w
            Ps, Pd = _pin(Ps, STEER_R, c.gyro_noise_rad_s ** 2), _pin(Pd, DIVE_Q, c.gyro_noise_rad_s ** 2)
            Pr = _pin(Pr, ROLL_P, c.gyro_noise_rad_s ** 2)
        changes.update(e_filt=e_filt, e_floor=e_floor, noise_var=nvar, e_last=e0)
        new = replace(s, steering=replace(sg, x=steer, P=Ps, **changes), diving=DivingState(dive, Pd),
                      rolling=RollState(roll, Pr), innovation=bias,
                      sensors=replace(s.sensors, t_imu=float(t), gyro=w))
        # rejected: the innovation statistics and the adaptation step are kept (not the estimate)
        return self._guard(s, new, changes)

    def depth(self, s: EstimatorState, t: float, z: float) -> EstimatorState:
        """Depth (m, down). If the IMU is silent, the depth alone corrects the diving observer."""
        fl = self.cfg.faults
        s = self.predict(s, t)
        if not math.isfinite(z) or not (fl.min_depth_m <= z <= fl.max_depth_m):
            return self._drop(s, "depth")
        sn = s.sensors
        dt_meas = min(t - sn.t_depth, 0.1) if sn.t_depth > -math.inf else 0.02
        new = replace(s, sensors=replace(sn, z_meas=float(z), t_depth=float(t)))
        if not self._fresh(s, sn.t_imu, fl.imu_timeout_s) and dt_meas > 0.0:
            _, dv = self._designs(s)
            x = s.diving.x
            dive = smo.correct(x, smo.diving_innovation(x, None, z), dv, dt_meas)
            Pd = smo.correct_covariance(self._covs(s)[1], dv, smo.C_DIVING_AUG(len(dive)), self._R_dive,
                                        dt_meas, used=(False, True))
            new = replace(new, diving=DivingState(dive, Pd))
        return self._guard(s, new)

    def dvl(self, s: EstimatorState, t: float, v_frd) -> EstimatorState:
        """DVL bottom-track body velocity over ground (3,) FRD m/s."""
        v = np.asarray(v_frd, dtype=float)
        t_dvl = s.sensors.t_dvl
        dt_meas = min(t - t_dvl, 1.0) if t_dvl > -math.inf else 0.2
        s = self.predict(s, t)
        if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(np.abs(v) > self.cfg.faults.max_abs_velocity_mps):
            return self._drop(s, "dvl")
        R = euler_to_rotation(s.rolling.x[ROLL_PHI], s.diving.x[DIVE_THETA], s.steering.x[STEER_PSI])
        if s.sensors.t_dvl == -math.inf and s.sensors.t_imu > -math.inf:
            s = self._split_first_dvl(s, v, R)
        u0 = s.actuators.u
        v_w = R @ np.array([u0, s.steering.x[STEER_V], s.diving.x[DIVE_W]])
        nav = navmod.update_current(s.nav, (R @ v)[:2], v_w[:2], self.cfg.navigation, max(dt_meas, 1e-3))
        # surge: ground surge minus the current seen in the body frame
        c_body = nav.current_body(R)
        u = u0 + min(1.0, self.cfg.surge_gain * dt_meas) * (v[0] - c_body[0] - u0)
        return self._guard(s, replace(s, nav=nav, sensors=replace(s.sensors, v_dvl=v, t_dvl=float(t)),
                                      actuators=replace(s.actuators, u=u)))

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
        u0 = s.actuators.u
        d = np.asarray(v, dtype=float) - c_body - np.array([u0, s.steering.x[STEER_V], s.diving.x[DIVE_W]])
        k = np.array([self.cfg.velocity_sigma_mps ** 2, Ps[STEER_V, STEER_V], Pd[DIVE_W, DIVE_W]])
        k = k / (k + var_c)
        steer, dive = s.steering.x.copy(), s.diving.x.copy()
        steer[STEER_V] += k[1] * d[1]
        dive[DIVE_W] += k[2] * d[2]
        return replace(s, actuators=replace(s.actuators, u=float(u0 + k[0] * d[0])),
                       steering=replace(s.steering, x=steer), diving=replace(s.diving, x=dive))

    def gps(self, s: EstimatorState, t: float, ne) -> EstimatorState:
        """GPS fix, horizontal NED position (2,) m (only sent near the surface)."""
        z = np.asarray(ne, dtype=float)
        s = self.predict(s, t)
        if z.shape != (2,) or not np.all(np.isfinite(z)) or np.any(np.abs(z) > 1e7):
            return self._drop(s, "gps")
        nav, ok = navmod.update_gps(s.nav, z, self.cfg.navigation)
        new = replace(s, nav=nav, sensors=replace(s.sensors, t_gps=float(t)) if ok else s.sensors)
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
        sg = s.steering
        return self._designs_at(sg.x.tolist(), s.diving.x.tolist(), s.actuators.fins.tolist(), s.actuators.u,
                                sg.e_filt, sg.e_floor)

    def _designs_at(self, st: list, dv: list, fins: list, u: float, e_filt: float, e_floor: float):
        """``_designs`` of the state with steer ``st``, dive ``dv``, fins ``fins`` (lists), speed u
        and the gain level's innovation e_filt and floor e_floor (rad)."""
        c, p = self.cfg, self.p
        Fs = smo.steering_error_bound(st[STEER_V], st[STEER_R], u, fins[0], p, c.steering.model_error_rel)
        Fd = smo.diving_error_bound(dv[DIVE_W], dv[DIVE_Q], dv[DIVE_THETA], u, fins[1], p, c.diving.model_error_rel)
        lev = (max(0.0, abs(e_filt) - e_floor) / c.steering.innovation_layer_rad
               if c.steering.innovation_tau_s > 0.0 else None)
        return (smo.design_for_bound("steering", u, Fs, p, c.steering, lev),
                smo.design_for_bound("diving", u, Fd, p, c.diving))

    def mode(self, s: EstimatorState, fix_timeout_s: float = 3.0) -> str:
        """'gps' while fixes are being accepted, else 'dead_reckoning'."""
        return "gps" if s.t - s.sensors.t_gps <= fix_timeout_s else "dead_reckoning"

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
        st, dv, rl, ns = s.steering.x.tolist(), s.diving.x.tolist(), s.rolling.x.tolist(), s.nav.s.tolist()
        phi, theta, psi = rl[ROLL_PHI], dv[DIVE_THETA], st[STEER_PSI]
        b_psi = s.nav.heading_bias
        if b_psi != 0.0:   # the AHRS heading minus its estimated bias (navigation.py)
            psi = wrap_angle(psi - b_psi)
        eta = np.array([ns[0], ns[1], dv[DIVE_Z], phi, theta, psi])
        R = euler_to_rotation(phi, theta, psi)
        cb = s.nav.current_body(R).tolist()
        nu = np.array([s.actuators.u + cb[0], st[STEER_V] + cb[1], dv[DIVE_W] + cb[2], rl[ROLL_P], dv[DIVE_Q],
                       st[STEER_R]])
        t_last = s.sensors.t_imu
        t_imu = max(0.0, s.t - t_last - fl.imu_timeout_s) if t_last > -math.inf else 1e3
        Ps, Pd = self._covs(s)
        NP = s.nav.P
        pose = np.zeros((6, 6))
        pose[:2, :2] = NP[:2, :2]
        bv = s.innovation.var
        pose[2, 2] = c.depth_floor_sigma_m ** 2 + Pd[DIVE_Z, DIVE_Z] + bv[2]
        att_var = fl.coast_angle_growth ** 2 * t_imu
        Pr = self._roll_cov(s)
        pose[3, 3] = c.pitch_sigma_rad ** 2 + Pr[ROLL_PHI, ROLL_PHI] + att_var + bv[0]
        pose[4, 4] = c.pitch_sigma_rad ** 2 + Pd[DIVE_THETA, DIVE_THETA] + bv[1]
        pose[5, 5] = c.heading_sigma_rad ** 2 + Ps[STEER_PSI, STEER_PSI]
        if s.nav.P_bb is not None:   # the AHRS heading-bias estimate's error is in the yaw error (navigation.py)
            pose[5, 5] += s.nav.heading_bias_var
            pose[:2, 5] = pose[5, :2] = navmod.position_yaw_cov(s.nav)
        twist = np.zeros((6, 6))
        cur_var = (float(NP[2, 2]) + float(NP[3, 3])) / 2.0     # the trace of the current block
        twist[0, 0] = twist[1, 1] = twist[2, 2] = c.velocity_sigma_mps ** 2 + cur_var
        twist[3, 3] = c.rate_sigma_rad_s ** 2 + fl.coast_rate_growth ** 2 * t_imu
        twist[4, 4] = c.rate_sigma_rad_s ** 2 + Pd[DIVE_Q, DIVE_Q]
        twist[5, 5] = c.rate_sigma_rad_s ** 2 + Ps[STEER_R, STEER_R]
        return eta, nu, pose, twist
