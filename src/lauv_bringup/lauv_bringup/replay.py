"""``lauv_replay`` / ``lauv replay RUN.mcap``: republish a recording with its original timing.

Messages are published as recorded (CDR bytes) on their recorded topics (or remapped ones), at
wall time ``t0 + (log_time - log_time_start) / rate``; QoS from the recorded
``offered_qos_profiles`` (reliable / transient-local only if every recorded publisher was).
``--clock`` publishes ``/clock`` from the log times (before each message and at
``clock_rate_hz`` in between), so ``use_sim_time`` nodes follow the recording; the recorded
``/clock`` is then not replayed. Replaying only ``sensors/*`` and the actuator topics into a
live observer re-runs navigation on recorded data.

Topic filters are names or globs; a relative one (``sensors/*``) matches any namespace.

``--wait-for-subscribers S`` waits up to S s (wall) before the first message: for a subscriber
on every replayed topic, or, with ``--consumers NODE ...``, for the named nodes (``name`` in any
namespace or ``/ns/name``): each must subscribe to at least one replayed topic, and every
subscription the graph shows on each replayed topic a consumer subscribes to must be matched by
the replay's publisher (its matched count >= the subscriptions discovered), so no consumer
misses the start because some other subscriber (the recorder) was there first.
"""
from __future__ import annotations

import argparse
import fnmatch
import math
import sys
import threading
import time
from dataclasses import dataclass, field

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from lauv_msgs_py import bag as bagmod
from lauv_msgs_py.node_main import run_node
from lauv_msgs_py.parameters import declare_table
from lauv_msgs_py.core import msgdef
from lauv_msgs_py.core.errors import ParameterError

from lauv_bringup.core.nodeparams import REPLAY_PARAMS as PARAMS, ReplayParams

#: the parameter defaults (lauv_bringup.core.nodeparams.ReplayParams)
_D = ReplayParams()

NODE_NAME = "lauv_replay"
CLOCK_TOPIC = "/clock"
CLOCK_RATE_HZ = 100.0



class ReplayError(bagmod.BagError):
    """Bad replay input (one-line message)."""


# ----------------------------------------------------------------------- pure helpers
def topic_matches(topic: str, pattern: str) -> bool:
    """``pattern`` (name or glob) matches the recorded absolute ``topic``; a relative pattern
    matches at any namespace depth (``sensors/*`` matches ``/lauv/sensors/imu``)."""
    if pattern.startswith("/"):
        return fnmatch.fnmatchcase(topic, pattern)
    return fnmatch.fnmatchcase(topic, "*/" + pattern) or fnmatch.fnmatchcase(topic, pattern)


def select_topics(recorded, patterns) -> list[str]:
    """Recorded topics kept by ``patterns`` (all if none); ReplayError if a pattern matches none."""
    recorded = sorted(recorded)
    if not patterns:
        return recorded
    keep = set()
    for p in patterns:
        hits = [t for t in recorded if topic_matches(t, p)]
        if not hits:
            raise ReplayError(f"topic filter '{p}' matches no recorded topic "
                              f"(recorded: {' '.join(recorded)})")
        keep.update(hits)
    return sorted(keep)


def parse_remaps(items) -> list[tuple[str, str]]:
    """``from:=to`` strings -> pairs (ReplayError on a malformed one)."""
    out = []
    for item in items:
        if ":=" not in item:
            raise ReplayError(f"remap '{item}' is not of the form from:=to")
        a, b = item.split(":=", 1)
        if not a or not b:
            raise ReplayError(f"remap '{item}' is not of the form from:=to")
        out.append((a, b))
    return out


def remapped(topic: str, remaps) -> str:
    """Output name of ``topic``: first matching ``from`` (absolute: whole name; relative: the
    name's tail) replaced by ``to`` (absolute: as is; relative: in the same namespace)."""
    for a, b in remaps:
        if a.startswith("/"):
            if topic == a:
                return b
        elif topic == a or topic.endswith("/" + a):
            if b.startswith("/"):
                return b
            return topic[: len(topic) - len(a)] + b
    return topic


