"""SIGKILL the recorder mid-run: the file is still readable (completed chunks recovered) and
holds >= 95 % of what was published before the kill, missing only the last fraction of a second;
`lauv recover` rewrites it into a complete file that mcap's standard (seeking) reader opens with
exactly the messages of the partial reader, the run's metadata and the recorder's start record."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from lauv_bag_testutil import (check_mcap_summary, fill_random, recorded, topic_publishers,
                               wait_matched, warm_up)

pytestmark = pytest.mark.ros

RATE_HZ = 50.0
DURATION_S = 6.0


def test_sigkill_keeps_95_percent(rclpy_context, processes, tmp_path):
    from rclpy.node import Node

    from lauv_msgs_py.bag import RECORDER_RECORD, RECOVER_RECORD, BagReader
    from lauv_msgs_py.core import topics as T
    from lauv_msgs_py.qos import qos_profile

    table = [row for row in T.TOPIC_TABLE if row[0] in (
        T.TRUTH_ODOMETRY, T.NAV_ODOMETRY, T.SENSOR_IMU, T.SENSOR_DEPTH,
        T.ACTUATOR_RUDDER, T.ACTUATOR_ELEVATOR, T.ACTUATOR_PROPELLER)]
    out = tmp_path / "killed.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}",
                          "-p", "metadata_json:='{\"lauv_run\": {\"scenario\": \"kill\", \"seed\": 7}}'")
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
    lost = {t: sent[t] - got[t] for t in pubs}
    print(f"kill test: lost at the kill per topic {lost} (1 message = {1e3 / RATE_HZ:.0f} ms)")

    # lauv recover -> a complete file the standard reader opens, same messages as the partial read
    import subprocess
    import sys
    from pathlib import Path

    from mcap.reader import make_reader

    fixed = tmp_path / "recovered.mcap"
    p = subprocess.run([str(Path(sys.executable).parent / "lauv"), "recover", str(out), str(fixed)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    with open(fixed, "rb") as f:
        reader = make_reader(f)
        std = [(c.topic, m.log_time, m.data) for _, c, m in reader.iter_messages(log_time_order=False)]
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    assert std == [(m.topic, m.log_time_ns, m.data) for m in r.messages]
    assert check_mcap_summary(fixed) == {t: i.message_count for t, i in r.topics.items() if i.message_count}
    assert meta["lauv_run"]["scenario"] == "kill"
    assert int(meta[RECORDER_RECORD]["wall_start_ns"]) > 1.7e18        # dated, although cut
    assert meta[RECORDER_RECORD]["software_version"].startswith("0.")
    assert meta[RECOVER_RECORD]["source_complete"] == "false"
