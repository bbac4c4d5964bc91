"""Helpers of the recorder/replay tests: seeded random messages, field-by-field comparison with
an independent decoder's output, publishers for every topic of the design."""
from __future__ import annotations

import re
import time

import numpy as np

_INT_RANGES = {"int8": (-128, 127), "uint8": (0, 255), "octet": (0, 255), "byte": (0, 255),
               "int16": (-2**15, 2**15 - 1), "uint16": (0, 2**16 - 1),
               "int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1),
               "int64": (-2**62, 2**62), "uint64": (0, 2**63)}
_ARRAY = re.compile(r"^(.*)\[(\d+)\]$")


def _scalar(kind: str, rng):
    if kind == "double":
        return float(rng.normal() * 100.0)
    if kind == "float":
        return float(np.float32(rng.normal() * 100.0))
    if kind in _INT_RANGES:
        lo, hi = _INT_RANGES[kind]
        v = int(rng.integers(lo, hi, endpoint=True))
        # rclpy takes an int for a byte field without complaint but serialises it wrongly
        return bytes([v]) if kind in ("octet", "byte") else v
    if kind == "boolean":
        return bool(rng.integers(0, 2))
    if kind == "string":
        return "".join(rng.choice(list("abcdefxyz_/")) for _ in range(int(rng.integers(0, 12))))
    raise KeyError(kind)


def fill_random(msg, rng, stamp_ns: int | None = None):
    """Set every field of ``msg`` (recursively) to a seeded random value; header stamps to
    ``stamp_ns`` when given. Returns ``msg``."""
    for name, kind in msg.get_fields_and_field_types().items():
        m = _ARRAY.match(kind)
        if m:
            base, n = m.group(1), int(m.group(2))
            setattr(msg, name, [_scalar(base, rng) for _ in range(n)])
        elif kind.startswith("sequence<"):
            base = kind[len("sequence<"):-1].split(",")[0]
            n = int(rng.integers(0, 4))
            if "/" in base:   # a sequence of messages (e.g. MultiArrayLayout.dim)
                from lauv_msgs_py.bag import message_class

                pkg, _, typ = base.partition("/")
                mc = message_class(f"{pkg}/msg/{typ}")
                setattr(msg, name, [fill_random(mc(), rng, stamp_ns) for _ in range(n)])
            else:
                setattr(msg, name, [_scalar(base, rng) for _ in range(n)])
        elif "/" in kind:
            sub = getattr(msg, name)
            if kind == "builtin_interfaces/Time":
                ns = int(rng.integers(0, 2**40)) if stamp_ns is None else stamp_ns
                sub.sec, sub.nanosec = divmod(ns, 1_000_000_000)
            else:
                fill_random(sub, rng, stamp_ns)
        else:
            setattr(msg, name, _scalar(kind, rng))
    return msg


def assert_same_fields(ros_msg, decoded, path: str = "") -> None:
    """Every field of ``ros_msg`` equals the same-named attribute of ``decoded`` (exactly)."""
    for name, kind in ros_msg.get_fields_and_field_types().items():
        a = getattr(ros_msg, name)
        b = getattr(decoded, name)
        where = f"{path}.{name}"
        if "/" in kind and not kind.startswith("sequence<") and not _ARRAY.match(kind):
            assert_same_fields(a, b, where)
        elif kind.startswith("sequence<") and "/" in kind:   # a sequence of messages
            assert len(a) == len(b), where
            for i, (x, y) in enumerate(zip(a, b)):
                assert_same_fields(x, y, f"{where}[{i}]")
        elif _ARRAY.match(kind) or kind.startswith("sequence<"):
            la = [x.item() if hasattr(x, "item") else x for x in list(a)]
            assert la == list(b), where
        else:
            if isinstance(a, bytes) and len(a) == 1 and isinstance(b, int):   # byte: rclpy b'\x01', mcap 1
                a = a[0]
            assert a == b, (where, a, b)


def topic_publishers(node, table, qos_profile):
    """{relative topic: (publisher, message class)} for every entry of ``table``."""
    from lauv_msgs_py.bag import message_class

    out = {}
    for topic, type_name, spec in table:
        cls = message_class(type_name)
        out[topic] = (node.create_publisher(cls, topic, qos_profile(spec)), cls)
    return out


