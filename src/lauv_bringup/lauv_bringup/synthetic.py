"""A synthetic recording with answers known in closed form, written without ROS running.

Used by the report tests (and reusable by e2e tests): :func:`write_synthetic_run` writes an MCAP
file through :mod:`lauv_msgs_py.bag` exactly as the recorder would (topics under ``/lauv``,
``lauv_run`` and ``lauv_recorder`` records) and returns a :class:`SyntheticSpec` with every
parameter the answers depend on.

Signals (NED/FRD, t in s on a grid of ``dt``; truth stamps = log times):
- heading: setpoint ``psi0`` at t=0, step to ``psi1`` at ``t_step`` (crosses +/-180 deg by
  default); true yaw first order, psi = psi0 + D (1 - exp(-(t - t_step)/tau)), D = wrap(psi1 - psi0);
- pitch: setpoint 0 at t=0, step to ``theta1`` at ``t_step``; true pitch the underdamped
  second-order step response (zeta, omega_d) whose peak at pi/omega_d lies on the grid;
- depth: no setpoint (axis not exercised, expected ``null``); with ``vertical="depth"`` instead
  of pitch: depth setpoint 0 then ``depth1`` at ``t_step``, true depth the same second-order
  response scaled to ``depth1`` (pitch then not exercised);
- observer: nav/odometry = truth + constant offsets (yaw, yaw rate, position, pitch);
- actuators: rudder/elevator 0.1 rad except +fin limit on [t_sat0, t_sat1); propeller 1000 rpm;
  every ``jitter_every``-th actuator sample logged ``jitter_ms`` late.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lauv_msgs_py import bag
from lauv_msgs_py.core import topics
from lauv_msgs_py.core.gnc import wrap_angle
from lauv_msgs_py.core.msgdef import spec_profile

NS = "/lauv"


def _full(rel: str) -> str:
    return rel if rel.startswith("/") else f"{NS}/{rel}"


@dataclass(frozen=True)
class SyntheticSpec:
    """Parameters of the synthetic run (SI, rad)."""

    duration_s: float = 30.0       # s, last sample
    dt: float = 1.0 / 64.0         # s, 64 Hz: every sample time is exact in binary
    t_step: float = 10.0           # s, time of both steps
    psi0: float = math.radians(170.0)   # rad, initial heading setpoint and yaw
    psi1: float = math.radians(-170.0)  # rad, heading setpoint after the step
    tau: float = 2.0               # s, heading first-order time constant
    theta1: float = math.radians(10.0)  # rad, pitch setpoint after the step
    vertical: str = "pitch"        # "pitch" or "depth": which vertical axis is exercised
    depth1: float = 5.0            # m, depth setpoint after the step (vertical="depth")
    zeta: float = 0.5              # pitch damping ratio
    omega_d: float = math.pi / 2.0  # rad/s, pitch damped frequency (peak at 2 s)
    yaw_offset: float = math.radians(1.0)        # rad, nav - truth
    yaw_rate_offset: float = math.radians(0.5)   # rad/s, nav - truth
    pos_offset: tuple = (3.0, 4.0, 0.0)          # m NED, nav - truth
    pitch_offset: float = math.radians(-0.2)     # rad, nav - truth
    fin_limit: float = math.radians(25.0)        # rad (config/lauv.yaml fin_max_deg)
    fin_base: float = 0.1          # rad, fin command outside the saturated interval
    t_sat0: float = 12.0           # s, saturated interval start
    t_sat1: float = 13.0           # s, saturated interval end (exclusive)
    jitter_every: int = 25         # every n-th actuator sample is late
    jitter_ms: float = 3.0         # ms late
    rtf: float = 2.5               # real-time factor stored in the recorder record
    dropped: int = 0               # messages_dropped stored in the recorder record
    scenario: str = "synthetic"
    law: str = "smc"
    nav: str = "gps"

    @property
    def t(self) -> np.ndarray:
        n = int(round(self.duration_s / self.dt)) + 1
        return np.arange(n) * self.dt

    def heading_true(self, t) -> np.ndarray:
        d = wrap_angle(self.psi1 - self.psi0)
        s = np.clip(np.asarray(t) - self.t_step, 0.0, None)
        y = self.psi0 + np.where(np.asarray(t) >= self.t_step, d * (1.0 - np.exp(-s / self.tau)), 0.0)
        return wrap_angle(y)

    def heading_rate_true(self, t) -> np.ndarray:
        d = wrap_angle(self.psi1 - self.psi0)
        s = np.asarray(t) - self.t_step
        return np.where(s >= 0, d / self.tau * np.exp(-np.clip(s, 0, None) / self.tau), 0.0)

    def pitch_true(self, t, size: float | None = None) -> np.ndarray:
        """Second-order step response of size ``size`` (default theta1) at t_step."""
        size = self.theta1 if size is None else size
        s = np.asarray(t) - self.t_step
        z, wd = self.zeta, self.omega_d
        sig = z * wd / math.sqrt(1.0 - z * z)
        sc = np.clip(s, 0.0, None)
        y = size * (1.0 - np.exp(-sig * sc) * (np.cos(wd * sc) + sig / wd * np.sin(wd * sc)))
        return np.where(s >= 0, y, 0.0)

    def fin(self, t) -> np.ndarray:
        t = np.asarray(t)
        return np.where((t >= self.t_sat0 - 1e-9) & (t < self.t_sat1 - 1e-9), self.fin_limit, self.fin_base)


def write_synthetic_run(path: str | Path, spec: SyntheticSpec = SyntheticSpec(),
                        close: bool = True) -> SyntheticSpec:
    """Write the synthetic recording to ``path``; ``close=False`` leaves it without a summary
    (as a killed recorder would: no ``lauv_recorder`` record, no footer)."""
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64

    from lauv_msgs_py.converters import ns_to_stamp, odometry_from_eta_nu

    types = {t: (ty, q) for t, ty, q in topics.TOPIC_TABLE}
    w = bag.BagWriter(path, chunk_size=65536, max_chunk_age_s=60.0)
    w.add_metadata(bag.RUN_RECORD, {"scenario": spec.scenario, "law": spec.law, "nav": spec.nav,
                                    "seed": 0, "software_version": "synthetic"})
    w.add_metadata(bag.VEHICLE_RECORD, {"path": "synthetic",
                                        "yaml": f"vehicle:\n  fin_max_deg: {math.degrees(spec.fin_limit)!r}\n"})

    def topic(rel):
        ty, q = types[rel]
        full = _full(rel)
        w.add_topic(full, ty, [spec_profile(q.reliable, q.transient_local, q.depth)])
        return full

    if spec.vertical not in ("pitch", "depth"):
        raise ValueError(f"vertical must be 'pitch' or 'depth', got {spec.vertical!r}")
    sp_vert = topics.SETPOINT_PITCH if spec.vertical == "pitch" else topics.SETPOINT_DEPTH
    v1 = spec.theta1 if spec.vertical == "pitch" else spec.depth1
    for rel in (topics.CLOCK, topics.SETPOINT_HEADING, sp_vert, topics.ACTUATOR_RUDDER,
                topics.ACTUATOR_ELEVATOR, topics.ACTUATOR_PROPELLER, topics.TRUTH_ODOMETRY,
                topics.NAV_ODOMETRY):
        topic(rel)
    t = spec.t
    psi = spec.heading_true(t)
    r = spec.heading_rate_true(t)
    vert = spec.pitch_true(t, v1)
    th = vert if spec.vertical == "pitch" else np.zeros_like(t)
    zz = vert if spec.vertical == "depth" else np.zeros_like(t)
    fin = spec.fin(t)
    step_k = int(round(spec.t_step / spec.dt))
    off = np.asarray(spec.pos_offset, dtype=float)
    n_total = 0
    for k, tk in enumerate(t):
        ns = int(round(tk * 1e9))
        w.write_message(_full(topics.CLOCK), Clock(clock=ns_to_stamp(ns)), ns)
        if k == 0:
            w.write_message(_full(topics.SETPOINT_HEADING), Float64(data=float(spec.psi0)), ns)
            w.write_message(_full(sp_vert), Float64(data=0.0), ns)
            n_total += 2
        if k == step_k:
            w.write_message(_full(topics.SETPOINT_HEADING), Float64(data=float(spec.psi1)), ns)
            w.write_message(_full(sp_vert), Float64(data=float(v1)), ns)
            n_total += 2
        eta = np.array([0.0, 0.0, zz[k], 0.0, th[k], psi[k]])
        nu = np.array([1.2, 0.0, 0.0, 0.0, 0.0, r[k]])
        w.write_message(_full(topics.TRUTH_ODOMETRY), odometry_from_eta_nu(eta, nu, ns_to_stamp(ns)), ns)
        eta_n = eta + np.array([off[0], off[1], off[2], 0.0, spec.pitch_offset, spec.yaw_offset])
        eta_n[5] = float(wrap_angle(eta_n[5]))
        nu_n = nu + np.array([0.0, 0.0, 0.0, 0.0, 0.0, spec.yaw_rate_offset])
        w.write_message(_full(topics.NAV_ODOMETRY), odometry_from_eta_nu(eta_n, nu_n, ns_to_stamp(ns)), ns)
        late = int(round(spec.jitter_ms * 1e6)) if (k % spec.jitter_every == spec.jitter_every - 1) else 0
        for rel, val in ((topics.ACTUATOR_RUDDER, fin[k]), (topics.ACTUATOR_ELEVATOR, fin[k]),
                         (topics.ACTUATOR_PROPELLER, 1000.0)):
            w.write_message(_full(rel), Float64(data=float(val)), ns + late)
        n_total += 6  # clock, truth, nav, three actuators
    if close:
        dur_ns = int(round(t[-1] * 1e9))
        wall0 = 1_700_000_000_000_000_000
        w.add_metadata(bag.RECORDER_RECORD, {
            "messages_received": n_total, "messages_written": n_total,
            "messages_dropped": spec.dropped, "first_ros_ns": 0, "last_ros_ns": dur_ns,
            "first_wall_ns": wall0, "last_wall_ns": wall0 + int(round(dur_ns / spec.rtf)),
            "real_time_factor": spec.rtf, "use_sim_time": True})
        w.close()
    else:
        w.abort()  # the file a killed recorder leaves: no summary, no recorder record
    return spec
