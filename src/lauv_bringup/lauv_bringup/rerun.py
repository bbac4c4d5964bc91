"""``lauv rerun RUN.mcap --out DIR``: a lockstep run's recorded inputs fed, one period at a time,
into a live observer (and with ``--nodes observer,controllers`` the three controllers) started
with the run's own parameters; their outputs recorded and compared
with the original (docs/recording.md "lauv rerun"; the period plan and exit codes are
``lauv_bringup.core.rerun``, the comparison ``lauv_bringup.core.rundiff``).

Each node is started as ``lauv run`` starts it (``run.node_commands``: its parameter file under
``DIR/params``, namespace and name), on the environment's ROS_DOMAIN_ID unless ``--domain-id``.
Before the first period the feeder waits until each node reports (``graph/matched``) its
endpoints matched (the observer: every input and nav/odometry by name), and its own writers
and readers matched: the named consumers, not any subscriber. No wall-clock pacing: each period waits for the node's
answer (stamp t_k), so the result does not depend on the machine's load.
"""
from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path

from lauv_bringup.core import rerun as core
from lauv_bringup.core import rundiff
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics

PROG = "lauv rerun"


class RerunFailed(RuntimeError):
    """The rerun could not complete (exit code 1)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("mcap", help="recording of a lockstep `lauv run` (its run.mcap)")
    p.add_argument("--nodes", default="observer", help="node(s) to rerun: observer (default) or "
                   "observer,controllers (the three controllers answer the rerun's estimates)")
    p.add_argument("--out", required=True, help="output directory: rerun.mcap, rerun.json, logs")
    p.add_argument("-p", dest="overrides", action="append", default=[], metavar="NODE:KEY:=VALUE",
                   help="change one of the run's parameters, e.g. -p observer:steering_switching_scale:=0.0")
    from lauv_bringup.up import domain_id

    p.add_argument("--domain-id", type=domain_id, metavar="N",
                   help="ROS_DOMAIN_ID of the rerun (default: the environment's)")
    p.add_argument("--connect-timeout", type=float, default=60.0, metavar="S",
                   help="wall seconds for the node to start and match (default 60)")
    p.add_argument("--period-timeout", type=float, default=30.0, metavar="S",
                   help="wall seconds to wait for the node's answer to one period (default 30)")
    p.add_argument("--json", action="store_true", help="print rerun.json instead of the table")


def _load(path: str, nodes: list[str], overrides: list[str]):
    """(reader, namespace, node -> parameters with the overrides, periods); RerunInputError."""
    from lauv_msgs_py.bag import PARAMETERS_RECORD, BagError, BagReader, header_stamp_ns

    try:
        bag = BagReader(path)
    except BagError as exc:
        raise core.RerunInputError(str(exc)) from None
    info = bag.run_info()
    if info.get("lockstep") is not True:
        raise core.RerunInputError(f"{path} is not a lockstep run (lauv_run lockstep = {info.get('lockstep')!r})")
    rec = bag.metadata.get(PARAMETERS_RECORD)
    if not rec:
        raise core.RerunInputError(f"{path} has no {PARAMETERS_RECORD} metadata record")
    params = {n: json.loads(v) for n, v in rec.items()}
    for n in nodes:
        if n not in params:
            raise core.RerunInputError(f"{path}: no recorded parameters of {n}")
    params = core.apply_overrides(params, [core.parse_override(o) for o in overrides])
    for n in (n for n in params if params[n] != json.loads(rec[n])):
        if n not in nodes:
            raise core.RerunInputError(f"-p: {n} is not rerun (--nodes {','.join(nodes)}); the change would have no effect")
    nav = bag.find_topic(topics.NAV_ODOMETRY)
    if nav is None:
        raise core.RerunInputError(f"{path} has no nav/odometry to compare with")
    ns = nav[: -len(topics.NAV_ODOMETRY) - 1] or "/"
    rel = {(f"{ns}/{t}" if not t.startswith("/") else t): t for t in (*core.OBSERVER_INPUTS, *topics.SETPOINT_TOPICS)}
    msgs = []
    for m in bag.iter_messages(list(rel)):
        t = rel[m.topic]
        stamp = header_stamp_ns(m.data) if t in core.OBSERVER_SENSORS else m.publish_time_ns
        msgs.append((t, stamp, m.data))
    return bag, ns, params, core.observer_periods(msgs)


def _odometry_vectors(items) -> tuple[dict, dict]:
    """{stamp ns: field vector (core.ODOMETRY_FIELDS)}, {stamp ns: CDR bytes} of nav/odometry."""
    import numpy as np

    from lauv_msgs_py import converters as conv

    vec, raw = {}, {}
    for data in items:
        eta, nu, pose, _, stamp = conv.eta_nu_from_odometry_cdr(bytes(data), covariances=True)
        vec[stamp] = np.concatenate([eta, nu, np.diag(pose)])
        raw[stamp] = bytes(data)
    return vec, raw


def _float64(data: bytes) -> list[float]:
    import struct

    return [struct.unpack_from("<d" if data[1] == 1 else ">d", data, 4)[0]]


def compare(original: dict, rerun: dict, period_stamps: list[int]) -> dict:
    """rerun.json's ``topics``: relative topic -> rundiff.topic_diff of the original's and the
    rerun's messages (CDR bytes, in order) plus ``bytes_identical`` (paired messages with equal
    bytes). nav/odometry is paired by stamp; a controller topic (one message per period) by
    period: its i-th message at ``period_stamps[i]``."""
    from lauv_control.core import internals
    from lauv_msgs_py.bag import deserialize, message_class

    out = {}
    for t in original:
        if t == topics.NAV_ODOMETRY:
            a, ra = _odometry_vectors(original[t])
            b, rb = _odometry_vectors(rerun.get(t, []))
            d = rundiff.topic_diff(a, b, fields=core.ODOMETRY_FIELDS, wrap=core.ODOMETRY_WRAP)
        else:
            if t in topics.ACTUATOR_TOPICS:
                vec, names = _float64, ["value"]
            else:
                cls = message_class("std_msgs/msg/Float64MultiArray")
                vec = lambda data, cls=cls: list(deserialize(data, cls).data)   # noqa: E731
                names = list(internals.FIELDS[t.split("/")[1]])
            ra = dict(zip(period_stamps, original[t]))
            rb = dict(zip(period_stamps, rerun.get(t, [])))
            a = {k: vec(v) for k, v in ra.items()}
            b = {k: vec(v) for k, v in rb.items()}
            n = len(next(iter(a.values()), names))
            d = rundiff.topic_diff(a, b, fields=names if len(names) == n else None)
        d["bytes_identical"] = sum(ra[k] == rb[k] for k in sorted(set(ra) & set(rb)))
        out[t] = d
    return out


class _Feeder:
    """The rerun's own node: writers of the recorded inputs, readers of the nodes' outputs, the
    nodes' ``graph/matched`` reports; :meth:`close` tears it down."""

    def __init__(self, args, ns: str, env: dict, nodes: list[str], procs):
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        self.args, self.ns, self.nodes, self.procs = args, ns, nodes, procs
        self.controllers = len(nodes) > 1
        inputs = [t for t in core.OBSERVER_INPUTS if not (self.controllers and t in topics.ACTUATOR_TOPICS)]
        if self.controllers:
            inputs += list(topics.SETPOINT_TOPICS)
        self.inputs = inputs
        outputs = [topics.NAV_ODOMETRY, *(core.CONTROLLER_OUTPUTS if self.controllers else ())]
        self.got: dict[str, list] = {t: [] for t in outputs}
        types = {t: ty for t, ty, _ in topics.TOPIC_TABLE}
        self.reports: dict = {}
        self.ctx = Context()
        self.node = self.executor = None
        rclpy.init(context=self.ctx, domain_id=int(env.get("ROS_DOMAIN_ID", "0") or 0),
                   signal_handler_options=SignalHandlerOptions.NO)
        try:
            self._endpoints(types, inputs, outputs)
        except BaseException:
            self.close()
            raise

    def _endpoints(self, types: dict, inputs: list, outputs: list) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from lauv_msgs_py import matched
        from lauv_msgs_py.bag import message_class
        from lauv_msgs_py.qos import qos_for_topic
        from std_msgs.msg import String

        ns, nodes = self.ns, self.nodes
        node = self.node = rclpy.create_node("lauv_rerun", namespace=ns, context=self.ctx)
        self.pubs = {t: node.create_publisher(message_class(types[t]), t, qos_for_topic(t)) for t in inputs}
        self.subs = {t: node.create_subscription(message_class(types[t]), t, self.got[t].append,
                                                 qos_for_topic(t), raw=True) for t in outputs}

        def on_matched(msg):
            r = matched.parse(msg.data)
            if r is not None:
                self.reports[r[0]] = r[1]

        node.create_subscription(String, matched.TOPIC, on_matched, matched.READER_QOS)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(node)
        # the named consumers: each node's own report of its matched endpoints, and ours
        self.need = {L.OBSERVER: ([self.full(t) for t in core.OBSERVER_INPUTS if t != topics.CLOCK],
                                  [self.full(topics.NAV_ODOMETRY)])}
        for n in nodes[1:]:
            self.need[n] = ([self.full(topics.NAV_ODOMETRY)], [])

    def full(self, t: str) -> str:
        return t if t.startswith("/") else f"{self.ns}/{t}"

    def wait(self, pred, timeout: float, what) -> None:
        deadline = time.monotonic() + timeout
        while not pred():
            self.procs.check()
            if time.monotonic() > deadline:
                raise RerunFailed(f"{what()} after {timeout:.0f} s")
            self.executor.spin_once(timeout_sec=0.02)

    def missing(self) -> list[str]:
        """What is not matched yet: each node's own endpoints (its report) and ours."""
        miss = []
        for n in self.nodes:
            rep = self.reports.get(n)
            if rep is None:
                miss.append(f"{n} (no graph/matched report)")
                continue
            want_sub, want_pub = self.need[n]
            miss += [f"{n} subscription {t}" for t in set(want_sub) | set(rep["sub"])
                     if rep["sub"].get(t, 0) < 1 and not t.endswith("/diagnostics")]
            miss += [f"{n} publisher {t}" for t in set(want_pub) | set(rep["pub"])
                     if rep["pub"].get(t, 0) < 1 and not t.endswith("/diagnostics")]
        miss += [f"our writer {t}" for t, p in self.pubs.items() if p.get_subscription_count() < 1]
        miss += [f"our reader {t}" for t, r in self.subs.items() if r.get_publisher_count() < 1]
        return miss

    def check_alone(self) -> None:
        """RerunFailed if another graph's node writes on our topics in this domain."""
        node = self.node
        mine = [self.full(t) for t in self.inputs if t != topics.CLOCK]
        others = [t for t in mine if node.count_publishers(t) > 1
                  or any(self.reports[n]["sub"].get(t, 0) > 1 for n in self.nodes)]
        others += [self.full(t) for t in self.subs if node.count_publishers(self.full(t)) > 1]
        if others:   # a live graph on this domain would mix its messages with the recording's
            raise RerunFailed(f"another node publishes on {', '.join(others[:3])} in this ROS domain: "
                              "rerun on a free one (--domain-id N)")

    def period(self, k: int, per) -> None:
        """Feed period ``k`` and wait for its answers (the estimate, then the commands)."""
        from lauv_msgs_py.bag import header_stamp_ns

        got, pubs, timeout = self.got, self.pubs, self.args.period_timeout
        nav = got[topics.NAV_ODOMETRY]
        if self.controllers:
            for t, data in per.setpoints:
                pubs[t].publish(data)
        if per.clock is not None:
            pubs[topics.CLOCK].publish(per.clock)
        for t, data in per.sensors:
            pubs[t].publish(data)
        self.wait(lambda: bool(nav) and header_stamp_ns(bytes(nav[-1])) >= per.stamp_ns, timeout,
                  lambda: f"{L.OBSERVER} did not answer period {k} (t = {per.stamp_ns / 1e9:.3f} s)")
        if header_stamp_ns(bytes(nav[-1])) != per.stamp_ns:
            raise RerunFailed(f"{L.OBSERVER} answered period {k} with stamp "
                              f"{header_stamp_ns(bytes(nav[-1])) / 1e9:.3f} s, not {per.stamp_ns / 1e9:.3f} s")
        if self.controllers:   # their commands go to the observer; the next period waits for all
            self.wait(lambda: all(len(got[t]) > k for t in core.CONTROLLER_OUTPUTS), timeout,
                      lambda: "the controllers did not answer period " + f"{k}: " + ", ".join(
                          t for t in core.CONTROLLER_OUTPUTS if len(got[t]) <= k))
        else:
            for t, data in per.commands:
                pubs[t].publish(data)

    def close(self) -> None:
        import rclpy

        try:
            if self.executor is not None:
                self.executor.shutdown()
            if self.node is not None:
                self.node.destroy_node()
            rclpy.shutdown(context=self.ctx)
        except Exception:  # pragma: no cover
            pass


