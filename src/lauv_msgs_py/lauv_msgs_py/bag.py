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
``lauv_recorder`` (written by the recorder at start: wall-clock start time, software version;
again at a clean close: counts, drops, clock spans), ``lauv_recover`` (written by
:func:`recover`: what was rewritten from a cut file).

A file cut short (SIGKILL, power loss) has no summary, no footer and no closing magic: MCAP
readers that seek to the footer reject it. :func:`scan_records` reads every record up to the
cut (and the decompressible prefix of a cut chunk); :func:`recover` rewrites them into a
complete file (summary, statistics, chunk/message/metadata indexes, footer).
"""
from __future__ import annotations

import importlib
import io
import json
import struct
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (Attachment, AttachmentIndex, Channel, Chunk, ChunkIndex, DataEnd, Footer,
                          Header, Message, MessageIndex, Metadata, MetadataIndex, Schema,
                          Statistics, SummaryOffset)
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
RECOVER_RECORD = "lauv_recover"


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


# --------------------------------------------------------------------------- record scan
_RECORD_READERS = {
    Opcode.HEADER: Header.read, Opcode.FOOTER: Footer.read, Opcode.SCHEMA: Schema.read,
    Opcode.CHANNEL: Channel.read, Opcode.CHUNK: Chunk.read, Opcode.MESSAGE_INDEX: MessageIndex.read,
    Opcode.CHUNK_INDEX: ChunkIndex.read, Opcode.ATTACHMENT: Attachment.read,
    Opcode.ATTACHMENT_INDEX: AttachmentIndex.read, Opcode.STATISTICS: Statistics.read,
    Opcode.METADATA: Metadata.read, Opcode.METADATA_INDEX: MetadataIndex.read,
    Opcode.SUMMARY_OFFSET: SummaryOffset.read, Opcode.DATA_END: DataEnd.read,
}


class _Cut(Exception):
    """A record extends past the end of the data."""


def _parse(opcode: int, body: bytes):
    """One record from its body (``None`` for an unknown opcode, skipped as the spec says)."""
    stream = ReadDataStream(io.BytesIO(body))
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    reader = _RECORD_READERS.get(opcode)
    return None if reader is None else reader(stream)


def _record_at(data, pos: int, end: int) -> tuple[int, int]:
    """(opcode, end of the body) of the record at ``pos`` (opcode byte, uint64 length, body);
    raises :class:`_Cut` if its header or body runs past ``end``."""
    if pos + 9 > end:
        raise _Cut(pos)
    (length,) = struct.unpack_from("<Q", data, pos + 1)
    body_end = pos + 9 + length
    if body_end > end:
        raise _Cut(pos)
    return data[pos], body_end


def _split_chunk(data: bytes, out: list) -> None:
    """Append the schema, channel and message records of uncompressed chunk ``data`` to
    ``out`` (other opcodes are skipped); raises :class:`_Cut` if the last record is cut."""
    pos, end = 0, len(data)
    while pos < end:
        opcode, body_end = _record_at(data, pos, end)
        if opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            out.append(_parse(opcode, bytes(data[pos + 9:body_end])))
        pos = body_end


def _decompress(chunk: Chunk, partial: bool) -> bytes:
    """The chunk's records; with ``partial`` the decodable prefix of cut compressed data."""
    if chunk.compression == "zstd":
        import zstandard

        if partial:
            return zstandard.ZstdDecompressor().decompressobj().decompress(chunk.data)
        return zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=chunk.uncompressed_size)
    if chunk.compression == "lz4":
        import lz4.frame

        if partial:
            return lz4.frame.LZ4FrameDecompressor().decompress(chunk.data)
        return lz4.frame.decompress(chunk.data)
    if chunk.compression == "":
        return chunk.data
    raise BagError(f"unsupported chunk compression '{chunk.compression}'")


@dataclass
class RecordScan:
    """Every readable record of an MCAP file, in file order, chunks opened (their schemas,
    channels and messages in place of the chunk record).

    ``complete``: the footer and the closing magic were read. ``error``: why reading stopped
    before them ('' if complete). ``salvaged``: records taken from the decodable prefix of a
    chunk cut short (the file ended inside it)."""

    records: list = field(default_factory=list)
    complete: bool = False
    error: str = ""
    salvaged: int = 0


