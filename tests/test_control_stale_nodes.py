"""Controller nodes in real time (no lockstep) under estimate faults: a dropout (hold, then
neutral, the event counted, recovery), a frozen estimate (stamps stop advancing while messages
keep arriving), a +1 h stamp (rejected, counted), stamps on another clock (arrival-time
fallback), and the exit summary of a node process. Every command is checked against the
node's own clock at its receipt, so no assertion depends on the machine's speed."""
from __future__ import annotations

import re
import signal
import time

import pytest

from conftest import wait_until
from test_control_nodes import _odom, _Rig, _state

pytestmark = [pytest.mark.ros, pytest.mark.faults]

S = 1_000_000_000


def _timed(rig, topic):
    """(node-clock ns at receipt, value) of every command on ``topic``."""
    from std_msgs.msg import Float64
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    out = []
    rig.tester.create_subscription(Float64, topic, lambda m: out.append((rig.now_ns(), m.data)),
                                   qos_profile(topics.QOS_ACTUATOR))
    return out


def _start_speed(rig, x):
    from lauv_msgs_py.core import topics
    rig.publish(topics.SETPOINT_SPEED, 1.2)
    assert wait_until(lambda: rig.node.setpoint == 1.2, 10.0, rig.spin)
    rig.spin_for(0.4, x)
    assert wait_until(lambda: rig.cmds and rig.cmds[-1] > 900.0, 10.0, rig.spin)
    assert wait_until(lambda: rig.node.gate.last_stamp_ns == rig.last_sent_ns, 10.0, rig.spin)
    rig.spin_for(0.02)                                     # and the answer to it


def _check_outage(timed, last_stamp_ns, hold_s, timeout_s, neutral):
    """Commands received after the last fresh estimate: computed ones until hold_s of its age,
    then the last computed one held, then ``neutral`` after timeout_s; returns (held, holds,
    neutrals)."""
    before = [v for t, v in timed if t <= last_stamp_ns + hold_s * S]
    after = [(t, v) for t, v in timed if t > last_stamp_ns + hold_s * S]
    held = before[-1]
    holds = [v for t, v in after if v == held]
    neutrals = [(t, v) for t, v in after if v != held]
    assert [v for _, v in after] == holds + [v for _, v in neutrals]       # hold first, then neutral
    assert len(holds) >= 1 and len(neutrals) >= 1
    assert all(v == neutral and t > last_stamp_ns + timeout_s * S for t, v in neutrals)
    return held, len(holds), len(neutrals)


def test_dropout_holds_then_neutral_counts_one_event_and_recovers(rclpy_context):
    """Defaults: hold after 0.5 s without a fresh estimate, neutral (propeller 0) after 2 s."""
    from lauv_control.core.stale import Mode
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_speed_controller")
    timed = _timed(rig, topics.ACTUATOR_PROPELLER)
    try:
        assert (rig.node.policy.hold_s, rig.node.policy.timeout_s, rig.node.safe_rpm) == (0.5, 2.0, 0.0)
        x = _state(u=1.0)
        _start_speed(rig, x)
        assert rig.node.monitor.mode is Mode.NORMAL and rig.node.monitor.events == 0
        last = rig.node.gate.last_stamp_ns
        # the estimates stop
        assert wait_until(lambda: rig.node.monitor.mode is Mode.HOLD, 10.0, rig.spin)
        assert rig.node.monitor.events == 0 and rig.node.monitor.holds == 1
        assert wait_until(lambda: rig.node.monitor.mode is Mode.NEUTRAL and timed[-1][1] == 0.0,
                          15.0, rig.spin)
        rig.spin_for(0.2)
        held, n_hold, n_neutral = _check_outage(timed, last, 0.5, 2.0, 0.0)
        assert held > 900.0
        assert rig.node.monitor.events == 1 and rig.node.stale
        assert rig.node.ctrl.integral == 0.0                                # controller reset
        # recovery
        rig.spin_for(0.3, x)
        assert wait_until(lambda: rig.cmds[-1] > 900.0, 10.0, rig.spin)
        assert rig.node.monitor.mode is Mode.NORMAL and not rig.node.stale
        assert rig.node.monitor.events == 1 and rig.node.monitor.holds == 1
        assert "1 stale events" in rig.node.summary()
    finally:
        rig.close()


def test_frozen_estimate_is_stale(rclpy_context):
    """nav/odometry keeps arriving at 50 Hz but its stamp no longer advances: the repeated stamps
    are counted and not used, the estimate ages, hold then neutral; control resumes when the
    stamp advances again."""
    from lauv_control.core.stale import REPEATED, Mode
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_speed_controller",
               overrides=[("stale_hold_s", 0.5), ("stale_timeout_s", 1.2), ("stale_rpm", 250.0)])
    timed = _timed(rig, topics.ACTUATOR_PROPELLER)
    try:
        x = _state(u=1.0)
        _start_speed(rig, x)
        frozen = rig.node.gate.last_stamp_ns
        computed = []
        compute = rig.node.compute
        rig.node.compute = lambda x, dt: computed.append(dt) or compute(x, dt)
        deadline = time.monotonic() + 15.0
        while not (rig.node.monitor.mode is Mode.NEUTRAL and timed[-1][1] == 250.0) \
                and time.monotonic() < deadline:
            rig.spin_for(0.05, x, stamp=lambda: frozen)
        rig.spin_for(0.2, x, stamp=lambda: frozen)
        assert rig.node.gate.last_stamp_ns == frozen
        n_rep = rig.node.gate.rejected[REPEATED]
        assert n_rep >= 20                                 # ~70 over 1.4 s at 50 Hz
        held, n_hold, n_neutral = _check_outage(timed, frozen, 0.5, 1.2, 250.0)
        assert held > 900.0 and rig.node.monitor.events == 1
        assert computed == []                              # none computed from the frozen ones
        rig.spin_for(0.3, x)                               # stamps advance again
        assert wait_until(lambda: rig.cmds[-1] > 900.0, 10.0, rig.spin)
        assert rig.node.monitor.mode is Mode.NORMAL and rig.node.monitor.events == 1
        assert rig.node.gate.rejected[REPEATED] >= n_rep and computed[0] == 0.02   # first dt: one period
    finally:
        rig.close()


