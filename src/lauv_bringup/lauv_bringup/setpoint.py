"""``lauv setpoint AXIS VALUE``: publish one setpoint by hand (the PyPI ROS wheels have no
``ros2 topic pub``).

Degrees at this edge for angles (heading is compass: 0 = north, 90 = east; pitch nose up
positive), metres positive down for depth, m/s for speed; ``--rad`` takes angles in radians.
The setpoint QoS is reliable + transient-local: the publisher stays up ``--hold`` seconds
(default 3 s after the first subscriber matched) so late subscribers get it too.

The value is checked before anything is published, by the rule the consuming controller node
applies (``lauv_control.core.setpoints.check``) with that node's limit parameter as
``lauv_bringup.core.scenario.setpoint_limits`` gives it: its default and ``config/<node>.yaml``, then the
``--params-file`` overrides (the file a graph was started with, ``lauv up --params-file``). A
rejected value is one line on stderr and exit code 2; no ROS participant is created.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Mapping

from lauv_control.core import setpoints
from lauv_msgs_py.core import topics

AXES = {
    "heading": topics.SETPOINT_HEADING,
    "depth": topics.SETPOINT_DEPTH,
    "pitch": topics.SETPOINT_PITCH,
    "speed": topics.SETPOINT_SPEED,
}
ANGLE_AXES = ("heading", "pitch")
_UNITS = {"heading": "rad", "pitch": "rad", "depth": "m", "speed": "m/s"}   # of SI values


def setpoint_value(axis: str, value: float, radians: bool = False,
                   limits: Mapping[str, Mapping[str, object]] | None = None) -> float:
    """The SI value sent on the wire (rad, m, m/s) of ``value`` (deg for heading/pitch unless
    ``radians``); raises ValueError (one line naming the limit) if the consuming node would
    reject it. ``limits``: node -> its limit parameters (default: :func:`node_limits`); a limit
    missing there is not checked (the node still is), finiteness and signs always are."""
    if axis not in AXES:
        raise ValueError(f"unknown axis '{axis}' (one of {', '.join(AXES)})")
    if not math.isfinite(value):
        raise ValueError(f"{axis} setpoint must be finite, got {value}")
    si = math.radians(value) if axis in ANGLE_AXES and not radians else float(value)
    topic = AXES[axis]
    node, pname = setpoints.LIMITS[topic]
    node_params = dict((node_limits() if limits is None else limits).get(node, {}))
    node_params.setdefault(pname, math.inf)
    bad = setpoints.check(topic, si, node_params)
    if bad is not None:
        unit = "deg" if axis in ANGLE_AXES and not radians else _UNITS[axis]
        raise ValueError(f"{axis} setpoint {value:g} {unit} rejected ({bad[0]}): {bad[1]} "
                         f"({node}); the node would reject it")
    return si


def node_limits(params_file: str | None = None,
                namespace: str = topics.DEFAULT_NAMESPACE) -> dict[str, dict[str, object]]:
    """node -> the setpoint-limit parameters it runs with: default + ``config/<node>.yaml``, then the
    ``params_file`` overrides; raises ValueError (one line) for an unreadable file."""
    from lauv_bringup.core import bringup
    from lauv_bringup.core.scenario import setpoint_limits

    try:
        overrides = bringup.read_overrides(Path(params_file), namespace) if params_file else None
        return setpoint_limits(overrides)
    except bringup.BringupError as exc:
        raise ValueError(str(exc)) from None


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        sys.stderr.write(f"lauv setpoint: error: {message}\n")
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="lauv setpoint", description=__doc__.split("\n\n")[0])
    p.add_argument("axis", choices=list(AXES))
    p.add_argument("value", type=float, help="deg for heading/pitch (unless --rad), m for depth, m/s for speed")
    p.add_argument("--rad", action="store_true", help="heading/pitch value in radians")
    p.add_argument("--namespace", default=topics.DEFAULT_NAMESPACE)
    p.add_argument("--params-file", metavar="FILE",
                   help="ROS 2 parameter file the nodes run with (their setpoint limits)")
    p.add_argument("--wait", type=float, default=10.0, help="seconds to wait for a subscriber")
    p.add_argument("--hold", type=float, default=3.0, help="seconds to stay up after matching")
    return p


def cli_main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    try:
        value = setpoint_value(args.axis, args.value, args.rad, node_limits(args.params_file, args.namespace))
    except ValueError as exc:
        sys.stderr.write(f"lauv setpoint: error: {exc}\n")
        return 2
    import rclpy
    from std_msgs.msg import Float64

    from lauv_msgs_py.qos import SETPOINT_QOS

    from lauv_msgs_py.core.dds import ensure_local_discovery

    ensure_local_discovery()   # LOCALHOST unless the user chose a range (empty = unset)
    rclpy.init()
    node = rclpy.create_node("lauv_setpoint", namespace=args.namespace)
    try:
        pub = node.create_publisher(Float64, AXES[args.axis], SETPOINT_QOS)
        deadline = time.monotonic() + args.wait
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        matched = pub.get_subscription_count()
        pub.publish(Float64(data=value))
        end = time.monotonic() + args.hold
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        print(f"{pub.topic_name} <- {value:.6g}" + ("" if matched else " (no subscriber matched)"))
        return 0
    except KeyboardInterrupt:
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