def _feed(args, out: Path, bag, ns: str, params: dict, periods: list, nodes: list[str]) -> dict:
    """Start ``nodes``, feed every period, return {relative output topic: CDR messages in order}."""
    from lauv_bringup import processes as P
    from lauv_bringup import run as R
    from lauv_bringup.core import bringup

    specs = [bringup.NodeSpec(name=n, package=bringup.NODE_PACKAGES[n], executable=n, parameters=params[n])
             for n in nodes]
    (out / "params").mkdir(exist_ok=True)
    cmds = R.node_commands(specs, out / "params", namespace=ns)
    env = P.child_env(args.domain_id)
    procs = P.ProcessSet()
    feeder = None
    try:
        for n in nodes:
            procs.start(P.NodeProcess(n, cmds[n], out / f"{n}.log", env))
        feeder = _Feeder(args, ns, env, nodes, procs)
        feeder.wait(lambda: not feeder.missing(), args.connect_timeout,
                    lambda: "not matched: " + ", ".join(feeder.missing()[:4]))
        feeder.check_alone()
        for k, per in enumerate(periods):
            feeder.period(k, per)
        procs.check()
    except P.NodeDied as exc:
        raise RerunFailed(str(exc)) from None
    finally:
        if feeder is not None:
            feeder.close()
        procs.stop_all(sigint_timeout=5.0)
    return {t: [bytes(m) for m in v] for t, v in feeder.got.items()}


