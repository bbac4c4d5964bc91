"""Controller nodes (lauv_control.nodes): parameters = `lauv config dump`, law switching, bad start
parameters, setpoint validation, stale estimate, lockstep, and the ros-tier closed loop with
the simulator (truth fed back by remap) following a heading setpoint from another process."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from conftest import assert_declared_equal_dump, wait_until

pytestmark = pytest.mark.ros

NODES = {
    "lauv_heading_controller": ("lauv_control.nodes.heading", "HeadingNode"),
    "lauv_pitch_controller": ("lauv_control.nodes.pitch", "PitchNode"),
    "lauv_speed_controller": ("lauv_control.nodes.speed", "SpeedNode"),
}


def _node_class(name):
    import importlib
    mod, cls = NODES[name]
    return getattr(importlib.import_module(mod), cls)


def _odom(x, stamp_s):
    from lauv_msgs_py import converters as conv
    stamp = conv.ns_to_stamp(stamp_s) if isinstance(stamp_s, int) else conv.sec_to_stamp(stamp_s)
    return conv.odometry_from_eta_nu(x[:6], x[6:], stamp)


def _state(depth=2.0, heading=0.0, u=1.2):
    x = np.zeros(12)
    x[2], x[5], x[6] = depth, heading, u
    return x


@pytest.mark.parametrize("name", list(NODES))
def test_declared_parameters_equal_config_dump(rclpy_context, name):
    node = _node_class(name)(context=rclpy_context)
    try:
        assert_declared_equal_dump(node, name)
    finally:
        node.destroy_node()


def test_law_switch_at_run_time_and_refusal(rclpy_context):
    from rclpy.parameter import Parameter
    node = _node_class("lauv_heading_controller")(context=rclpy_context)
    try:
        assert node.ctrl.law_name == "smc"
        from lauv_control.core.laws import law_names
        for law in [n for n in law_names() if n != "smc"] + ["smc"]:   # ends on the default
            r = node.set_parameters([Parameter("law", value=law)])[0]
            assert r.successful and node.ctrl.law_name == law
        r = node.set_parameters([Parameter("law", value="lqr")])[0]
        assert not r.successful and "law" in r.reason and "smc|mss|dsc|pid" in r.reason
        assert node.ctrl.law_name == "smc"
        r = node.set_parameters([Parameter("smc.k", value=-1.0)])[0]
        assert not r.successful and "smc.k" in r.reason
        r = node.set_parameters([Parameter("smc.k", value=0.6)])[0]
        assert r.successful and node.ctrl.gains.smc.k == 0.6
    finally:
        node.destroy_node()


def test_stale_parameters_validated_at_run_time(rclpy_context):
    from rclpy.parameter import Parameter
    node = _node_class("lauv_speed_controller")(context=rclpy_context)
    try:
        r = node.set_parameters([Parameter("stale_hold_s", value=3.0)])[0]     # not < 2.0
        assert not r.successful and "stale_hold_s" in r.reason
        r = node.set_parameters([Parameter("stale_rpm", value=-5.0)])[0]
        assert not r.successful and "stale_rpm" in r.reason
        assert node.policy.hold_s == 0.5 and node.safe_rpm == 0.0
        r = node.set_parameters([Parameter("stale_timeout_s", value=5.0), Parameter("stale_hold_s", value=3.0),
                                 Parameter("stale_rpm", value=200.0)])[0]
        assert r.successful
        assert node.gate.policy.hold_s == node.monitor.policy.timeout_s - 2.0 == 3.0
        assert node.neutral() == 200.0
    finally:
        node.destroy_node()


@pytest.mark.parametrize("exe,arg,key", [
    ("lauv_heading_controller", "law:=lqr", "law"),
    ("lauv_pitch_controller", "depth.lookahead_m:=-2.0", "depth.lookahead_m"),
    ("lauv_speed_controller", "speed.i_max_rpm:=0.0", "speed.i_max_rpm"),
    ("lauv_speed_controller", "stale_hold_s:=3.0", "stale_hold_s"),        # not < stale_timeout_s
    ("lauv_heading_controller", "stale_timeout_s:=-1.0", "stale_timeout_s"),
    ("lauv_speed_controller", "stale_rpm:=5000.0", "stale_rpm"),            # > rpm_max
    ("lauv_pitch_controller", "stamp_future_tol_s:=1", "stamp_future_tol_s"),  # int for a double
])
def test_bad_start_parameter_exits_2(processes, exe, arg, key):
    p = processes.start(exe, "--ros-args", "-r", "__ns:=/lauv", "-p", arg)
    assert p.wait(30) == 2
    assert key in processes.log(0)


class _Rig:
    """A controller node plus a test node in one executor (private context)."""

    def __init__(self, ctx, name, overrides=()):
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Float64
        from lauv_msgs_py.core import topics
        from lauv_msgs_py.qos import qos_profile

        self.node = _node_class(name)(context=ctx, parameter_overrides=[
            Parameter(k, value=v) for k, v in overrides])
        self.tester = Node("tester", context=ctx)
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.ex.add_node(self.tester)
        self.cmds = []
        out = {"lauv_heading_controller": topics.ACTUATOR_RUDDER,
               "lauv_pitch_controller": topics.ACTUATOR_ELEVATOR,
               "lauv_speed_controller": topics.ACTUATOR_PROPELLER}[name]
        self.tester.create_subscription(Float64, out, lambda m: self.cmds.append(m.data),
                                        qos_profile(topics.QOS_ACTUATOR))
        self.odom = self.tester.create_publisher(Odometry, topics.NAV_ODOMETRY,
                                                 qos_profile(topics.QOS_STREAM))
        self.sp = {t: self.tester.create_publisher(Float64, t, qos_profile(topics.QOS_SETPOINT))
                   for t in topics.SETPOINT_TOPICS}
        assert wait_until(lambda: self.odom.get_subscription_count() > 0
                          and self.node.pub.get_subscription_count() > 0
                          and sum(p.get_subscription_count() for p in self.sp.values()) > 0,
                          15.0, self.spin)

    def spin(self, t=0.01):
        self.ex.spin_once(timeout_sec=t)

    def now_ns(self) -> int:
        """The controller node's clock (ns): estimates stamped with it are fresh."""
        return self.node.get_clock().now().nanoseconds

    def spin_for(self, seconds, odom_x=None, rate=50.0, stamp=None):
        """Spin; with ``odom_x`` publish it at ``rate`` stamped ``stamp()`` (ns, default now)."""
        end = time.monotonic() + seconds
        nxt = time.monotonic()
        while time.monotonic() < end:
            if odom_x is not None and time.monotonic() >= nxt:
                self.last_sent_ns = self.now_ns() if stamp is None else stamp()
                self.odom.publish(_odom(odom_x, self.last_sent_ns))
                nxt += 1.0 / rate
            self.spin(0.005)

    def publish(self, topic, value):
        from std_msgs.msg import Float64
        self.sp[topic].publish(Float64(data=float(value)))

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.tester.destroy_node()


