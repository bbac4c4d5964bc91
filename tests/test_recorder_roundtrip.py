"""Recorder round trip: every topic of the design published with seeded random field values,
recorded by the `lauv_recorder` process, decoded by the independent `mcap-ros2-support`
decoder message for message with equal field values; the file is in rosbag2's ROS 2 profile."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest
import yaml

from lauv_bag_testutil import (assert_same_fields, fill_random, is_warm, recorded, topic_publishers,
                               wait_matched, warm_up)

pytestmark = pytest.mark.ros

N_PER_TOPIC = 20


def test_round_trip_every_topic(rclpy_context, processes, tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rclpy.duration import Duration
    from rclpy.node import Node

    from lauv_msgs_py.bag import BagReader, message_class
    from lauv_msgs_py.core.topics import TOPIC_TABLE
    from lauv_msgs_py.qos import qos_profile

    out = tmp_path / "run.mcap"
    info = tmp_path / "run_info.json"
    info.write_text('{"lauv_run": {"scenario": "rt", "law": "pid", "nav": "gps", "seed": 7}}')
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv",
                          "-p", f"output:={out}", "-p", f"metadata_file:={info}",
                          # no status of its own on /diagnostics during the test (its count is exact)
                          "-p", "diagnostics.period_s:=3600.0",
                          # a JSON string parameter must be YAML-quoted on the command line
                          "-p", """metadata_json:='{"lauv_extra": {"note": "quoted"}}'""")
    node = Node("rt_publisher", namespace="/lauv", context=rclpy_context)
    pubs = topic_publishers(node, TOPIC_TABLE, qos_profile)
    assert wait_matched(pubs), "recorder did not subscribe to every topic"
    rng = np.random.default_rng(1234)
    warm_up(pubs, out, rng)
    sent: dict[str, list] = {t: [] for t in pubs}
    for i in range(N_PER_TOPIC):
        for topic, (pub, cls) in pubs.items():
            msg = fill_random(cls(), rng, stamp_ns=1_000_000_000 * (i + 1) + 17 * i)
            pub.publish(msg)
            sent[topic].append(msg)
            if topic.startswith("setpoint/"):  # depth-1 history: one at a time
                assert pub.wait_for_all_acked(Duration(seconds=10))
        time.sleep(0.005)
    rec.send_signal(signal.SIGINT)
    assert rec.wait(20) == 0, processes.log(0)
    node.destroy_node()

    # the project's reader: complete, counts, metadata, times
    r = BagReader(out)
    assert r.complete and not r.truncated and r.profile == "ros2"
    full = {t: (t if t.startswith("/") else "/lauv/" + t) for t in pubs}
    for t, msgs in sent.items():
        assert len(recorded(r, t)) == len(msgs), t
    assert r.run_info() == {"scenario": "rt", "law": "pid", "nav": "gps", "seed": 7}
    assert r.metadata["lauv_extra"] == {"note": "quoted"}
    stats = r.recorder_info()
    assert stats["messages_dropped"] == 0
    assert stats["messages_written"] == r.count()
    assert r.statistics is not None and r.statistics.message_count == stats["messages_written"]
    odo = recorded(r, "truth/odometry")
    assert [m.publish_time_ns for m in odo] == [1_000_000_000 * (i + 1) + 17 * i for i in range(N_PER_TOPIC)]
    assert all(m.log_time_ns > 1_600_000_000 * 10**9 for m in odo)  # wall ROS clock (no sim time)

    # the independent decoder: same messages, same field values
    with open(out, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert reader.get_header().profile == "ros2"
        schemas = {s.name: s for s in summary.schemas.values()}
        got: dict[str, list] = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
            if is_warm(_as_bag_message(schema, channel, message)):
                continue
            got.setdefault(channel.topic, []).append(decoded)
    for t, msgs in sent.items():
        assert len(got[full[t]]) == len(msgs)
        for a, b in zip(msgs, got[full[t]]):
            assert_same_fields(a, b, t)
            assert type(a) is message_class(schemas_name(summary, full[t]))

    text = schemas["nav_msgs/msg/Odometry"].data.decode()
    for dep in ("std_msgs/msg/Header", "builtin_interfaces/msg/Time", "geometry_msgs/msg/PoseWithCovariance",
                "geometry_msgs/msg/Pose", "geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion",
                "geometry_msgs/msg/TwistWithCovariance", "geometry_msgs/msg/Twist", "geometry_msgs/msg/Vector3"):
        assert f"\n{'=' * 80}\nMSG: {dep}\n" in text, dep
    assert text.count("MSG: geometry_msgs/msg/Vector3") == 1
    assert "MSG: sensor_msgs/msg/NavSatStatus" in schemas["sensor_msgs/msg/NavSatFix"].data.decode()
    assert set(schemas) == {ty for _, ty, _ in TOPIC_TABLE}

    # offered_qos_profiles: rosbag2 YAML with integer enums, matching what was offered
    for ch in summary.channels.values():
        profiles = yaml.safe_load(ch.metadata["offered_qos_profiles"])
        # /diagnostics: this test's publisher and the recorder's own
        assert isinstance(profiles, list) and len(profiles) == (2 if ch.topic == "/diagnostics" else 1), ch.topic
        p = profiles[0]
        assert set(p) == {"history", "depth", "reliability", "durability", "deadline", "lifespan",
                          "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"}
        assert all(isinstance(p[k], int) for k in ("history", "depth", "reliability", "durability", "liveliness"))
        spec = next(s for t, _, s in TOPIC_TABLE if full[t] == ch.topic)
        assert p["reliability"] == (1 if spec.reliable else 2), ch.topic
        assert p["durability"] == (1 if spec.transient_local else 2), ch.topic
        assert p["deadline"] == {"sec": 9223372036, "nsec": 854775807}


def _as_bag_message(schema, channel, message):
    from lauv_msgs_py.bag import BagMessage

    return BagMessage(channel.topic, schema.name, message.log_time, message.publish_time, message.data)


def schemas_name(summary, topic):
    ch = next(c for c in summary.channels.values() if c.topic == topic)
    return summary.schemas[ch.schema_id].name


def test_bad_parameter_exits_2_naming_it(processes, tmp_path):
    p = processes.start("lauv_recorder", "--ros-args", "-p", f"output:={tmp_path / 'x.mcap'}",
                        "-p", "compression:=bogus")
    assert p.wait(30) == 2
    assert "compression" in processes.log(0)