def command_waits_expired(log: Path) -> int | None:
    """The observer's exit summary count "lockstep command waits expired N" (None if absent)."""
    from lauv_bringup.processes import last_count

    return last_count(log, r"lockstep command waits expired (\d+)")


def _write_mcap(path: Path, bag, ns: str, outputs: dict, stamps: list[int], meta: dict, params: dict) -> None:
    """The rerun's outputs: nav/odometry logged at its stamp, a controller topic's i-th message
    at period i (as the original's recorder logs them, to within the clock race)."""
    from lauv_msgs_py.bag import BagWriter, header_stamp_ns

    with BagWriter(path) as w:
        for t, msgs in outputs.items():
            full = f"{ns}/{t}"
            info = bag.topics.get(full)
            w.add_topic(full, info.type_name if info else dict((a, b) for a, b, _ in topics.TOPIC_TABLE)[t],
                        info.qos_profiles if info else None)
            for i, data in enumerate(msgs):
                log = header_stamp_ns(data) if t == topics.NAV_ODOMETRY else stamps[min(i, len(stamps) - 1)]
                w.write(full, data, log)
        w.add_metadata("lauv_rerun", {k: json.dumps(v) for k, v in meta.items()})
        w.add_metadata("lauv_parameters", {n: json.dumps(p, sort_keys=True) for n, p in params.items()})


