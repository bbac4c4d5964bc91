"""SIGKILL the recorder mid-run: the file is still readable (completed chunks recovered) and
holds >= 95 % of what was published before the kill, missing only the last fraction of a second."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from lauv_bag_testutil import fill_random, recorded, topic_publishers, wait_matched, warm_up

pytestmark = pytest.mark.ros

RATE_HZ = 50.0
DURATION_S = 6.0


def test_sigkill_keeps_95_percent(rclpy_context, processes, tmp_path):
    from rclpy.node import Node

    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core import topics as T
    from lauv_msgs_py.qos import qos_profile

    table = [row for row in T.TOPIC_TABLE if row[0] in (
        T.TRUTH_ODOMETRY, T.NAV_ODOMETRY, T.SENSOR_IMU, T.SENSOR_DEPTH,
        T.ACTUATOR_RUDDER, T.ACTUATOR_ELEVATOR, T.ACTUATOR_PROPELLER)]
    out = tmp_path / "killed.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}")
    node = Node("kill_publisher", namespace="/lauv", context=rclpy_context)
    pubs = topic_publishers(node, table, qos_profile)
    assert wait_matched(pubs)
    rng = np.random.default_rng(7)
    warm_up(pubs, out, rng)
    sent = {t: 0 for t in pubs}
    values = {t: [] for t in pubs}  # Float64 data (no header) to check order
    t0 = time.monotonic()
    k = 0
    while True:
        target = t0 + k / RATE_HZ
        if target > t0 + DURATION_S:
            break
        time.sleep(max(0.0, target - time.monotonic()))
        for t, (pub, cls) in pubs.items():
            msg = fill_random(cls(), rng, stamp_ns=(k + 1) * 20_000_000)
            pub.publish(msg)
            sent[t] += 1
            if hasattr(msg, "data"):
                values[t].append(msg.data)
        k += 1
    rec.send_signal(signal.SIGKILL)   # mid-run: right after the last publish
    rec.wait(10)
    node.destroy_node()

    r = BagReader(out)
    assert not r.complete and r.truncated          # no summary: it was killed
    total_sent = sum(sent.values())
    recs = {t: recorded(r, t) for t in pubs}
    got = {t: len(v) for t, v in recs.items()}
    ratio = sum(got.values()) / total_sent
    print(f"kill test: recovered {sum(got.values())} of {total_sent} = {100 * ratio:.2f} %")
    assert ratio >= 0.95, (got, sent)
    # what is missing is the tail: per topic the recovered stamps are 1..n without holes
    from std_msgs.msg import Float64

    from lauv_msgs_py.bag import deserialize

    for t in pubs:
        if values[t]:
            data = [deserialize(m.data, Float64).data for m in recs[t]]
            assert data == values[t][:len(data)], t
        else:
            stamps = [m.publish_time_ns for m in recs[t]]
            assert stamps == [(i + 1) * 20_000_000 for i in range(len(stamps))], t
        assert got[t] >= sent[t] - int(0.5 * RATE_HZ), t   # at most the last 0.5 s lost
