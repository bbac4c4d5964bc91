"""In-process twin of the lockstep graph of ``lauv run`` (pure: no ROS; docs/twin.md).

It composes the cores the nodes call, with the nodes' parameter values (``lauv_bringup.run
.node_parameters``: config files, scenario conditions, overrides), in the graph's lockstep order:

period k, t_k = k T (integer ns, T = round(1e9 / control_rate_hz)):
1. truth k: the plant state x_k on the wire (ENU/FLU and back, ``frames``), as sensors and recorder see it;
2. sensors: ``SensorSuite.step`` (lauv_dynamics.core.sensors) on the decoded truth; the messages'
   conversions: GPS through geodetic (``geodesy``), depth through pressure (``pressure``), IMU
   attitude through the ENU quaternion, rates and DVL through FLU;
3. observer: the commands k-1 were applied on arrival at the estimate's time t_{k-1}; then the
   batch of IMU k in ``lauv_observer.core.batch.lockstep_batch`` order (GPS/DVL of t_{k-1},
   depth k, IMU k; the estimate starts at the first IMU from the depth received before it);
   nav k stamped with the estimate's time rounded to ns (``sec_to_stamp``), on the wire;
4. controllers on nav k (``lauv_control.core.step``): the setpoint events of period
   n = ceil(t_s / T) applied before nav n; heading and pitch use the propeller command of period
   k-1 for the surge model (none at k = 0); internals packed as on control/<axis>/state;
5. simulator: commands k saturated (``SimulatorCore.saturate``), period k integrated -> x_{k+1}.
The run ends after the commands answering truth N = round(duration / T).
Series as the recorder logs them: truth/nav by stamp, actuators at t_k, setpoint events of period
n >= 1 at t_{n-1} (published after the commands of period n-1, before /clock n), at 0 for n = 0.

That order is ``lauv_msgs_py.core.lockstep.run_periods``, the one closed loop of the project: the twin composes it from the
nodes' cores; ``lauv_control.core.closedloop`` (three controllers on the true state) and
``lauv_observer.core.closed_loop`` (a PD on the true state, several observers) compose it from
their own stages. Composition options of :class:`Twin`: ``feedback="truth"`` (controllers on
the decoded truth k instead of nav k; the observer still runs and receives the commands) and
``observer`` (factory of the estimator, e.g. a baseline of ``lauv_observer.core.baselines``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from lauv_control.core import internals, setpoints
from lauv_control.core import step as cstep
from lauv_control.core.config import axis_gains_from, depth_gains_from, speed_gains_from
from lauv_control.core.controller import AttitudeController, PitchDepthController
from lauv_control.core.speed import SpeedController, SurgeModel
from lauv_dynamics.core import sensors as S
from lauv_dynamics.core.params import VehicleParams, vehicle_from_parameter
from lauv_dynamics.core.simulator import SimulatorCore
from lauv_msgs_py.core import frames, geodesy, lockstep as L, pressure, topics
from lauv_msgs_py.core.schema import flatten as flat   # nested params-file form -> a.b names
from lauv_msgs_py.core.geodesy import GeoOrigin
from lauv_observer.core.batch import DEPTH, DVL, GPS, IMU, lockstep_batch
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import observer_params_from

from .scenario import Scenario, event_step


_VEHICLES: dict = {}
_OBSERVER_PARAMS: dict = {}


def _vehicle(v: dict) -> VehicleParams:
    """The (nominal) vehicle of a node, one object per file in this process: the observer's gain
    designs are cached by object identity (``smo``), so successive runs reuse them."""
    key = v.get("vehicle_file") or ""
    if key not in _VEHICLES:
        _VEHICLES[key] = vehicle_from_parameter(key)
    return _VEHICLES[key]


def _observer_params(vo: dict):
    """ObserverParams of the observer's values, one object per distinct set (see :func:`_vehicle`)."""
    key = repr(sorted(vo.items()))
    if key not in _OBSERVER_PARAMS:
        _OBSERVER_PARAMS[key] = observer_params_from(vo)
    return _OBSERVER_PARAMS[key]


