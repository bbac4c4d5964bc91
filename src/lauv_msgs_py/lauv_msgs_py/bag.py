"""MCAP recordings in the ROS 2 profile, written and read the way rosbag2's MCAP storage does.

File layout: profile ``ros2``; one schema per type named ``pkg/msg/Type`` with encoding
``ros2msg`` and the full definition (every nested dependency, :mod:`lauv_msgs_py.core.msgdef`);
channels with message encoding ``cdr`` and metadata ``offered_qos_profiles`` (rosbag2 YAML,
integer enums); ``log_time`` = receive time on the ROS clock in use, ``publish_time`` = the
header stamp where the type starts with a ``std_msgs/Header`` (else the log time). Chunks are
zstd-compressed and closed when they exceed ``chunk_size`` bytes or ``max_chunk_age_s``
seconds, then flushed to the OS, so a process killed with SIGKILL loses at most the open chunk.
A clean :meth:`BagWriter.close` writes the summary (statistics, indexes).

Run metadata records (MCAP ``Metadata``, string -> string maps) used by the project:
``lauv_run`` (scenario, law, nav, seed, software_version, ...), ``lauv_parameters``
(node name -> parameter YAML), ``lauv_vehicle`` / ``lauv_scenario`` (file path and text),
``lauv_recorder`` (written by the recorder at clean close: counts, drops, clock spans).
"""
from __future__ import annotations

import importlib
import io
import json
import struct
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

from mcap.records import Channel, DataEnd, Footer, Header, Metadata, Message, Schema, Statistics
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from lauv_msgs_py.core import msgdef

PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
LIBRARY = "lauv_msgs_py.bag"
MAGIC = b"\x89MCAP0\r\n"

# metadata record names (see module docstring)
RUN_RECORD = "lauv_run"
PARAMETERS_RECORD = "lauv_parameters"
VEHICLE_RECORD = "lauv_vehicle"
SCENARIO_RECORD = "lauv_scenario"
RECORDER_RECORD = "lauv_recorder"


class BagError(Exception):
    """A recording cannot be written or read (the message is one line, fit for a CLI)."""


def header_stamp_ns(data: bytes) -> int | None:
    """Stamp (ns) of a CDR-serialised message whose first field is a std_msgs/Header."""
    if len(data) < 12:
        return None
    fmt = "<iI" if data[1] == 1 else ">iI"
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nsec


_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE, "": CompressionType.NONE}


