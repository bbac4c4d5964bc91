"""The observer's estimator cycle as it was before its float fast paths (commit a2e9b4d of
``lauv_observer.core.estimator`` / ``smo``, with the covariance terms added since: the roll
covariance, the innovation bias, the dead-reckoning heading noise): the reference of
tests/test_observer_fast_cycle.py.

``MainEstimator`` is ``Estimator`` with the methods the fast paths replaced restored verbatim
(array RK4 of the adaptive steering model, array adaptation law, ...); the smo functions whose
bodies changed are restored verbatim as ``_main_<name>``. Test support only, not imported by the
package."""
from __future__ import annotations

import math

import numpy as np

from lauv_dynamics.core import actuators as act
from lauv_dynamics.core.integrator import rk4_step, rk4_step_floats
from lauv_msgs_py.core.gnc import (DIVE_Q, ROLL_P, STEER_PSI, STEER_R,
                                   euler_to_rotation, wrap_angle)
from lauv_observer.core import navigation as navmod
from lauv_observer.core import smo
from lauv_observer.core.estimator import _SUM, Estimator, EstimatorState, _all_finite, _any_above, _pin
from lauv_observer.core.smo import SmoDesign

# the reference reads and writes the state under its former flat names (tests/estimator_flat.py)
from estimator_flat import replace



def _main_secant_gain(e, d: SmoDesign) -> np.ndarray:
    """G (n, m) with G e = L e + K sat(e/Phi) for this innovation (the gain actually applied)."""
    e = np.asarray(e, dtype=float)
    ratio = np.where(np.abs(e) < d.phi, 1.0 / d.phi, np.abs(1.0 / np.where(e == 0.0, 1.0, e)))
    return d.L + d.K * ratio[None, :]


def _main_adapt_step(theta, P_th, sens, e, G, C, R, bound: float, q_walk: float, dt: float,
                     update: bool = True):
    """One recursive-least-squares step of the adaptive-observer parameters with projection.

    Innovation model e = C sens (theta - theta_hat) + n, cov(n) = R (Zhang 2002 adaptive
    observer, with the least-squares gain of Ioannou & Sun 1996 sec. 4.3.6 instead of a fixed
    one): S = C sens P C^T sens^T + R, K = P sens^T C^T / S, theta <- Proj(theta + K e) onto the
    box |theta_i| <= bound (sec. 4.4), P <- P - K C sens P + q_walk^2 dt I. The sensitivity
    sens = d x_hat / d theta is corrected like the error, sens <- (I - dt G C) sens, with G the
    gain actually applied (``secant_gain``). ``update`` False: only the sensitivity step (and
    the random walk of P). Returns (theta_new, P_new, dx, sens_new), dx = sens (theta_new -
    theta) the state step that goes with the parameter step. Inputs are not mutated.
    """
    theta = np.asarray(theta, dtype=float)
    sens = np.asarray(sens, dtype=float)
    C = np.atleast_2d(C)
    P_th = np.asarray(P_th, dtype=float)
    H = C @ sens                                   # (m, p)
    walk = (q_walk ** 2) * dt * np.eye(len(theta))
    sens_new = sens - dt * (np.asarray(G, dtype=float) @ H)
    if not update:
        return theta.copy(), P_th + walk, np.zeros(sens.shape[0]), sens_new
    S = H @ P_th @ H.T + np.atleast_2d(R)
    K = P_th @ H.T @ np.linalg.inv(S)
    th = np.clip(theta + K @ np.asarray(e, dtype=float), -bound, bound)
    P_new = P_th - K @ H @ P_th + walk
    P_new = 0.5 * (P_new + P_new.T)
    dx = sens @ (th - theta)
    return th, P_new, dx, sens_new


