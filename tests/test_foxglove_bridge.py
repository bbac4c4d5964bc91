"""ros tier: ``lauv_foxglove`` against a publisher of odometry, setpoints and commands in this
process, read by a plain WebSocket client (``websockets``, the Foxglove protocol by hand): the
server listens on 127.0.0.1 only, advertises every channel, and what arrives on the odometry
channels decodes to what was published (the CDR pass-through with the advertised ``ros2msg``
schema through mcap_ros2's independent decoder; the FrameTransform protobuf through a small
wire-format reader; the JSON plot channels directly)."""
from __future__ import annotations

import json
import math
import os
import queue
import re
import signal
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from lauv_bringup.core import liveview as LV
from lauv_msgs_py.core import frames, topics

pytestmark = pytest.mark.ros

websockets_sync = pytest.importorskip("websockets.sync.client")


# ----------------------------------------------------------------------------- protobuf reader
def pb_fields(data: bytes) -> dict[int, list]:
    """field number -> values of a protobuf message (varint: int; 64-bit: float; bytes)."""
    out: dict[int, list] = {}
    i = 0
    while i < len(data):
        key, i = _varint(data, i)
        num, wire = key >> 3, key & 7
        if wire == 0:
            v, i = _varint(data, i)
        elif wire == 1:
            (v,) = struct.unpack_from("<d", data, i)
            i += 8
        elif wire == 2:
            n, i = _varint(data, i)
            v, i = bytes(data[i:i + n]), i + n
        elif wire == 5:
            (v,) = struct.unpack_from("<f", data, i)
            i += 4
        else:
            raise ValueError(f"wire type {wire}")
        out.setdefault(num, []).append(v)
    return out


def _varint(data: bytes, i: int) -> tuple[int, int]:
    v = shift = 0
    while True:
        b = data[i]
        i += 1
        v |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return v, i


def frame_transform(data: bytes) -> dict:
    """foxglove.FrameTransform: timestamp=1 (seconds=1, nanos=2), parent=2, child=3,
    translation=4 (x,y,z = 1,2,3), rotation=5 (x,y,z,w = 1..4); absent fields are 0."""
    f = pb_fields(data)
    ts = pb_fields(f.get(1, [b""])[0])
    tr = pb_fields(f.get(4, [b""])[0])
    rot = pb_fields(f.get(5, [b""])[0])
    return {"stamp_ns": ts.get(1, [0])[0] * 10**9 + ts.get(2, [0])[0],
            "parent": f.get(2, [b""])[0].decode(), "child": f.get(3, [b""])[0].decode(),
            "t": [tr.get(k, [0.0])[0] for k in (1, 2, 3)], "q": [rot.get(k, [0.0])[0] for k in (1, 2, 3, 4)]}


def test_protobuf_reader_reads_the_sdk_encoding():
    fm = pytest.importorskip("foxglove.messages")
    m = fm.FrameTransform(timestamp=fm.Timestamp(5, 250), parent_frame_id="odom", child_frame_id="base_link",
                          translation=fm.Vector3(x=1.5, y=-2.0, z=0.0),
                          rotation=fm.Quaternion(x=0.0, y=0.1, z=0.6, w=0.8))
    assert frame_transform(m.encode()) == {"stamp_ns": 5 * 10**9 + 250, "parent": "odom", "child": "base_link",
                                           "t": [1.5, -2.0, 0.0], "q": [0.0, 0.1, 0.6, 0.8]}