def scan_records(raw: bytes) -> RecordScan:
    """Read ``raw`` (a whole MCAP file, clean or cut) record by record up to the first record
    that is cut or corrupt. Chunk CRCs are checked; a chunk that fails its CRC ends the scan."""
    if len(raw) < len(MAGIC) or raw[:len(MAGIC)] != MAGIC:
        raise BagError("not an MCAP file (no MCAP magic)")
    out = RecordScan()
    pos, end = len(MAGIC), len(raw)
    view = memoryview(raw)
    try:
        while pos < end:
            try:
                opcode, body_end = _record_at(raw, pos, end)
                rec = _parse(opcode, bytes(view[pos + 9:body_end]))
            except _Cut:
                if raw[pos] == Opcode.CHUNK and pos + 9 + 40 <= end:
                    out.salvaged = _salvage_chunk(bytes(view[pos + 9:end]), out.records)
                out.error = f"the file ends inside a record at byte {pos} of {end}"
                return out
            start, pos = pos, body_end
            if isinstance(rec, Chunk):
                data = _decompress(rec, partial=False)
                if rec.uncompressed_crc and zlib.crc32(data) != rec.uncompressed_crc:
                    out.error = f"chunk at byte {start} fails its CRC"
                    return out
                try:
                    _split_chunk(data, out.records)
                except _Cut:
                    out.error = f"a record of the chunk at byte {start} is cut"
                    return out
            elif rec is not None:
                out.records.append(rec)
                if isinstance(rec, Footer):
                    if raw[pos:pos + len(MAGIC)] == MAGIC:
                        out.complete = True
                    else:
                        out.error = "no closing magic after the footer"
                    return out
        out.error = f"the file ends after {end} bytes without a footer"
    except Exception as exc:  # noqa: BLE001 - McapError, zstd/lz4/struct errors of a corrupt record
        out.error = f"{type(exc).__name__}: {exc}".splitlines()[0] + f" (at byte {pos})"
    return out


def _salvage_chunk(body: bytes, records: list) -> int:
    """Records of a chunk whose body is cut short: decode the prefix, keep whole records."""
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
        data = _decompress(chunk, partial=True)
    except Exception:  # noqa: BLE001 - nothing decodable
        return 0
    got: list = []
    try:
        _split_chunk(data, got)
    except Exception:  # noqa: BLE001 - _Cut or a corrupt record: keep the whole ones before it
        pass
    records.extend(got)
    return len(got)


def recover(src: str | Path, dst: str | Path, compression: str = "zstd",
            chunk_size: int = 1 << 20) -> dict:
    """Rewrite every readable record of ``src`` (:func:`scan_records`) into ``dst``, a complete
    MCAP file: the same header profile, schemas, channels, messages (file order, times and bytes
    unchanged), metadata and attachments, then a summary (schemas, channels, statistics), chunk,
    message, metadata and attachment indexes, summary offsets and the footer. Appends a
    ``lauv_recover`` metadata record (source, its size, why it ended, counts). ``dst`` is written
    to a temporary file and renamed, so it is never a half-written file. Returns the counts."""
    src, dst = Path(src), Path(dst)
    try:
        raw = src.read_bytes()
    except OSError as exc:
        raise BagError(f"cannot read {src}: {exc.strerror}") from None
    if dst.exists() and dst.resolve() == src.resolve():
        raise BagError("the output must not be the input")
    try:
        scan = scan_records(raw)
    except BagError as exc:
        raise BagError(f"{src}: {exc}") from None
    if compression not in _COMPRESSION:
        raise BagError(f"unknown compression '{compression}' (zstd, lz4 or none)")
    tmp = dst.with_name(f".{dst.name}.recover-tmp")
    header = next((r for r in scan.records if isinstance(r, Header)), None)
    schema_ids: dict[int, int] = {0: 0}
    channel_ids: dict[int, int] = {}
    counts = {"messages": 0, "schemas": 0, "channels": 0, "metadata": 0, "attachments": 0,
              "orphan_messages": 0}
    try:
        with open(tmp, "wb") as f:
            w = Writer(f, chunk_size=int(chunk_size), compression=_COMPRESSION[compression])
            w.start(profile=header.profile if header else PROFILE,
                    library=header.library if header and header.library else LIBRARY)
            for r in scan.records:
                if isinstance(r, Schema):
                    if r.id not in schema_ids:
                        schema_ids[r.id] = w.register_schema(r.name, r.encoding, r.data)
                        counts["schemas"] += 1
                elif isinstance(r, Channel):
                    if r.id not in channel_ids and r.schema_id in schema_ids:
                        channel_ids[r.id] = w.register_channel(r.topic, r.message_encoding,
                                                               schema_ids[r.schema_id], dict(r.metadata))
                        counts["channels"] += 1
                elif isinstance(r, Message):
                    cid = channel_ids.get(r.channel_id)
                    if cid is None:
                        counts["orphan_messages"] += 1
                        continue
                    w.add_message(cid, r.log_time, r.data, r.publish_time, r.sequence)
                    counts["messages"] += 1
                elif isinstance(r, Metadata):
                    w.add_metadata(r.name, dict(r.metadata))
                    counts["metadata"] += 1
                elif isinstance(r, Attachment):
                    w.add_attachment(r.create_time, r.log_time, r.name, r.media_type, r.data)
                    counts["attachments"] += 1
            summary = {"source": str(src), "source_bytes": len(raw),
                       "source_complete": scan.complete, "source_error": scan.error,
                       "salvaged_from_cut_chunk": scan.salvaged, **counts,
                       "recovered_wall_ns": time.time_ns()}
            w.add_metadata(RECOVER_RECORD, {k: (v if isinstance(v, str) else json.dumps(v))
                                            for k, v in summary.items()})
            w.finish()
        tmp.replace(dst)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise BagError(f"cannot write {dst}: {exc.strerror}") from None
    return summary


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
        self.salvaged = 0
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
        scan = scan_records(raw)
        for rec in scan.records:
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
            elif isinstance(rec, Header):
                self.profile = rec.profile
        self.complete = scan.complete
        self.truncated = not scan.complete
        self.error = scan.error
        self.salvaged = scan.salvaged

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
