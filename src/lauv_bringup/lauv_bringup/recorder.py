"""``lauv_recorder``: record every topic of the design (and extras) to one MCAP file.

ROS 2 profile as rosbag2's MCAP storage writes it (:mod:`lauv_msgs_py.bag`). Messages are taken
serialised (``raw=True``) and written unchanged; ``log_time`` = receive time on the node's
clock (simulated time with ``use_sim_time``), ``publish_time`` = header stamp where one exists.
Counts per topic, detects loss (DDS publication sequence gaps per publisher,
:mod:`lauv_bringup.core.sequence`; QoS-incompatible publishers are warned about) and, on
SIGINT/SIGTERM, writes the ``lauv_recorder`` metadata record, the summary (with a channel for
every subscribed topic, messages or not), and logs the counts. At start it writes a
``lauv_recorder`` record with the wall-clock start time and the software version, so a file
cut by SIGKILL is dated too.

Run metadata: parameter ``metadata_file`` (JSON or YAML file) or ``metadata_json`` (string),
both an object ``{record_name: {key: value}}``, e.g. ``{"lauv_run": {"scenario": "default",
"law": "smc", "nav": "gps", "seed": 1, "software_version": "0.1.0"}}``; written at start.
"""
from __future__ import annotations

import fnmatch
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from lauv_bringup.core.sequence import SequenceStreams
from lauv_msgs_py import bag as bagmod
from lauv_msgs_py import diagnostics
from lauv_msgs_py.core import diagnostics as diag
from lauv_msgs_py.core import lockstep, msgdef
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.topics import CLOCK, SENSOR_TOPICS, TOPIC_TABLE, TRUTH_ODOMETRY, QosSpec
from lauv_msgs_py.parameters import declare_table
from lauv_msgs_py.qos import sensor_qos_spec

from lauv_bringup.core.nodeparams import RECORDER_PARAMS as PARAMS, RecorderParams

NODE_NAME = lockstep.RECORDER
_IGNORED = ("/rosout", "/parameter_events")
#: the parameter defaults (lauv_bringup.core.nodeparams.RecorderParams)
_D = RecorderParams()



@dataclass(frozen=True)
class RecorderConfig:
    """Recorder settings (the node's parameters)."""

    output: str = _D.output                   # path of the MCAP file written
    extra_topics: tuple = ()                           # more topics (names or globs), relative or absolute
    record_all: bool = _D.record_all            # also every topic under the node namespace
    compression: str = _D.compression           # zstd | lz4 | none
    chunk_size: int = _D.chunk_size             # bytes (uncompressed) per chunk
    max_chunk_age_s: float = _D.max_chunk_age_s    # s wall, a chunk is closed after this
    queue_depth: int = _D.queue_depth           # messages, subscription history depth
    discovery_period_s: float = _D.discovery_period_s    # s, graph poll for extras
    metadata: dict = field(default_factory=dict)       # {record: {key: value}} written at start
    lockstep: bool = _D.lockstep                # sensors/* reliable (lockstep) or best effort

    def __post_init__(self):
        if not self.output:
            raise ParameterError("output", self.output, "must name a file")
        if self.compression not in ("zstd", "lz4", "none"):
            raise ParameterError("compression", self.compression, "must be zstd, lz4 or none")
        if not 1024 <= int(self.chunk_size) <= 64 * 2**20:
            raise ParameterError("chunk_size", self.chunk_size, "must be in [1024, 64 MiB]")
        if not 0.01 <= float(self.max_chunk_age_s) <= 60.0:
            raise ParameterError("max_chunk_age_s", self.max_chunk_age_s, "must be in [0.01, 60] s")
        if not 1 <= int(self.queue_depth) <= 100000:
            raise ParameterError("queue_depth", self.queue_depth, "must be in [1, 100000]")
        if not 0.05 <= float(self.discovery_period_s) <= 60.0:
            raise ParameterError("discovery_period_s", self.discovery_period_s, "must be in [0.05, 60] s")
        for name, rec in self.metadata.items():
            if not isinstance(rec, dict):
                raise ParameterError("metadata_json", name, "each record must be an object of key: value")


