"""``/diagnostics`` of a LAUV node: one ``diagnostic_msgs/DiagnosticArray`` with one status per
``diagnostics.period_s`` of the node's clock (core and level rules:
:mod:`lauv_msgs_py.core.diagnostics`; keys and thresholds: docs/diagnostics.md).

A node attaches it in its constructor with a callable that fills a
:class:`lauv_msgs_py.core.diagnostics.Window` from the node's own counters::

    self.diagnostics = attach(self, "graph", self._diagnostics)

    def _diagnostics(self, w):
        w.rate("sensors/imu", self.counts["imu"], w.params.expected_rate_hz)
        w.rejections(self.rejections.counts)

The helper declares the node's ``diagnostics.*`` parameters (read-only; a bad value is a
ParameterError naming the key, so the node exits 2 with one line) and publishes on its own timer
on the node's clock: ROS time, i.e. simulated time under ``use_sim_time``, so in lockstep a
status is due every ``period_s`` SIMULATED seconds and publishing it changes no estimate or
command. Status name ``<node name>: <what>``, hardware_id ``lauv``. The fill callable runs in
the executor's thread; an exception in it gives an ERROR status naming it (logged once), never a
dead timer.
"""
from __future__ import annotations

from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from .core import diagnostics as D
from .core.topics import QOS_DIAGNOSTICS
from .parameters import declare_table
from .qos import qos_profile



def declare_params(node, node_name: str | None = None) -> D.DiagnosticsParams:
    """Declare ``diagnostics.<field>`` of ``node`` (read-only) and return them validated."""
    return D.params_from(declare_table(node, D.param_table(node_name or node.get_name())))


def to_message(status: D.Status, stamp) -> DiagnosticArray:
    """A DiagnosticArray with ``status`` stamped ``stamp`` (builtin_interfaces/Time)."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [DiagnosticStatus(level=bytes([status.level]), name=status.name, message=status.message,
                                   hardware_id=status.hardware_id,
                                   values=[KeyValue(key=k, value=v) for k, v in status.values])]
    return msg


def from_message(msg: DiagnosticArray) -> list[D.Status]:
    """The statuses of a DiagnosticArray as core records."""
    out = []
    for s in msg.status:
        level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
        out.append(D.Status(name=s.name, level=int(level), message=s.message,
                            values=tuple((kv.key, kv.value) for kv in s.values), hardware_id=s.hardware_id))
    return out


class DiagnosticsPublisher:
    """Publishes ``fill``'s status of ``node`` on /diagnostics every ``period_s`` (module doc)."""

    def __init__(self, node, what: str, fill: Callable[[D.Window], None]):
        self.node = node
        self.what = what
        self.fill = fill
        self.params = declare_params(node)
        self.monitor = D.Monitor(self.params)
        self.pub = node.create_publisher(DiagnosticArray, D.TOPIC, qos_profile(QOS_DIAGNOSTICS))
        self.last: D.Status | None = None
        self.published = 0
        self._failed = False
        self.timer = node.create_timer(self.params.period_s, self.publish)

    def build(self) -> D.Status:
        """The status now (node clock), and the new baseline of the counters."""
        t = self.node.get_clock().now().nanoseconds * 1e-9
        w = self.monitor.window(t)
        try:
            self.fill(w)
        except Exception as exc:  # noqa: BLE001 - a diagnostics bug must not stop the node
            if not self._failed:
                self._failed = True
                self.node.get_logger().error(f"diagnostics: the status could not be built: {exc!r}")
            w.level(D.ERROR, f"status not built: {exc!r}")
        return w.status(f"{self.node.get_name()}: {self.what}")

    def publish(self) -> None:
        now = self.node.get_clock().now()
        status = self.build()
        try:
            self.pub.publish(to_message(status, now.to_msg()))
        except RuntimeError:       # shutting down (context gone under the timer)
            return
        self.last = status
        self.published += 1


def attach(node, what: str, fill: Callable[[D.Window], None]) -> DiagnosticsPublisher:
    """Attach /diagnostics to ``node`` (call it in the constructor, before the node's parameter
    names are checked)."""
    return DiagnosticsPublisher(node, what, fill)