def wire_eta_nu(eta, nu):
    """(eta, nu) after an Odometry round trip (NED/FRD -> ENU/FLU -> NED/FRD)."""
    pos, q, lin, ang = frames.eta_nu_to_enu(eta, nu)
    return frames.enu_to_eta_nu(pos, q, lin, ang)


@dataclass
class TwinSeries:
    """What the recorder would hold (NED/FRD, SI): arrays by sample."""

    t_truth: np.ndarray
    truth: np.ndarray                # (N, 12) [eta, nu], decoded from the wire
    t_nav: np.ndarray
    nav: np.ndarray                  # (N, 12)
    nav_pose_cov: np.ndarray         # (N, 6, 6) NED
    t_act: np.ndarray
    actuators: np.ndarray            # (N, 3) rudder, elevator, propeller as published
    internals: dict                  # axis -> list of data rows (internals.FIELDS order)
    truth_raw: np.ndarray | None = None   # (N, 12) plant state as published (before the wire)
    nav_raw: np.ndarray | None = None     # (N, 12) estimate as published
    nav_pose_cov_raw: np.ndarray | None = None   # (N, 6, 6) NED, as published
    setpoints: dict = field(default_factory=dict)   # topic -> list of (log time s, value)
    counts: dict = field(default_factory=dict)   # topic -> messages the graph would publish