def qos_from_profiles(profiles: list) -> QoSProfile:
    """Publisher QoS from recorded offered profiles (rosbag2 rules: reliable / transient-local
    only if every profile is; depth the recorded one when known)."""
    rel = bool(profiles) and all(int(p.get("reliability", 0)) == msgdef.RELIABILITY["reliable"]
                                 for p in profiles)
    tl = bool(profiles) and all(int(p.get("durability", 0)) == msgdef.DURABILITY["transient_local"]
                                for p in profiles)
    depths = [int(p.get("depth", 0)) for p in profiles
              if int(p.get("history", 3)) == msgdef.HISTORY["keep_last"] and int(p.get("depth", 0)) > 0]
    depth = max(depths) if depths else (1 if tl else 100)
    if not profiles:
        rel = True
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if rel else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if tl else DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class ReplayConfig:
    """Replay settings (the node's parameters / the CLI options)."""

    input: str                       # MCAP file
    rate: float = _D.rate            # playback speed factor (> 0)
    loop: bool = _D.loop             # start again at the end
    start_offset_s: float = _D.start_offset_s  # s of the recording skipped
    clock: bool = _D.clock           # publish /clock from the log times
    topics: tuple = ()               # filters (names or globs)
    remap: tuple = ()                # (from, to) pairs
    wait_for_subscribers_s: float = _D.wait_for_subscribers_s  # s wall to wait for a subscriber on every topic
    consumers: tuple = ()            # node names waited for instead of any subscriber
    partial: bool = _D.partial       # accept a truncated recording

    def __post_init__(self):
        if not self.input:
            raise ParameterError("input", self.input, "name the MCAP file to replay")
        if not (math.isfinite(self.rate) and 1e-3 <= self.rate <= 1000.0):
            raise ParameterError("rate", self.rate, "must be in [0.001, 1000]")
        if not (math.isfinite(self.start_offset_s) and self.start_offset_s >= 0.0):
            raise ParameterError("start_offset_s", self.start_offset_s, "must be >= 0")
        if not (math.isfinite(self.wait_for_subscribers_s) and 0.0 <= self.wait_for_subscribers_s <= 600.0):
            raise ParameterError("wait_for_subscribers_s", self.wait_for_subscribers_s, "must be in [0, 600] s")
        for c in self.consumers:
            if not c or c.endswith("/") or not all(ch.isalnum() or ch in "_/" for ch in c):
                raise ParameterError("consumers", c, "must be node names (name or /namespace/name)")
        if self.consumers and self.wait_for_subscribers_s <= 0:
            raise ParameterError("consumers", " ".join(self.consumers),
                                 "needs wait_for_subscribers_s > 0 (how long to wait for them)")


def consumer_matches(consumer: str, node_name: str, node_namespace: str) -> bool:
    """``name`` matches that node name in any namespace; ``/ns/name`` only that node."""
    if not consumer.startswith("/"):
        return consumer == node_name
    full = node_namespace.rstrip("/") + "/" + node_name
    return consumer == full


@dataclass
class ReplayPlan:
    """What will be published: messages (log-time order) and their output topics."""

    reader: bagmod.BagReader
    topics: list
    out_topics: dict
    messages: list = field(default_factory=list)
    start_ns: int = 0


def plan(cfg: ReplayConfig) -> ReplayPlan:
    """Read and check the recording for ``cfg``; raises ReplayError (one line) on bad input."""
    try:
        reader = bagmod.BagReader(cfg.input)
    except bagmod.BagError as exc:
        raise ReplayError(str(exc)) from None
    if reader.truncated and not cfg.partial:
        raise ReplayError(f"{cfg.input} is truncated ({reader.count()} messages recoverable): "
                          "use --partial to replay them")
    if not reader.messages:
        raise ReplayError(f"{cfg.input} holds no messages")
    recorded = [t for t, i in reader.topics.items() if i.message_count > 0]
    chosen = select_topics(recorded, cfg.topics)
    if cfg.clock:
        chosen = [t for t in chosen if t != CLOCK_TOPIC]
        if not chosen:
            raise ReplayError("nothing to replay besides /clock")
    for t in chosen:
        bagmod.message_class(reader.topics[t].type_name)  # raises BagError if not installed
    first = min(m.log_time_ns for m in reader.messages)
    last = max(m.log_time_ns for m in reader.messages)
    start = first + int(round(cfg.start_offset_s * 1e9))
    if start > last:
        raise ReplayError(f"--start {cfg.start_offset_s} s is past the end of the recording "
                          f"({(last - first) * 1e-9:.3f} s long)")
    keep = set(chosen)
    msgs = [m for m in reader.iter_messages() if m.topic in keep and m.log_time_ns >= start]
    if not msgs:
        raise ReplayError("no message of the selected topics after the start offset")
    remaps = list(cfg.remap)
    return ReplayPlan(reader, chosen, {t: remapped(t, remaps) for t in chosen}, msgs, start)


