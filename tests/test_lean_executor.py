"""lauv_msgs_py.spin.LeanExecutor: the hot-path spin loop every LAUV node uses. It must deliver
what rclpy's SingleThreadedExecutor delivers - plain and message-info callbacks, raw
subscriptions, guard conditions, timers at their rate - and still serve what it leaves to the
polled full executor: parameter services."""
from __future__ import annotations

import time

import pytest

from conftest import wait_until

pytestmark = pytest.mark.ros


def _nodes(ctx):
    from rclpy.node import Node

    return Node("lean_pub", context=ctx), Node("lean_sub", context=ctx)


def test_delivers_messages_in_order_with_info_raw_and_guards(rclpy_context):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64

    from lauv_msgs_py.spin import LeanExecutor

    pub_node, sub_node = _nodes(rclpy_context)
    qos = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
    got_plain, got_info, got_raw, guard_hits = [], [], [], []
    sub_node.create_subscription(Float64, "lean/a", lambda m: got_plain.append(m.data), qos)
    sub_node.create_subscription(Float64, "lean/a", lambda m, info: got_info.append(
        (m.data, info["received_timestamp"])), qos)
    sub_node.create_subscription(Float64, "lean/a", lambda raw: got_raw.append(
        deserialize_message(raw, Float64).data), qos, raw=True)
    guard = sub_node.create_guard_condition(lambda: guard_hits.append(len(got_plain)))
    pub = pub_node.create_publisher(Float64, "lean/a", qos)
    lean = LeanExecutor(sub_node)
    pub_exec = SingleThreadedExecutor(context=rclpy_context)
    pub_exec.add_node(pub_node)

    def spin():
        lean.spin_once(0.02)
        pub_exec.spin_once(timeout_sec=0.0)

    assert wait_until(lambda: pub.get_subscription_count() == 3, 15.0, spin)
    for i in range(100):
        pub.publish(Float64(data=float(i)))
    assert wait_until(lambda: len(got_plain) == 100 and len(got_info) == 100 and len(got_raw) == 100,
                      10.0, spin)
    expected = [float(i) for i in range(100)]
    assert got_plain == expected and got_raw == expected
    assert [d for d, _ in got_info] == expected
    stamps = [t for _, t in got_info]
    assert all(b >= a for a, b in zip(stamps, stamps[1:])) and stamps[0] > 0
    guard.trigger()
    assert wait_until(lambda: guard_hits == [100], 5.0, spin)
    lean.spin_once(0.05)
    assert guard_hits == [100]          # a trigger runs the callback once
    pub_node.destroy_node()
    sub_node.destroy_node()


def test_serves_timers_and_parameter_services(rclpy_context):
    from rcl_interfaces.srv import SetParameters
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from lauv_msgs_py.spin import LeanExecutor

    client_node, node = _nodes(rclpy_context)
    node.declare_parameter("gain", 1.0)
    ticks = []
    node.create_timer(0.02, lambda: ticks.append(1))
    lean = LeanExecutor(node, service_period_s=0.05)
    cli_exec = SingleThreadedExecutor(context=rclpy_context)
    cli_exec.add_node(client_node)
    client = client_node.create_client(SetParameters, "/lean_sub/set_parameters")

    def spin():
        lean.spin_once(0.02)
        cli_exec.spin_once(timeout_sec=0.0)

    assert wait_until(client.service_is_ready, 15.0, spin)
    fut = client.call_async(SetParameters.Request(parameters=[Parameter("gain", value=2.5).to_parameter_msg()]))
    assert wait_until(fut.done, 10.0, spin)
    assert fut.result().results[0].successful
    assert node.get_parameter("gain").value == 2.5
    # the 50 Hz timer fires at its rate (it is on the lean wait set, not the 20 Hz service poll)
    t_end = time.monotonic() + 1.0
    n0 = len(ticks)
    while time.monotonic() < t_end:
        lean.spin_once(0.1)
    assert 40 <= len(ticks) - n0 <= 52
    client_node.destroy_node()
    node.destroy_node()