class MainEstimator(Estimator):
    """``Estimator`` with its pre-fast-path cycle methods (see module doc)."""

    def _step_model(self, s: EstimatorState, dt: float, t_end: float | None = None) -> EstimatorState:
        """Open-loop model prediction over dt (s) with the latest commands; the new state's time
        is ``t_end`` if given, else s.t + dt.

        The small models are integrated on Python floats (``rk4_step_floats`` of
        ``smo.steering_f_floats`` / ``diving_f_floats``: the same operations as ``rk4_step`` of
        ``steering_f`` / ``diving_f`` on arrays, so the same values); with adaptation the
        steering model and its sensitivity stay on arrays.
        """
        p = self.p
        fins_l = act.actuator_step_floats(s.fins.tolist(), s.cmd.tolist(), dt, p)
        fins = np.array(fins_l)
        st0, dv0, rl0 = s.steer.tolist(), s.dive.tolist(), s.roll.tolist()
        u0 = s.u
        u = u0 + dt * self._surge_dot(u0, fins_l[2], st0[0], st0[1], dv0[0], dv0[1])
        phi, theta = rl0[0], dv0[2]
        sphi, cphi = math.sin(phi), math.cos(phi)
        gs = self.cfg.steering
        if not gs.adapt:
            steer = rk4_step_floats(smo.steering_f_floats, st0, dt, fins_l[0], u0, dv0[1], sphi, cphi,
                                    max(math.cos(theta), 0.1), p)
            steer[2] = wrap_angle(steer[2])
            steer = np.array(steer)
            dive = np.array(rk4_step_floats(smo.diving_f_floats, dv0, dt, fins_l[1], u0, st0[0], st0[1],
                                            sphi, cphi, p))
            roll = np.array(rk4_step_floats(self._roll_f_floats, rl0, dt))
            return self._step_rest(s, dt, fins, u, steer, dive, roll, phi, theta, st0, dv0, t_end)
        # adaptation: the steering model with the adapted parameters, and its sensitivity
        phi, theta = s.roll[0], s.dive[2]
        th = np.zeros(2) if s.adapt is None else s.adapt
        sens = np.zeros((len(s.steer), 2)) if s.sens is None else s.sens
        steer = rk4_step(smo.steering_f, s.steer, dt, fins[0], s.u, s.dive[1], phi, theta, p, th)
        A_s = smo.linear_model("steering", s.u, p, len(s.steer))[0]
        sens = sens + dt * (A_s @ sens + smo.steering_regressor(s.steer, fins[0], s.u, p))
        s = replace(s, adapt=th, sens=sens)
        dive = rk4_step(smo.diving_f, s.dive, dt, fins[1], s.u, s.steer[0], s.steer[1], phi, p)
        roll = rk4_step(self._roll_f, s.roll, dt)
        steer[2] = wrap_angle(steer[2])
        return self._step_rest(s, dt, fins, u, steer, dive, roll, float(phi), float(theta), st0, dv0, t_end)

    def _step_rest(self, s: EstimatorState, dt: float, fins, u, steer, dive, roll, phi, theta,
                   st0, dv0, t_end) -> EstimatorState:
        """Navigation and covariance prediction of ``_step_model`` (st0, dv0: the old steer and
        dive states as lists)."""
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
        Ps = smo.propagate_covariance_bounds(Ps, smo.linear_model("steering", s.u, p, len(steer))[0], "steering",
                                             dt, Fb, self.cfg.steering.model_noise_time_s)
        Pd = smo.propagate_covariance(Pd, smo.linear_model("diving", s.u, p, len(dive))[0], "diving", dt)
        Pr = smo.propagate_covariance(self._roll_cov(s), self._roll_A, "roll", dt)
        return replace(s, t=s.t + dt if t_end is None else t_end, fins=fins, u=u, steer=steer, dive=dive,
                       roll=roll, nav=nav, P_steer=Ps, P_dive=Pd, P_roll=Pr)

    def _adapted_rel(self, s: EstimatorState) -> tuple:
        """(rel_fin, rel_damp): remaining relative uncertainty of the adapted rudder effectiveness
        and yaw damping, sqrt(3 P_adapt_ii) (the uniform +-rel prior has variance rel^2 / 3),
        at most model_error_rel; (None, None) without adaptation."""
        gs = self.cfg.steering
        if not gs.adapt or s.P_adapt is None:
            return None, None
        d = smo.adapted_bounds(s.P_adapt, gs.model_error_rel)
        return float(d[0]), float(d[1])

    def _guard(self, old: EstimatorState, new: EstimatorState) -> EstimatorState:
        """``new`` if the sum of its arrays and u is finite, else ``old`` at new's time.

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
        return replace(old, t=new.t)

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
        e_psi = smo.steering_innovation(s.steer, e[2])
        gs = self.cfg.steering
        e_filt = s.e_filt
        e_floor = 0.0
        nvar = ((0.0 if gs.noise_tau_s > 0.0 else self.cfg.heading_noise_rad ** 2)
                if s.noise_var is None else s.noise_var)
        if gs.noise_tau_s > 0.0 and s.e_last is not None:
            b = dt_meas / (gs.noise_tau_s + dt_meas)
            nvar = nvar + b * (0.5 * (float(e_psi[0]) - s.e_last) ** 2 - nvar)
        if gs.innovation_tau_s > 0.0:
            a = dt_meas / (gs.innovation_tau_s + dt_meas)
            e_filt = e_filt + a * (float(e_psi[0]) - e_filt)
            e_floor = gs.deadzone_sigma * math.sqrt(nvar * a / (2.0 - a))
        s = replace(s, e_filt=e_filt, e_floor=e_floor, noise_var=nvar, e_last=float(e_psi[0]))
        st, dv = self._designs(s)
        z_meas = s.z_meas if self._fresh(s, s.t_depth, fl.depth_timeout_s) else None
        steer = smo.correct(s.steer, e_psi, st, dt_meas)
        if gs.adapt and s.sens is not None:
            # parameters are updated only in the quasi-sliding regime (|filtered innovation| inside
            # the boundary layer): a large innovation is a state transient (start-up, reaching
            # phase, IMU return), not parameter information
            Cs = smo.C_STEERING_AUG(len(steer))
            Pa = smo.initial_adapt_covariance(gs.model_error_rel) if s.P_adapt is None else s.P_adapt
            R_e = Cs @ self._covs(s)[0] @ Cs.T + self.cfg.heading_noise_rad ** 2
            th, Pa, dx, sens = _main_adapt_step(s.adapt, Pa, s.sens, e_psi, _main_secant_gain(e_psi, st), Cs,
                                              R_e, gs.model_error_rel, gs.adapt_random_walk, dt_meas,
                                              update=abs(s.e_filt) <= gs.boundary_layer[0])
            steer = steer + dx
            s = replace(s, adapt=th, sens=sens, P_adapt=Pa)
        steer[STEER_PSI] = wrap_angle(steer[STEER_PSI])
        e_dv = smo.diving_innovation(s.dive, e[1], z_meas)
        dive = smo.correct(s.dive, e_dv, dv, dt_meas)
        r0, r1, r2 = s.roll.tolist()
        ev = wrap_angle(float(e[0]) - r0)
        l0, l1, l2 = self._roll_L_floats
        roll = np.array([r0 + dt_meas * l0 * ev, r1 + dt_meas * l1 * ev, r2 + dt_meas * l2 * ev])
        c = self.cfg
        Ps, Pd = self._covs(s)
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
        new = replace(s, steer=steer, dive=dive, roll=roll, t_imu=float(t), gyro=w, P_steer=Ps, P_dive=Pd,
                      P_roll=Pr, innov_filt=filt, bias_var=bias_var)
        return self._guard(s, new)

    def _designs(self, s: EstimatorState):
        """(steering, diving) SmoDesign at the current speed estimate (re-designed per 0.05 m/s)."""
        c, p = self.cfg, self.p
        st, dv, fins = s.steer.tolist(), s.dive.tolist(), s.fins.tolist()
        Fs = smo.steering_error_bound(st[0], st[1], s.u, fins[0], p, c.steering.model_error_rel)
        Fd = smo.diving_error_bound(dv[0], dv[1], dv[2], s.u, fins[1], p, c.diving.model_error_rel)
        lev = (max(0.0, abs(s.e_filt) - s.e_floor) / c.steering.innovation_layer[0]
               if c.steering.innovation_tau_s > 0.0 else None)
        return (smo.design_for_bound("steering", s.u, Fs, p, c.steering, lev),
                smo.design_for_bound("diving", s.u, Fd, p, c.diving))
