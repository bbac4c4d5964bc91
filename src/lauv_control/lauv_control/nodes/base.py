"""Common machinery of the three controller nodes (messages and parameters only; the laws are
in ``lauv_control.core``).

- subscribes ``nav/odometry`` (the ESTIMATE; tests remap it to truth/odometry) raw, decoded with
  ``lauv_msgs_py.converters.eta_nu_from_odometry_cdr`` into x = [eta, nu] NED/FRD and the stamp
  (no message object: the covariances are not used);
- publishes exactly one command per nav/odometry message, computed when it arrives (dt = the
  difference of consecutive estimate stamps, outside (0, 10 periods) one period):
  - without ``lockstep`` (real time): in the subscription callback, for estimates that pass the
    freshness gate (``lauv_control.core.stale.FreshnessGate``: the stamp advances, is not from the
    future, and is at most ``stale_hold_s`` old by the node clock); a watchdog timer at
    ``control_rate_hz`` (ROS time) applies the stale policy when estimates stop or freeze
    (``core.stale.StaleMonitor``: hold the last command up to ``stale_timeout_s``, then fins
    neutral and propeller at ``stale_rpm``, one warning and one counted event per outage, the
    controller state reset; recovery logged);
  - with ``lockstep``: the callback only queues the message and triggers a guard condition,
    whose callback computes and publishes, so setpoints and propeller commands delivered in the
    same executor batch are applied first whatever the subscription order (the result of a
    lockstep run must not depend on process timing); no freshness gate or stale policy (the
    protocol delivers every estimate, in order, on simulated time);
- setpoints are validated by the subclass (``lauv_control.core.setpoints``); a rejected one is
  counted per topic and reason (``lauv_msgs_py.core.rejections``), logged (at once for a new
  reason, then throttled per reason) and the last valid one kept; rejected estimates likewise;
- with ``publish_state`` (default true), after each computed command its internals on
  ``control/<axis>/state`` (std_msgs/Float64MultiArray, layout ``lauv_control.core.internals``;
  not for the held or neutral commands of the stale policy);
- at exit (``run_node``) one summary line: commands published, stale events, rejected
  estimates by reason, rejected setpoints by topic and reason.
"""
from __future__ import annotations

import math
import time

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from lauv_dynamics.core.params import vehicle_from_parameter
from lauv_msgs_py import converters as conv
from lauv_msgs_py import diagnostics
from lauv_msgs_py.core import diagnostics as diag
from lauv_msgs_py.core import topics
from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.core.rejections import Rejections
from lauv_msgs_py import parameters
from lauv_msgs_py.qos import qos_profile

from ..core import internals
from ..core.nodeparams import BASE_PARAMS
from ..core import setpoints
from ..core.step import period_dt
from ..core.stale import (CLOCK_AGREE_S, FUTURE, LATE, NO_CLOCK, REPEATED, Mode, StaleMonitor,
                          StalePolicy, FreshnessGate)


#: lockstep: wall time (s) the guard waits for an input of the period (see lockstep_ready)
LOCKSTEP_INPUT_WAIT_S = 2.0


def stale_policy_from(values: dict) -> StalePolicy:
    """StalePolicy from the node parameter values (raises ParameterError naming the key)."""
    return StalePolicy(hold_s=values["stale_hold_s"], timeout_s=values["stale_timeout_s"],
                       future_tol_s=values["stamp_future_tol_s"])


