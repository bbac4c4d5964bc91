"""Load: every topic of the design at 5x its nominal rate (truth/nav/imu/depth 50 Hz, dvl 5 Hz,
gps 1 Hz, actuators 50 Hz each, setpoints rare, /clock 50 Hz) for 30 s: zero messages lost
(publisher counts vs. the file), and the recorder reports no drop. The only long test."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from lauv_bag_testutil import fill_random, recorded, topic_publishers, wait_matched, warm_up

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FACTOR = 5.0
DURATION_S = 30.0
NOMINAL_HZ = {"truth/odometry": 50, "nav/odometry": 50, "sensors/imu": 50, "sensors/depth": 50,
              "sensors/dvl": 5, "sensors/gps": 1, "actuators/rudder": 50, "actuators/elevator": 50,
              "actuators/propeller": 50, "/clock": 50, "setpoint/heading": 0.2,
              "setpoint/depth": 0.2, "setpoint/pitch": 0.1, "setpoint/speed": 0.1,
              "control/heading/state": 50, "control/pitch/state": 50, "control/speed/state": 50,
              "/diagnostics": 7}   # one status per node per second


def test_five_times_nominal_rates_zero_loss(rclpy_context, processes, tmp_path):
    from rclpy.node import Node

    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core.topics import TOPIC_TABLE
    from lauv_msgs_py.qos import qos_profile

    out = tmp_path / "load.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}",
                          "-p", "diagnostics.period_s:=3600.0")   # no status of its own: exact counts
    node = Node("load_publisher", namespace="/lauv", context=rclpy_context)
    pubs = topic_publishers(node, TOPIC_TABLE, qos_profile)
    assert wait_matched(pubs)
    rng = np.random.default_rng(5)
    warm_up(pubs, out, rng)
    # pre-built messages (random content) so the publisher keeps the pace on 2 cores
    pool = {t: [fill_random(cls(), rng, stamp_ns=1000 + i) for i in range(8)] for t, (_, cls) in pubs.items()}
    base_hz = FACTOR * 50.0
    periods = {t: max(1, int(round(base_hz / (FACTOR * hz)))) for t, hz in NOMINAL_HZ.items()}
    sent = {t: 0 for t in pubs}
    late = 0
    t0 = time.monotonic()
    n_ticks = int(DURATION_S * base_hz)
    for k in range(n_ticks):
        target = t0 + k / base_hz
        dt = target - time.monotonic()
        if dt > 0:
            time.sleep(dt)
        elif dt < -0.05:
            late += 1
        for t, (pub, _) in pubs.items():
            if k % periods[t] == 0:
                pub.publish(pool[t][k % 8])
                sent[t] += 1
    wall = time.monotonic() - t0
    rec.send_signal(signal.SIGINT)      # clean stop: the recorder drains its queues
    assert rec.wait(60) == 0, processes.log(0)
    node.destroy_node()

    r = BagReader(out)
    assert r.complete
    got = {t: len(recorded(r, t)) for t in pubs}
    total = sum(sent.values())
    rate = total / wall
    print(f"load test: published {total} messages in {wall:.1f} s ({rate:.0f} msg/s), "
          f"recorded {sum(got.values())}, ticks late > 50 ms: {late}")
    assert got == sent
    stats = r.recorder_info()
    assert stats["messages_dropped"] == 0
    assert rate > 0.8 * sum(FACTOR * hz for hz in NOMINAL_HZ.values())  # the load was really applied
