"""lauv_observer node: sensors/* + actuators/* -> nav/odometry (sliding-mode observer + navigation).

Only message <-> core conversion lives here; the estimator is ``lauv_observer.core.estimator``.
Wire frames ENU/FLU via ``lauv_msgs_py.converters``; the core works in NED/FRD.

Time base: the message stamps. The node's clock is never a time of validity; it is only the
reference of the stamp gates (``lauv_msgs_py.core.stamps``), one per sensor topic, which reject
a non-finite stamp, a stamp more than ``stamp_future_tolerance_s`` ahead of the node's clock
(plus the steady time since that clock last changed: a /clock left stale by a backlog), a
stamp older than the topic's last accepted one (``stamp_out_of_order_tolerance_s``) and a lone
forward jump larger than ``stamp_max_jump_s`` (IMU only; the other topics may be silent for
minutes, e.g. GPS under water); ``stamp_confirm_count`` consecutive self-consistent such stamps
are a new time base (simulator restarted, clock jumped): on the IMU gate that re-initialises the
estimator (the next valid IMU starts it), as does the node's clock jumping back. Without
lockstep, a depth/DVL/GPS stamp further than ``stamp_base_window_s`` from the estimate's time
(the IMU time base) is rejected too (``off_base``), so the covariance never integrates across two
time bases. Rejections are counted per topic and reason (``summary()``) and logged (throttled);
stamps more than ``stamp_clock_offset_warn_s`` from the node's clock are counted and warned once
(the usual cause: sensors on simulated time, this node without ``use_sim_time``).

- Without ``lockstep``: sensor subscriptions are best effort (``qos.sensor_qos``), so reliable and
  best-effort publishers both connect. Exactly one nav/odometry per accepted sensors/imu message
  that advances the estimate, stamped with the estimate's time, i.e. the IMU stamp: depth/DVL/GPS
  messages stamped after the estimate's time are held and applied, sorted by stamp, just before
  the first IMU not older than them (while the IMU is silent for more than ``imu_timeout_s`` they
  are applied at once: depth-only diving correction).
- With ``lockstep``: exactly one nav/odometry per sensors/imu message, stamped with the IMU
  stamp. Every sensor callback only queues its message; the IMU callback then triggers a guard
  condition whose callback applies the queue sorted by (stamp, gps < dvl < depth < imu) and
  publishes. The result therefore does not depend on the order in which the executor happens to
  run the callbacks of one batch (it runs them in subscription order, not arrival order), so
  two lockstep runs give the same estimates. Subscriptions are reliable.
GPS fixes are used only with ``nav_mode`` = gps and a NavSatFix status >= STATUS_FIX; the
origin parameters must equal the sensors node's (same names, same defaults). A position reset
by the ``gps_reset_count`` rule (consecutive consistent out-of-gate fixes) is a WARN with the
jump in metres and is counted (``gps position resets`` in the exit summary).
Rejected inputs (undecodable messages, an IMU quaternion whose norm differs from 1 by more than
``imu_quaternion_tolerance``: rejected, never normalised; stamps refused by the gates;
measurements the estimator drops) are counted per topic and reason
(``lauv_msgs_py.core.rejections``) and logged: a new reason at once, a repeated one at most
every 5 s; the exit summary lists the counts.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import replace

import numpy as np
from rclpy.clock import Clock, ClockType, JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix
from std_msgs.msg import Float64

from lauv_dynamics.core.params import vehicle_from_parameter
from lauv_msgs_py import converters as conv
from lauv_msgs_py import diagnostics
from lauv_msgs_py.core import diagnostics as diag
from lauv_msgs_py.core import lockstep, schema, topics
from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.core.rejections import Rejections
from lauv_msgs_py.core.geodesy import GeoOrigin
from lauv_msgs_py.core.pressure import PressureParams
from lauv_msgs_py.core.stamps import REJECTIONS, StampGate, StampGateParams, Verdict
from lauv_msgs_py.node_main import check_parameter_names, run_node
from lauv_msgs_py import parameters
from lauv_msgs_py.qos import qos_profile, sensor_qos

from lauv_observer.core import smo
from lauv_observer.core.batch import DEPTH, DVL, GPS, IMU, lockstep_batch
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.nodeparams import PARAMS, ObserverNodeParams
from lauv_observer.core.params import observer_params_from

NODE_NAME = lockstep.OBSERVER
#: m/s, real time: the gain families are designed at start for the speed bins up to this (above
#: the LAUV's top speed); a faster estimate designs its bin on first use, as in lockstep
WARM_UP_SPEED_MPS = 2.5


#: sensor name of each order (keys of the stamp gates and their counters)
SENSOR_NAMES = ("gps", "dvl", "depth", "imu")
#: rejection reasons counted per sensor: the stamp gate's, and off_base (not on the IMU time base)
STAMP_REASONS = tuple(v.value for v in REJECTIONS) + ("off_base",)

class ObserverNode(Node):
    """Estimates the vehicle state from sensors/* and actuators/*; publishes nav/odometry."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        parameters.declare_table(self, PARAMS)
        self.innovation = diag.RunningRms()   # heading innovations (rad) since the last status
        self.diagnostics = diagnostics.attach(self, "estimator", self._diagnostics)
        check_parameter_names(self)     # before the warm-up: a strict-mode error comes at once
        v = self._values()
        sw = self.switches = schema.build(ObserverNodeParams, v)
        self.cfg = observer_params_from(v)
        self.origin = GeoOrigin(lat_deg=v["origin_lat_deg"], lon_deg=v["origin_lon_deg"])
        self.pressure = schema.build(PressureParams, v)
        try:
            self.vehicle = vehicle_from_parameter(v["vehicle_file"])
        except (OSError, LauvValueError) as e:
            raise ParameterError("vehicle_file", v["vehicle_file"], str(e)) from None
        self.lockstep = sw.lockstep
        self.quat_tol = sw.imu_quaternion_tolerance
        self.rejections = Rejections(throttle_s=5.0)   # (topic, reason) -> count, log gate
        self.nav_mode = sw.nav_mode
        # pole placements of earlier runs (smo.placement_cache_path; the same numbers, only faster)
        self.placement_cache = smo.placement_cache_path()
        cached = smo.load_placements(self.placement_cache) if self.placement_cache else 0
        self.est = Estimator(self.vehicle, self.cfg)
        if not self.lockstep:
            # real time: every gain design now, before any subscription exists (so no backlog of
            # old samples builds up meanwhile), so that reaching a new speed never holds an
            # estimate back for its pole placements
            t0 = time.monotonic()
            n = self.est.warm_up(WARM_UP_SPEED_MPS)
            self.save_placements()
            self.get_logger().info(f"{n} gain designs for 0-{WARM_UP_SPEED_MPS} m/s ready in "
                                   f"{time.monotonic() - t0:.1f} s ({cached} placements from "
                                   f"{self.placement_cache or 'no cache'})")
        gate = schema.build(StampGateParams, v)
        self._init_state(v, gate)
        parameters.on_set_validated(self, PARAMS, self._validate_parameters, self._apply_parameters)
        self._create_endpoints(gate)
        self.get_logger().info(
            f"observer up: lockstep={self.lockstep} nav_mode={self.nav_mode} use_gyro={self.cfg.use_gyro}")

    def _init_state(self, v: dict, gate) -> None:
        """The node's state before the first message: no estimate, empty queues, zero counts,
        one stamp gate per sensor topic."""
        self.state = None            # EstimatorState, created at the first valid IMU sample
        self.queue = []              # lockstep: (stamp, order, arrival, handler, msg) to apply
        self.first_depth = 0.0       # m, latest depth received before the first IMU
        self.counts = {"imu": 0, "nav": 0, "bad_msg": 0, "command_waits_expired": 0,
                       "stamp_resets": 0, "clock_offset": 0, "gps_resets": 0}
        # IMU: forward jumps held until confirmed; the other topics may be silent for long
        # (GPS under water), their time base is checked against the estimate's (off_base)
        other = replace(gate, max_jump_s=math.inf)
        self.gates = {name: StampGate(gate if name == "imu" else other) for name in SENSOR_NAMES}
        self.stamp_rejected = {name: {r: 0 for r in STAMP_REASONS} for name in SENSOR_NAMES}
        self.base_window_s = self.switches.stamp_base_window_s
        self.prev_now = None         # s, node clock at the previous sensor message
        self.clock_changed = 0.0     # s (steady), when that clock value was first read
        self.offset_warned = False
        self.pending = []            # real time: (stamp, order, arrival, handler, msg) ahead of the estimate
        self.n_in = 0                # real time: arrival counter (ties in pending)
        self.last_nav_t = -math.inf  # s, stamp of the last nav/odometry published
        self.dropped_before = {}     # estimator drop counts of the estimates before a reset
        self.rejected_fixes_before = 0
        self.cmd_fresh = [True, True, True]  # lockstep: a command since the last nav (rudder, elevator, propeller)
        self.deferred_since = None   # lockstep: wall time since the guard waits for a command/depth
        self.depth_stamp = -math.inf  # lockstep: stamp of the newest depth message queued
        self.command_wait_s = 2.0    # s (wall), then the estimate goes on without it
        self.mode = None             # 'gps' while fixes are accepted, else 'dead_reckoning' (logged)

    def _create_endpoints(self, gate) -> None:
        """Publisher, subscriptions, the lockstep guard and the clock-jump callback."""
        stream = qos_profile(topics.QOS_STREAM)
        sensors = sensor_qos(self.lockstep)
        act = qos_profile(topics.QOS_ACTUATOR)
        self.pub = self.create_publisher(Odometry, topics.NAV_ODOMETRY, stream)
        self.create_subscription(Imu, topics.SENSOR_IMU, self._sensor(IMU, self._on_imu), sensors)
        self.create_subscription(FluidPressure, topics.SENSOR_DEPTH, self._sensor(DEPTH, self._on_depth), sensors)
        self.create_subscription(TwistWithCovarianceStamped, topics.SENSOR_DVL,
                                 self._sensor(DVL, self._on_dvl), sensors)
        self.create_subscription(NavSatFix, topics.SENSOR_GPS, self._sensor(GPS, self._on_gps), sensors)
        for i, name in enumerate(topics.ACTUATOR_TOPICS):
            self.create_subscription(Float64, name, lambda m, i=i: self._on_actuator(i, m), act)
        if self.lockstep:
            self.guard = self.create_guard_condition(self._on_guard)
            self.create_timer(0.1, self._retrigger, clock=Clock(clock_type=ClockType.STEADY_TIME))
        # this node's clock jumping back (or switching time source) is a new time base
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-int(gate.future_tolerance_s * 1e9) - 1),
                          on_clock_change=True), post_callback=self._on_clock_jump)

    # ------------------------------------------------------------------ parameters
    def _values(self) -> dict:
        return parameters.values(self, PARAMS)

    def _validate_parameters(self, vals: dict):
        return schema.build(ObserverNodeParams, vals), observer_params_from(vals)

    def _apply_parameters(self, vals: dict, built, _changed: tuple) -> None:
        sw, cfg = built
        self.switches, self.cfg = sw, cfg
        self.nav_mode = sw.nav_mode
        self.quat_tol = sw.imu_quaternion_tolerance
        self.est = Estimator(self.vehicle, cfg)

    # ------------------------------------------------------------------ helpers
    def _now(self) -> float | None:
        """Reference time of the stamp gates, s: this node's clock (ROS time) plus the steady
        time since its value last changed, or None while it is unknown (use_sim_time and no
        /clock received yet). Under use_sim_time the clock is the last /clock message the
        executor has taken, which lags while it drains a backlog of sensor messages; the steady
        extrapolation keeps such a lag from making current stamps look like the future (it can
        only make the future rule more lenient). A step back of the clock by more than the
        future tolerance resets the estimate."""
        clock = self.get_clock()
        ns = clock.now().nanoseconds
        if ns == 0 and clock.ros_time_is_active:
            return None
        now = ns * 1e-9
        steady = time.monotonic()
        if self.prev_now is not None and now < self.prev_now - self.gates["imu"].params.future_tolerance_s:
            self._reset(f"this node's clock jumped back {self.prev_now - now:.3f} s", clear_all=True)
        if now != self.prev_now:
            self.prev_now, self.clock_changed = now, steady
        return now + (steady - self.clock_changed)

    def _on_clock_jump(self, jump) -> None:
        """rclpy time jump callback: the clock went back (or changed source): a new time base."""
        self.prev_now = None
        self._reset(f"this node's clock jumped ({jump.clock_change.name}, "
                    f"{jump.delta.nanoseconds * 1e-9:+.3f} s)", clear_all=True)

    def _reset(self, why: str, clear_all: bool = False, keep: str | None = None) -> None:
        """A new time base: forget the estimate (the next valid IMU starts it again) and the
        other topics' time bases (all of them with ``clear_all``, else all but ``keep``)."""
        self.counts["stamp_resets"] += 1
        self.get_logger().warning(f"time base reset: {why}; estimator re-initialised at the next valid IMU"
                                  + (f" (estimate was at t = {self.state.t:.3f} s)" if self.state is not None else ""))
        if self.state is not None:
            for k, n in self.state.health.dropped.items():
                self.dropped_before[k] = self.dropped_before.get(k, 0) + n
            self.rejected_fixes_before += self.state.nav.fixes_rejected
        self.state = None
        self.mode = None
        self.pending = []
        self.queue = []
        self.last_nav_t = -math.inf
        self.depth_stamp = -math.inf
        for name, g in self.gates.items():
            if clear_all or name != keep:
                g.clear()

    def _reject(self, name: str, reason: str, t: float, now) -> None:
        self.stamp_rejected[name][reason] += 1
        if not self.rejections.add(name, f"stamp {reason}")[1]:
            return
        ref = "unknown" if now is None else f"{now:.3f} s"
        last = self.gates[name].last
        base = f", estimate at {self.state.t:.3f} s" if self.state is not None else ""
        self.get_logger().warning(
            f"{name} stamp {t:.3f} s rejected ({reason}; node clock {ref}, last accepted "
            f"{'none' if last is None else f'{last:.3f} s'}{base}); counts {self.stamp_rejected[name]}")

    @staticmethod
    def _stamp(msg) -> float:
        """Header stamp of a message, s (NaN if it has none)."""
        try:
            return conv.stamp_to_sec(msg.header.stamp)
        except (LauvValueError, AttributeError):
            return math.nan

    def _gate(self, order: int, msg):
        """Stamp (s) of a sensor message if its stamp gate lets it through, else None (counted,
        logged). A confirmed new IMU time base resets the estimate."""
        name = SENSOR_NAMES[order]
        now = self._now()
        t = self._stamp(msg)
        chk = self.gates[name].check(t, now)
        if chk.offset:
            self.counts["clock_offset"] += 1
            if not self.offset_warned:
                self.offset_warned = True
                self.get_logger().warning(
                    f"{name} stamps are {t - now:+.3f} s from this node's clock: two time bases. If the "
                    "sensors run on simulated time start this node with -p use_sim_time:=true (the "
                    "estimate uses the message stamps only; counted as clock_offset)")
        if chk.verdict is Verdict.RESET:
            if order == IMU:
                self._reset(f"imu stamps moved to a new time base at {t:.3f} s (confirmed by "
                            f"{self.gates[name].params.confirm_count} consecutive stamps)", keep="imu")
            else:
                self.counts["stamp_resets"] += 1
                self.get_logger().warning(f"{name}: stamps moved to a new time base at {t:.3f} s")
        elif not chk.accepted:
            self._reject(name, chk.verdict.value, t, now)
            return None
        return t

    def _bad(self, what: str, err, reason: str = "invalid") -> None:
        """A message that cannot be used: counted (bad_msg, and per topic and reason), logged
        (a new reason at once, a repeated one at most every 5 s)."""
        self.counts["bad_msg"] += 1
        n, log = self.rejections.add(what, reason)
        if log:
            self.get_logger().warning(f"dropped {what}: {err} ({n} {reason} so far)")

    def _apply(self, fn, *args, counted: bool = False) -> None:
        """Apply an estimator update; measurements it drops are counted and logged (unless
        ``counted``: the message was already rejected here, its NaN placeholder is not a second
        rejection); a GPS position reset is a WARN with the jump, counted."""
        if self.state is None:
            return
        before = self.state.health.dropped
        resets, out_of_gate = self.state.nav.position_resets, self.state.nav.fixes_rejected
        self.state = fn(self.state, *args)
        for key, n in self.state.health.dropped.items():
            if n > before.get(key, 0) and not counted and self.rejections.add(key, "rejected by the estimator")[1]:
                self.get_logger().warning(f"{key} measurement rejected by the estimator "
                                          f"(counts {self.state.health.dropped})")
        nav = self.state.nav
        if nav.fixes_rejected > out_of_gate:
            n, log = self.rejections.add("gps", "out of gate")
            if log:
                self.get_logger().warning(
                    f"gps fix rejected: further than gps_gate_m = {self.cfg.navigation.gps_gate_m:g} m and "
                    f"beyond the chi-square gate from the estimate ({n} out of gate so far)")
        if nav.position_resets > resets:
            self.counts["gps_resets"] += 1
            self.get_logger().warning(
                f"gps: position reset after {self.cfg.navigation.gps_reset_count} consecutive consistent "
                f"out-of-gate fixes: the estimate jumped {nav.last_reset_jump_m:.1f} m "
                f"(reset {self.counts['gps_resets']}; a GPS fault would look the same)")

    # ------------------------------------------------------------------ callbacks
    def _sensor(self, order: int, handler):
        """The subscription callback of a sensor: gate its stamp, then apply it (real time) or
        queue it for the guard (lockstep)."""
        if not self.lockstep:
            return lambda msg: self._realtime(order, handler, msg)

        def queue(msg) -> None:
            stamp = self._gate(order, msg)
            if stamp is None:
                return
            self.queue.append((stamp, order, len(self.queue), handler, msg))
            if order == DEPTH and stamp > self.depth_stamp:
                self.depth_stamp = stamp
                if self.deferred_since is not None:
                    self.guard.trigger()      # the guard was waiting for this depth
            if order == IMU:
                self.guard.trigger()
        return queue

    def _on_actuator(self, i: int, msg: Float64) -> None:
        self.cmd_fresh[i] = True
        if self.lockstep and self.deferred_since is not None and self._commands_complete():
            self.guard.trigger()
        if self.state is None:
            return
        val = float(msg.data)
        args = [None, None, None]
        args[i] = val
        # applied from the estimate's time on: advancing the state to "now" here would make the
        # next (older-stamped) measurement meet a prediction ahead of it. In lockstep the
        # command of period k arrives after nav k, i.e. exactly at the estimate's time t_k.
        self._apply(self.est.command, self.state.t, *args)

    def _on_depth(self, msg: FluidPressure) -> None:
        try:
            t = conv.stamp_to_sec(msg.header.stamp)
        except LauvValueError as e:
            self._bad("depth stamp", e)
            if self.state is None:
                return
            t = self.state.t
        bad = False
        try:
            z = conv.depth_from_fluid_pressure(msg, self.pressure)
        except LauvValueError as e:
            z, bad = math.nan, True
            self._bad("depth", e)
        if self.state is None:
            if math.isfinite(z):
                self.first_depth = z     # initial depth of the estimate (set at the first IMU)
            return
        self._apply(self.est.depth, t, z, counted=bad)

    def _on_dvl(self, msg: TwistWithCovarianceStamped) -> None:
        try:
            t = conv.stamp_to_sec(msg.header.stamp)
            v, _, valid = conv.velocity_from_dvl(msg)
        except LauvValueError as e:
            self._bad("dvl", e)
            if self.state is not None:
                self._apply(self.est.dvl, self.state.t, np.full(3, np.nan), counted=True)
            return
        if valid:
            self._apply(self.est.dvl, t, v)

    def _on_gps(self, msg: NavSatFix) -> None:
        if self.nav_mode != "gps" or not conv.navsatfix_has_fix(msg):
            return
        try:
            t = conv.stamp_to_sec(msg.header.stamp)
            ned = conv.ned_from_navsatfix(msg, self.origin)
        except LauvValueError as e:
            self._bad("gps", e)
            if self.state is not None:
                self._apply(self.est.gps, self.state.t, np.full(2, np.nan), counted=True)
            return
        self._apply(self.est.gps, t, ned[:2])

    def _on_imu(self, msg: Imu) -> None:
        try:
            t = conv.stamp_to_sec(msg.header.stamp)
        except LauvValueError as e:
            self._bad("imu stamp", e)
            if self.state is None:
                return
            t = self.state.t
        bad = False
        try:
            data = conv.imu_to_arrays(msg, quat_tol=self.quat_tol)
            euler = data.euler if data.euler is not None else np.full(3, np.nan)
            omega = data.omega
        except LauvValueError as e:
            self._bad("imu", e, conv.NON_UNIT_QUATERNION if conv.NON_UNIT_QUATERNION in str(e) else "invalid")
            euler, omega, bad = np.full(3, np.nan), None, True
        self.counts["imu"] += 1
        if self.state is None:
            if not np.all(np.isfinite(euler)):
                return
            eta = np.array([0.0, 0.0, self.first_depth, *euler])
            self.state = self.est.initial(t=t, eta=eta)
        self._apply(self.est.imu, t, euler, omega, counted=bad)
        if self.state is not None and self.state.sensors.t_imu == t and self.state.steering.e_last is not None:
            self.innovation.add(self.state.steering.e_last)
        if self.lockstep and self.state is not None:
            self._publish(self.state, self.state.t)

    def _commands_complete(self) -> bool:
        """Lockstep: every controller has answered the last nav/odometry published.

        A command can reach the simulator (which then advances) before it reaches this node,
        so IMU k+1 may arrive before command k: it is held until command k is in (a new message
        on each actuator topic that has a publisher, since nav k went out), otherwise the
        command would be applied a period late in some runs and not in others.
        """
        return all(fresh or self.count_publishers(topic) == 0
                   for fresh, topic in zip(self.cmd_fresh, topics.ACTUATOR_TOPICS))

    def _depth_in(self) -> bool:
        """Lockstep: the depth of the newest queued IMU's period is in. The sensors node
        publishes depth and IMU on every truth message, depth first, but by two writers, and
        the middleware does not order messages across writers: IMU k can arrive before depth k
        (seen once in about 2500 periods). Without this wait depth k would be applied with
        IMU k in some runs and with IMU k + 1 in others."""
        imu = [e[0] for e in self.queue if e[1] == IMU]
        # a depth lost at start-up (its writer matched this reader late) is not waited for
        # forever: the wall timer _retrigger re-runs the guard, which gives up after command_wait_s
        return (not imu or self.depth_stamp >= max(imu)
                or self.count_publishers(topics.SENSOR_DEPTH) == 0)

    def _retrigger(self) -> None:
        """Lockstep, wall clock: re-run a deferred guard so its command_wait_s fallback fires
        even when no further message arrives (nothing else would before the simulator's own
        lockstep timeout)."""
        if self.deferred_since is not None:
            self.guard.trigger()

    def _on_guard(self) -> None:
        if not self._commands_complete() or not self._depth_in():
            now = time.monotonic()
            if self.deferred_since is None:
                self.deferred_since = now
            if now - self.deferred_since < self.command_wait_s:
                return        # re-triggered by the missing command (or the next IMU)
            self.counts["command_waits_expired"] += 1
            self.get_logger().warning("lockstep: a controller's command or the period's depth did "
                                      "not arrive; estimating without it", throttle_duration_sec=5.0)
        self.deferred_since = None
        # this period's GPS fix / DVL sample waits for the next batch (core.batch: the race it avoids)
        queued, self.queue = lockstep_batch(self.queue)
        for _, _, _, handler, msg in queued:
            handler(msg)

    def _realtime(self, order: int, handler, msg) -> None:
        """Real time: gate the stamp; depth/DVL/GPS must be on the estimate's time base and are
        held while stamped after it (and the IMU is fresh); an IMU applies the held messages not
        newer than itself, sorted by (stamp, gps < dvl < depth), then itself, and publishes."""
        if order != IMU and self.state is not None:
            t = self._stamp(msg)
            if abs(t - self.state.t) > self.base_window_s:      # checked first: the topic's gate
                self._reject(SENSOR_NAMES[order], "off_base", t, self.prev_now)   # keeps its base
                return
        t = self._gate(order, msg)
        if t is None:
            return
        self.n_in += 1
        if order != IMU:
            if self.state is not None:
                t_imu = self.gates["imu"].last
                if (t > self.state.t and t_imu is not None
                        and t - t_imu <= self.cfg.faults.imu_timeout_s and len(self.pending) < 500):
                    self.pending.append((t, order, self.n_in, handler, msg))
                    return
                self._flush(t)
            handler(msg)
            return
        self._flush(t)
        handler(msg)
        if self.state is not None and self.state.t > self.last_nav_t:
            self._publish(self.state, self.state.t)

    def _flush(self, t: float) -> None:
        """Apply the held depth/DVL/GPS messages stamped at or before t (s), in stamp order."""
        if not self.pending:
            return
        due = sorted((e for e in self.pending if e[0] <= t), key=lambda e: e[:3])
        self.pending = [e for e in self.pending if e[0] > t]
        for _, _, _, handler, msg in due:
            handler(msg)

    def _publish(self, s, t: float) -> None:
        mode = self.est.mode(s)
        if mode != self.mode:
            self.get_logger().info(f"navigation mode: {mode}")
            self.mode = mode
        eta, nu, pose, twist = self.est.output(s)
        try:
            msg = conv.odometry_cdr_from_eta_nu(eta, nu, t, pose, twist)   # serialised: no message object
        except LauvValueError as e:
            self._bad("nav output", e)
            return
        self.pub.publish(msg)
        self.counts["nav"] += 1
        self.last_nav_t = t
        self.cmd_fresh = [False, False, False]

    def stamp_rejections(self) -> dict:
        """{sensor: {reason: count}} of the rejected stamps, non-zero entries only."""
        return {n: {r: c for r, c in d.items() if c} for n, d in self.stamp_rejected.items()
                if any(d.values())}

    def save_placements(self) -> None:
        """Store this run's new pole placements for the next run (smo.save_placements)."""
        if self.placement_cache is not None:
            smo.save_placements(self.placement_cache)

    def _diagnostics(self, w) -> None:
        """/diagnostics (docs/diagnostics.md): IMU and nav rates, navigation mode, innovation
        health (RMS heading innovation / configured AHRS heading noise), GPS fixes, resets,
        rejections per topic and reason, lockstep waits and time-base events."""
        p, c = w.params, self.counts
        w.rate(topics.SENSOR_IMU, c["imu"], p.expected_rate_hz)
        w.rate(topics.NAV_ODOMETRY, c["nav"], p.expected_rate_hz)
        w.value("navigation mode", self.mode or "none")
        if self.state is None:
            w.level(diag.ERROR, "no estimate (no valid IMU sample yet)")
        rms = self.innovation.take()
        if rms is not None:
            w.value("heading innovation RMS (deg)", math.degrees(rms))
            w.ratio("heading innovation RMS / heading noise", rms / self.cfg.heading_noise_rad,
                    p.innovation_warn_ratio, p.innovation_error_ratio)
        nav = self.state.nav if self.state is not None else None
        w.value("gps fixes accepted", nav.fixes_accepted if nav is not None else 0)
        w.events("gps position resets", c["gps_resets"])
        w.rejections(self.rejections.counts)
        w.events("lockstep command waits expired", c["command_waits_expired"])
        w.events("time base resets", c["stamp_resets"])
        w.events("stamps off the node clock", c["clock_offset"])

    def summary(self) -> str:
        d = dict(self.dropped_before)
        for k, n in (self.state.health.dropped.items() if self.state is not None else ()):
            d[k] = d.get(k, 0) + n
        rej = self.rejected_fixes_before + (self.state.nav.fixes_rejected if self.state is not None else 0)
        return (f"observer: {self.counts['imu']} imu, {self.counts['nav']} nav published, "
                f"dropped {d}, bad messages {self.counts['bad_msg']}, gps rejected {rej}, "
                f"lockstep command waits expired {self.counts['command_waits_expired']}, "
                f"stamps rejected {self.stamp_rejections()}, time base resets {self.counts['stamp_resets']}, "
                f"stamps > {self.gates['imu'].params.clock_offset_warn_s:g} s from the node clock "
                f"{self.counts['clock_offset']}, gps position resets {self.counts['gps_resets']}; "
                f"rejected inputs: {self.rejections.summary()}")


def main(args=None) -> int:
    return run_node(ObserverNode, NODE_NAME, args,
                    finish=lambda node: (node.get_logger().info(node.summary()), node.save_placements()))


if __name__ == "__main__":
    sys.exit(main())