def load_metadata(metadata_file: str, metadata_json: str) -> dict:
    """Merge the records of ``metadata_file`` (JSON/YAML) and ``metadata_json`` (string)."""
    out: dict = {}
    if metadata_file:
        try:
            text = Path(metadata_file).read_text()
        except OSError as exc:
            raise ParameterError("metadata_file", metadata_file, f"cannot read: {exc.strerror}") from None
        try:
            import yaml

            data = yaml.safe_load(text) or {}
        except Exception as exc:  # noqa: BLE001 - report any YAML/JSON error by name
            raise ParameterError("metadata_file", metadata_file, f"not JSON/YAML: {exc}") from None
        if not isinstance(data, dict):
            raise ParameterError("metadata_file", metadata_file, "must hold an object {record: {key: value}}")
        out.update(data)
    if metadata_json:
        try:
            data = json.loads(metadata_json)
        except ValueError as exc:
            raise ParameterError("metadata_json", metadata_json, f"not JSON: {exc}") from None
        if not isinstance(data, dict):
            raise ParameterError("metadata_json", metadata_json, "must be an object {record: {key: value}}")
        for name, record in data.items():
            if isinstance(record, dict) and isinstance(out.get(name), dict):
                out[name] = {**out[name], **record}
            else:
                out[name] = record
    return out