class ReplayNode(Node):
    """Publishes a :class:`ReplayPlan` from a playback thread; ``done`` is set at the end."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.config = self._read_parameters()
        try:
            self.plan = plan(self.config)
        except bagmod.BagError as exc:
            raise ParameterError("input", self.config.input, str(exc)) from None
        self._pubs = {}
        for t in self.plan.topics:
            info = self.plan.reader.topics[t]
            cls = bagmod.message_class(info.type_name)
            self._pubs[t] = self.create_publisher(cls, self.plan.out_topics[t],
                                                  qos_from_profiles(info.qos_profiles))
        self._clock_pub = None
        if self.config.clock:
            from rosgraph_msgs.msg import Clock

            self._clock_cls = Clock
            self._clock_pub = self.create_publisher(
                Clock, CLOCK_TOPIC, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.published = 0
        self._last_clock = -1
        self.done = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="lauv_replay", daemon=True)
        self._thread.start()
        self.get_logger().info(
            f"replaying {len(self.plan.messages)} messages on {len(self.plan.topics)} topics of "
            f"{self.config.input} at rate {self.config.rate}"
            + (" with /clock" if self.config.clock else "") + (" in a loop" if self.config.loop else ""))

    def _read_parameters(self) -> ReplayConfig:
        v = declare_table(self, PARAMS)
        split = lambda s: tuple(x for x in str(s).replace(",", " ").split() if x)  # noqa: E731
        try:
            remaps = tuple(parse_remaps(split(v["remap"])))
        except ReplayError as exc:
            raise ParameterError("remap", v["remap"], str(exc)) from None
        return ReplayConfig(input=v["input"], rate=float(v["rate"]), loop=bool(v["loop"]),
                            start_offset_s=float(v["start_offset_s"]), clock=bool(v["clock"]),
                            topics=split(v["topics"]), remap=remaps,
                            wait_for_subscribers_s=float(v["wait_for_subscribers_s"]),
                            consumers=split(v["consumers"]), partial=bool(v["partial"]))

    # ------------------------------------------------------------------ playback
    def _publish_clock(self, ns: int) -> None:
        self._last_clock = int(ns)
        msg = self._clock_cls()
        msg.clock.sec, msg.clock.nanosec = divmod(int(ns), 1_000_000_000)
        self._clock_pub.publish(msg)

    def _consumers_missing(self) -> list[str]:
        """Named consumers not yet ready (see the module docstring), with the reason."""
        out = []
        for c in self.config.consumers:
            topics = []
            for t, pub in self._pubs.items():
                infos = self.get_subscriptions_info_by_topic(pub.topic_name)
                if any(consumer_matches(c, i.node_name, i.node_namespace) for i in infos):
                    topics.append(pub.topic_name)
                    if pub.get_subscription_count() < len(infos):
                        out.append(f"{c} ({pub.topic_name} not matched yet)")
                        break
            else:
                if not topics:
                    out.append(f"{c} (no subscription on a replayed topic)")
        return out

    def _wait_subscribers(self) -> None:
        limit = self.config.wait_for_subscribers_s
        if limit <= 0:
            return
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline and not self._stop.is_set():
            if self.config.consumers:
                if not self._consumers_missing():
                    self.get_logger().info(f"consumers ready: {' '.join(self.config.consumers)}")
                    return
            elif all(p.get_subscription_count() > 0 for p in self._pubs.values()):
                return
            time.sleep(0.01)
        if self._stop.is_set():
            return
        if self.config.consumers:
            self.get_logger().warning(f"starting without consumers: {self._consumers_missing()}")
            return
        missing = [t for t, p in self._pubs.items() if p.get_subscription_count() == 0]
        if missing:
            self.get_logger().warning(f"starting without subscribers on {missing}")

    def _sleep_until(self, target: float, clock_from: tuple | None, cap_ns: int = 0) -> None:
        """Sleep (wall) until ``target``; with ``clock_from = (wall0, log0)`` publish /clock
        ticks on the way, never beyond ``cap_ns`` (the next message's log time)."""
        period = 1.0 / CLOCK_RATE_HZ
        while not self._stop.is_set():
            left = target - time.monotonic()
            if left <= 0:
                return
            if clock_from is not None and left > period:
                time.sleep(period)
                wall0, log0 = clock_from
                tick = log0 + int((time.monotonic() - wall0) * self.config.rate * 1e9)
                if tick < cap_ns and tick > self._last_clock:
                    self._publish_clock(tick)
            else:
                # a plain sleep: the scheduler favours a thread waking from sleep, while a
                # polling one loses its turn to other processes on a loaded machine
                time.sleep(left)

    def _run(self) -> None:
        try:
            self._wait_subscribers()
            msgs = self.plan.messages
            rate = self.config.rate
            while not self._stop.is_set():
                wall0 = time.monotonic()
                log0 = msgs[0].log_time_ns
                self._last_clock = -1
                for m in msgs:
                    if self._stop.is_set():
                        break
                    target = wall0 + (m.log_time_ns - log0) * 1e-9 / rate
                    self._sleep_until(target, (wall0, log0) if self._clock_pub is not None else None,
                                      m.log_time_ns)
                    if self._clock_pub is not None and m.log_time_ns > self._last_clock:
                        self._publish_clock(m.log_time_ns)
                    self._pubs[m.topic].publish(m.data)
                    self.published += 1
                if not self.config.loop:
                    break
        except Exception as exc:  # noqa: BLE001 - report, never die silently
            if not self._stop.is_set():
                self.get_logger().error(f"replay stopped: {exc}")
        finally:
            self.done.set()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)


