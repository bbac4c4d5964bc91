"""In-process closed loop for observer tests and benchmarks: plant + sensors + estimators.

The vehicle is steered by a simple PD on the TRUE state (so the observer is assessed on its
own, independently of the control laws); the estimators receive the sensor samples and the
applied commands, exactly as the node would. Everything seeded; NED/FRD, SI.
The loop is the twin's (``lauv_msgs_py.core.lockstep.run_periods``, ``feedback="truth"``): period k senses
the true state x_k at t_k (from k = 1; the sensors node's ``SensorSuite``), updates the observers,
then the PD commands k reach the observers at t_k and the plant integrates period k; the run ends
after the estimate of truth n = round(duration / dt).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from lauv_msgs_py.core.lockstep import Stages, run_periods
from lauv_dynamics.core import plant as plantmod
from lauv_dynamics.core import sensors
from lauv_dynamics.core import thruster
from lauv_dynamics.core.model import Environment
from lauv_msgs_py.core.gnc import X_D, wrap_angle


@dataclass(frozen=True)
class Schedule:
    """Piecewise-constant references: (t_start s, value) pairs; heading/pitch rad, depth m."""

    heading: tuple = ((0.0, 0.0),)
    pitch: tuple | None = None      # direct pitch references (rad) ...
    depth: tuple | None = None      # ... or depth references (m, down), then pitch from depth
    speed: tuple | None = None      # surge references (m/s) -> rpm by the steady map; None = speed_mps
    surface_speed: float | None = None  # m/s cap while the true depth is < 0.5 m (the plant
                                        # pitches up when driven fast at the surface)

    @staticmethod
    def _at(table, t):
        val = table[0][1]
        for t0, v in table:
            if t >= t0:
                val = v
        return val

    def refs(self, t: float):
        psi = self._at(self.heading, t)
        if self.pitch is not None:
            return psi, self._at(self.pitch, t)
        if self.depth is not None:
            return psi, ("depth", self._at(self.depth, t))
        return psi, 0.0


def heading_schedule(step_s: float = 30.0) -> Schedule:
    """docs/design.md heading schedule (config/scenarios/heading_*.yaml): 0, then 90, -45, 180 deg."""
    d = math.radians
    return Schedule(heading=((0.0, 0.0), (5.0, d(90)), (5.0 + step_s, d(-45)), (5.0 + 2 * step_s, d(180))))


def pitch_schedule(step_s: float = 30.0) -> Schedule:
    """docs/design.md pitch schedule (config/scenarios/pitch_*.yaml): +10, -10 and 0 deg, heading 0."""
    d = math.radians
    return Schedule(heading=((0.0, 0.0),),
                    pitch=((0.0, 0.0), (5.0, d(10)), (5.0 + step_s, d(-10)), (5.0 + 2 * step_s, 0.0)))


def pd_on_truth(x, psi_ref, pitch_ref, p, kp_psi=1.2, kd_psi=1.5, kp_th=1.5, kd_th=1.0):
    """Rudder and elevator (rad) from a PD on the true heading/pitch (test controller only).

    Positive rudder turns to port, positive elevator pitches nose down (project convention),
    hence the minus signs. A depth reference is turned into a pitch reference (0.1 rad/m, +-15 deg).
    """
    eta, nu = x[:6], x[6:]
    if isinstance(pitch_ref, tuple):
        pitch_ref = float(np.clip(-0.1 * (pitch_ref[1] - eta[2]), -math.radians(15), math.radians(15)))
    e_psi = wrap_angle(psi_ref - eta[5])
    rudder = -(kp_psi * e_psi - kd_psi * nu[5])
    elevator = -(kp_th * (pitch_ref - eta[4]) - kd_th * nu[4])
    lim = p.fin_max_rad
    return float(np.clip(rudder, -lim, lim)), float(np.clip(elevator, -lim, lim))


class SensorSuite:
    """The sensors node's suite (``lauv_dynamics.core.sensors.SensorSuite``, one call per truth
    sample, stamps rounded to integer ns) as the ``sense(t, x, rng)`` callable of :func:`simulate`:
    returns the samples the observer uses ('gps' (2,) horizontal, 'dvl' (3,) when valid,
    'depth', 'imu' (euler, omega)). The generator is the one given here (the ``rng`` argument of
    the call is ignored: the suite draws from one stream, as the node)."""

    def __init__(self, params=None, rng: np.random.Generator | None = None):
        self.suite = sensors.SensorSuite(params or sensors.SensorParams(), rng)
        self.sp = self.suite.sp

    def __call__(self, t: float, x, rng=None) -> dict:
        s = self.suite.step(int(round(t * 1e9)), x)
        out = {}
        if s.gps is not None:
            out["gps"] = s.gps[0][:2]
        if s.dvl is not None and s.dvl[2]:
            out["dvl"] = s.dvl[0]
        out["depth"] = s.depth[0]
        out["imu"] = (s.imu[0], s.imu[1])
        return out


@dataclass
class Run:
    """Recorded closed-loop run: time (K,), truth (K, 12), estimates name -> (K, 12) [eta, nu]."""

    t: np.ndarray
    truth: np.ndarray
    est: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)


def simulate(p_plant, schedule: Schedule, duration_s: float, estimators: dict,
             sense: Callable, rng: np.random.Generator, env: Environment | None = None,
             speed_mps: float = 1.2, x0=None, dt: float = 0.02, substeps: int = 4,
             hooks: Callable | None = None, record_cov: bool = False) -> Run:
    """Run the loop for ``duration_s`` at control period dt (s), physics dt/substeps.

    estimators: name -> (Estimator-like object, initial state); each gets
    ``command``/``imu``/``depth``/``dvl``/``gps`` events from ``sense(t, x, rng)``, which
    returns a dict with keys among 'gps' (2,), 'dvl' (3,), 'depth', 'imu' ((3,), (3,)).
    ``hooks(k, t, samples) -> samples`` may tamper with the samples (faults).
    ``record_cov``: also keep the reported variances, ``extra['var'][name]`` (K, 6) =
    [pose psi, twist r, pose theta, twist q, pose z, pose roll] (rad^2, (rad/s)^2, m^2).
    """
    box = {"state": plantmod.PlantState(x=np.zeros(12) if x0 is None else np.asarray(x0, dtype=float))}
    n = int(round(duration_s / dt))
    T = np.empty(n)
    X = np.empty((n, 12))
    est_out = {k: np.empty((n, 12)) for k in estimators}
    states = {k: s0 for k, (_, s0) in estimators.items()}
    var_out = {k: np.empty((n, 6)) for k in estimators} if record_cov else {}

    def sense_k(k, x):   # truth k (k >= 1) -> samples of t_k, row k - 1
        if k == 0:
            return
        t1 = k * dt
        samples = sense(t1, x, rng)
        box["samples"] = hooks(k - 1, t1, samples) if hooks is not None else samples
        T[k - 1] = t1
        X[k - 1] = x

    def estimate_k(k):
        if k == 0:
            return
        _update_observers(estimators, states, k * dt, box["samples"], k - 1, est_out, var_out)

    def control_k(k, x):
        t = k * dt
        psi_ref, pitch_ref = schedule.refs(t)
        rudder, elevator = pd_on_truth(x, psi_ref, pitch_ref, p_plant)
        speed = speed_mps if schedule.speed is None else schedule._at(schedule.speed, t)
        if schedule.surface_speed is not None and x[X_D] < 0.5:
            speed = min(speed, schedule.surface_speed)
        rpm = float(thruster.steady_rpm(speed, p_plant))
        for name, (obs, _) in estimators.items():
            states[name] = obs.command(states[name], t, rudder, elevator, rpm)
        return np.array([rudder, elevator, rpm])

    def step_k(k, cmd):
        for _ in range(substeps):
            box["state"] = plantmod.step(box["state"], cmd, dt / substeps, p_plant, env)

    run_periods(n, Stages(truth=lambda k: box["state"].x, control=control_k, step=step_k, sense=sense_k,
                       estimate=estimate_k), feedback="truth", last="estimate")
    extra = {"final_states": states}
    if record_cov:
        extra["var"] = var_out
    return Run(t=T, truth=X, est=est_out, extra=extra)


def _update_observers(estimators: dict, states: dict, t1: float, samples: dict, row: int,
                      est_out: dict, var_out: dict) -> None:
    """Every observer's events of one sample set at t1 (gps, dvl, depth, then imu or a
    prediction); its output into ``est_out[name][row]`` (and the variances into ``var_out``)."""
    for name, (obs, _) in estimators.items():
        s = states[name]
        if "gps" in samples:
            s = obs.gps(s, t1, samples["gps"])
        if "dvl" in samples:
            s = obs.dvl(s, t1, samples["dvl"])
        if "depth" in samples:
            s = obs.depth(s, t1, samples["depth"])
        if "imu" in samples:
            s = obs.imu(s, t1, *samples["imu"])
        else:
            s = obs.predict(s, t1)
        states[name] = s
        eta, nu, pose, twist = obs.output(s)
        est_out[name][row] = np.concatenate([eta, nu])
        if name in var_out:
            var_out[name][row] = (pose[5, 5], twist[5, 5], pose[4, 4], twist[4, 4], pose[2, 2], pose[3, 3])


def rms_errors(run: Run, name: str, t_from: float = 0.0) -> dict:
    """RMS estimate-minus-truth errors (deg, deg/s, m) from t_from on."""
    m = run.t >= t_from
    e = run.est[name][m] - run.truth[m]
    yaw = wrap_angle(e[:, 5])
    return {
        "yaw_rms_deg": math.degrees(float(np.sqrt(np.mean(yaw ** 2)))),
        "yaw_rate_rms_deg_s": math.degrees(float(np.sqrt(np.mean(e[:, 11] ** 2)))),
        "pitch_rms_deg": math.degrees(float(np.sqrt(np.mean(wrap_angle(e[:, 4]) ** 2)))),
        "pitch_rate_rms_deg_s": math.degrees(float(np.sqrt(np.mean(e[:, 10] ** 2)))),
        "depth_rms_m": float(np.sqrt(np.mean(e[:, 2] ** 2))),
        "position_rms_m": float(np.sqrt(np.mean(e[:, 0] ** 2 + e[:, 1] ** 2))),
    }
