"""No DDS participant socket of a LAUV process is bound beyond loopback.

A node started the way a user starts it (``ROS_AUTOMATIC_DISCOVERY_RANGE`` and the Fast DDS
profiles variables unset) is inspected through /proc: the inodes of its socket file
descriptors (/proc/<pid>/fd) are looked up in /proc/<pid>/net/udp and udp6, and every bound
address must be loopback (127.0.0.0/8, ::1). The node must still be discovered by a peer on the
same domain (the profile keeps traffic local, it does not cut it).
"""
from __future__ import annotations

import ipaddress
import os
import socket
import struct

import pytest

from conftest import ProcessGroup, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.faults]

UNSET = ("ROS_AUTOMATIC_DISCOVERY_RANGE", "FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def _socket_inodes(pid: int) -> set[str]:
    out = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            out.add(target[len("socket:["):-1])
    return out


def _addr(hexaddr: str, v6: bool) -> str:
    raw = bytes.fromhex(hexaddr)
    if not v6:
        return socket.inet_ntop(socket.AF_INET, struct.pack("<I", int(hexaddr, 16)))
    # /proc prints the 16 bytes as four host-order 32-bit words
    words = [raw[i:i + 4][::-1] for i in range(0, 16, 4)]
    return socket.inet_ntop(socket.AF_INET6, b"".join(words))


def udp_bindings(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every UDP socket the process holds open."""
    inodes = _socket_inodes(pid)
    out = []
    for name, v6 in (("udp", False), ("udp6", True)):
        try:
            lines = open(f"/proc/{pid}/net/{name}").read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[9] in inodes:
                a, p = f[1].split(":")
                out.append((_addr(a, v6), int(p, 16)))
    return sorted(out)


def beyond_loopback(bindings) -> list[tuple[str, int]]:
    return [(a, p) for a, p in bindings if not ipaddress.ip_address(a).is_loopback]


def test_bindings_parser_flags_any_and_keeps_loopback():
    assert beyond_loopback([("127.0.0.1", 7400), ("::1", 7401), ("0.0.0.0", 7410),
                            ("239.255.0.1", 7400), ("::", 1)]) == [("0.0.0.0", 7410), ("239.255.0.1", 7400), ("::", 1)]
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        assert ("127.0.0.1", port) in udp_bindings(os.getpid())
    finally:
        s.close()


def test_node_started_by_a_user_binds_loopback_only(ros_env, tmp_path, rclpy_context):
    """A controller node with no discovery settings of the user's: every UDP socket on loopback,
    and a peer on the domain still discovers it."""
    from rclpy.node import Node
    from std_msgs.msg import Float64
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    env = {k: v for k, v in ros_env.items() if k not in UNSET}
    group = ProcessGroup(env, tmp_path)
    peer = Node("isolation_peer", context=rclpy_context)
    try:
        got = []
        peer.create_subscription(Float64, "/lauv/" + topics.ACTUATOR_RUDDER, got.append,
                                 qos_profile(topics.QOS_ACTUATOR))
        p = group.start("lauv_heading_controller", "--ros-args", "-r", "__ns:=/lauv")
        # discovered: its rudder writer matched this peer's reader (the node is up, sockets open)
        assert wait_until(lambda: peer.count_publishers("/lauv/" + topics.ACTUATOR_RUDDER) > 0, 20.0), group.log(0)
        assert p.poll() is None
        bound = udp_bindings(p.pid)
        assert bound, "no UDP socket found: the inspection is broken"
        assert beyond_loopback(bound) == [], f"bound beyond loopback: {bound}\n{group.log(0)}"
    finally:
        peer.destroy_node()
        group.stop_all()


def _started_and_received(ros_env, tmp_path, rclpy_context, msg_type, topic: str, qos, enough,
                          timeout: float, *command: str):
    """Start ``command`` (an executable in the venv and its arguments) with no discovery settings
    of the user's, and receive ``topic`` on a peer until ``enough(got, process)``; returns
    (group, process, got). The caller stops the group (``group.stop_all``)."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    env = {k: v for k, v in ros_env.items() if k not in UNSET}
    group = ProcessGroup(env, tmp_path)
    peer = Node("isolation_peer", context=rclpy_context)
    got = []
    try:
        peer.create_subscription(msg_type, topic, got.append, qos)
        p = group.start(*command)
        ex = SingleThreadedExecutor(context=rclpy_context)
        ex.add_node(peer)
        ok = wait_until(lambda: enough(got, p), timeout, lambda: ex.spin_once(timeout_sec=0.05))
        ex.shutdown()
    except BaseException:
        group.stop_all()
        raise
    finally:
        peer.destroy_node()
    assert ok, group.log(0)
    return group, p, got


def test_lauv_setpoint_binds_loopback_only(ros_env, tmp_path, rclpy_context):
    """`lauv setpoint` (the CLI the issue caught multicasting on eth0), no settings of the user's."""
    from std_msgs.msg import Float64
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    group, p, got = _started_and_received(
        ros_env, tmp_path, rclpy_context, Float64, "/lauv/" + topics.SETPOINT_HEADING,
        qos_profile(topics.QOS_SETPOINT), lambda got, p: bool(got), 30.0,
        "lauv", "setpoint", "heading", "10", "--wait", "30", "--hold", "30")
    try:
        assert got[0].data == pytest.approx(0.17453292519943295)     # 10 deg, delivered
        bound = udp_bindings(p.pid)
        assert bound and beyond_loopback(bound) == [], f"bound beyond loopback: {bound}\n{group.log(0)}"
    finally:
        group.stop_all()


def _descendants(pid: int) -> list[int]:
    """pid's children, grandchildren, ... (from /proc/<n>/stat's ppid field)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = open(f"/proc/{d}/stat").read()
            except OSError:
                continue
            parent[int(d)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def test_lauv_run_and_its_nodes_bind_loopback_only(ros_env, tmp_path, rclpy_context):
    """`lauv run` started with no discovery settings of the user's (the runner's own participant
    is the one the issue caught on 0.0.0.0:18400 and 239.255.0.1): the runner and every node
    process it started hold UDP sockets on loopback only, while the graph runs and a peer on
    the domain receives its truth stream."""
    from nav_msgs.msg import Odometry
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    group, p, got = _started_and_received(
        ros_env, tmp_path, rclpy_context, Odometry, "/lauv/" + topics.TRUTH_ODOMETRY,
        qos_profile(topics.QOS_STREAM), lambda got, p: len(got) >= 50 or p.poll() is not None, 120.0,
        "lauv", "run", "ci_heading_depth", "--realtime", "--duration", "60", "--out", str(tmp_path / "run"))
    try:
        assert p.poll() is None and len(got) >= 50, group.log(0)
        pids = [p.pid, *_descendants(p.pid)]
        bound = {q: udp_bindings(q) for q in pids}
        with_sockets = [q for q, b in bound.items() if b]
        assert len(with_sockets) >= 7, (bound, group.log(0))   # the runner and at least 6 nodes
        bad = {q: beyond_loopback(b) for q, b in bound.items() if beyond_loopback(b)}
        assert bad == {}, f"bound beyond loopback: {bad}\n{group.log(0)}"
    finally:
        group.stop_all(timeout=20.0)
