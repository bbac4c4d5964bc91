"""lauv_msgs_py.core.msgdef and lauv_msgs_py.bag without ROS: rosbag2-style schema text, QoS
YAML, header stamps, chunking by size and age, zstd, recovery of every cut of a file."""
from __future__ import annotations

import struct
import time

import numpy as np
import pytest

from lauv_msgs_py import bag
from lauv_msgs_py.core import msgdef

pytestmark = pytest.mark.unit


def cdr_float64(x: float) -> bytes:
    return b"\x00\x01\x00\x00" + struct.pack("<d", x)


def cdr_header_stamp(sec: int, nsec: int) -> bytes:
    # std_msgs/Header {stamp, frame_id ""} then nothing: enough for the stamp parser
    return b"\x00\x01\x00\x00" + struct.pack("<iII", sec, nsec, 1) + b"\x00"


def test_odometry_schema_is_rosbag2_ros2msg():
    text = msgdef.full_definition("nav_msgs/msg/Odometry")
    own = msgdef.msg_definition_path("nav_msgs/msg/Odometry").read_text()
    assert text.startswith(own)
    parts = text.split("\n" + "=" * 80 + "\n")
    names = [p.splitlines()[0] for p in parts[1:]]
    # depth first, each type once, the dependencies of one message in sorted order
    assert names == ["MSG: geometry_msgs/msg/PoseWithCovariance", "MSG: geometry_msgs/msg/Pose",
                     "MSG: geometry_msgs/msg/Point", "MSG: geometry_msgs/msg/Quaternion",
                     "MSG: geometry_msgs/msg/TwistWithCovariance", "MSG: geometry_msgs/msg/Twist",
                     "MSG: geometry_msgs/msg/Vector3", "MSG: std_msgs/msg/Header",
                     "MSG: builtin_interfaces/msg/Time"]
    for p in parts[1:]:
        name = p.splitlines()[0][len("MSG: "):]
        assert p[len("MSG: " + name) + 1:] == msgdef.msg_definition_path(name).read_text()


def test_dependencies_parse_constants_defaults_and_bounded():
    text = ("int8 STATUS_FIX = 0  # constant\nint8 status -2 # default\nstring<=10 name\n"
            "Pose[] poses\nstd_msgs/Header header\ngeometry_msgs/msg/Point[3] pts\n")
    assert msgdef.dependencies(text, "geometry_msgs") == [
        "geometry_msgs/msg/Point", "geometry_msgs/msg/Pose", "std_msgs/msg/Header"]
    assert msgdef.has_leading_header("sensor_msgs/msg/Imu")
    assert not msgdef.has_leading_header("std_msgs/msg/Float64")
    assert not msgdef.has_leading_header("rosgraph_msgs/msg/Clock")
    with pytest.raises(FileNotFoundError):
        msgdef.full_definition("no_such_msgs/msg/Thing")


def test_qos_yaml_round_trip_integers():
    prof = msgdef.spec_profile(True, True, 1)
    text = msgdef.qos_profiles_yaml([prof, dict(prof, reliability=2, deadline_ns=1_500_000_000)])
    back = msgdef.parse_qos_profiles_yaml(text)
    assert back[0]["reliability"] == 1 and back[0]["durability"] == 1 and back[0]["history"] == 1
    assert back[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert back[1]["deadline"] == {"sec": 1, "nsec": 500_000_000}
    assert back[0]["avoid_ros_namespace_conventions"] is False


def test_publish_time_is_header_stamp(tmp_path):
    p = tmp_path / "a.mcap"
    with bag.BagWriter(p) as w:
        w.add_topic("/lauv/sensors/depth", "sensor_msgs/msg/FluidPressure")
        w.add_topic("/lauv/actuators/rudder", "std_msgs/msg/Float64")
        w.write("/lauv/sensors/depth", cdr_header_stamp(12, 345), log_time_ns=99)
        w.write("/lauv/actuators/rudder", cdr_float64(0.5), log_time_ns=100)
    r = bag.BagReader(p)
    m = {x.topic: x for x in r.messages}
    assert m["/lauv/sensors/depth"].publish_time_ns == 12_000_000_345
    assert m["/lauv/actuators/rudder"].publish_time_ns == 100
    assert r.topics["/lauv/sensors/depth"].schema_text.startswith(
        msgdef.msg_definition_path("sensor_msgs/msg/FluidPressure").read_text())


def test_chunks_closed_by_age_and_size_zstd(tmp_path):
    from mcap.reader import make_reader

    p = tmp_path / "c.mcap"
    with bag.BagWriter(p, chunk_size=4096, max_chunk_age_s=0.05) as w:
        w.add_topic("/x", "std_msgs/msg/Float64")
        for i in range(20):                 # slow writes: closed by age
            w.write("/x", cdr_float64(i), i)
            time.sleep(0.01)
        for i in range(20, 2000):           # fast writes: closed by size
            w.write("/x", cdr_float64(i), i)
    with open(p, "rb") as f:
        s = make_reader(f).get_summary()
    chunks = s.chunk_indexes
    assert len(chunks) >= 4 + 2000 * 33 // 4096 - 2
    assert {c.compression for c in chunks} == {"zstd"}
    assert max(c.uncompressed_size for c in chunks) < 4096 + 200
    assert s.statistics.message_count == 2000


def test_every_cut_recovers_a_prefix(tmp_path):
    p = tmp_path / "full.mcap"
    with bag.BagWriter(p, chunk_size=2048) as w:
        w.add_topic("/x", "std_msgs/msg/Float64")
        w.add_metadata("lauv_run", {"scenario": "cut"})
        for i in range(3000):
            w.write("/x", cdr_float64(float(i)), i)
    raw = p.read_bytes()
    full = [m.data for m in bag.BagReader(p).messages]
    rng = np.random.default_rng(11)
    cuts = sorted(set(rng.integers(9, len(raw) - 1, 60).tolist()))
    prev = -1
    for c in cuts:
        q = tmp_path / "cut.mcap"
        q.write_bytes(raw[:c])
        r = bag.BagReader(q)
        assert r.truncated and not r.complete
        got = [m.data for m in r.messages]
        assert got == full[:len(got)]
        assert len(got) >= prev          # a longer file never yields fewer messages
        prev = len(got)
    assert prev > 2500                  # near the end almost everything is back


def test_not_mcap_is_bag_error(tmp_path):
    p = tmp_path / "n.mcap"
    p.write_bytes(b"PK\x03\x04 zip, not mcap")
    with pytest.raises(bag.BagError, match="not an MCAP file"):
        bag.BagReader(p)
    with pytest.raises(bag.BagError, match="cannot read"):
        bag.BagReader(tmp_path / "missing.mcap")
    with pytest.raises(bag.BagError, match="compression"):
        bag.BagWriter(tmp_path / "w.mcap", compression="gzip")