class Twin:
    """The graph of one run: ``Twin(params, scenario).run()`` -> :class:`TwinSeries`.

    ``params``: node -> parameter values as ``lauv_bringup.run.node_parameters`` gives them.
    ``reference``: the wire round trips through the array functions of ``frames`` (with their
    validation per call) and the plant through ``SimulatorCore.step_period_reference``, instead of
    their float paths (``frames.*_round_trip_floats``, ``step_period``); the same bits either way
    (tests/test_twin_fast.py).
    ``feedback``: "estimate" (the graph: controllers on nav k) or "truth" (on the decoded truth k,
    stamped t_k). ``observer``: ``observer(vehicle, observer_params)`` -> an Estimator-like object
    (``initial``/``imu``/``depth``/``dvl``/``gps``/``command``/``output``, states carrying the
    estimate's time ``t`` in s); default ``Estimator``.
    """

    def __init__(self, params: dict, scenario: Scenario, reference: bool = False,
                 feedback: str = "estimate", observer: Callable | None = None):
        L.check_feedback(feedback)
        self.sc = scenario
        self.reference = bool(reference)
        self.feedback = feedback
        vs = flat(params[L.SIMULATOR])
        self.sim = SimulatorCore(vs, _vehicle(vs))
        self.period_ns = self.sim.period_ns
        vn = flat(params[L.SENSORS])
        self.suite = S.SensorSuite(S.sensor_params_from(vn), np.random.default_rng(int(vn["seed"])))
        self.s_origin = GeoOrigin(lat_deg=vn["origin_lat_deg"], lon_deg=vn["origin_lon_deg"], alt_m=0.0)
        self.s_press = pressure.PressureParams(rho=vn["water_density"], p_atm=vn["atmospheric_pressure_pa"])
        vo = flat(params[L.OBSERVER])
        self.est = (observer or Estimator)(_vehicle(vo), _observer_params(vo))
        self.o_nav_mode = vo["nav_mode"]
        self.o_origin = GeoOrigin(lat_deg=vo["origin_lat_deg"], lon_deg=vo["origin_lon_deg"])
        self.o_press = pressure.PressureParams(rho=vo["water_density"], p_atm=vo["atmospheric_pressure_pa"])
        self.vh = vh = flat(params[L.HEADING_CONTROLLER])
        self.vp = vp = flat(params[L.PITCH_CONTROLLER])
        self.vv = vv = flat(params[L.SPEED_CONTROLLER])
        self.h_ctrl = AttitudeController("heading", axis_gains_from("heading", vh, math.radians(vh["fin_max_deg"])),
                                         _vehicle(vh), vh["law"])
        self.p_ctrl = PitchDepthController(axis_gains_from("pitch", vp, math.radians(vp["fin_max_deg"])),
                                           depth_gains_from(vp), _vehicle(vp), vp["law"])
        self.v_ctrl = SpeedController(speed_gains_from(vv), _vehicle(vv))
        self.h_surge, self.p_surge = SurgeModel(_vehicle(vh)), SurgeModel(_vehicle(vp))
        self.periods = {n: 1.0 / float(v["control_rate_hz"]) for n, v in
                        ((L.HEADING_CONTROLLER, vh), (L.PITCH_CONTROLLER, vp), (L.SPEED_CONTROLLER, vv))}
        self.events: dict[int, list] = {}
        for e in scenario.schedule:
            self.events.setdefault(event_step(e.t_s, scenario.period_s), []).append(e)
        self.end_step = int(round(scenario.duration_s / scenario.period_s))

    # ------------------------------------------------------------------ the run
    def run(self) -> TwinSeries:
        """Every period of the run in the graph's lockstep order (module doc, ``run_periods``)."""
        n = self.end_step + 1
        T_ns = self.period_ns
        truth = np.empty((n, 12))
        truth_raw = np.empty((n, 12))
        nav_raw = np.empty((n, 12))
        cov_raw = np.empty((n, 6, 6))
        nav = np.empty((n, 12))
        navcov = np.empty((n, 6, 6))
        t_nav = np.empty(n)
        acts = np.empty((n, 3))
        rs = _RunState(self.periods)
        step_period = self.sim.step_period_reference if self.reference else self.sim.step_period

        def truth_k(k):   # 1. truth k on the wire
            x = self.sim.state.x
            truth_raw[k] = x
            truth[k] = xw = self._wire_state(x)
            return xw

        def estimate_k(k):   # 3. the observer's batch of IMU k
            eta, nu, pose = self._estimate(rs)
            nav_ns = int(round(rs.state.t * 1e9))
            nav_raw[k, :6], nav_raw[k, 6:], cov_raw[k] = eta, nu, pose
            xn, navcov[k] = self._wire_nav(eta, nu, pose)
            nav[k] = xn
            t_nav[k] = rs.nav_stamp = nav_ns / 1e9
            return xn

        def control_k(k, fb):   # 4. controllers on nav k (or truth k); commands to observer and simulator
            acts[k] = cmd = self._control(rs, fb, rs.nav_stamp if self.feedback == "estimate" else k * T_ns / 1e9)
            return cmd

        def step_k(k, cmd):   # 5. the simulator: commands saturated, period k integrated
            step_period(k, np.array([self.sim.saturate(i, c)[0] for i, c in enumerate(cmd)]))

        L.run_periods(self.end_step, L.Stages(truth=truth_k, control=control_k, step=step_k,
                                       sense=lambda k, xw: self._sense(k * T_ns, xw, rs),   # 2. sensors
                                       estimate=estimate_k, setpoints=lambda k: self._setpoints(k, rs)),
                 feedback=self.feedback)
        t_truth = np.arange(n) * T_ns / 1e9
        counts = {topics.TRUTH_ODOMETRY: n, topics.SENSOR_IMU: n, topics.SENSOR_DEPTH: n,
                  topics.SENSOR_DVL: rs.counts["dvl"], topics.SENSOR_GPS: rs.counts["gps"], topics.NAV_ODOMETRY: n,
                  **{a: n for a in topics.ACTUATOR_TOPICS}, **{c: n for c in topics.CONTROL_STATE_TOPICS},
                  **{s: len(v) for s, v in rs.sps.items()}, "/clock": n}
        return TwinSeries(t_truth, truth, t_nav, nav, navcov, t_truth.copy(), acts, rs.rows, truth_raw, nav_raw,
                          cov_raw, rs.sps, counts)

    def _setpoints(self, k: int, rs: "_RunState") -> None:
        """The setpoint events of period k (logged at t_{k-1}), applied before nav k."""
        T_ns = self.period_ns
        for e in self.events.get(k, ()):
            rs.sps[e.topic].append((max(0, k - 1) * T_ns / 1e9, float(e.value)))
            if e.topic == topics.SETPOINT_HEADING:
                if setpoints.check(e.topic, e.value, self.vh) is None:
                    rs.h_sp, rs.h_has = cstep.heading_setpoint(e.value), True
            elif e.topic in (topics.SETPOINT_DEPTH, topics.SETPOINT_PITCH):
                if setpoints.check(e.topic, e.value, self.vp) is None:
                    mode = "depth" if e.topic == topics.SETPOINT_DEPTH else "pitch"
                    rs.p_mode, rs.p_sp = cstep.pitch_setpoint(self.p_ctrl, rs.p_mode, mode, e.value)
            elif setpoints.check(e.topic, e.value, self.vv) is None:
                rs.v_sp = float(e.value)

    def _wire_state(self, x) -> np.ndarray:
        """x (12,) NED/FRD after the ENU/FLU round trip of the truth message."""
        if self.reference:
            eta_w, nu_w = wire_eta_nu(x[:6], x[6:])
            return np.concatenate([eta_w, nu_w])
        return np.array(frames.eta_nu_round_trip_floats(x.tolist()))

    def _wire_nav(self, eta, nu, pose) -> tuple[np.ndarray, np.ndarray]:
        """The estimate and its pose covariance after the round trip of nav/odometry."""
        if self.reference:
            xn = np.concatenate(wire_eta_nu(eta, nu))
            return xn, frames.pose_covariance_enu_to_ned(frames.pose_covariance_ned_to_enu(pose))
        return (np.array(frames.eta_nu_round_trip_floats(eta.tolist() + nu.tolist())),
                frames.pose_covariance_round_trip(pose))

    def _sense(self, t_ns: int, xw, rs: "_RunState") -> None:
        """The sensor suite on truth k; its messages, converted as on the wire, queued for the
        observer (GPS through geodetic, depth through pressure, IMU and DVL through ENU/FLU)."""
        ref = self.reference
        smp = self.suite.step(t_ns, xw)
        t = t_ns / 1e9
        queue = rs.queue
        if smp.gps is not None:
            rs.counts["gps"] += 1
            lla = geodesy.ned_to_geodetic(smp.gps[0], self.s_origin)
            if self.o_nav_mode == "gps":
                queue.append((t, GPS, len(queue), geodesy.geodetic_to_ned(lla, self.o_origin)[:2]))
        if smp.dvl is not None:
            rs.counts["dvl"] += 1
            v, _, valid = smp.dvl
            if valid:
                queue.append((t, DVL, len(queue), frames.flu_to_frd(frames.frd_to_flu(v)) if ref
                              else np.array(frames.body_round_trip_floats(v.tolist()))))
        z = pressure.depth_from_pressure(pressure.pressure_from_depth(smp.depth[0], self.s_press), self.o_press)
        queue.append((t, DEPTH, len(queue), z))
        euler, omega = smp.imu[0], smp.imu[1]
        if ref:
            euler_w = frames.enu_quat_to_ned_euler(frames.ned_euler_to_enu_quat(euler))
            omega_w = frames.flu_to_frd(frames.frd_to_flu(omega))
        else:
            euler_w = np.array(frames.euler_round_trip_floats(*euler.tolist()))
            omega_w = np.array(frames.body_round_trip_floats(omega.tolist()))
        queue.append((t, IMU, len(queue), (euler_w, omega_w)))

    def _estimate(self, rs: "_RunState"):
        """The observer's batch of IMU k in lockstep order; its output (eta, nu, pose covariance)."""
        est = self.est
        batch, queue = lockstep_batch(rs.queue)
        state = rs.state
        for tm, order, _, val in batch:
            if order == DEPTH:
                if state is None:
                    if math.isfinite(val):
                        rs.first_depth = val
                    continue
                state = est.depth(state, tm, val)
            elif order == IMU:
                if state is None:
                    if not np.all(np.isfinite(val[0])):
                        continue
                    state = est.initial(t=tm, eta=np.array([0.0, 0.0, rs.first_depth, *val[0]]))
                state = est.imu(state, tm, val[0], val[1])
            elif state is not None:
                state = est.dvl(state, tm, val) if order == DVL else est.gps(state, tm, val)
        rs.state = state
        rs.queue = [(e[0], e[1], i, e[3]) for i, e in enumerate(queue)]
        eta, nu, pose, _ = est.output(state)
        return eta, nu, pose

    def _control(self, rs: "_RunState", xn, stamp: float) -> tuple[float, float, float]:
        """The three controllers on nav k (internals rows as on control/<axis>/state); commands
        k applied to the observer at the estimate's time."""
        prev, periods = rs.prev_stamp, self.periods
        dt = cstep.period_dt(prev[L.HEADING_CONTROLLER], stamp, periods[L.HEADING_CONTROLLER])
        prev[L.HEADING_CONTROLLER] = stamp
        rud, rs.h_sp = cstep.heading_command(self.h_ctrl, rs.h_sp, xn, dt,
                                             cstep.water_speed(self.h_surge, rs.rpm_prev, dt))
        rud = float(rud)
        mode_h = internals.HEADING_MODES["tracking" if rs.h_has else "none"]
        rs.rows["heading"].append(internals.pack("heading", internals.attitude_values(
            self.h_ctrl, stamp, rs.h_sp, xn, rud, mode_h)))
        dt = cstep.period_dt(prev[L.PITCH_CONTROLLER], stamp, periods[L.PITCH_CONTROLLER])
        prev[L.PITCH_CONTROLLER] = stamp
        ele = float(cstep.pitch_command(self.p_ctrl, rs.p_mode, rs.p_sp, xn, dt,
                                        cstep.water_speed(self.p_surge, rs.rpm_prev, dt)))
        if rs.p_mode is None:
            pv = {"stamp_s": stamp, "mode": internals.PITCH_MODES[None], "command": ele,
                  **internals.law_values(self.p_ctrl.pitch.law)}
        else:
            pv = internals.pitch_values(self.p_ctrl, stamp, rs.p_mode, rs.p_sp, xn, ele)
        rs.rows["pitch"].append(internals.pack("pitch", pv))
        dt = cstep.period_dt(prev[L.SPEED_CONTROLLER], stamp, periods[L.SPEED_CONTROLLER])
        prev[L.SPEED_CONTROLLER] = stamp
        rpm = float(self.v_ctrl.update(xn, rs.v_sp, dt))
        rs.rows["speed"].append(internals.pack("speed", internals.speed_values(self.v_ctrl, stamp, rs.v_sp, xn, rpm)))
        cmd = (rud, ele, rpm)
        rs.rpm_prev = rpm
        state = rs.state
        for i, c in enumerate(cmd):
            args = [None, None, None]
            args[i] = c
            state = self.est.command(state, state.t, *args)
        rs.state = state
        return cmd


class _RunState:
    """What one run of the twin carries from period to period: the observer's queue and state,
    the controllers' setpoints and previous stamps, the recorded setpoints and internals rows."""

    def __init__(self, periods: dict):
        self.queue: list = []
        self.state = None
        self.first_depth = 0.0
        self.h_sp, self.h_has = None, False
        self.p_mode, self.p_sp = None, 0.0
        self.v_sp = 0.0
        self.prev_stamp = {k: None for k in periods}
        self.rpm_prev = None
        self.nav_stamp = 0.0
        self.counts = {"gps": 0, "dvl": 0}
        self.sps: dict = {t: [] for t in topics.SETPOINT_TOPICS}
        self.rows: dict = {"heading": [], "pitch": [], "speed": []}