def wait_matched(pubs, timeout: float = 20.0) -> bool:
    """True once every publisher has at least one matched subscription."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if all(p.get_subscription_count() > 0 for p, _ in pubs.values()):
            return True
        time.sleep(0.02)
    return False


WARM_SENTINEL = -1.0e300   # Float64 data of warm-up messages (stamps of the others: 1 ns)


def _warm_msg(cls, rng):
    msg = fill_random(cls(), rng, stamp_ns=1)
    if hasattr(msg, "data"):
        msg.data = [WARM_SENTINEL] if hasattr(msg, "layout") else WARM_SENTINEL
    return msg


def is_warm(m) -> bool:
    """True for a recorded warm-up message (see :func:`warm_up`)."""
    from lauv_msgs_py.bag import deserialize, message_class

    msg = deserialize(m.data, message_class(m.type_name))
    if hasattr(msg, "header"):
        return msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 1
    if hasattr(msg, "clock"):
        return msg.clock.sec == 0 and msg.clock.nanosec == 1
    data = getattr(msg, "data", None)
    if hasattr(msg, "layout"):   # Float64MultiArray
        return len(data) == 1 and data[0] == WARM_SENTINEL
    return data == WARM_SENTINEL


def recorded(reader, topic: str) -> list:
    """Recorded messages of ``topic`` (relative to /lauv or absolute), warm-ups removed."""
    full = topic if topic.startswith("/") else "/lauv/" + topic
    return [m for m in reader.iter_messages([full]) if not is_warm(m)]


def warm_up(pubs, out_path, rng, timeout: float = 30.0) -> None:
    """Publish recognisable warm-up messages until the recording at ``out_path`` holds one on
    every topic (proves both discovery sides matched, best-effort ones included).
    Count the real messages afterwards with :func:`recorded`."""
    from lauv_msgs_py.bag import BagError, BagReader

    full = {t: (t if t.startswith("/") else "/lauv/" + t) for t in pubs}
    deadline = time.monotonic() + timeout
    pending = set(pubs)
    while pending and time.monotonic() < deadline:
        for t in sorted(pending):
            pub, cls = pubs[t]
            pub.publish(_warm_msg(cls, rng))
        time.sleep(0.1)  # one recorder flush period; polling, not a discovery wait
        try:
            r = BagReader(out_path)
        except BagError:
            continue
        pending = {t for t in pending if r.count(full[t]) == 0}
    if pending:
        raise AssertionError(f"recorder never received {sorted(pending)}")
    for t, (pub, _) in pubs.items():  # the reliable warm-ups are all delivered before we go on
        from rclpy.duration import Duration

        pub.wait_for_all_acked(Duration(seconds=10))


def check_mcap_summary(path) -> dict:
    """Strict check of a complete MCAP file's summary and indexes (MCAP spec): closing magic;
    the footer's summary CRC; every summary offset names a group of records of its opcode; every
    chunk index points at a chunk record of that length and time range whose message indexes
    (at the offsets listed) point at message records of that channel and log time in the
    decompressed chunk; every metadata index points at a metadata record of that name; the
    statistics count the messages per channel. Returns {channel topic: message count}."""
    import io
    import struct
    import zlib

    import zstandard
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.records import Chunk, Message, MessageIndex, Metadata
    from mcap.reader import make_reader

    raw = open(path, "rb").read()
    magic = b"\x89MCAP0\r\n"
    assert raw[:8] == magic and raw[-8:] == magic
    footer_at = len(raw) - 8 - (9 + 20)
    assert raw[footer_at] == Opcode.FOOTER
    summary_start, offsets_start, crc = struct.unpack_from("<QQI", raw, footer_at + 9)
    assert summary_start > 0 and offsets_start > summary_start
    assert crc == zlib.crc32(raw[summary_start:footer_at + 9 + 16]), "summary CRC"

    def record_at(off):
        op = raw[off]
        (length,) = struct.unpack_from("<Q", raw, off + 1)
        return op, length, raw[off + 9:off + 9 + length]

    pos = offsets_start
    groups = {}
    while pos < footer_at:
        op, length, body = record_at(pos)
        assert op == Opcode.SUMMARY_OFFSET
        g_op, g_start, g_len = struct.unpack_from("<BQQ", body)
        q = g_start
        while q < g_start + g_len:
            o, ln, _ = record_at(q)
            assert o == g_op, (Opcode(g_op).name, o)
            q += 9 + ln
        assert q == g_start + g_len
        groups[Opcode(g_op)] = g_len
        pos += 9 + length
    for op in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.STATISTICS, Opcode.CHUNK_INDEX,
               Opcode.METADATA_INDEX):
        assert op in groups, op
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
    n_chunk_messages = {}
    for ci in summary.chunk_indexes:
        op, length, body = record_at(ci.chunk_start_offset)
        assert op == Opcode.CHUNK and 9 + length == ci.chunk_length
        chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
        assert (chunk.message_start_time, chunk.message_end_time) == (ci.message_start_time, ci.message_end_time)
        data = zstandard.decompress(chunk.data, chunk.uncompressed_size) if chunk.compression == "zstd" \
            else chunk.data
        assert len(data) == chunk.uncompressed_size == ci.uncompressed_size
        assert zlib.crc32(data) == chunk.uncompressed_crc
        for cid, off in ci.message_index_offsets.items():
            op, length, body = record_at(off)
            assert op == Opcode.MESSAGE_INDEX
            mi = MessageIndex.read(ReadDataStream(io.BytesIO(body)))
            assert mi.channel_id == cid and mi.records
            for log_time, moff in mi.records:
                assert data[moff] == Opcode.MESSAGE
                (mlen,) = struct.unpack_from("<Q", data, moff + 1)
                m = Message.read(ReadDataStream(io.BytesIO(data[moff + 9:moff + 9 + mlen])), mlen)
                assert (m.channel_id, m.log_time) == (cid, log_time)
                assert ci.message_start_time <= log_time <= ci.message_end_time
            n_chunk_messages[cid] = n_chunk_messages.get(cid, 0) + len(mi.records)
    for mdi in summary.metadata_indexes:
        op, length, body = record_at(mdi.offset)
        assert op == Opcode.METADATA and 9 + length == mdi.length
        assert Metadata.read(ReadDataStream(io.BytesIO(body))).name == mdi.name
    stats = summary.statistics
    assert {k: v for k, v in stats.channel_message_counts.items() if v} == n_chunk_messages
    assert stats.message_count == sum(n_chunk_messages.values())
    assert stats.channel_count == len(summary.channels)
    return {summary.channels[cid].topic: n for cid, n in n_chunk_messages.items()}
