"""lauv_msgs_py.spin.LeanExecutor under a flood: another process publishes on one subscription
as fast as it can (faster than its callback can take), while the node also has a 50 Hz timer
and a second subscription fed at 20 Hz. Neither the timer nor the second subscription may
starve: over a 3 s window the timer keeps >= 80 % of its nominal ticks and the second
subscription gets >= 80 % of what was sent to it."""
from __future__ import annotations

import subprocess
import sys
import time

import pytest

from conftest import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.faults]

TIMER_HZ = 50.0
SLOW_HZ = 20.0
WINDOW_S = 3.0
CALLBACK_S = 100e-6     # cost of one flood callback (a node's callback does real work)

#: the flooder: ``flood/a`` in a tight loop, ``flood/b`` every 1/SLOW_HZ s; on stdin EOF (or
#: after ``max_s``) prints "<sent a> <sent b>" and exits
FLOODER = r"""
import sys, threading, time
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64
rate_b, max_s = float(sys.argv[1]), float(sys.argv[2])
rclpy.init()
node = rclpy.create_node("flooder")
pa = node.create_publisher(Float64, "flood/a", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
pb = node.create_publisher(Float64, "flood/b", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
done = threading.Event()
threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
na = nb = 0
t_end = time.monotonic() + max_s
next_b = time.monotonic()
msg = Float64()
while not done.is_set() and time.monotonic() < t_end:
    now = time.monotonic()
    if now >= next_b:
        pb.publish(Float64(data=float(nb)))
        nb += 1
        next_b += 1.0 / rate_b
    if pa.get_subscription_count() and pb.get_subscription_count():
        for _ in range(50):
            msg.data = float(na)
            pa.publish(msg)
            na += 1
print(na, nb, flush=True)
node.destroy_node()
rclpy.try_shutdown()
"""


def _busy(seconds: float) -> None:
    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end:
        pass


def test_flood_on_one_subscription_starves_neither_timers_nor_other_subscriptions(rclpy_context, ros_env):
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    from lauv_msgs_py.spin import LeanExecutor

    node = Node("flood_sub", context=rclpy_context)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    ticks, got_a, got_b = [], [], []

    def on_a(m):
        got_a.append(m.data)
        _busy(CALLBACK_S)

    # a deep queue: the backlog behind the flood never drains
    sub_a = node.create_subscription(Float64, "flood/a", on_a, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    sub_b = node.create_subscription(Float64, "flood/b", lambda m: got_b.append(m.data), qos)
    node.create_timer(1.0 / TIMER_HZ, lambda: ticks.append(time.monotonic()))
    lean = LeanExecutor(node)
    flooder = subprocess.Popen([sys.executable, "-c", FLOODER, str(SLOW_HZ), "60"], env=ros_env,
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        spin = lambda: lean.spin_once(0.05)  # noqa: E731
        assert wait_until(lambda: sub_a.get_publisher_count() and sub_b.get_publisher_count(), 20.0, spin)
        assert wait_until(lambda: len(got_a) > 1000 and len(got_b) > 2, 20.0, spin), (len(got_a), len(got_b))
        n_tick, n_a, n_b = len(ticks), len(got_a), len(got_b)
        t_end = time.monotonic() + WINDOW_S
        while time.monotonic() < t_end:
            lean.spin_once(0.1)
        ticks_w, a_w, b_w = len(ticks) - n_tick, len(got_a) - n_a, len(got_b) - n_b
        sent_a, _sent_b = map(int, flooder.communicate("", timeout=20.0)[0].split())
    finally:
        if flooder.poll() is None:
            flooder.kill()
            flooder.wait()
        node.destroy_node()
    print(f"flood window {WINDOW_S} s: timer {ticks_w} ticks (nominal {TIMER_HZ * WINDOW_S:.0f}), "
          f"flood/a {a_w} taken ({len(got_a)} of {sent_a} sent in all), flood/b {b_w} "
          f"(nominal {SLOW_HZ * WINDOW_S:.0f}); longest timer gap "
          f"{1e3 * max(b - a for a, b in zip(ticks[n_tick:], ticks[n_tick + 1:])):.0f} ms")
    # it was a flood: the writer published faster than the callback could take
    assert sent_a > 2 * len(got_a), (sent_a, len(got_a))
    assert a_w > 0.1 * WINDOW_S / CALLBACK_S          # and the flooded subscription is still served
    assert ticks_w >= 0.8 * TIMER_HZ * WINDOW_S, ticks_w
    assert b_w >= 0.8 * SLOW_HZ * WINDOW_S, b_w
