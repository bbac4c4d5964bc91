"""The node graph ``lauv run`` expects, and checks of it against the live ROS graph.

An edge is (topic, publishing node, subscribing node). The runner waits until every edge is
seen in the ROS graph (``get_publishers_info_by_topic`` / ``get_subscriptions_info_by_topic``,
which name the endpoint's node), and until its own endpoints are matched.
"""
from __future__ import annotations

from dataclasses import dataclass

from lauv_msgs_py.core import topics

RUNNER = "lauv_runner"
SIM, SENS, OBS = "lauv_simulator", "lauv_sensors", "lauv_observer"
HDG, PIT, SPD, REC = ("lauv_heading_controller", "lauv_pitch_controller",
                      "lauv_speed_controller", "lauv_recorder")


@dataclass(frozen=True)
class Edge:
    topic: str        # relative to the namespace (or absolute, /clock)
    publisher: str    # node name
    subscriber: str   # node name


def expected_edges(scenario=None, lockstep: bool = True) -> list[Edge]:
    """The edges every run needs (a node may have more). Every input a node's first output
    depends on is listed: a link that matches late changes the first periods of a run, and
    with them the report numbers, so repeatability depends on this list."""
    e = [Edge(topics.TRUTH_ODOMETRY, SIM, SENS), Edge(topics.TRUTH_ODOMETRY, SIM, REC),
         Edge(topics.TRUTH_ODOMETRY, SIM, RUNNER)]
    for t in topics.SENSOR_TOPICS:
        e += [Edge(t, SENS, OBS), Edge(t, SENS, REC)]
    e += [Edge(topics.NAV_ODOMETRY, OBS, n) for n in (HDG, PIT, SPD, REC)]
    for t, ctrl in zip(topics.ACTUATOR_TOPICS, (HDG, PIT, SPD)):
        e += [Edge(t, ctrl, n) for n in (SIM, OBS, REC, RUNNER)]
    # the heading and pitch laws follow the propeller command (water-speed model)
    e += [Edge(topics.ACTUATOR_PROPELLER, SPD, HDG), Edge(topics.ACTUATOR_PROPELLER, SPD, PIT)]
    e += [Edge(topics.SETPOINT_HEADING, RUNNER, HDG), Edge(topics.SETPOINT_DEPTH, RUNNER, PIT),
          Edge(topics.SETPOINT_PITCH, RUNNER, PIT), Edge(topics.SETPOINT_SPEED, RUNNER, SPD)]
    e += [Edge(t, RUNNER, REC) for t in topics.SETPOINT_TOPICS]
    if lockstep:
        e.append(Edge("lockstep/ack", RUNNER, SIM))
    return e


def _fqn(topic: str, ns: str) -> str:
    return topic if topic.startswith("/") else f"{ns.rstrip('/')}/{topic}"


def missing(node, edges: list[Edge], ns: str) -> list[Edge]:
    """Edges not (yet) visible in the graph as seen by ``node``."""
    pubs: dict[str, set] = {}
    subs: dict[str, set] = {}
    out = []
    for e in edges:
        t = _fqn(e.topic, ns)
        if t not in pubs:
            pubs[t] = {i.node_name for i in node.get_publishers_info_by_topic(t)}
            subs[t] = {i.node_name for i in node.get_subscriptions_info_by_topic(t)}
        if e.publisher not in pubs[t] or e.subscriber not in subs[t]:
            out.append(e)
    return out


def describe(edges: list[Edge]) -> str:
    if not edges:
        return "all edges seen"
    shown = "; ".join(f"{e.topic}: {e.publisher} -> {e.subscriber}" for e in edges[:6])
    more = f" (+{len(edges) - 6} more)" if len(edges) > 6 else ""
    return f"missing {shown}{more}"


def check_single_graph(node, ns: str) -> None:
    """Raise RuntimeError-like RunError if another LAUV graph shares this domain."""
    from lauv_bringup.run import RunError

    t = _fqn(topics.TRUTH_ODOMETRY, ns)
    n = len(node.get_publishers_info_by_topic(t))
    if n > 1:
        raise RunError(f"{n} publishers on {t}: another LAUV graph runs on this ROS_DOMAIN_ID; "
                       "use `lauv run --domain-id N` with a free domain")