def rerun(args) -> int:
    try:
        nodes = core.parse_nodes(args.nodes)
        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise core.RerunInputError(f"--out {out}: cannot be written ({exc.strerror})") from None
        bag, ns, params, periods = _load(args.mcap, nodes, args.overrides)
    except core.RerunInputError as exc:
        sys.stderr.write(f"{PROG}: error: {' '.join(str(exc).split())}\n")
        return core.EXIT_BAD_INPUT
    t0 = time.monotonic()

    def _term(signum, frame):    # SIGTERM as SIGINT: the started nodes are stopped (exit 130)
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, _term)
    try:
        got = _feed(args, out, bag, ns, params, periods, nodes)
    except RerunFailed as exc:
        sys.stderr.write(f"{PROG}: error: {' '.join(str(exc).split())} (logs in {out}/)\n")
        return 2 if "exited with code 2" in str(exc) else core.EXIT_FAILED   # a bad -p value
    finally:
        signal.signal(signal.SIGTERM, old_term)
    wall = time.monotonic() - t0
    waits = command_waits_expired(out / f"{L.OBSERVER}.log")
    if waits:
        sys.stderr.write(f"{PROG}: warning: the observer gave up waiting for a period's commands {waits} "
                         "times (command_wait_s): those periods are not reproduced exactly\n")
    original = {t: [m.data for m in bag.iter_messages([f"{ns}/{t}"])] for t in got}
    stamps = [p.stamp_ns for p in periods]
    diffs = compare(original, got, stamps)
    code = core.exit_code(diffs)
    meta = {"source": str(Path(args.mcap).resolve()), "nodes": nodes, "overrides": args.overrides,
            "periods": len(periods)}
    _write_mcap(out / "rerun.mcap", bag, ns, got, stamps, meta, {n: params[n] for n in nodes})
    report = {**meta, "wall_s": round(wall, 3), "observer_command_waits_expired": waits, "identical": code == core.EXIT_SAME, "exit_code": code,
              "topics": diffs}
    (out / "rerun.json").write_text(json.dumps(report, indent=2) + "\n")
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(rundiff.format_diff(diffs))
        fields = rundiff.format_field_diffs(diffs)
        if fields:
            print(fields)
        same = ", ".join(f"{t} {d['bytes_identical']}/{d['paired']}" for t, d in diffs.items())
        print(f"{len(periods)} periods fed to {', '.join(nodes)} in {wall:.1f} s; CDR bytes identical: {same}; "
              + ("IDENTICAL to the original" if code == core.EXIT_SAME else f"DIFFERENT from the original (exit {code})")
              + f"; wrote {out}/rerun.mcap, {out}/rerun.json")
    return code
