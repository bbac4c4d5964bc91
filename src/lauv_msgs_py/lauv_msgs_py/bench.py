"""Benchmarks of the MCAP layer (``lauv bench``): write and read throughput of
:mod:`lauv_msgs_py.bag` against the bare ``mcap`` library on the same data in the same
process (ratios < 1 mean slower than the baseline), and the file size per message."""
from __future__ import annotations

import struct
import tempfile
import time
from pathlib import Path


def _payloads(n: int) -> list[bytes]:
    # CDR: a Float64 and an Odometry-sized blob with a header stamp (the recorder's mix)
    out = []
    for i in range(n):
        if i % 2:
            out.append(b"\x00\x01\x00\x00" + struct.pack("<d", i * 1e-3))
        else:
            out.append(b"\x00\x01\x00\x00" + struct.pack("<iI", i // 50, (i % 50) * 20_000_000)
                       + bytes(700))
    return out


def run_benchmarks(quick: bool = False) -> dict:
    """Figures: messages/s written and read by ``bag`` and by bare ``mcap``, and their ratios."""
    from mcap.reader import make_reader
    from mcap.writer import CompressionType, Writer

    from lauv_msgs_py.bag import BagReader, BagWriter

    n = 20_000 if quick else 100_000
    data = _payloads(n)
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base.mcap"
        ours = Path(tmp) / "ours.mcap"
        t0 = time.perf_counter()
        with open(base, "wb") as f:
            w = Writer(f, chunk_size=32768, compression=CompressionType.ZSTD)
            w.start(profile="ros2")
            sid = w.register_schema("std_msgs/msg/Float64", "ros2msg", b"float64 data")
            cid = w.register_channel("/x", "cdr", sid)
            for i, d in enumerate(data):
                w.add_message(cid, i, d, i)
            w.finish()
        t_base_w = time.perf_counter() - t0
        t0 = time.perf_counter()
        with BagWriter(ours) as b:
            b.add_topic("/x", "std_msgs/msg/Float64")
            for i, d in enumerate(data):
                b.write("/x", d, i, i)
        t_ours_w = time.perf_counter() - t0
        t0 = time.perf_counter()
        with open(base, "rb") as f:
            k = sum(1 for _ in make_reader(f).iter_messages(log_time_order=False))
        t_base_r = time.perf_counter() - t0
        t0 = time.perf_counter()
        k2 = BagReader(ours).count()
        t_ours_r = time.perf_counter() - t0
        size = ours.stat().st_size
    assert k == k2 == n
    return {
        "bag_messages": n,
        "bag_write_msg_per_s": n / t_ours_w,
        "mcap_write_msg_per_s": n / t_base_w,
        "bag_write_ratio_vs_mcap": t_base_w / t_ours_w,
        "bag_read_msg_per_s": n / t_ours_r,
        "mcap_read_msg_per_s": n / t_base_r,
        "bag_read_ratio_vs_mcap": t_base_r / t_ours_r,
        "bag_bytes_per_message": size / n,
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run_benchmarks(quick=True), indent=2))