class BagWriter:
    """Write one MCAP file in the ROS 2 profile.

    ``chunk_size``: bytes of uncompressed records per chunk (default 32 KiB);
    ``max_chunk_age_s``: a chunk older than this is closed on the next write or
    :meth:`flush_if_due` call (default 0.2 s wall time).
    """

    def __init__(self, path: str | Path, compression: str = "zstd", chunk_size: int = 32768,
                 max_chunk_age_s: float = 0.2):
        if compression not in _COMPRESSION:
            raise BagError(f"unknown compression '{compression}' (zstd, lz4 or none)")
        self.path = Path(path)
        try:
            self._file = open(self.path, "wb")
        except OSError as exc:
            raise BagError(f"cannot write {self.path}: {exc.strerror}") from None
        self._writer = Writer(self._file, chunk_size=int(chunk_size),
                              compression=_COMPRESSION[compression])
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._file.flush()
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._header_types: dict[str, bool] = {}
        self._types: dict[str, str] = {}
        self.counts: dict[str, int] = {}
        self.max_chunk_age_s = float(max_chunk_age_s)
        self._chunk_open_since: float | None = None
        self._closed = False

    # ------------------------------------------------------------------ topics
    def add_topic(self, topic: str, type_name: str, qos_profiles: Iterable[dict] | None = None,
                  extra_metadata: dict | None = None) -> int:
        """Register ``topic`` of ``pkg/msg/Type`` (once); returns its channel id."""
        if topic in self._channels:
            return self._channels[topic]
        type_name = msgdef.normalize_type(type_name)
        if type_name not in self._schemas:
            try:
                text = msgdef.full_definition(type_name)
            except (FileNotFoundError, ValueError) as exc:
                raise BagError(f"no message definition for {type_name}: {exc}") from None
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding=SCHEMA_ENCODING, data=text.encode())
            self._header_types[type_name] = msgdef.has_leading_header(type_name)
        meta = {"offered_qos_profiles": msgdef.qos_profiles_yaml(qos_profiles or [])}
        meta.update(extra_metadata or {})
        cid = self._writer.register_channel(topic=topic, message_encoding=MESSAGE_ENCODING,
                                            schema_id=self._schemas[type_name], metadata=meta)
        self._channels[topic] = cid
        self._types[topic] = type_name
        self.counts[topic] = 0
        return cid

    def has_topic(self, topic: str) -> bool:
        return topic in self._channels

    # ---------------------------------------------------------------- messages
    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None,
              sequence: int = 0) -> None:
        """Append CDR bytes on a registered topic."""
        if self._closed:
            raise BagError("write on a closed recording")
        cid = self._channels.get(topic)
        if cid is None:
            raise BagError(f"topic {topic} was not registered with add_topic")
        if publish_time_ns is None:
            publish_time_ns = (header_stamp_ns(data) if self._header_types[self._types[topic]]
                               else None)
            if publish_time_ns is None or publish_time_ns < 0:
                publish_time_ns = log_time_ns
        self._writer.add_message(channel_id=cid, log_time=int(log_time_ns), data=bytes(data),
                                 publish_time=int(publish_time_ns), sequence=int(sequence))
        self.counts[topic] += 1
        now = time.monotonic()
        if self._chunk_open_since is None:
            self._chunk_open_since = now
        elif now - self._chunk_open_since >= self.max_chunk_age_s:
            self.flush()

    def write_message(self, topic: str, msg, log_time_ns: int,
                      publish_time_ns: int | None = None) -> None:
        """Serialise a ROS message (rclpy.serialization) and append it."""
        from rclpy.serialization import serialize_message

        self.write(topic, serialize_message(msg), log_time_ns, publish_time_ns)

    def add_metadata(self, name: str, data: dict) -> None:
        """Append a metadata record; values that are not strings are stored as JSON."""
        if self._closed:
            raise BagError("metadata on a closed recording")
        record = {str(k): (v if isinstance(v, str) else json.dumps(v)) for k, v in data.items()}
        self._writer.add_metadata(name, record)
        self._file.flush()

    def flush(self) -> None:
        """Close the open chunk and push everything to the OS."""
        if not self._closed:
            self._writer.flush()
            self._chunk_open_since = None

    def flush_if_due(self) -> None:
        """Close the open chunk if it is older than ``max_chunk_age_s`` (call from a timer)."""
        if (self._chunk_open_since is not None
                and time.monotonic() - self._chunk_open_since >= self.max_chunk_age_s):
            self.flush()

    def close(self) -> None:
        """Write the summary section (schemas, channels, statistics, indexes) and close."""
        if self._closed:
            return
        self._writer.finish()
        self._file.close()
        self._closed = True

    def abort(self) -> None:
        """Flush and close WITHOUT the summary: the file a killed recorder leaves (for tests)."""
        if not self._closed:
            self.flush()
            self._file.close()
            self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# --------------------------------------------------------------------------- reading
@dataclass
class TopicInfo:
    """One recorded channel: topic, type, QoS profiles as recorded, schema text, count."""

    topic: str
    type_name: str
    qos_profiles: list = field(default_factory=list)
    schema_text: str = ""
    message_count: int = 0
    metadata: dict = field(default_factory=dict)


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: CDR bytes and its two times (ns)."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes
    sequence: int = 0


