"""Each node's matched-endpoint counts, published for whoever starts the graph.

The ROS graph API (``get_publishers_info_by_topic``) tells that an endpoint exists, as seen by
the asking participant; it does not tell whether a writer in another process has matched a
reader in a third one. A message published before its writer has matched a reader is lost to
that reader (volatile durability), which in a lockstep graph costs a timeout at start-up and
with it repeatability. Only the process that owns an endpoint knows its matched count
(``Publisher.get_subscription_count``, ``Subscription.get_publisher_count``), so every LAUV
node runs a :class:`MatchReporter`: a steady-clock timer that publishes, whenever a count
changes, one ``std_msgs/String`` with JSON

    {"node": "lauv_observer", "pub": {"/lauv/nav/odometry": 4, ...},
     "sub": {"/lauv/sensors/imu": 1, ...}}

on ``graph/matched`` (reliable, transient local, depth 1: a late reader gets each node's latest
counts; read it with :data:`READER_QOS`). ``lauv run`` waits on these counts (``lauv_bringup.graph.unmatched``) before it lets
the simulator publish truth 0. ``ros2 topic echo /lauv/graph/matched`` shows them to a user.

At shutdown (the context going away, an endpoint or the node destroyed under the timer) a
check that cannot count or publish is skipped without a word; once the context is no longer
valid the timer is cancelled.
"""
from __future__ import annotations

import json

from rclpy.clock import Clock, ClockType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

TOPIC = "graph/matched"
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: for a reader: every node writes on the one topic, and a keyless topic has one history for all
#: writers, so a depth-1 reader would keep only the newest node's report
READER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: infrastructure topics every node has; not part of the LAUV graph
_SKIP = ("/rosout", "/parameter_events", "/" + TOPIC)


def _skip(topic: str) -> bool:
    return topic.endswith(_SKIP) or "/_" in topic


def counts(node) -> dict:
    """The node's matched counts: {"pub": {topic: readers}, "sub": {topic: writers}} (fully
    qualified names; several endpoints on one topic add up)."""
    pub: dict[str, int] = {}
    sub: dict[str, int] = {}
    for p in node.publishers:
        if not _skip(p.topic_name):
            pub[p.topic_name] = pub.get(p.topic_name, 0) + p.get_subscription_count()
    for s in node.subscriptions:
        if not _skip(s.topic_name):
            sub[s.topic_name] = sub.get(s.topic_name, 0) + s.get_publisher_count()
    return {"pub": pub, "sub": sub}


class MatchReporter:
    """Publishes :func:`counts` of ``node`` on ``graph/matched`` each time they change, checked
    every ``period_s`` of wall time (a steady clock: nodes on simulated time have no /clock
    before the simulator runs) while the graph is forming; once the counts have not changed for
    ``settle_s``, every ``slow_period_s`` (a check walks every endpoint of the node, and a
    running graph's counts change only when a node comes or goes), back to ``period_s`` at the
    first change."""

    def __init__(self, node, period_s: float = 0.1, settle_s: float = 5.0, slow_period_s: float = 1.0):
        from std_msgs.msg import String

        self._String = String
        self.node = node
        self.pub = node.create_publisher(String, TOPIC, QOS)
        self.last = None
        self.period_ns, self.slow_period_ns = int(period_s * 1e9), int(slow_period_s * 1e9)
        self.settle_checks = max(1, int(round(settle_s / period_s)))
        self.unchanged = 0          # consecutive fast checks without a change
        self.timer = node.create_timer(period_s, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.check()

    def check(self) -> None:
        try:
            now = counts(self.node)
            if now != self.last:
                self.pub.publish(self._String(data=json.dumps({"node": self.node.get_name(), **now},
                                                               sort_keys=True)))
                self.last = now
                if self.unchanged >= self.settle_checks:
                    self.timer.timer_period_ns = self.period_ns
                self.unchanged = 0
            elif self.unchanged < self.settle_checks:
                self.unchanged += 1
                if self.unchanged == self.settle_checks:
                    self.timer.timer_period_ns = self.slow_period_ns
        except RuntimeError:   # rclpy's RCLError / InvalidHandle: shutting down (module doc)
            if not self.node.context.ok():
                try:
                    self.timer.cancel()
                except RuntimeError:
                    pass
            # otherwise the count is tried again at the next check


def parse(data: str) -> tuple[str, dict] | None:
    """(node name, counts) from one ``graph/matched`` message, or None if it is not one."""
    try:
        d = json.loads(data)
        return str(d["node"]), {"pub": dict(d["pub"]), "sub": dict(d["sub"])}
    except (ValueError, KeyError, TypeError):
        return None