# ----------------------------------------------------------------------------- the bridge process
@pytest.fixture
def bridge(ros_env, tmp_path):
    """lauv_foxglove on a free port (port 0), every message forwarded (max_rate_hz 0); yields
    (url, process, log path)."""
    log = tmp_path / "lauv_foxglove.log"
    cmd = [sys.executable, "-m", "lauv_bringup.foxglove_bridge", "--ros-args", "-r", "__ns:=/lauv",
           "-p", "port:=0", "-p", "max_rate_hz:=0.0", "-p", "track_spacing_s:=0.05"]
    with open(log, "wb") as f:
        p = subprocess.Popen(cmd, env=ros_env, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        url = None
        deadline = time.monotonic() + 60.0
        while url is None and time.monotonic() < deadline and p.poll() is None:
            m = re.search(r"foxglove live view on (ws://[0-9.]+:\d+)", log.read_text(errors="replace"))
            url = m.group(1) if m else time.sleep(0.1)
        assert url, f"no URL in the log (rc {p.poll()}): {log.read_text(errors='replace')[-2000:]}"
        yield url, p, log
    finally:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def _listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, /proc/net/tcp{,6} form) listening on ``port``."""
    out = set()
    for name in ("tcp", "tcp6"):
        path = Path(f"/proc/net/{name}")
        if not path.is_file():
            continue
        for row in path.read_text().splitlines()[1:]:
            cols = row.split()
            addr, hexport = cols[1].rsplit(":", 1)
            if cols[3] == "0A" and int(hexport, 16) == port:
                out.add(addr)
    return out


class Client(threading.Thread):
    """A Foxglove protocol client: reads every frame into a queue (JSON ops as dicts, binary
    message data as (subscription id, log time ns, payload))."""

    def __init__(self, ws):
        super().__init__(daemon=True)
        self.ws = ws
        self.q: queue.Queue = queue.Queue()

    def run(self):
        try:
            for frame in self.ws:
                if isinstance(frame, str):
                    self.q.put(json.loads(frame))
                elif frame[0] == 1:      # opcode 1: message data
                    sub, ts = struct.unpack_from("<IQ", frame, 1)
                    self.q.put((sub, ts, bytes(frame[13:])))
        except Exception:  # noqa: BLE001 - closed at teardown
            pass

    def send(self, op: dict):
        self.ws.send(json.dumps(op))


def test_bridge_serves_odometry_that_decodes_to_what_was_published(bridge, rclpy_context):
    import rclpy
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64

    from lauv_msgs_py.qos import qos_profile

    url, proc, log = bridge
    port = int(url.rsplit(":", 1)[1])
    assert _listening_addresses(port) == {"0100007F"}     # 127.0.0.1, nothing else

    node = rclpy.create_node("fox_test_pub", namespace="/lauv", context=rclpy_context)
    ex = rclpy.executors.SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    stream = qos_profile(topics.QOS_STREAM)
    pubs = {"truth": node.create_publisher(Odometry, topics.TRUTH_ODOMETRY, stream),
            "nav": node.create_publisher(Odometry, topics.NAV_ODOMETRY, stream)}
    sp_heading = node.create_publisher(Float64, topics.SETPOINT_HEADING, qos_profile(topics.QOS_SETPOINT))
    rudder = node.create_publisher(Float64, topics.ACTUATOR_RUDDER, qos_profile(topics.QOS_ACTUATOR))
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p in (*pubs.values(), rudder)):
        ex.spin_once(timeout_sec=0.05)
    assert all(p.get_subscription_count() for p in pubs.values()), "the bridge did not subscribe"
    sp_heading.publish(Float64(data=math.radians(-90.0)))      # -> 270 deg compass

    # offered: the SDK's subprotocol and the protocol's older name (the server picks the first it knows)
    with websockets_sync.connect(url, subprotocols=["foxglove.websocket.v1", LV.SUBPROTOCOL],
                                 open_timeout=30, compression=None) as ws:
        assert ws.subprotocol == LV.SUBPROTOCOL
        client = Client(ws)
        client.start()
        _check_live_view(client, channels_wanted=set(LV.channel_topics("/lauv")), pubs=pubs, rudder=rudder, ex=ex)
    node.destroy_node()
    _check_stop(proc, log)


def _check_live_view(client, channels_wanted, pubs, rudder, ex):
    from mcap_ros2._dynamic import generate_dynamic
    from std_msgs.msg import Float64

    from lauv_msgs_py.converters import ns_to_stamp, odometry_from_eta_nu

    channels: dict[str, dict] = {}
    info = None
    deadline = time.monotonic() + 30.0
    want = channels_wanted
    while time.monotonic() < deadline and not want <= set(channels):
        try:
            op = client.q.get(timeout=0.5)
        except queue.Empty:
            continue
        if isinstance(op, dict) and op.get("op") == "serverInfo":
            info = op
        if isinstance(op, dict) and op.get("op") == "advertise":
            channels.update({c["topic"]: c for c in op["channels"]})
    assert info is not None and "time" in info["capabilities"]
    assert want <= set(channels), sorted(want - set(channels))
    assert channels["/lauv/nav/odometry"]["encoding"] == "cdr"
    assert channels["/lauv/nav/odometry"]["schemaName"] == "nav_msgs/msg/Odometry"
    assert channels["/lauv/nav/odometry"]["schemaEncoding"] == "ros2msg"
    assert channels["/lauv/tf/truth"]["schemaName"] == "foxglove.FrameTransform"
    assert channels["/lauv/track/nav"]["schemaName"] == "foxglove.PosesInFrame"
    assert channels["/lauv/view/truth"]["encoding"] == "json"
    assert channels["/diagnostics"]["schemaName"] == "diagnostic_msgs/msg/DiagnosticArray"

    names = ["/lauv/truth/odometry", "/lauv/nav/odometry", "/lauv/tf/truth", "/lauv/tf/nav",
             "/lauv/view/truth", "/lauv/view/nav", "/lauv/view/setpoint", "/lauv/track/truth"]
    by_sub = {i: n for i, n in enumerate(names, start=1)}
    client.send({"op": "subscribe", "subscriptions": [{"id": i, "channelId": channels[n]["id"]}
                                                      for i, n in by_sub.items()]})
    decode = generate_dynamic("nav_msgs/msg/Odometry", channels["/lauv/nav/odometry"]["schema"])["nav_msgs/msg/Odometry"]

    rng = np.random.default_rng(19)
    published: dict[tuple[str, int], tuple] = {}     # (which, stamp ns) -> (eta, nu)
    got: dict[str, list] = {n: [] for n in names}
    k = 0
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and min(len(v) for v in got.values()) < 3:
        k += 1
        stamp = k * 100_000_000                       # 0.1 s steps of message time
        for which in ("truth", "nav"):
            eta = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 20),
                            rng.uniform(-0.3, 0.3), rng.uniform(-0.4, 0.4), rng.uniform(-3.1, 3.1)])
            nu = rng.uniform(-1, 1, 6)
            published[(which, stamp)] = (eta, nu)
            pubs[which].publish(odometry_from_eta_nu(eta, nu, ns_to_stamp(stamp)))
        rudder.publish(Float64(data=0.1))
        ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 0.1
        while time.monotonic() < end:
            try:
                item = client.q.get(timeout=0.02)
            except queue.Empty:
                continue
            if isinstance(item, tuple) and item[0] in by_sub:
                got[by_sub[item[0]]].append(item[1:])
    assert min(len(v) for v in got.values()) >= 3, {n: len(v) for n, v in got.items()}

    checked = 0
    for name, which in (("/lauv/truth/odometry", "truth"), ("/lauv/nav/odometry", "nav")):
        for ts, payload in got[name]:
            msg = decode(payload)
            stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            assert ts == stamp
            eta, nu = published[(which, stamp)]
            p, q, lin, ang = frames.eta_nu_to_enu(eta, nu)
            pose = msg.pose.pose
            np.testing.assert_allclose([pose.position.x, pose.position.y, pose.position.z], p, atol=1e-12)
            got_q = np.array([pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z])
            np.testing.assert_allclose(got_q * np.sign(got_q[0]), q, atol=1e-12)
            np.testing.assert_allclose([msg.twist.twist.linear.x, msg.twist.twist.linear.y,
                                        msg.twist.twist.linear.z], lin, atol=1e-12)
            assert msg.header.frame_id == topics.FRAME_WORLD
            checked += 1
    for name, which, child in (("/lauv/tf/truth", "truth", "base_link"), ("/lauv/tf/nav", "nav", "base_link_nav")):
        for ts, payload in got[name]:
            tf = frame_transform(payload)
            assert tf["stamp_ns"] == ts and tf["parent"] == "odom" and tf["child"] == child
            eta, nu = published[(which, ts)]
            p, q, _, _ = frames.eta_nu_to_enu(eta, nu)
            np.testing.assert_allclose(tf["t"], p, atol=1e-9)
            xyzw = np.array(tf["q"])
            np.testing.assert_allclose(xyzw * np.sign(xyzw[3]), [q[1], q[2], q[3], q[0]], atol=1e-9)
            checked += 1
    for name, which in (("/lauv/view/truth", "truth"), ("/lauv/view/nav", "nav")):
        for ts, payload in got[name]:
            v = json.loads(payload)
            eta, nu = published[(which, ts)]
            assert v["t_s"] == pytest.approx(ts * 1e-9)
            assert v["north_m"] == pytest.approx(eta[0], abs=1e-9) and v["east_m"] == pytest.approx(eta[1], abs=1e-9)
            assert v["depth_m"] == pytest.approx(eta[2], abs=1e-9)
            assert v["heading_deg"] == pytest.approx(math.degrees(eta[5]) % 360.0, abs=1e-7)
            assert v["pitch_deg"] == pytest.approx(math.degrees(eta[4]), abs=1e-7)
            assert v["surge_mps"] == pytest.approx(nu[0], abs=1e-12)
            checked += 1
    sp = [json.loads(p) for _, p in got["/lauv/view/setpoint"]]
    assert any(s.get("heading_deg") == pytest.approx(270.0) for s in sp), sp[-3:]
    track = pb_fields(got["/lauv/track/truth"][-1][1])
    assert track[2] == [b"odom"] and len(track[3]) >= 2, "a track of poses in odom"
    assert checked >= 18


def _check_stop(proc, log):
    proc.send_signal(signal.SIGINT)
    assert proc.wait(15) == 0
    text = log.read_text(errors="replace")
    m = re.search(r"stopped: (\d+) messages forwarded, (\d+) rejected", text)
    assert m and int(m.group(1)) >= 2 * 3 and int(m.group(2)) == 0, text[-1500:]


@pytest.mark.faults
def test_bad_input_is_rejected_and_counted_and_a_busy_port_names_the_key(rclpy_context):
    """In-process: a NaN odometry, a truncated and a non-finite Float64 reach no derived channel
    (counted); the good odometry still does. A port already served stops the node naming ``port``."""
    from rclpy.parameter import Parameter

    from lauv_bringup.foxglove_bridge import FoxgloveBridge
    from lauv_msgs_py.converters import ns_to_stamp, odometry_cdr_from_eta_nu
    from lauv_msgs_py.core.errors import ParameterError

    node = FoxgloveBridge(context=rclpy_context, namespace="/lauv",
                          parameter_overrides=[Parameter("port", value=0)])
    try:
        port = node.server.port
        assert node.url == f"ws://127.0.0.1:{port}" and _listening_addresses(port) == {"0100007F"}
        good = odometry_cdr_from_eta_nu(np.array([1.0, 2.0, 3.0, 0.0, 0.1, 0.2]), np.zeros(6), ns_to_stamp(5_000_000_000))
        bad = bytearray(good)
        struct.pack_into("<d", bad, len(bad) - 85 * 8, math.nan)       # position x
        node._on_message(topics.TRUTH_ODOMETRY, bytes(bad), 5_000_000_000)
        node._on_message(topics.SETPOINT_DEPTH, b"\x00\x01\x00\x00\x00", None)
        node._on_message(topics.SETPOINT_DEPTH, b"\x00\x01\x00\x00" + struct.pack("<d", math.inf), None)
        assert node.counts["rejected"] == 3 and node.stamp_ns == 0 and node.setpoints == {}
        assert len(node.tracks["truth"].poses) == 0
        node._on_message(topics.TRUTH_ODOMETRY, good, 5_000_000_000)
        node._on_message(topics.SETPOINT_DEPTH, b"\x00\x01\x00\x00" + struct.pack("<d", 4.0), None)
        assert node.counts["rejected"] == 3 and node.stamp_ns == 5_000_000_000
        assert node.setpoints == {topics.SETPOINT_DEPTH: 4.0} and len(node.tracks["truth"].poses) == 1
        with pytest.raises(ParameterError, match="port"):
            FoxgloveBridge(context=rclpy_context, namespace="/lauv", parameter_overrides=[Parameter("port", value=port)])
    finally:
        node.close()
        node.destroy_node()