class BagReader:
    """Read a whole recording (clean or truncated) in one linear pass.

    A file cut short (a killed recorder) yields every message of its completed chunks;
    ``complete`` tells whether the summary and footer were found, ``truncated`` whether the
    data ended in the middle of a record. Raises :class:`BagError` for a file that is not MCAP.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        try:
            raw = self.path.read_bytes()
        except OSError as exc:
            raise BagError(f"cannot read {self.path}: {exc.strerror}") from None
        if len(raw) < len(MAGIC) or raw[:len(MAGIC)] != MAGIC:
            raise BagError(f"{self.path} is not an MCAP file")
        self.profile = ""
        self.topics: dict[str, TopicInfo] = {}
        self.metadata: dict[str, dict] = {}
        self.metadata_records: list[tuple[str, dict]] = []
        self.statistics: Statistics | None = None
        self.messages: list[BagMessage] = []
        self.complete = False
        self.truncated = False
        self.error = ""
        self._read(raw)

    def _read(self, raw: bytes) -> None:
        schemas: dict[int, Schema] = {}
        channels: dict[int, tuple[TopicInfo, str]] = {}
        reader = StreamReader(io.BytesIO(raw), skip_magic=False)
        try:
            for rec in reader.records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    if rec.id in channels:
                        continue
                    schema = schemas.get(rec.schema_id)
                    type_name = schema.name if schema is not None else ""
                    info = self.topics.get(rec.topic)
                    if info is None:
                        qos = []
                        text = rec.metadata.get("offered_qos_profiles", "")
                        if text:
                            try:
                                qos = msgdef.parse_qos_profiles_yaml(text)
                            except Exception:  # noqa: BLE001 - a bad YAML only loses QoS
                                qos = []
                        info = TopicInfo(rec.topic, type_name, qos,
                                         schema.data.decode(errors="replace") if schema else "",
                                         0, dict(rec.metadata))
                        self.topics[rec.topic] = info
                    channels[rec.id] = (info, type_name)
                elif isinstance(rec, Message):
                    entry = channels.get(rec.channel_id)
                    if entry is None:
                        continue
                    info, type_name = entry
                    info.message_count += 1
                    self.messages.append(BagMessage(info.topic, type_name, rec.log_time,
                                                    rec.publish_time, rec.data, rec.sequence))
                elif isinstance(rec, Metadata):
                    self.metadata_records.append((rec.name, dict(rec.metadata)))
                    self.metadata.setdefault(rec.name, {}).update(rec.metadata)
                elif isinstance(rec, Statistics):
                    self.statistics = rec
                elif isinstance(rec, Footer):
                    self.complete = True
                elif isinstance(rec, DataEnd):
                    pass
                elif isinstance(rec, Header):
                    self.profile = rec.profile
        except Exception as exc:  # noqa: BLE001 - McapError, EOF, zstd/lz4 errors on a cut chunk
            self.truncated = True
            self.complete = False
            self.error = f"{type(exc).__name__}: {exc}".splitlines()[0]
        if not self.complete and not self.truncated:
            self.truncated = True

    # ------------------------------------------------------------------ helpers
    def iter_messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Messages in log-time order (stable), optionally only on ``topics``."""
        wanted = None if topics is None else set(topics)
        for m in sorted(self.messages, key=lambda m: m.log_time_ns):
            if wanted is None or m.topic in wanted:
                yield m

    def count(self, topic: str | None = None) -> int:
        if topic is None:
            return len(self.messages)
        info = self.topics.get(topic)
        return info.message_count if info else 0

    def find_topic(self, name: str) -> str | None:
        """The recorded topic equal to ``name`` or ending in ``/name`` (e.g. ``truth/odometry``)."""
        if name in self.topics:
            return name
        suffix = "/" + name.lstrip("/")
        hits = sorted(t for t in self.topics if t.endswith(suffix))
        return hits[0] if hits else None

    def decoded(self, topic: str) -> list[tuple[BagMessage, object]]:
        """(record, ROS message) pairs of one topic in log-time order (rclpy deserialiser)."""
        info = self.topics.get(topic)
        if info is None:
            return []
        cls = message_class(info.type_name)
        out = []
        for m in self.iter_messages([topic]):
            out.append((m, deserialize(m.data, cls)))
        return out

    def run_info(self) -> dict:
        """The ``lauv_run`` record, values JSON-decoded where they are JSON."""
        return {k: _maybe_json(v) for k, v in self.metadata.get(RUN_RECORD, {}).items()}

    def recorder_info(self) -> dict:
        """The ``lauv_recorder`` record (present after a clean stop), JSON-decoded."""
        return {k: _maybe_json(v) for k, v in self.metadata.get(RECORDER_RECORD, {}).items()}


def _maybe_json(value: str):
    try:
        return json.loads(value)
    except (ValueError, TypeError):
        return value


def message_class(type_name: str):
    """The Python class of ``pkg/msg/Type`` (imports ``pkg.msg``)."""
    pkg, sub, name = msgdef.normalize_type(type_name).split("/")
    try:
        return getattr(importlib.import_module(f"{pkg}.{sub}"), name)
    except (ImportError, AttributeError):
        raise BagError(f"message type {type_name} is not installed") from None


def deserialize(data: bytes, cls):
    """CDR bytes -> ROS message (rclpy.serialization; no ROS graph needed)."""
    from rclpy.serialization import deserialize_message

    return deserialize_message(data, cls)
