"""The node graph ``lauv run`` expects, and checks of it against the live ROS graph.

An edge is (topic, publishing node, subscribing node). The runner waits until every edge is
seen in the ROS graph (``get_publishers_info_by_topic`` / ``get_subscriptions_info_by_topic``,
which name the endpoint's node) AND matched at both ends: each node publishes its matched
counts on ``graph/matched`` (:mod:`lauv_msgs_py.matched`), and the writer of an edge must have
at least as many matched readers on the topic as the edges list for it, the reader as many
matched writers. Seeing both endpoints in the graph is not enough: a writer can match its
reader some time after both are visible, and a message sent before is lost.
"""
from __future__ import annotations

from dataclasses import dataclass

from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics

# short aliases of the node names (lauv_msgs_py.core.lockstep)
RUNNER, SIM, SENS, OBS = L.RUNNER, L.SIMULATOR, L.SENSORS, L.OBSERVER
HDG, PIT, SPD, REC = L.HEADING_CONTROLLER, L.PITCH_CONTROLLER, L.SPEED_CONTROLLER, L.RECORDER


@dataclass(frozen=True)
class Edge:
    topic: str        # relative to the namespace (or absolute, /clock)
    publisher: str    # node name
    subscriber: str   # node name


def expected_edges(scenario=None, lockstep: bool = True, foxglove: bool = False) -> list[Edge]:
    """The edges every run needs (a node may have more). Every input a node's first output
    depends on is listed: a link that matches late changes the first periods of a run, and
    with them the report numbers, so repeatability depends on this list. With ``foxglove``,
    the live view reads every topic listed too: its readers are counted, so a writer's matched
    count is not reached by the live view in place of a node that has not matched yet."""
    e = [Edge(topics.TRUTH_ODOMETRY, SIM, SENS), Edge(topics.TRUTH_ODOMETRY, SIM, REC),
         Edge(topics.TRUTH_ODOMETRY, SIM, RUNNER)]
    for t in topics.SENSOR_TOPICS:
        e += [Edge(t, SENS, OBS), Edge(t, SENS, REC)]
    e += [Edge(topics.NAV_ODOMETRY, OBS, n) for n in (HDG, PIT, SPD, REC)]
    for t, ctrl in zip(topics.ACTUATOR_TOPICS, (HDG, PIT, SPD)):
        e += [Edge(t, ctrl, n) for n in (SIM, OBS, REC, RUNNER)]
    # controller internals (control/<axis>/state): recorded from the first period on
    e += [Edge(t, ctrl, REC) for t, ctrl in zip(topics.CONTROL_STATE_TOPICS, (HDG, PIT, SPD))]
    # the heading and pitch laws follow the propeller command (water-speed model)
    e += [Edge(topics.ACTUATOR_PROPELLER, SPD, HDG), Edge(topics.ACTUATOR_PROPELLER, SPD, PIT)]
    e += [Edge(topics.SETPOINT_HEADING, RUNNER, HDG), Edge(topics.SETPOINT_DEPTH, RUNNER, PIT),
          Edge(topics.SETPOINT_PITCH, RUNNER, PIT), Edge(topics.SETPOINT_SPEED, RUNNER, SPD)]
    e += [Edge(t, RUNNER, REC) for t in topics.SETPOINT_TOPICS]
    if foxglove:
        from lauv_bringup.core.bringup import FOXGLOVE

        e += list(dict.fromkeys(Edge(x.topic, x.publisher, FOXGLOVE) for x in e))
    if lockstep:
        e.append(Edge(L.ACK_TOPIC, RUNNER, SIM))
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


def other_graph(node, ns: str) -> str | None:
    """Why another LAUV graph shares this domain (more than one truth publisher), or None."""
    t = _fqn(topics.TRUTH_ODOMETRY, ns)
    n = len(node.get_publishers_info_by_topic(t))
    if n > 1:
        return (f"{n} publishers on {t}: another LAUV graph runs on this ROS_DOMAIN_ID; "
                "use `lauv run --domain-id N` with a free domain")
    return None


def _need(edges: list[Edge], ns: str) -> tuple[dict, dict]:
    """{(node, topic): readers its writer needs}, {(node, topic): writers its reader needs}."""
    readers: dict[tuple, set] = {}
    writers: dict[tuple, set] = {}
    for e in edges:
        t = _fqn(e.topic, ns)
        readers.setdefault((e.publisher, t), set()).add(e.subscriber)
        writers.setdefault((e.subscriber, t), set()).add(e.publisher)
    return ({k: len(v) for k, v in readers.items()}, {k: len(v) for k, v in writers.items()})


def unmatched(reports: dict[str, dict], edges: list[Edge], ns: str) -> list[str]:
    """What is not matched yet, given each node's latest ``graph/matched`` counts
    (``reports[node] = {"pub": {topic: n}, "sub": {topic: n}}``; the runner adds its own):
    one line per (node, topic) whose matched count is below what ``edges`` needs."""
    readers, writers = _need(edges, ns)
    out = []
    for (node, t), n in sorted(readers.items()):
        have = reports.get(node, {}).get("pub", {}).get(t, 0)
        if have < n:
            out.append(f"{node} writer {t}: {have}/{n} readers matched")
    for (node, t), n in sorted(writers.items()):
        have = reports.get(node, {}).get("sub", {}).get(t, 0)
        if have < n:
            out.append(f"{node} reader {t}: {have}/{n} writers matched")
    return out


def describe_unmatched(lines: list[str]) -> str:
    more = f" (+{len(lines) - 4} more)" if len(lines) > 4 else ""
    return "not matched: " + "; ".join(lines[:4]) + more


def readers_per_topic(reports: dict[str, dict]) -> dict[str, int]:
    """Matched readers per topic, summed over its writers, from each node's ``graph/matched``
    counts (``reports[node] = {"pub": {topic: readers}, ...}``, as :func:`unmatched` takes them)."""
    out: dict[str, int] = {}
    for counts in reports.values():
        for t, n in counts.get("pub", {}).items():
            out[t] = out.get(t, 0) + int(n)
    return dict(sorted(out.items()))