def qos_to_dict(qos) -> dict:
    """rclpy QoSProfile -> profile mapping for :func:`msgdef.qos_profiles_yaml` (integer enums)."""
    def ns(d):
        try:
            return int(d.nanoseconds)
        except AttributeError:
            return None
    return {"history": int(qos.history), "depth": int(qos.depth),
            "reliability": int(qos.reliability), "durability": int(qos.durability),
            "liveliness": int(qos.liveliness), "deadline_ns": ns(qos.deadline),
            "lifespan_ns": ns(qos.lifespan),
            "liveliness_lease_duration_ns": ns(qos.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": bool(qos.avoid_ros_namespace_conventions)}


@dataclass
class TopicStats:
    """What the recorder saw on one topic."""

    type_name: str
    received: int = 0
    written: int = 0
    gaps: int = 0          # messages missing in publication sequence numbers
    write_errors: int = 0
    seqs: SequenceStreams = field(default_factory=SequenceStreams)
    spec: QosSpec | None = None


class RecorderNode(Node):
    """Subscribes to every topic of ``TOPIC_TABLE`` (+ extras) and writes them to MCAP."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.config = self._read_parameters()
        self._stats: dict[str, TopicStats] = {}
        self.diagnostics = diagnostics.attach(self, "recording", self._diagnostics)
        self._subs = {}
        self._first = None  # (ros_ns, wall_ns) of the first message on a running clock
        self._last = None
        self._wall_start_ns = time.time_ns()
        try:
            Path(self.config.output).parent.mkdir(parents=True, exist_ok=True)
            self._bag = bagmod.BagWriter(self.config.output, self.config.compression,
                                         self.config.chunk_size, self.config.max_chunk_age_s)
        except (bagmod.BagError, OSError) as exc:
            raise ParameterError("output", self.config.output, str(exc)) from None
        for name, record in self.config.metadata.items():
            self._bag.add_metadata(str(name), record)
        self._bag.add_metadata(bagmod.RECORDER_RECORD, self.start_record())
        # /clock first: within one executor batch its callback then runs before the others
        self._clock_topic = self.resolve_topic_name(CLOCK)
        self._clock_marks: list[tuple[int, int]] = []   # (arrival wall ns, clock ns), recent
        for topic, type_name, spec in sorted(TOPIC_TABLE, key=lambda row: row[0] != CLOCK):
            if topic in SENSOR_TOPICS:
                spec = sensor_qos_spec(self.config.lockstep)
            self._subscribe(self.resolve_topic_name(topic), type_name, spec)
        # extras (names or globs) are subscribed once the graph tells their type
        self._patterns = [p for p in self.config.extra_topics if p]
        self._discover()
        # housekeeping on the wall clock: simulated time may be paused, slow or fast
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.05, self._bag.flush_if_due, clock=wall)
        self._incompatible_seen: set = set()
        self.create_timer(2.0, self._check_incompatible, clock=wall)
        if self._patterns or self.config.record_all:
            self.create_timer(self.config.discovery_period_s, self._discover, clock=wall)
        self.get_logger().info(
            f"recording {len(self._subs)} topics to {self.config.output}"
            + (f" (+ extras {self._patterns})" if self._patterns else "")
            + (" (+ all under namespace)" if self.config.record_all else ""))

    # ------------------------------------------------------------------ parameters
    def _read_parameters(self) -> RecorderConfig:
        p = declare_table(self, PARAMS)
        mfile, mjson = p["metadata_file"], p["metadata_json"]
        extras = tuple(t for t in str(p["extra_topics"]).replace(",", " ").split() if t)
        return RecorderConfig(output=p["output"], extra_topics=extras, record_all=p["record_all"],
                              compression=p["compression"], chunk_size=p["chunk_size"],
                              max_chunk_age_s=p["max_chunk_age_s"], queue_depth=p["queue_depth"],
                              discovery_period_s=p["discovery_period_s"],
                              metadata=load_metadata(mfile, mjson), lockstep=bool(p["lockstep"]))

    # ----------------------------------------------------------------- subscriptions
    def _subscribe(self, topic: str, type_name: str, spec: QosSpec | None) -> None:
        if topic in self._subs:
            return
        cls = bagmod.message_class(type_name)
        if spec is None:
            spec = self._adapted_spec(topic)
        depth = max(int(spec.depth), int(self.config.queue_depth))
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE if spec.reliable else ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local else DurabilityPolicy.VOLATILE)
        st = TopicStats(msgdef.normalize_type(type_name), spec=spec)
        self._stats[topic] = st

        def callback(data, info, topic=topic, st=st):
            self._on_message(topic, st, data, info)
            self._take_more(topic, st)
        # no QoS event handlers (not even rclpy's defaults): each is a waitable the executor
        # adds to every wait set, which halved the throughput; loss is detected from
        # publication sequence gaps and incompatible publishers by the periodic graph check
        sub = self.create_subscription(
            cls, topic, callback, qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False))
        self._subs[topic] = sub

    def _take_more(self, topic: str, st: TopicStats, limit: int = 256) -> None:
        """Take what else is queued on ``topic`` in this callback (as the executor's own take
        does), so a backlog costs one wait-set rebuild instead of one per message."""
        sub = self._subs.get(topic)
        if sub is None:
            return
        for _ in range(limit):
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, True)
            if taken is None:
                return
            self._on_message(topic, st, taken[0], taken[1])

    def _adapted_spec(self, topic: str) -> QosSpec:
        """rosbag2-style adaptation: reliable / transient-local only if every publisher is."""
        infos = self.get_publishers_info_by_topic(topic)
        if not infos:
            return QosSpec(reliable=True, transient_local=False, depth=10)
        rel = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        tl = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return QosSpec(reliable=rel, transient_local=tl, depth=10)

    def _check_incompatible(self) -> None:
        """Warn once per publisher whose offered QoS cannot reach the recorder's request."""
        for topic, st in self._stats.items():
            if st.spec is None:
                continue
            for info in self.get_publishers_info_by_topic(topic):
                q = info.qos_profile
                bad = []
                if st.spec.reliable and q.reliability != ReliabilityPolicy.RELIABLE:
                    bad.append("reliability")
                if st.spec.transient_local and q.durability != DurabilityPolicy.TRANSIENT_LOCAL:
                    bad.append("durability")
                key = (topic, bytes(info.endpoint_gid))
                if bad and key not in self._incompatible_seen:
                    self._incompatible_seen.add(key)
                    self.get_logger().warning(
                        f"{topic}: publisher {info.node_namespace}/{info.node_name} offers incompatible "
                        f"{' and '.join(bad)}; its messages are NOT recorded")

    def _discover(self) -> None:
        if not self._patterns and not self.config.record_all:
            return
        ns = self.get_namespace().rstrip("/") + "/"
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or name in _IGNORED or not types:
                continue
            if name.endswith("/rosout") or name.endswith("/parameter_events") or "/_" in name:
                continue
            wanted = self.config.record_all and name.startswith(ns)
            for p in self._patterns:
                full = self.resolve_topic_name(p) if not any(c in p for c in "*?[") else (
                    p if p.startswith("/") else ns + p)
                if fnmatch.fnmatchcase(name, full):
                    wanted = True
            if wanted:
                try:
                    self._subscribe(name, types[0], None)
                    self.get_logger().info(f"recording extra topic {name} [{types[0]}]")
                except bagmod.BagError as exc:
                    self.get_logger().warning(f"cannot record {name}: {exc}")

    def _log_time(self, topic: str, data: bytes, info: dict) -> int:
        """Receive time on the ROS clock in use, at the middleware's arrival stamp.

        Wall clock: the arrival stamp itself. Simulated time: the value of the last /clock
        message that ARRIVED before this message (arrival stamps, not callback order, so a
        command k received before /clock k+1 is logged at t_k even if processed later)."""
        arrival = info.get("received_timestamp") if isinstance(info, dict) else None
        clock = self.get_clock()
        if not clock.ros_time_is_active:
            return int(arrival) if arrival else clock.now().nanoseconds
        if topic == self._clock_topic:
            value = bagmod.header_stamp_ns(data)  # Clock's first field is the Time
            if arrival and value is not None:
                marks = self._clock_marks
                marks.append((int(arrival), value))
                if len(marks) > 4096:
                    del marks[:2048]
                return value
            return clock.now().nanoseconds
        self._drain_clock()
        if arrival:
            for t_arr, value in reversed(self._clock_marks):
                if t_arr <= arrival:
                    return value
        return clock.now().nanoseconds

    def _drain_clock(self) -> None:
        """Take the /clock messages already arrived, so the marks are complete."""
        st = self._stats.get(self._clock_topic)
        if st is not None:
            self._take_more(self._clock_topic, st, limit=64)

    def _on_message(self, topic: str, st: TopicStats, data: bytes, info: dict) -> None:
        now = self._log_time(topic, data, info)
        st.received += 1
        seq = info.get("publication_sequence_number") if isinstance(info, dict) else None
        if seq is not None and seq > 0:   # 0: not supported by the middleware
            gap, new = st.seqs.observe(int(seq), lambda: self.count_publishers(topic))
            if gap:
                st.gaps += gap
                self.get_logger().warning(f"{topic}: {gap} messages missing before sequence {seq}",
                                          throttle_duration_sec=1.0)
            elif new and seq > 1 and not (st.spec and st.spec.transient_local):
                self.get_logger().info(f"{topic}: first message of a publisher has publication "
                                       f"sequence {seq}: {seq - 1} were published before the "
                                       "recorder matched")
        try:
            if not self._bag.has_topic(topic):
                self._add_channel(topic, st)
            self._bag.write(topic, data, now)
            st.written += 1
        except Exception as exc:  # noqa: BLE001 - never lose silently: count and log
            st.write_errors += 1
            self.get_logger().error(f"{topic}: write failed: {exc}", throttle_duration_sec=1.0)
        if now > 0:
            wall = time.time_ns()
            if self._first is None:
                self._first = (now, wall)
            self._last = (now, wall)

    def _diagnostics(self, w) -> None:
        """/diagnostics (docs/diagnostics.md): truth/odometry and total receive rates, messages
        lost (publication sequence gaps: WARN) and write errors (ERROR)."""
        truth = self._stats.get(self.resolve_topic_name(TRUTH_ODOMETRY))
        w.rate(TRUTH_ODOMETRY, truth.received if truth else 0, w.params.expected_rate_hz)
        stats = list(self._stats.values())
        w.rate("all topics", sum(s.received for s in stats))
        w.value("messages written", sum(s.written for s in stats))
        w.events("messages lost (sequence gaps)", sum(s.gaps for s in stats))
        w.events("write errors", sum(s.write_errors for s in stats), diag.ERROR)

    def _add_channel(self, topic: str, st: TopicStats) -> None:
        """The topic's channel, with its publishers' offered QoS (the subscription's if none)."""
        infos = self.get_publishers_info_by_topic(topic)
        profiles = [qos_to_dict(i.qos_profile) for i in infos]
        if not profiles and st.spec is not None:
            profiles = [msgdef.spec_profile(st.spec.reliable, st.spec.transient_local, st.spec.depth)]
        self._bag.add_topic(topic, st.type_name, profiles)

    # --------------------------------------------------------------------- stop
    def start_record(self) -> dict:
        """The ``lauv_recorder`` record written at start: wall-clock start (ns since the Unix
        epoch and ISO 8601 UTC), software version, node, output."""
        from datetime import datetime, timezone

        from lauv_bringup.provenance import software_version

        return {"wall_start_ns": self._wall_start_ns,
                "wall_start_utc": datetime.fromtimestamp(self._wall_start_ns / 1e9, timezone.utc)
                .isoformat(timespec="milliseconds"),
                "software_version": software_version(),
                "node": self.get_fully_qualified_name(), "output": self.config.output}

    def summary(self) -> dict:
        """Counts and loss figures as stored in the ``lauv_recorder`` record."""
        counts = {t: s.received for t, s in self._stats.items()}
        written = {t: s.written for t, s in self._stats.items()}
        gaps = {t: s.gaps for t, s in self._stats.items() if s.gaps}
        errors = {t: s.write_errors for t, s in self._stats.items() if s.write_errors}
        dropped = sum(gaps.values()) + sum(errors.values())
        rtf = None
        if self._first and self._last and self._last[1] > self._first[1]:
            rtf = (self._last[0] - self._first[0]) / (self._last[1] - self._first[1])
        use_sim = bool(self.get_parameter("use_sim_time").value)
        return {"counts": counts, "written": written, "gaps": gaps,
                "write_errors": errors, "messages_received": sum(counts.values()),
                "messages_written": sum(written.values()), "messages_dropped": dropped,
                "first_ros_ns": self._first[0] if self._first else None,
                "last_ros_ns": self._last[0] if self._last else None,
                "first_wall_ns": self._first[1] if self._first else None,
                "last_wall_ns": self._last[1] if self._last else None,
                "real_time_factor": rtf, "use_sim_time": use_sim,
                "wall_start_ns": self._wall_start_ns, "wall_stop_ns": time.time_ns(),
                "output": self.config.output}

    def drain(self, executor, quiet_s: float = 0.3, max_s: float = 3.0) -> None:
        """Take what is still queued: spin until no message arrived for ``quiet_s`` (wall); also
        after a signal (``executor.take_after_signal``, where the executor has it)."""
        if hasattr(executor, "take_after_signal"):
            executor.take_after_signal = True
        t_end = time.monotonic() + max_s
        last_n, last_change = -1, time.monotonic()
        while time.monotonic() < t_end and rclpy.ok():
            executor.spin_once(timeout_sec=0.02)
            n = sum(s.received for s in self._stats.values())
            if n != last_n:
                last_n, last_change = n, time.monotonic()
            elif time.monotonic() - last_change >= quiet_s:
                break

    def close(self) -> dict:
        """Write the ``lauv_recorder`` record and the summary; log the counts. Idempotent."""
        if self._bag.closed:
            return {}
        s = self.summary()
        try:
            for topic, st in self._stats.items():   # a channel for every subscribed topic
                if not self._bag.has_topic(topic):
                    try:
                        self._add_channel(topic, st)
                    except Exception as exc:  # noqa: BLE001 - the file still closes
                        self.get_logger().warning(f"{topic}: no channel: {exc}")
            self._bag.add_metadata(bagmod.RECORDER_RECORD, s)
        finally:
            self._bag.close()
        log = self.get_logger()
        for t in sorted(self._stats):
            st = self._stats[t]
            lost = st.gaps + st.write_errors
            log.info(f"{t}: received {st.received}, written {st.written}"
                     + (f", LOST {lost}" if lost else ""))
        log.info(f"closed {self.config.output}: {s['messages_written']} messages, "
                 f"{s['messages_dropped']} dropped")
        return s


def main(args=None) -> int:
    """Console script ``lauv_recorder``; SIGINT/SIGTERM (once or repeated) drain the queues and
    close the file cleanly."""
    from lauv_msgs_py.node_main import check_parameter_names, init_ros, node_ready, teardown
    from lauv_msgs_py.spin import LeanExecutor, exit_if_interrupted, interrupted

    init_ros(args)   # signals only recorded (the loop ends at its next wake-up), local DDS
    node = None
    code = 0
    try:
        node = RecorderNode()
        check_parameter_names(node)
        node_ready(node)
        executor = LeanExecutor(node)
        while not interrupted() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        node.drain(executor, max_s=1.0)   # bounded: the process is gone within 2 s of the signal
    except ParameterError as exc:
        rclpy.logging.get_logger(NODE_NAME).error(f"bad parameter: {exc}")
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:
            if node is not None:
                node.close()
        finally:
            teardown(node, NODE_NAME, code)
    exit_if_interrupted(code)
    return code


if __name__ == "__main__":
    sys.exit(main())
