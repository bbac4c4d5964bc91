"""The float / cached fast paths of the pure cores against straightforward reference
implementations (the array code they replace), on seeded trajectories.

Each fast path keeps the IEEE operations and their order, so the values are expected to be
identical; the tests allow 1e-12 relative (plus 1e-15 absolute near zero) so that they do not
depend on the last bit of a libm function of another machine.
"""
from __future__ import annotations

import math
from dataclasses import replace as dc_replace

import numpy as np
import pytest

from lauv_control.core import closedloop as CL
from lauv_dynamics.core import actuators as act
from lauv_dynamics.core import model as mdl
from lauv_dynamics.core import plant, reduced, thruster
from lauv_dynamics.core.integrator import rk4_step, rk4_step_floats
from lauv_dynamics.core.params import VehicleParams
from lauv_msgs_py.core.gnc import euler_to_rotation, wrap_angle
from lauv_observer.core import smo
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = pytest.mark.unit

RTOL, ATOL = 1e-12, 1e-15


def _close(a, b):
    np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=RTOL, atol=ATOL)


@pytest.fixture(scope="module")
def p():
    return VehicleParams.default()


# ------------------------------------------------------------------ references (the array code)

def _ref_steering_accel(v, r, u, p, c=1.0):
    Y = ((p.Y_v + p.Y_uv * u) * v + p.Y_vv * abs(v) * v + (p.Y_r + p.Y_ur * u) * r + p.Y_rr * abs(r) * r
         - (p.m - c * p.X_udot) * u * r)
    N = ((p.N_v + p.N_uv * u) * v + p.N_vv * abs(v) * v + (p.N_r + p.N_ur * u) * r + p.N_rr * abs(r) * r
         + c * (p.Y_vdot - p.X_udot) * u * v - p.m * p.x_g * u * r)
    a, b, c_, d = np.linalg.inv(reduced.steering_mass(p)).ravel().tolist()
    uu = u * abs(u)
    return (np.array([a * Y + b * N, c_ * Y + d * N]),
            np.array([(a * p.Y_uudr + b * p.N_uudr) * uu, (c_ * p.Y_uudr + d * p.N_uudr) * uu]))


def _ref_diving_accel(w, q, theta, u, p, c=1.0):
    Z = ((p.Z_w + p.Z_uw * u) * w + p.Z_ww * abs(w) * w + (p.Z_q + p.Z_uq * u) * q + p.Z_qq * abs(q) * q
         + (p.m - c * p.X_udot) * u * q + p.m * p.z_g * q * q + (p.W - p.B) * math.cos(theta))
    M = ((p.M_w + p.M_uw * u) * w + p.M_ww * abs(w) * w + (p.M_q + p.M_uq * u) * q + p.M_qq * abs(q) * q
         + c * (p.X_udot - p.Z_wdot) * u * w - p.m * p.z_g * q * w - p.m * p.x_g * u * q
         - p.z_g * p.W * math.sin(theta) - p.x_g * p.W * math.cos(theta))
    a, b, c_, d = np.linalg.inv(reduced.diving_mass(p)).ravel().tolist()
    uu = u * abs(u)
    return (np.array([a * Z + b * M, c_ * Z + d * M]),
            np.array([(a * p.Z_uuds + b * p.M_uuds) * uu, (c_ * p.Z_uuds + d * p.M_uuds) * uu]))


def _ref_thrust(rpm, u, p):
    n = np.asarray(rpm, dtype=float) / 60.0
    T = np.abs(n) * (p.T_nn * n + p.T_nVa * ((1.0 - p.wake_fraction) * np.asarray(u, dtype=float)))
    return float(np.clip(T, 0.0, p.thrust_max_n))


def _ref_propagate(P, A, kind, dt, model_q=None):
    F = np.eye(P.shape[0]) + dt * np.asarray(A)
    q = smo._trim(kind, smo.PROCESS_NOISE, P.shape[0]) ** 2
    if model_q is not None:
        q = q + model_q
    return F @ P @ F.T + np.diag(q * dt)