def test_future_stamp_rejected_and_counted(rclpy_context):
    """A +1 h stamped estimate is rejected (no command, counted) and does not stop the
    following estimates from being used."""
    from lauv_control.core.stale import FUTURE, Mode
    rig = _Rig(rclpy_context, "lauv_heading_controller",
               overrides=[("stale_hold_s", 2.0), ("stale_timeout_s", 4.0)])
    try:
        x = _state(heading=0.3)
        rig.spin_for(0.3, x)
        assert wait_until(lambda: rig.node.monitor.mode is Mode.NORMAL and rig.cmds, 10.0, rig.spin)
        assert wait_until(lambda: rig.node.gate.last_stamp_ns == rig.last_sent_ns, 10.0, rig.spin)
        n = rig.node.n_commands
        rig.spin_for(0.2)
        assert rig.node.n_commands == n                    # event-driven: no estimate, no command
        rig.odom.publish(_odom(x, rig.now_ns() + 3600 * S))
        assert wait_until(lambda: rig.node.gate.rejected[FUTURE] == 1, 10.0, rig.spin)
        rig.spin_for(0.1)
        assert rig.node.n_commands == n and rig.node.gate.last_stamp_ns < rig.now_ns()
        rig.odom.publish(_odom(x, rig.now_ns()))
        assert wait_until(lambda: rig.node.n_commands == n + 1, 10.0, rig.spin)
        assert rig.node.gate.rejected[FUTURE] == 1
        assert "1 future stamp" in rig.node.summary()
    finally:
        rig.close()


def test_stamps_on_another_clock_fall_back_to_arrival_time(rclpy_context):
    """Stamps from the monotonic clock (far behind the node's system clock): one warning, the
    estimates judged by arrival time and used; when they stop, hold then neutral by arrival."""
    from lauv_control.core.stale import Mode
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_speed_controller",
               overrides=[("stale_hold_s", 0.5), ("stale_timeout_s", 1.0)])
    try:
        x = _state(u=1.0)
        rig.publish(topics.SETPOINT_SPEED, 1.2)
        assert wait_until(lambda: rig.node.setpoint == 1.2, 10.0, rig.spin)
        rig.spin_for(0.4, x, stamp=time.monotonic_ns)
        assert wait_until(lambda: rig.cmds and rig.cmds[-1] > 900.0, 10.0, rig.spin)
        assert rig.node.gate.clock is False and rig.node.mismatch_warned
        assert rig.node.gate.by_arrival >= 5 and rig.node.monitor.mode is Mode.NORMAL
        assert wait_until(lambda: rig.node.monitor.mode is Mode.NEUTRAL, 10.0, rig.spin)
        assert rig.node.monitor.events == 1 and rig.node.monitor.holds == 1
    finally:
        rig.close()


def test_exit_summary_states_commands_stale_events_and_rejections(processes, rclpy_context):
    """A node process fed estimates, then none (one stale event), then a +1 h and a repeated
    stamp; SIGINT: the summary line gives the counts, in the form '<N> stale events'."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    p = processes.start("lauv_speed_controller", "--ros-args", "-p", "stale_hold_s:=0.5",
                        "-p", "stale_timeout_s:=1.0")
    node = Node("tester", context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    cmds = []
    node.create_subscription(Float64, topics.ACTUATOR_PROPELLER, lambda m: cmds.append(m.data),
                             qos_profile(topics.QOS_ACTUATOR))
    odom = node.create_publisher(Odometry, topics.NAV_ODOMETRY, qos_profile(topics.QOS_STREAM))
    spin = lambda: ex.spin_once(timeout_sec=0.02)  # noqa: E731
    now = lambda: node.get_clock().now().nanoseconds  # noqa: E731
    try:
        assert wait_until(lambda: odom.get_subscription_count() > 0 and len(cmds) > 0, 30.0, spin), \
            processes.log(0)[-500:]
        x = _state(u=1.0)
        end = time.monotonic() + 0.4
        while time.monotonic() < end:
            odom.publish(_odom(x, now()))
            wait_until(lambda: False, 0.02, spin)
        stamp = now()
        odom.publish(_odom(x, stamp))
        wait_until(lambda: False, 1.6, spin)               # > stale_timeout_s without estimates
        odom.publish(_odom(x, now() + 3600 * S))
        odom.publish(_odom(x, stamp))                      # repeated
        wait_until(lambda: False, 0.3, spin)
        p.send_signal(signal.SIGINT)
        assert p.wait(20) == 0
        log = processes.log(0)
        line = [ln for ln in log.splitlines() if "commands published" in ln]
        assert len(line) == 1, log[-800:]
        assert int(re.search(r"(\d+) stale events", line[0]).group(1)) == 1
        assert int(re.search(r"(\d+) commands published", line[0]).group(1)) >= 20
        assert "1 future stamp" in line[0] and "1 repeated or older stamp" in line[0]
        assert "stale (newest fresh estimate" in log                      # the event's warning
    finally:
        ex.shutdown()
        node.destroy_node()
