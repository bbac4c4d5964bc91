"""The transport floor of the node graph: what one message costs in CPU between two rclpy
processes on this machine, and what the lockstep graph's messages cost at that price.

Measured (``lauv bench``, part ``transport``) with the graph's own means: serialised messages
published as bytes, raw subscriptions, one :class:`lauv_msgs_py.spin.LeanExecutor` per process,
the Fast DDS profile of ``lauv run`` (``processes.child_env``). One writer process publishes
``n`` messages, one every ``interval_s`` of wall time, to ``k`` reader processes; each process
measures its CPU time (``time.process_time``: every thread, the DDS threads included):

- reader: CPU per message received, from its first message to its last;
- writer: CPU per message published, less the same loop's CPU without the publish (the sleeps).

for a reliable (``QOS_STREAM``) and a best-effort (``QOS_CLOCK``-like) stream, and a writer with one
and with four readers (the write cost between them by linear interpolation in k).

The floor of a graph is then

    floor = sum over topics of m_topic * (w(k_topic) + k_topic * r)      (CPU s per period)

with m_topic the messages per control period on the topic, k_topic its readers and r, w the
read and write costs of its reliability. It is what the graph's messages cost with no
computation and one wake-up per message, a lower bound of the graph's CPU.
"""
from __future__ import annotations

import json
import subprocess
import sys
import time

__all__ = ["measure", "floor_per_period", "write_cost", "main"]


def _qos(reliable: bool):
    from lauv_msgs_py.core.topics import QosSpec
    from lauv_msgs_py.qos import qos_profile

    return qos_profile(QosSpec(reliable=reliable, transient_local=False, depth=50))


def _msg_class(kind: str):
    if kind == "odometry":
        from nav_msgs.msg import Odometry

        return Odometry
    from std_msgs.msg import Float64

    return Float64


def _child(role: str, n: int, kind: str, readers: int, reliable: bool, interval_s: float) -> dict:
    """One process of a measurement (``python -m lauv_bringup.transport ROLE ...``)."""
    import rclpy
    from rclpy.serialization import serialize_message

    from lauv_msgs_py.spin import LeanExecutor

    cls = _msg_class(kind)
    qos = _qos(reliable)
    rclpy.init()
    node = rclpy.create_node(f"lauv_transport_{role}", start_parameter_services=False)
    ex = LeanExecutor(node)
    try:
        if role == "writer":
            pub = node.create_publisher(cls, "lauv_transport", qos)
            deadline = time.monotonic() + 30.0
            while pub.get_subscription_count() < readers and time.monotonic() < deadline:
                ex.spin_once(0.05)
            if pub.get_subscription_count() < readers:
                return {"error": f"{pub.get_subscription_count()}/{readers} readers matched in 30 s"}
            payload = serialize_message(cls())
            c0 = time.process_time()
            for _ in range(n):
                time.sleep(interval_s)
            idle = time.process_time() - c0
            time.sleep(0.5)
            c0 = time.process_time()
            for _ in range(n):
                pub.publish(payload)
                time.sleep(interval_s)
            busy = time.process_time() - c0
            time.sleep(1.0)   # the readers drain before the writer leaves
            return {"write_us": 1e6 * (busy - idle) / n}
        got = [0]
        first = [None]

        def callback(_raw):
            got[0] += 1
            if first[0] is None:
                first[0] = time.process_time()

        node.create_subscription(cls, "lauv_transport", callback, qos, raw=True)
        last = time.monotonic()
        seen = 0
        c1 = None
        while got[0] < n and time.monotonic() - last < 5.0:
            ex.spin_once(0.1)
            if got[0] != seen:
                seen, last, c1 = got[0], time.monotonic(), time.process_time()
        if got[0] < 2:
            return {"error": f"{got[0]} messages received"}
        return {"read_us": 1e6 * (c1 - first[0]) / (got[0] - 1), "received": got[0]}
    finally:
        node.destroy_node()
        rclpy.shutdown()


def measure(domain_id: int, n: int = 2000, kind: str = "float64", readers: int = 1,
            reliable: bool = True, interval_s: float = 0.002) -> dict:
    """One writer and ``readers`` reader processes on ``domain_id`` (module doc): write and read
    CPU per message, us."""
    from lauv_bringup.processes import child_env

    env = child_env(domain_id)
    args = [str(n), kind, str(readers), "1" if reliable else "0", repr(interval_s)]
    cmd = [sys.executable, "-m", "lauv_bringup.transport"]
    procs = [subprocess.Popen(cmd + ["reader", *args], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(readers)]
    procs.append(subprocess.Popen(cmd + ["writer", *args], env=env, stdout=subprocess.PIPE, text=True))
    outs = []
    try:
        for p in procs:
            out, _ = p.communicate(timeout=60 + 3 * n * interval_s)
            outs.append(json.loads(out.strip().splitlines()[-1]) if out.strip() else {"error": "no output"})
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    errors = [o["error"] for o in outs if "error" in o]
    if errors:
        return {"error": "; ".join(errors)}
    reads = [o["read_us"] for o in outs[:-1]]
    return {"write_us": outs[-1]["write_us"], "read_us": sum(reads) / len(reads),
            "received_min": min(o["received"] for o in outs[:-1]), "sent": n}


def write_cost(costs: dict, reliable: bool, k: int) -> float:
    """Write CPU per message (us) to ``k`` readers, interpolated in k between the measured one-
    and four-reader writes of ``costs`` (:func:`main`'s figures)."""
    tag = "reliable" if reliable else "best_effort"
    w1, w4 = costs[f"{tag}_1_reader"]["write_us"], costs[f"{tag}_4_readers"]["write_us"]
    return w1 + (k - 1) * (w4 - w1) / 3.0


def floor_per_period(costs: dict, streams) -> float:
    """The floor (module doc), CPU us per control period, of ``streams``: an iterable of
    (messages per period, readers, reliable)."""
    total = 0.0
    for m, k, reliable in streams:
        if m <= 0 or k <= 0:
            continue
        tag = "reliable" if reliable else "best_effort"
        total += m * (write_cost(costs, reliable, k) + k * costs[f"{tag}_1_reader"]["read_us"])
    return total


def main(domain_id: int, n: int = 2000) -> dict:
    """The four measurements: reliable and best effort, one and four readers (Float64)."""
    out = {}
    for reliable in (True, False):
        tag = "reliable" if reliable else "best_effort"
        for k, name in ((1, "1_reader"), (4, "4_readers")):
            out[f"{tag}_{name}"] = measure(domain_id, n=n, readers=k, reliable=reliable)
    return out


if __name__ == "__main__":
    role, n_, kind_, k_, rel_, iv_ = sys.argv[1:7]
    print(json.dumps(_child(role, int(n_), kind_, int(k_), rel_ == "1", float(iv_))), flush=True)