def _ref_correct_covariance(P, d, C, R, dt, used=None):
    C = np.atleast_2d(C)
    R = np.atleast_2d(np.asarray(R, dtype=float))
    S = np.diag(C @ P @ C.T + R)
    N = np.array([math.erf(ph / math.sqrt(2.0 * max(sj, 1e-30))) / ph for ph, sj in zip(d.phi, S)])
    G = d.L + d.K * N[None, :]
    if used is not None:
        G = G * np.asarray(used, dtype=float)[None, :]
    M = np.eye(P.shape[0]) - dt * G @ C
    return M @ P @ M.T + dt * dt * G @ R @ G.T


def _ref_nav_predict(state, v, dt, p, over_ground, heading_var, heading_tau_s):
    F = np.eye(4)
    if not over_ground:
        F[:2, 2:] = dt * np.eye(2)
    s = F @ state.s
    s[:2] = s[:2] + np.asarray(v, dtype=float) * dt
    speed = float(np.hypot(v[0], v[1]))
    q_vel = p.dvl_sigma_mps ** 2 * 0.2 if over_ground else p.model_velocity_sigma_mps ** 2 * p.model_velocity_tau_s
    qp = (q_vel + 2.0 * speed ** 2 * heading_var * heading_tau_s) * dt
    qc = p.current_random_walk ** 2 * dt
    P = F @ state.P @ F.T + np.diag([qp, qp, qc, qc])
    return s, 0.5 * (P + P.T)


class _ReferenceEstimator(Estimator):
    """The estimator with the straightforward array prediction (no float fast path) and the
    reference covariance correction."""

    def _step_model(self, s, dt, t_end=None):
        p = self.p
        a, st, dv = s.actuators, s.steering.x, s.diving.x
        fins = act.actuator_step(a.fins, a.cmd, dt, p)
        u = a.u + dt * self._surge_dot(a.u, fins[2], st[0], st[1], dv[0], dv[1])
        phi, theta = s.rolling.x[0], dv[2]
        steer = rk4_step(smo.steering_f, st, dt, fins[0], a.u, dv[1], phi, theta, p)
        dive = rk4_step(smo.diving_f, dv, dt, fins[1], a.u, st[0], st[1], phi, p)
        roll = rk4_step(self._roll_f, s.rolling.x, dt)
        steer[2] = wrap_angle(steer[2])
        R = euler_to_rotation(phi, theta, st[2])
        Ps, Pd = self._covs(s)
        hv = self.cfg.heading_sigma_rad ** 2 + Ps[2, 2]
        tau = 1.0 / min(abs(v) for v in self.cfg.steering.poles)
        sn = s.sensors
        if sn.v_dvl is not None and self._fresh(s, sn.t_dvl, self.cfg.faults.dvl_timeout_s):
            ns, nP = _ref_nav_predict(s.nav, (R @ sn.v_dvl)[:2], dt, self.cfg.navigation, True, hv, tau)
        else:
            v_w = R @ np.array([a.u, st[0], dv[0]])
            ns, nP = _ref_nav_predict(s.nav, v_w[:2], dt, self.cfg.navigation, False, hv, tau)
        Fb = smo.steering_error_bounds(st[0], st[1], a.u, a.fins[0], p, self.cfg.steering.model_error_rel)
        q = np.zeros(len(steer))
        q[:2] = self.cfg.steering.model_noise_time_s * np.asarray(Fb) ** 2
        Ps = _ref_propagate(Ps, smo.linear_model("steering", a.u, p, len(steer))[0], "steering", dt, q)
        Pd = _ref_propagate(Pd, smo.linear_model("diving", a.u, p, len(dive))[0], "diving", dt)
        Pr = _ref_propagate(self._roll_cov(s), self._roll_A, "roll", dt)
        return dc_replace(s, t=s.t + dt if t_end is None else t_end, actuators=dc_replace(a, fins=fins, u=u),
                          steering=dc_replace(s.steering, x=steer, P=Ps), diving=dc_replace(s.diving, x=dive, P=Pd),
                          rolling=dc_replace(s.rolling, x=roll, P=Pr), nav=dc_replace(s.nav, s=ns, P=nP))


# ------------------------------------------------------------------ tests