def _spin_until_done(node: ReplayNode) -> None:
    """Spin until the playback is done or a signal is recorded (then ``_stop`` ends it)."""
    from rclpy.executors import SingleThreadedExecutor

    from lauv_msgs_py.spin import interrupted

    ex = SingleThreadedExecutor()
    ex.add_node(node)
    while rclpy.ok() and not node.done.is_set() and not interrupted():
        ex.spin_once(timeout_sec=0.05)
    # let reliable transport deliver the tail before the publishers go away
    t_end = time.monotonic() + 0.5
    while rclpy.ok() and time.monotonic() < t_end and not interrupted():
        ex.spin_once(timeout_sec=0.05)


def _stop(node) -> None:
    node.stop()


def _log_bad_parameter(name: str, exc: Exception) -> None:
    rclpy.logging.get_logger(name).error(f"bad parameter: {exc}")


def main(args=None) -> int:
    """Console script ``lauv_replay`` (parameters: ``lauv config dump lauv_replay``)."""
    return run_node(ReplayNode, NODE_NAME, args, spin=_spin_until_done, finish=_stop,
                    report=_log_bad_parameter)


class _ArgParser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2
        raise ReplayError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _ArgParser(prog="lauv replay", description="Republish a recording with its original timing.")
    p.add_argument("mcap", help="the recording (run.mcap)")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    p.add_argument("--loop", action="store_true", help="start again at the end")
    p.add_argument("--start", type=float, default=0.0, metavar="S", help="skip the first S seconds")
    p.add_argument("--clock", action="store_true", help="publish /clock from the recording's log times")
    p.add_argument("--topics", nargs="+", default=[], metavar="T", help="only these topics (names or globs)")
    p.add_argument("--remap", nargs="+", action="extend", default=[], metavar="FROM:=TO",
                   help="publish topic FROM as TO")
    p.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S",
                   help="wait up to S s (wall) for a subscriber on every topic before starting")
    p.add_argument("--consumers", nargs="+", default=[], metavar="NODE",
                   help="with --wait-for-subscribers: wait for these nodes (name or /ns/name) to "
                   "subscribe and be matched, not for any subscriber")
    p.add_argument("--partial", action="store_true", help="accept a truncated recording")
    return p


def cli_main(argv=None) -> int:
    """``lauv replay``: 0 when done, 2 (one line on stderr) on bad input. ``--ros-args ...``
    after the options goes to rclpy (e.g. ``-r __ns:=/replay``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = []
    if "--ros-args" in argv:
        i = argv.index("--ros-args")
        argv, ros_args = argv[:i], argv[i:]
    try:
        args = build_parser().parse_args(argv)
        cfg = ReplayConfig(input=args.mcap, rate=args.rate, loop=args.loop, start_offset_s=args.start,
                           clock=args.clock, topics=tuple(args.topics),
                           remap=tuple(parse_remaps(args.remap)),
                           wait_for_subscribers_s=args.wait_for_subscribers,
                           consumers=tuple(args.consumers), partial=args.partial)
        plan(cfg)  # validate before any ROS work
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    except ParameterError as exc:
        opt = {"rate": "--rate", "start_offset_s": "--start", "input": "RUN.mcap",
               "wait_for_subscribers_s": "--wait-for-subscribers",
               "consumers": "--consumers"}.get(exc.key, exc.key)
        print(f"lauv replay: error: {opt} {exc.value!r}: {exc.reason}", file=sys.stderr)
        return 2
    except bagmod.BagError as exc:
        print(f"lauv replay: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - never a traceback for bad input
        print(f"lauv replay: error: {type(exc).__name__}: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    overrides = [Parameter("input", value=cfg.input), Parameter("rate", value=float(cfg.rate)),
                 Parameter("loop", value=cfg.loop), Parameter("start_offset_s", value=float(cfg.start_offset_s)),
                 Parameter("clock", value=cfg.clock), Parameter("topics", value=" ".join(cfg.topics)),
                 Parameter("remap", value=" ".join(f"{a}:={b}" for a, b in cfg.remap)),
                 Parameter("wait_for_subscribers_s", value=float(cfg.wait_for_subscribers_s)),
                 Parameter("consumers", value=" ".join(cfg.consumers)),
                 Parameter("partial", value=cfg.partial)]
    return run_node(lambda: ReplayNode(parameter_overrides=overrides), NODE_NAME,
                    ["lauv_replay", *ros_args], spin=_spin_until_done, finish=_stop,
                    report=lambda _name, exc: print(f"lauv replay: error: {exc}".splitlines()[0],
                                                    file=sys.stderr))


if __name__ == "__main__":
    sys.exit(cli_main())