def test_pitch_setpoints_validated_and_stale_estimate(rclpy_context):
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_pitch_controller",
               overrides=[("stale_hold_s", 0.5), ("stale_timeout_s", 1.0)])
    try:
        x = _state(depth=2.0)
        rig.spin_for(0.3, x)
        assert rig.cmds and all(c == 0.0 for c in rig.cmds)        # no setpoint yet: neutral
        rig.publish(topics.SETPOINT_DEPTH, 10.0)
        rig.spin_for(0.5, x)
        assert rig.node.mode == "depth" and rig.node.setpoint == 10.0
        assert rig.cmds[-1] > 0.0                                    # deeper: nose down (+elevator)
        for bad in (float("nan"), float("inf"), -1.0, 150.0):
            rig.publish(topics.SETPOINT_DEPTH, bad)
            rig.spin_for(0.1, x)
            assert rig.node.setpoint == 10.0 and rig.node.mode == "depth"
        rig.publish(topics.SETPOINT_PITCH, math.radians(30.0))         # beyond 15 deg
        rig.spin_for(0.1, x)
        assert rig.node.mode == "depth"
        rig.publish(topics.SETPOINT_PITCH, math.radians(5.0))
        rig.spin_for(5.0, x)                 # the pitch reference filter swings over to +5 deg
        # (from the depth mode's nose-down reference it crosses 0 only near 2 s; the state here
        # is static, so the SMC's disturbance estimate, which adapts outside the boundary layer
        # too, has wound up during the depth phase and unwinds for ~1 s more: 5 s has margin)
        assert rig.node.mode == "pitch" and rig.node.setpoint == pytest.approx(math.radians(5.0))
        assert rig.cmds[-1] < 0.0                                    # nose up: -elevator
        # stale: no odometry for > stale_timeout_s = 1 s -> neutral, then recovery
        rig.spin_for(1.5)
        assert rig.node.stale and rig.cmds[-1] == 0.0 and rig.node.monitor.events == 1
        n = len(rig.cmds)
        rig.spin_for(0.3)
        assert len(rig.cmds) > n and all(c == 0.0 for c in rig.cmds[n:])
        rig.spin_for(0.4, x)
        assert not rig.node.stale and rig.cmds[-1] < 0.0
    finally:
        rig.close()