def test_reduced_accelerations_float_paths_match_the_formulas(p):
    rng = np.random.default_rng(11)
    for _ in range(300):
        v, r, w, q = rng.normal(0.0, [0.3, 0.2, 0.3, 0.2])
        theta = rng.normal(0.0, 0.3)
        u = float(rng.uniform(0.0, 2.5))
        for c, flag in ((1.0, True), (0.0, False)):
            f, g = _ref_steering_accel(v, r, u, p, c)
            _close(reduced.steering_accel_floats(v, r, u, p, flag), [*f, *g])
            fs, gs = reduced.steering_accel(v, r, u, p, flag)
            _close(np.concatenate([fs, gs]), [*f, *g])
            f, g = _ref_diving_accel(w, q, theta, u, p, c)
            _close(reduced.diving_accel_floats(w, q, theta, u, p, flag), [*f, *g])
            _close(reduced.diving_accel_floats(w, q, theta, u, p, flag, cos_theta=math.cos(theta),
                                               sin_theta=math.sin(theta)), [*f, *g])


def test_scalar_thruster_and_wrap_paths_match_the_array_paths(p):
    rng = np.random.default_rng(12)
    for _ in range(500):
        rpm, u = float(rng.uniform(-200.0, 2000.0)), float(rng.normal(1.0, 1.0))
        assert thruster.thrust(rpm, u, p) == pytest.approx(_ref_thrust(rpm, u, p), rel=RTOL, abs=ATOL)
        assert thruster.thrust(np.float64(rpm), np.float64(u), p) == thruster.thrust(rpm, u, p)
        _close(thruster.thrust(np.array([rpm, rpm]), np.array([u, u]), p), [thruster.thrust(rpm, u, p)] * 2)
        _close(thruster.steady_rpm(np.array([u]), p), [thruster.steady_rpm(u, p)])
        _close(thruster.surge_drag(np.array([u]), p), [thruster.surge_drag(u, p)])
        a = float(rng.normal(0.0, 20.0))
        assert wrap_angle(a) == pytest.approx(float(wrap_angle(np.array([a]))[0]), rel=RTOL, abs=ATOL)
    assert math.isnan(thruster.thrust(math.nan, 1.0, p)) and math.isnan(thruster.steady_rpm(math.nan, p))
    assert thruster.steady_rpm(-1.0, p) == thruster.steady_rpm(0.0, p)


def test_float_rk4_of_the_observer_models_matches_the_array_rk4(p):
    rng = np.random.default_rng(13)
    for n_s, n_d in ((4, 5), (3, 4)):
        xs = np.array([0.05, 0.02, 0.3, 0.001][:n_s])
        xd = np.array([0.02, 0.01, 0.05, 5.0, -0.002][:n_d])
        for _ in range(200):
            rud, el = rng.uniform(-0.4, 0.4, 2)
            u, phi, theta, q = 1.2 + rng.normal(0.0, 0.2), rng.normal(0.0, 0.1), xd[2], xd[1]
            ref_s = rk4_step(smo.steering_f, xs, 0.02, rud, u, q, phi, theta, p)
            new_s = rk4_step_floats(smo.steering_f_floats, xs.tolist(), 0.02, rud, u, q, math.sin(phi),
                                    math.cos(phi), max(math.cos(theta), 0.1), p)
            ref_d = rk4_step(smo.diving_f, xd, 0.02, el, u, xs[0], xs[1], phi, p)
            new_d = rk4_step_floats(smo.diving_f_floats, xd.tolist(), 0.02, el, u, xs[0], xs[1],
                                    math.sin(phi), math.cos(phi), p)
            _close(new_s, ref_s)
            _close(new_d, ref_d)
            xs, xd = ref_s, ref_d


