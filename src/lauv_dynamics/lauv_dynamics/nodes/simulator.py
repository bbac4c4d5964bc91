"""lauv_simulator: the 6-DOF LAUV plant as a ROS 2 node (core: lauv_dynamics.core.plant).

Subscribes ``actuators/rudder``, ``actuators/elevator`` (std_msgs/Float64, rad; + rudder turns
to port, + elevator pitches nose down) and ``actuators/propeller`` (rpm >= 0); publishes
``/clock`` and ``truth/odometry`` (nav_msgs/Odometry, ENU/FLU, twist in the body frame) once per
control period k at t_k = k / control_rate_hz (simulated time, from 0), integrating each period
with physics_rate_hz / control_rate_hz RK4 substeps.

Pacing: ``lockstep`` false -> wall-clock pacing by ``speed_factor`` (1 = real time, 0 = as fast
as possible) with the latest commands; paced (``speed_factor`` > 0), ``/clock`` is published half a
period after truth k, with the simulated time of that instant (t_k + T/2): the clock's wake-up of
every node of the graph then falls between two sensor-to-actuator chains instead of on their
start (docs/realtime.md); a message stamped t_k then reaches nodes whose clock reads t_k - T/2
(the stamp gates' future tolerances are 1 s). ``lockstep`` true -> after publishing truth k it waits
for one NEW message on each actuator topic (and, with ``lockstep_gate``, a std_msgs/UInt64 on
``lockstep/ack`` with data == k) or ``lockstep_timeout_s`` of wall time (counted), then
integrates one period. Before truth 0 in lockstep it waits (up to lockstep_startup_timeout_s)
until truth/odometry and /clock have ``lockstep_min_subscribers`` matched readers and each
actuator subscription (and, gated, lockstep/ack) a matched writer (matched counts, not the
graph: an endpoint can be visible before it has matched). ``lauv run`` creates its ack writer
only once every other edge of the graph has matched (``graph/matched``), so truth 0 waits for
the whole graph.

NaN/inf commands are dropped (the previous command stays, and in lockstep the message still
counts as the controller's answer); out-of-range ones are saturated to the actuator limits. Both
are counted per topic and reason (``not finite``, ``saturated``; lauv_msgs_py.core.rejections)
and logged: a new (topic, reason) at once, a repeated one at most every 2 s with its count. A non-finite state (or pitch at +/-90 deg) logs the last good state and
exits with code 3; NaN is never published. Bad parameters at start: error naming it, code 2.
At exit the counts (steps, dropped commands, saturated commands, lockstep timeouts) are logged.
The simulation runs in its own thread; the executor only moves messages.
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np
import rclpy
import rclpy.exceptions
import rclpy.logging
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64, UInt64

from lauv_msgs_py import converters, diagnostics
from lauv_msgs_py import parameters
from lauv_msgs_py.core import diagnostics as diag
from lauv_msgs_py.core import lockstep, topics
from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.core.rejections import Rejections
from lauv_msgs_py.qos import ACTUATOR_QOS, CLOCK_QOS, STREAM_QOS, qos_profile
from lauv_msgs_py.node_main import check_parameter_names, init_ros, node_ready, teardown
from lauv_msgs_py.spin import (LeanExecutor, exit_if_interrupted,
                               interrupted)

from ..core.params import vehicle_from_parameter
from ..core.nodeparams import SIMULATOR_PARAMS
from ..core.simulator import SimulatorCore

NAME = lockstep.SIMULATOR

PARAMS = SIMULATOR_PARAMS


class SimulatorNode(Node):
    """Holds the plant state; a simulation thread steps it and publishes truth and /clock."""

    def __init__(self, **kwargs):
        super().__init__(NAME, **kwargs)
        v = parameters.declare_table(self, PARAMS)
        self.cfg = v
        self.p_nominal = vehicle_from_parameter(v["vehicle_file"])
        self.core = SimulatorCore(v, self.p_nominal)
        self.substeps, self.period_ns, self.dt = self.core.substeps, self.core.period_ns, self.core.dt
        self.p = self.core.p
        self.state = self.core.state
        self.lock = threading.Condition()
        self.command = np.array([0.0, 0.0, 0.0])
        self.rx = [0, 0, 0]
        self.ack = -1
        self.k = 0
        self.counts = {"steps": 0, "dropped_commands": 0, "saturated_commands": 0, "lockstep_timeouts": 0}
        self.rejections = Rejections(throttle_s=2.0)   # (actuator topic, reason) -> count, log gate
        self.timeout_log = Rejections(throttle_s=2.0)  # lockstep timeouts by missing inputs: log gate
        self.fatal: str | None = None
        self._stop = threading.Event()
        self.pub_truth = self.create_publisher(Odometry, topics.TRUTH_ODOMETRY, STREAM_QOS)
        self.pub_clock = self.create_publisher(Clock, topics.CLOCK, CLOCK_QOS)
        self.sub_cmd = []
        for i, t in enumerate(topics.ACTUATOR_TOPICS):
            self.sub_cmd.append(self.create_subscription(Float64, t, lambda m, i=i: self._on_command(i, m),
                                                         ACTUATOR_QOS))
        self.sub_ack = self.create_subscription(UInt64, lockstep.ACK_TOPIC, self._on_ack,
                                               qos_profile(lockstep.QOS_ACK))
        parameters.on_set_validated(self, PARAMS, self._validate_parameters, self._apply_parameters)
        self.diagnostics = diagnostics.attach(self, "plant", self._diagnostics)
        self.thread = threading.Thread(target=self._run, name="lauv_simulator_loop", daemon=True)
        self.get_logger().info(
            f"plant ready: {self.substeps} x {self.dt * 1e3:.2f} ms RK4 per {self.period_ns / 1e6:.1f} ms period, "
            f"lockstep={v['lockstep']} gate={v['lockstep_gate']} speed_factor={v['speed_factor']}, "
            f"uncertainty={v['uncertainty']} seed={v['seed']}, current {self.core.current_params.speed_mps} m/s "
            f"toward {v['current_direction_deg']} deg, disturbance {self.core.dist_params.kind}")

    # --- setup ----------------------------------------------------------------------------------
    @property
    def current_params(self):
        return self.core.current_params

    #: the parameters that may change at run time (the others are read-only)
    RUNTIME = ("speed_factor", "lockstep_timeout_s", "current_speed_mps", "current_direction_deg")

    def _validate_parameters(self, vals: dict) -> None:
        for name in self.RUNTIME:
            try:
                val = float(vals[name])
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be a number") from None
            if not math.isfinite(val):
                raise ValueError(f"{name} must be finite")
            if name == "lockstep_timeout_s" and val <= 0.0:
                raise ValueError("lockstep_timeout_s must be > 0")
            if name in ("speed_factor", "current_speed_mps") and val < 0.0:
                raise ValueError(f"{name} must be >= 0")

    def _apply_parameters(self, vals: dict, _built, changed: tuple) -> None:
        """Pacing values at once; a current value given restarts the current model at it."""
        for name in changed:
            if name in ("speed_factor", "lockstep_timeout_s"):
                self.cfg[name] = float(vals[name])
            elif name in ("current_speed_mps", "current_direction_deg"):
                with self.lock:
                    self.cfg[name] = float(vals[name])
                    self.core.set_current(self.cfg["current_speed_mps"], self.cfg["current_direction_deg"])

    # --- inputs --------------------------------------------------------------------------------
    def _on_command(self, i: int, msg: Float64) -> None:
        val = msg.data
        topic = topics.ACTUATOR_TOPICS[i]
        if not isinstance(val, float) or not math.isfinite(val):
            with self.lock:
                self.counts["dropped_commands"] += 1
                self.rx[i] += 1          # lockstep: the controller answered, the old command stays
                self.lock.notify_all()
            n, log = self.rejections.add(topic, "not finite")
            if log:
                self.get_logger().warning(f"dropping non-finite command {val!r} on {topic}; the previous "
                                          f"command stays ({n} not finite on {topic} so far)")
            return
        val, saturated = self.core.saturate(i, val)
        if saturated:
            with self.lock:
                self.counts["saturated_commands"] += 1
            n, log = self.rejections.add(topic, "saturated")
            if log:
                self.get_logger().warning(f"saturating out-of-range command {msg.data!r} on {topic} to {val} "
                                          f"({n} saturated on {topic} so far)")
        with self.lock:
            self.command[i] = val
            self.rx[i] += 1
            self.lock.notify_all()

    def _on_ack(self, msg: UInt64) -> None:
        with self.lock:
            self.ack = int(msg.data)
            self.lock.notify_all()

    # --- simulation loop -------------------------------------------------------------------------
    def start(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self._stop.set()
        with self.lock:
            self.lock.notify_all()
        if self.thread.is_alive():
            self.thread.join(timeout=5.0)

    def _publish(self, clock: bool = True) -> None:
        """truth/odometry of period k (and /clock = t_k unless ``clock`` is False)."""
        ns = self.k * self.period_ns
        stamp = converters.ns_to_stamp(ns)
        if clock:
            self.pub_clock.publish(Clock(clock=stamp))
        x = self.state.x
        self.pub_truth.publish(converters.odometry_cdr_from_eta_nu(x[:6], x[6:], stamp))   # serialised

    def _wait_for_peers(self) -> None:
        deadline = time.monotonic() + self.cfg["lockstep_startup_timeout_s"]
        while not self._stop.is_set() and time.monotonic() < deadline:
            n = self.cfg["lockstep_min_subscribers"]
            # matched counts, not the graph: an endpoint seen in the graph may not have matched yet
            ok = self.pub_truth.get_subscription_count() >= n and self.pub_clock.get_subscription_count() >= n and all(
                s.get_publisher_count() > 0 for s in self.sub_cmd) and (
                not self.cfg["lockstep_gate"] or self.sub_ack.get_publisher_count() > 0)
            if ok:
                return
            time.sleep(0.02)
        if not self._stop.is_set():
            self.get_logger().warning("lockstep: peers not all matched at start; starting anyway")

    def _wait_lockstep(self, snapshot) -> None:
        gate = self.cfg["lockstep_gate"]
        deadline = time.monotonic() + self.cfg["lockstep_timeout_s"]
        with self.lock:
            while not self._stop.is_set():
                if all(self.rx[i] > snapshot[i] for i in range(3)) and (not gate or self.ack >= self.k):
                    return
                left = deadline - time.monotonic()
                if left <= 0.0:
                    self.counts["lockstep_timeouts"] += 1
                    missing = [topics.ACTUATOR_TOPICS[i] for i in range(3) if self.rx[i] <= snapshot[i]]
                    if gate and self.ack < self.k:
                        missing.append(f"{lockstep.ACK_TOPIC} == {self.k}")
                    # logged at once for a new set of missing inputs (which node held the period),
                    # a repeated set at most every 2 s
                    if self.timeout_log.add("lockstep", " ".join(m.split(" ")[0] for m in missing))[1]:
                        self.get_logger().warning(
                            f"lockstep timeout at k={self.k} waiting for {missing} "
                            f"({self.counts['lockstep_timeouts']} so far)")
                    return
                self.lock.wait(timeout=left)

    def _integrate_period(self, command) -> None:
        self.state = self.core.step_period(self.k, command, lock=self.lock)   # the current: parameter callbacks
        self.counts["steps"] += self.substeps

    def _run(self) -> None:
        try:
            lockstep = self.cfg["lockstep"]
            if lockstep:
                self._wait_for_peers()
            wall0 = time.monotonic()
            sf = self.cfg["speed_factor"]
            paced = not lockstep and sf > 0.0
            while not self._stop.is_set():
                with self.lock:
                    snapshot = list(self.rx)
                self._publish(clock=not paced)
                if lockstep:
                    self._wait_lockstep(snapshot)
                elif paced:
                    target = wall0 + (self.k + 1) * self.period_ns * 1e-9 / sf
                    half = wall0 + (self.k + 0.5) * self.period_ns * 1e-9 / sf
                    clock_due = True
                    while not self._stop.is_set():
                        now = time.monotonic()
                        if clock_due and now >= half:
                            clock_due = False
                            self.pub_clock.publish(Clock(clock=converters.ns_to_stamp(
                                self.k * self.period_ns + self.period_ns // 2)))
                        left = (half if clock_due else target) - now
                        if left <= 0.0:
                            if clock_due:
                                continue
                            break
                        self._stop.wait(min(left, 0.1))
                    if time.monotonic() - target > 1.0:
                        wall0 = time.monotonic() - (self.k + 1) * self.period_ns * 1e-9 / sf  # re-anchor
                if self._stop.is_set():
                    break
                with self.lock:
                    command = self.command.copy()
                last_good = self.state
                try:
                    self._integrate_period(command)
                except LauvValueError as e:
                    self.state = last_good
                    self.fatal = (f"state became invalid at t={self.k * self.period_ns * 1e-9:.3f} s ({e}); "
                                  f"last good x = {np.array2string(last_good.x, precision=6, max_line_width=400)}, "
                                  f"actuators = {last_good.actuators.tolist()}")
                    break
                self.k += 1
        except Exception as e:  # noqa: BLE001 - report any failure of the loop and stop the node
            if self.context.ok() and not self._stop.is_set():   # not just shutting down
                self.fatal = f"simulation loop failed: {e!r}"
        finally:
            if self.fatal:
                self.get_logger().error(self.fatal)   # main() sees self.fatal, exits with code 3

    def _diagnostics(self, w) -> None:
        """/diagnostics (docs/diagnostics.md): truth rate against control_rate_hz (on simulated
        time, or paced at real time), lockstep timeouts (ERROR), dropped and saturated commands."""
        with self.lock:
            c, k, rej = dict(self.counts), self.k, dict(self.rejections.counts)
        v = self.cfg
        paced_real_time = not v["lockstep"] and v["speed_factor"] == 1.0
        w.rate(topics.TRUTH_ODOMETRY, k, v["control_rate_hz"]
               if self.get_clock().ros_time_is_active or paced_real_time else None)
        w.value("simulated time (s)", k * self.period_ns * 1e-9)
        w.events("lockstep timeouts", c["lockstep_timeouts"], diag.ERROR)
        w.events("dropped commands (not finite)", c["dropped_commands"], diag.WARN)
        w.events("saturated commands (out of range)", c["saturated_commands"], diag.WARN)
        w.rejections(rej)         # the same commands per actuator topic and reason

    def summary(self) -> str:
        c = self.counts
        return (f"simulated {self.k * self.period_ns * 1e-9:.2f} s: {c['steps']} physics steps, "
                f"{self.k} periods, {c['dropped_commands']} dropped bad commands, "
                f"{c['saturated_commands']} saturated commands, {c['lockstep_timeouts']} lockstep timeouts; "
                f"commands by topic and reason: {self.rejections.summary()}")


def main(args=None) -> int:
    # signals are only recorded (lauv_msgs_py.spin): the loop below ends at its next wake-up and
    # the context is still valid while the exit summary is logged; a repeated SIGINT (`lauv run`
    # stops the simulator first, then the whole graph) cannot abort the stop and lose the
    # summary with its lockstep-timeout count
    init_ros(args)   # signals only recorded (the loop ends at its next wake-up), local DDS
    node = None
    code = 0
    try:
        try:
            node = SimulatorNode()
            check_parameter_names(node)
        except (ParameterError, LauvValueError, OSError, rclpy.exceptions.ParameterException) as e:
            rclpy.logging.get_logger(NAME).error(f"bad parameter: {e}")
            return 2
        node_ready(node)
        executor = LeanExecutor(node)
        node.start()
        try:
            while rclpy.ok() and node.fatal is None and not interrupted():
                executor.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
    finally:
        if node is not None:
            node.stop()
            node.get_logger().info(node.summary())
            if node.fatal:
                code = 3
        teardown(node, NAME, code)
    exit_if_interrupted(code)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