def test_speed_and_heading_setpoints_and_stale(rclpy_context):
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_speed_controller",
               overrides=[("stale_hold_s", 0.5), ("stale_timeout_s", 1.0), ("stale_rpm", 300.0)])
    try:
        x = _state(u=1.0)
        rig.publish(topics.SETPOINT_SPEED, 1.2)
        rig.spin_for(0.4, x)
        assert rig.cmds[-1] > 900.0
        for bad in (float("nan"), -0.5, 9.0):
            rig.publish(topics.SETPOINT_SPEED, bad)
            rig.spin_for(0.1, x)
            assert rig.node.setpoint == 1.2
        rig.spin_for(1.5)
        assert rig.cmds[-1] == 300.0                                 # stale: propeller at stale_rpm
    finally:
        rig.close()


def test_heading_lockstep_one_command_per_odometry(rclpy_context):
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_heading_controller", overrides=[("lockstep", True)])
    try:
        rig.publish(topics.SETPOINT_HEADING, math.radians(-30.0))
        rig.spin_for(0.3)
        assert rig.cmds == []                                        # no timer in lockstep
        x = _state()
        for k in range(20):
            rig.odom.publish(_odom(x, 0.02 * k))
            assert wait_until(lambda: len(rig.cmds) == k + 1, 5.0, rig.spin)
        rig.spin_for(0.2)
        assert len(rig.cmds) == 20
        assert rig.cmds[-1] > 0.0                                    # turn to port: +rudder
        rig.publish(topics.SETPOINT_HEADING, float("nan"))
        rig.spin_for(0.1)
        assert rig.node.setpoint == pytest.approx(math.radians(-30.0))
    finally:
        rig.close()


def test_lockstep_period_waits_for_the_previous_propeller_command(rclpy_context):
    """Lockstep: nav k is computed only once propeller command k-1 is in (another writer, so it
    can arrive after nav k), or after the 2 s fallback (counted); the run then does not depend
    on that race."""
    from std_msgs.msg import Float64
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile
    rig = _Rig(rclpy_context, "lauv_heading_controller", overrides=[("lockstep", True)])
    node = rig.node
    prop = rig.tester.create_publisher(Float64, topics.ACTUATOR_PROPELLER, qos_profile(topics.QOS_ACTUATOR))
    try:
        assert wait_until(lambda: prop.get_subscription_count() > 0
                          and node.count_publishers(topics.ACTUATOR_PROPELLER) > 0, 15.0, rig.spin)
        x = _state()
        rig.odom.publish(_odom(x, 0.0))                              # period 0: no command before it
        assert wait_until(lambda: len(rig.cmds) == 1, 10.0, rig.spin)
        rig.odom.publish(_odom(x, 0.02))                             # period 1 before propeller 0
        assert wait_until(lambda: node.n_input_waits == 1, 10.0, rig.spin)
        rig.spin_for(0.3)
        assert len(rig.cmds) == 1 and node.n_input_waits_expired == 0
        prop.publish(Float64(data=1000.0))                           # propeller command 0
        assert wait_until(lambda: len(rig.cmds) == 2, 10.0, rig.spin)
        assert node.surge.rpm == 1000.0                              # period 1 used command 0
        rig.odom.publish(_odom(x, 0.04))                             # propeller 1 never comes
        assert wait_until(lambda: len(rig.cmds) == 3, 15.0, rig.spin)
        assert node.n_input_waits == 2 and node.n_input_waits_expired == 1
        assert "lockstep input waits 2 (1 expired)" in node.summary()
    finally:
        rig.close()