class ControllerNode(Node):
    """Base class: parameters, estimate input, freshness and stale policy, command output."""

    OUTPUT_TOPIC = ""
    STATE_AXIS = ""                # internals layout (lauv_control.core.internals.FIELDS key)
    STATE_TOPIC = ""

    def __init__(self, name: str, params: dict, **kwargs):
        super().__init__(name, **kwargs)
        self.param_table = {**BASE_PARAMS, **params}
        parameters.declare_table(self, self.param_table)
        v = self.values()
        try:
            self.vehicle = vehicle_from_parameter(v["vehicle_file"])
        except (OSError, LauvValueError) as e:
            raise ParameterError("vehicle_file", v["vehicle_file"], str(e)) from None
        self.lockstep = bool(v["lockstep"])
        self.period = 1.0 / float(v["control_rate_hz"])
        self.policy = stale_policy_from(v)
        self.configure(v)              # subclass: build the controller (raises ParameterError)
        parameters.on_set_validated(self, self.param_table, self._validate_parameters, self._apply_parameters)

        self.x = None                  # latest estimate used for control (12,)
        self.t_prev_stamp = None       # stamp (s) of the previous estimate used for control (dt)
        self.gate = FreshnessGate(self.policy)
        self.monitor = StaleMonitor(self.policy)
        self.n_invalid = 0             # undecodable / non-finite estimates
        self.rejections = Rejections(throttle_s=2.0)   # (topic, reason) -> count, log gate
        self.mismatch_warned = False
        self.t_left_normal_ns = None   # node time at which control last left NORMAL
        self.last_cmd = None
        self.n_commands = 0
        self.n_saturated = 0           # commands at the actuator limit (saturated())
        self.saturated_run = 0         # consecutive ones now, and the longest since the last status
        self.saturated_run_max = 0
        self.diagnostics = diagnostics.attach(self, "control", self._diagnostics)

        self.pub = self.create_publisher(Float64, self.OUTPUT_TOPIC, qos_profile(topics.QOS_ACTUATOR))
        self.state_pub = None
        if bool(v["publish_state"]) and self.STATE_TOPIC:
            self.state_pub = self.create_publisher(Float64MultiArray, self.STATE_TOPIC,
                                                   qos_profile(topics.QOS_STREAM))
            n = len(internals.FIELDS[self.STATE_AXIS])
            self.state_dim = [MultiArrayDimension(label=internals.label(self.STATE_AXIS), size=n, stride=n)]
        self.create_subscription(Odometry, topics.NAV_ODOMETRY, self._on_odom, qos_profile(topics.QOS_STREAM),
                                 raw=True)
        self.nav_queue = []            # lockstep: nav/odometry messages waiting for the guard
        self.deferred_since = None     # lockstep: wall time since the guard waits for an input
        self.n_input_waits = 0         # lockstep: periods whose input the guard had to wait for
        self.n_input_waits_expired = 0
        if self.lockstep:
            self.guard = self.create_guard_condition(self._on_guard)
            self.create_timer(0.1, self._retrigger, clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            self.create_timer(self.period, self._on_watchdog)

    # ------------------------------------------------------------------ parameters
    def values(self) -> dict:
        return parameters.values(self, self.param_table)

    def _validate_parameters(self, vals: dict) -> StalePolicy:
        policy = stale_policy_from(vals)
        self.validate(vals)
        return policy

    def _apply_parameters(self, vals: dict, policy: StalePolicy, _changed: tuple) -> None:
        self.apply(vals)
        if policy != self.policy:
            self.policy = self.gate.policy = self.monitor.policy = policy

    # subclass hooks
    def configure(self, values: dict) -> None:
        raise NotImplementedError

    def validate(self, values: dict) -> None:
        """Raise ParameterError if the values cannot be applied."""

    def apply(self, values: dict) -> None:
        """Apply validated runtime values."""

    def compute(self, x, dt: float) -> float:
        raise NotImplementedError

    def neutral(self) -> float:
        """Command of the NEUTRAL stale mode (fins: 0 rad; the speed node: stale_rpm)."""
        return 0.0

    def reset_controller(self) -> None:
        """Forget the controller state (called at a stale event)."""

    def state_values(self, stamp_s: float, x, cmd: float) -> dict:
        """Field -> value of the internals after ``compute`` (lauv_control.core.internals)."""
        return {}

    def saturated(self, value: float) -> bool:
        """The command is at the actuator limit (counted for /diagnostics)."""
        return False

    def lockstep_ready(self) -> bool:
        """Lockstep: every input the next queued nav/odometry's period needs is in (the
        guard computes it only then, or after LOCKSTEP_INPUT_WAIT_S)."""
        return True

    def lockstep_awaited(self) -> str:
        """Lockstep: what ``lockstep_ready`` waits for (for the warning)."""
        return "an input"

    # ------------------------------------------------------------------ helpers
    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def reject(self, what: str, value, reason: str, text: str | None = None) -> None:
        """Count a rejected input of topic ``what`` under ``reason``; log it (a new reason at
        once, a repeated one at most every 2 s per reason)."""
        n, log = self.rejections.add(what, reason)
        if log:
            self.get_logger().warning(f"rejected {what} = {value!r}: {text or reason}; keeping the last "
                                      f"valid one ({n} {reason} so far)")

    def check_setpoint(self, topic: str, value) -> bool:
        """Accept ``value`` on setpoint ``topic`` (:func:`lauv_control.core.setpoints.check`
        with this node's parameters), or count and log its rejection."""
        bad = setpoints.check(topic, value, self.values())
        if bad is not None:
            self.reject(topic, value, *bad)
        return bad is None

    @staticmethod
    def finite(value) -> bool:
        return isinstance(value, (int, float)) and math.isfinite(value)

    @property
    def stale(self) -> bool:
        """Real time: control is not NORMAL (holding or neutral); always False in lockstep."""
        return not self.lockstep and self.monitor.mode is not Mode.NORMAL

    # ------------------------------------------------------------------ input / output
    def _on_odom(self, msg: bytes) -> None:
        if self.lockstep:
            self.nav_queue.append(msg)
            self.guard.trigger()
            return
        self._use_realtime(msg)

    def _on_guard(self) -> None:
        while self.nav_queue:
            if not self.lockstep_ready():
                now = time.monotonic()
                if self.deferred_since is None:
                    self.deferred_since = now
                    self.n_input_waits += 1
                if now - self.deferred_since < LOCKSTEP_INPUT_WAIT_S:
                    return                 # re-triggered by the awaited input (or the retry timer)
                self.n_input_waits_expired += 1
                self.get_logger().warning(
                    f"lockstep: {self.lockstep_awaited()} did not arrive within "
                    f"{LOCKSTEP_INPUT_WAIT_S:g} s; computing without it "
                    f"({self.n_input_waits_expired} so far)", throttle_duration_sec=5.0)
            self.deferred_since = None
            self._use_lockstep(self.nav_queue.pop(0))

    def _retrigger(self) -> None:
        """Lockstep, wall clock: re-run a deferred guard so its wait expires even when no
        further message arrives."""
        if self.deferred_since is not None:
            self.guard.trigger()

    def _decode(self, msg: bytes):
        """(x, stamp_ns): x = [eta, nu] (12,) NED/FRD of a serialised nav/odometry, or None
        (counted, logged) if unusable."""
        try:
            eta, nu, _, _, stamp_ns = conv.eta_nu_from_odometry_cdr(msg, covariances=False)
            x = np.concatenate([eta, nu])
            if not np.all(np.isfinite(x)):
                raise LauvValueError("non-finite state")
        except LauvValueError as e:
            self.n_invalid += 1
            if self.rejections.add(topics.NAV_ODOMETRY, "invalid")[1]:
                self.get_logger().warning(f"dropped nav/odometry: {e} ({self.n_invalid} so far)")
            return None
        return x, stamp_ns

    def _dt(self, stamp: float) -> float:
        """Stamp difference to the previous estimate used (s); one period if none or outside
        (0, 10 periods)."""
        dt = period_dt(self.t_prev_stamp, stamp, self.period)
        self.t_prev_stamp = stamp
        return dt

    def _use_lockstep(self, msg: bytes) -> None:
        got = self._decode(msg)
        if got is None:
            return
        x, stamp_ns = got
        self.x = x
        stamp = stamp_ns / 1e9
        self._publish(self.compute(x, self._dt(stamp)))
        self._publish_state(stamp, x)

    def _use_realtime(self, msg: bytes) -> None:
        got = self._decode(msg)
        if got is None:
            return
        x, stamp_ns = got
        now_ns = self.get_clock().now().nanoseconds
        why = self.gate.offer(stamp_ns, now_ns)
        if why is not None:
            self._log_rejected(why)
        elif self.gate.clock is False and not self.mismatch_warned:
            self.mismatch_warned = True
            self.get_logger().warning(
                f"nav/odometry stamps are {self.gate.offset_s:.1f} s behind this node's clock "
                f"(> {CLOCK_AGREE_S:g} s): the clocks disagree, so freshness falls back to arrival "
                "time; if the graph runs on simulated time, start this node with "
                "-p use_sim_time:=true")
        mode = self._apply_policy(now_ns)
        if why is None and mode is Mode.NORMAL:
            self.x = x
            stamp = stamp_ns / 1e9
            self._publish(self.compute(x, self._dt(stamp)))
            self._publish_state(stamp, x)

    def _log_rejected(self, why: str) -> None:
        n = self.gate.rejected[why]
        log = self.get_logger()
        if not self.rejections.add(topics.NAV_ODOMETRY, why)[1]:   # a new reason: logged at once
            return
        if why == NO_CLOCK:       # normal at start-up under use_sim_time
            log.info(f"nav/odometry before this node's clock started (simulated time, no /clock "
                     f"yet): not used; {n} so far")
            return
        if why == FUTURE:
            text = (f"nav/odometry stamped more than stamp_future_tol_s = {self.policy.future_tol_s:g} s "
                    "ahead of this node's clock (and of the newest estimate): rejected (if every "
                    "estimate is, check that this node and the estimator agree on use_sim_time)")
        elif why == REPEATED:
            text = "nav/odometry stamp did not advance (repeated or older): not used for control"
        else:
            text = (f"nav/odometry {self.gate.offset_s:.3f} s old on arrival (> stale_hold_s = "
                    f"{self.policy.hold_s:g} s): not used for control")
        log.warning(f"{text}; {n} so far")

    def _apply_policy(self, now_ns: int) -> Mode:
        """Step the stale policy at ``now_ns``; log and act on its transitions."""
        mon = self.monitor
        age = self.gate.age(now_ns)
        mode = mon.step(age)
        if mode is mon.previous:
            return mode
        log = self.get_logger()
        if mon.previous is Mode.NORMAL:
            self.t_left_normal_ns = now_ns
        if mode is Mode.NEUTRAL:
            self.reset_controller()
            how = "none since the node clock jumped back" if age is None else f"{age:.2f} s old"
            log.warning(f"nav/odometry stale (newest fresh estimate {how}, > stale_timeout_s = "
                        f"{self.policy.timeout_s:g} s): {self.OUTPUT_TOPIC} = {self.neutral():g} "
                        f"(neutral), controller reset (stale event {mon.events})")
        elif mode is Mode.HOLD:
            log.warning(f"nav/odometry late (newest fresh estimate {age:.2f} s old, > stale_hold_s = "
                        f"{self.policy.hold_s:g} s): holding the last command",
                        throttle_duration_sec=2.0)
        elif mon.recovered:
            out = (now_ns - self.t_left_normal_ns) * 1e-9 if self.t_left_normal_ns is not None else 0.0
            log.info(f"nav/odometry is back after {out:.2f} s: control resumed")
        return mode

    def _on_watchdog(self) -> None:
        mode = self._apply_policy(self.get_clock().now().nanoseconds)
        if mode is Mode.NEUTRAL:
            self._publish(self.neutral())
        elif mode is Mode.HOLD and self.last_cmd is not None:
            self._publish(self.last_cmd)

    def _publish(self, value: float) -> None:
        self.last_cmd = float(value)
        self.pub.publish(Float64(data=self.last_cmd))
        self.n_commands += 1
        if self.saturated(self.last_cmd):
            self.n_saturated += 1
            self.saturated_run += 1
            self.saturated_run_max = max(self.saturated_run_max, self.saturated_run)
        else:
            self.saturated_run = 0

    def _publish_state(self, stamp_s: float, x) -> None:
        if self.state_pub is None:
            return
        msg = Float64MultiArray()
        msg.layout.dim = self.state_dim
        msg.data = internals.pack(self.STATE_AXIS, self.state_values(stamp_s, x, self.last_cmd))
        self.state_pub.publish(msg)

    def _diagnostics(self, w) -> None:
        """/diagnostics (docs/diagnostics.md): command rate against control_rate_hz, fraction of
        commands at the limit and their longest run (consecutive commands x the period), stale events (ERROR) and holds, rejected estimates and setpoints
        per reason (nav/odometry before the clock started: OK), lockstep input waits."""
        p = w.params
        w.rate(self.OUTPUT_TOPIC, self.n_commands, 1.0 / self.period)
        w.fraction("commands at the limit (fraction)", self.n_saturated, self.n_commands,
                   p.saturation_warn_fraction)
        w.duration("longest run at the limit (s)", self.saturated_run_max * self.period, p.saturation_error_s)
        self.saturated_run_max = self.saturated_run
        if not self.lockstep:
            w.value("stale mode", self.monitor.mode.value)
        w.events("stale events (neutral)", self.monitor.events, diag.ERROR)
        w.events("stale holds", self.monitor.holds)
        w.rejections(self.rejections.counts, ok_reasons=(NO_CLOCK,))
        if self.lockstep:
            w.events("lockstep input waits expired", self.n_input_waits_expired)

    def setpoint_rejections(self) -> str:
        """``setpoint/depth: 1 not finite, 2 out of range`` (``none``)."""
        d = {t: r for t, r in self.rejections.by_topic().items() if t in topics.SETPOINT_TOPICS}
        return "; ".join(f"{t}: " + ", ".join(f"{n} {k}" for k, n in r.items()) for t, r in d.items()) or "none"

    def summary(self) -> str:
        """The exit summary line."""
        r, g = self.gate.rejected, self.gate
        line = (f"{self.get_name()}: {self.n_commands} commands published, "
                f"{self.monitor.events} stale events, {self.monitor.holds} holds; rejected "
                f"estimates: {r[REPEATED]} repeated or older stamp, {r[FUTURE]} future stamp, "
                f"{r[LATE]} late, {r[NO_CLOCK]} before the clock started, {self.n_invalid} invalid; "
                f"{g.by_arrival} judged by arrival time (clock mismatch), {g.clock_resets} clock resets; "
                f"rejected setpoints: {self.setpoint_rejections()}")
        if self.lockstep:
            line += f"; lockstep input waits {self.n_input_waits} ({self.n_input_waits_expired} expired)"
        return line


def run_node(cls, args=None) -> int:
    """main() of a controller node (see lauv_msgs_py.node_main.run_node); logs the summary at exit."""
    from lauv_msgs_py.node_main import run_node as _run

    return _run(cls, cls.NODE_NAME, args, finish=lambda node: node.get_logger().info(node.summary()))