def test_signal_inside_take_message_is_raised_as_keyboard_interrupt(rclpy_context, monkeypatch):
    """pybind11 turns a KeyboardInterrupt raised while take_message builds the message into
    RuntimeError (seen in CI: the simulator exited 1 on SIGINT). After a recorded signal the
    executor raises it as KeyboardInterrupt; without one the RuntimeError is a real error."""
    from rclpy.node import Node

    from lauv_msgs_py import spin

    node = Node("lean_sig", context=rclpy_context)
    lean = spin.LeanExecutor(node)

    class Handle:
        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def take_message(self, msg_type, raw):
            raise RuntimeError("Unable to convert call argument '0' to Python object")

    class Sub:
        handle, msg_type, raw = Handle(), None, False

    monkeypatch.setattr(spin, "_SIGNALS", [])
    assert not spin.interrupted()
    with pytest.raises(RuntimeError, match="Unable to convert"):
        lean._take(Sub)
    monkeypatch.setattr(spin, "_SIGNALS", [2])
    with pytest.raises(KeyboardInterrupt):
        lean._take(Sub)
    node.destroy_node()


def test_one_wake_up_takes_at_most_max_batch_per_subscription(rclpy_context):
    """A backlog drains in rounds of max_batch, a due timer served in between."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    from lauv_msgs_py.spin import LeanExecutor

    pub_node, node = _nodes(rclpy_context)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    got = []
    node.create_subscription(Float64, "lean/batch", lambda m: got.append(m.data), qos)
    pub = pub_node.create_publisher(Float64, "lean/batch", qos)
    # (no service poll after the first: the polled full executor would take a message too)
    lean = LeanExecutor(node, max_batch=4, service_period_s=1e3)
    assert wait_until(lambda: pub.get_subscription_count() == 1, 15.0, lambda: lean.spin_once(0.02))
    lean.spin_once(0.0)              # the one service poll
    for i in range(20):
        pub.publish(Float64(data=float(i)))
    # all 20 are in the reader's queue once one has arrived and nothing new comes for a while
    assert wait_until(lambda: len(got) > 0, 10.0, lambda: lean.spin_once(0.05))
    assert len(got) <= 4
    sizes = [len(got)]
    while len(got) < 20:
        n = len(got)
        lean.spin_once(0.5)
        sizes.append(len(got) - n)
    assert got == [float(i) for i in range(20)]
    assert max(sizes) <= 4 and sum(sizes) == 20
    with pytest.raises(ValueError):
        LeanExecutor(node, max_batch=0)
    pub_node.destroy_node()
    node.destroy_node()


def test_spin_returns_once_a_signal_is_recorded(rclpy_context, monkeypatch):
    from rclpy.node import Node

    from lauv_msgs_py import spin

    node = Node("lean_stop", context=rclpy_context)
    lean = spin.LeanExecutor(node)
    monkeypatch.setattr(spin, "_SIGNALS", [])
    ticks = []
    node.create_timer(0.01, lambda: (ticks.append(1), len(ticks) == 5 and spin._record(2, None)))
    t0 = time.monotonic()
    lean.spin()                      # the fifth tick records a "signal"
    assert len(ticks) == 5 and spin.interrupted()
    assert time.monotonic() - t0 < 5.0
    node.destroy_node()


def test_match_reporter_is_silent_after_the_context_is_gone(ros_domain):
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    from lauv_msgs_py.matched import MatchReporter

    ctx = Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    from std_msgs.msg import Float64

    node = Node("lean_matched", context=ctx)
    node.create_publisher(Float64, "lean/x", 10)
    rep = MatchReporter(node)
    rclpy.shutdown(context=ctx)
    rep.check()                      # counting now fails inside rclpy: no exception, timer off
    assert rep.timer.is_canceled()
    node.destroy_node()