def test_heading_real_time_one_command_per_estimate_on_arrival(rclpy_context):
    """Without lockstep: each fresh nav/odometry is answered by one command computed in its
    callback, with dt = the stamp difference (the first: one period); the watchdog publishes
    nothing while the estimate is fresh."""
    from lauv_msgs_py.core import topics
    rig = _Rig(rclpy_context, "lauv_heading_controller",
               overrides=[("stale_hold_s", 2.0), ("stale_timeout_s", 4.0)])
    node = rig.node
    calls = []
    compute = node.compute
    node.compute = lambda x, dt: calls.append((dt, node.n_commands)) or compute(x, dt)
    try:
        rig.publish(topics.SETPOINT_HEADING, math.radians(-30.0))
        assert wait_until(lambda: node.setpoint is not None, 10.0, rig.spin)
        x = _state()
        base = rig.now_ns() - 900_000_000                          # 0.9 s ago, 30 ms apart
        for k in range(20):
            rig.odom.publish(_odom(x, base + k * 30_000_000))
            assert wait_until(lambda: len(calls) == k + 1, 10.0, rig.spin)
        rig.spin_for(0.3)
        assert len(calls) == 20
        assert [dt for dt, _ in calls] == pytest.approx([0.02] + [0.03] * 19, abs=1e-6)
        n0 = calls[0][1]
        assert [n for _, n in calls] == list(range(n0, n0 + 20))  # nothing published in between
        assert node.n_commands == n0 + 20 and not node.stale
        assert rig.cmds[-1] > 0.0                                    # turn to port: +rudder
    finally:
        rig.close()


def test_closed_loop_with_simulator_follows_heading_setpoint(processes, rclpy_context):
    """Simulator + three controllers as processes, truth fed back by remap; the heading
    setpoint comes from this (test) process."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64
    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    ns = ["--ros-args", "-r", "__ns:=/lauv"]
    processes.start("lauv_simulator", *ns, "-p", "start_at_surface:=false", "-p", "initial_depth_m:=3.0",
                    "-p", "initial_surge_mps:=1.2", "-p", "speed_factor:=2.0")
    for exe in NODES:
        processes.start(exe, *ns, "-p", "use_sim_time:=true", "-r", "nav/odometry:=truth/odometry")
    node = Node("tester", namespace="/lauv", context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    truth = []
    node.create_subscription(Odometry, topics.TRUTH_ODOMETRY,
                             lambda m: truth.append((conv.stamp_to_sec(m.header.stamp),
                                                     conv.eta_nu_from_odometry(m)[0])),
                             qos_profile(topics.QOS_STREAM))
    pubs = {t: node.create_publisher(Float64, t, qos_profile(topics.QOS_SETPOINT))
            for t in (topics.SETPOINT_HEADING, topics.SETPOINT_DEPTH, topics.SETPOINT_SPEED)}
    rudder = []
    node.create_subscription(Float64, topics.ACTUATOR_RUDDER, lambda m: rudder.append(m.data),
                             qos_profile(topics.QOS_ACTUATOR))
    spin = lambda: ex.spin_once(timeout_sec=0.05)  # noqa: E731
    try:
        assert wait_until(lambda: all(p.get_subscription_count() > 0 for p in pubs.values())
                          and len(truth) > 0 and len(rudder) > 0, 30.0, spin), \
            "graph did not come up: " + " | ".join(processes.log(i)[-300:] for i in range(4))
        target = math.radians(60.0)
        pubs[topics.SETPOINT_SPEED].publish(Float64(data=1.2))
        pubs[topics.SETPOINT_DEPTH].publish(Float64(data=3.0))
        pubs[topics.SETPOINT_HEADING].publish(Float64(data=target))
        t0 = truth[-1][0]

        def settled():
            if not truth or truth[-1][0] - t0 < 12.0:
                return False
            recent = [e for t, e in truth if t > truth[-1][0] - 3.0]
            return all(abs(math.remainder(e[5] - target, 2 * math.pi)) < math.radians(2.0) for e in recent)
        assert wait_until(settled, 90.0, spin), (
            f"heading {math.degrees(truth[-1][1][5]):.1f} deg at t = {truth[-1][0]:.1f} s")
        last = truth[-1][1]
        assert abs(last[2] - 3.0) < 0.5                              # depth held
        overshoot = max(math.remainder(e[5] - target, 2 * math.pi) for t, e in truth if t > t0)
        assert overshoot <= 0.05 * math.radians(60.0)               # <= 5 % past the target
    finally:
        ex.shutdown()
        node.destroy_node()