def test_covariance_fast_paths_match_the_formulas(p):
    rng = np.random.default_rng(14)
    g = ObserverParams()
    for kind, n, C, R, used in (("steering", 4, smo.C_STEERING_AUG(4), [[7.6e-5]], None),
                                ("diving", 5, smo.C_DIVING_AUG(5), np.diag([3e-6, 4e-4]), (True, False)),
                                ("diving", 5, smo.C_DIVING_AUG(5), np.diag([3e-6, 4e-4]), (True, True))):
        gains = g.steering if kind == "steering" else g.diving
        d = smo.design_for_bound(kind, 1.2, 0.3, p, gains, 0.5 if kind == "steering" else None)
        A = smo.linear_model(kind, 1.2, p, n)[0]
        for _ in range(50):
            X = rng.normal(size=(n, n)) * 0.01
            P = X @ X.T + np.eye(n) * 1e-4
            _close(smo.correct_covariance(P, d, C, R, 0.02, used=used), _ref_correct_covariance(P, d, C, R, 0.02, used))
            _close(smo.correct_covariance(P, d, np.asarray(C).copy(), R, 0.02, used=used),
                   _ref_correct_covariance(P, d, C, R, 0.02, used))
            _close(smo.propagate_covariance(P, A, kind, 0.02), _ref_propagate(P, A, kind, 0.02))
            b = rng.uniform(0.0, 2.0, 2)
            q = smo.model_error_noise(b, n, 1e-3)
            _close(smo.propagate_covariance_bounds(P, A, kind, 0.02, b, 1e-3), _ref_propagate(P, A, kind, 0.02, q))


def test_estimator_matches_the_array_reference_on_a_seeded_run(p):
    truth = CL.run(8.0, p.replace(N_r=p.N_r * 0.8), p, "smc",
                   heading=((0.0, 0.0), (2.0, math.radians(120.0))), depth=((0.0, 5.0), (4.0, 2.0)),
                   state=CL.initial_state(p, depth_m=5.0))
    # the float fast path is the NON-adaptive prediction branch (the reference has no adaptation)
    cfg = ObserverParams()
    cfg = dc_replace(cfg, steering=dc_replace(cfg.steering, adapt=False))
    for c in (cfg, dc_replace(cfg, use_gyro=True, surge_gain=0.5)):
        fast, ref = Estimator(p, c), _ReferenceEstimator(p, c)
        rng = np.random.default_rng(15)
        sf = fast.initial(eta=truth.x[0, :6], u=1.0)
        sr = ref.initial(eta=truth.x[0, :6], u=1.0)
        for k in range(1, len(truth.t)):
            t, x = truth.t[k], truth.x[k]
            eul = x[3:6] + rng.normal(0.0, [0.002, 0.002, 0.009])
            z = x[2] + rng.normal(0.0, 0.02)
            v = x[6:9] + rng.normal(0.0, 0.01, 3)
            out = []
            for est, s in ((fast, sf), (ref, sr)):
                s = est.command(s, t - 0.001, *truth.cmd[k - 1].tolist())
                if not 200 <= k < 230:          # an IMU gap: coasting on the model
                    s = est.imu(s, t, eul, x[9:12])
                s = est.depth(s, t, z)
                if k % 10 == 0:
                    s = est.dvl(s, t + 0.002, v)
                out.append((s, est.output(s)))
            (sf, of), (sr, orf) = out
            for a, b in zip(of, orf):
                _close(a, b)
            for name in ("steering", "diving", "rolling"):
                _close(getattr(sf, name).x, getattr(sr, name).x)
                _close(getattr(sf, name).P, getattr(sr, name).P)
            _close(sf.actuators.fins, sr.actuators.fins)
            _close(sf.nav.P, sr.nav.P)
            assert sf.actuators.u == pytest.approx(sr.actuators.u, rel=RTOL, abs=ATOL) and sf.t == sr.t


def test_plant_step_matches_the_generic_array_rk4(p):
    env = mdl.Environment(current_ned=[0.2, -0.1, 0.0], tau_disturbance=[0.0, 0.0, 0.0, 0.0, 0.3, 0.3])
    rng = np.random.default_rng(16)
    for e in (None, mdl.Environment.calm(), env):
        s = plant.PlantState(x=[0.0, 0.0, 3.0, 0.0, 0.0, 0.2, 1.2, 0.0, 0.0, 0.0, 0.0, 0.0],
                             actuators=[0.0, 0.0, 1000.0])
        x, a = s.x.copy(), s.actuators.copy()
        for _ in range(200):
            cmd = [float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(800, 1400))]
            s = plant.step(s, cmd, 0.01, p, e)
            a = act.actuator_step(a, cmd, 0.01, p)
            x = rk4_step(mdl.state_derivative, x, 0.01, a, p, e)
            _close(s.actuators, a)
            _close(s.x, x)
            assert not s.x.flags.writeable and not s.actuators.flags.writeable
    assert mdl.Environment.calm() is mdl.Environment.calm()
