"""`lauv recover` / lauv_msgs_py.bag.recover without ROS: every cut of a recording is rewritten
into a complete file that mcap's seeking reader opens (summary, statistics, chunk and message
indexes checked record by record), holding exactly the messages the partial reader gets; an
uncompressed chunk cut short gives up its whole records; bad input is one line, exit 2."""
from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lauv_bag_testutil import check_mcap_summary
from lauv_msgs_py import bag

pytestmark = pytest.mark.unit

LAUV = str(Path(sys.executable).parent / "lauv")


def cdr_float64(x: float) -> bytes:
    return b"\x00\x01\x00\x00" + struct.pack("<d", x)


def _write(path, compression="zstd", n=3000):
    with bag.BagWriter(path, compression=compression, chunk_size=2048) as w:
        w.add_topic("/lauv/x", "std_msgs/msg/Float64")
        w.add_topic("/lauv/y", "std_msgs/msg/Float64")
        w.add_metadata("lauv_run", {"scenario": "cut", "seed": 5})
        for i in range(n):
            w.write("/lauv/x" if i % 3 else "/lauv/y", cdr_float64(float(i)), 1000 + i)
    return path.read_bytes()


def _standard_read(path):
    """(topic, log_time, publish_time, data) of every message, through mcap's seeking reader."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        r = make_reader(f)
        meta = {m.name: dict(m.metadata) for m in r.iter_metadata()}
        return [(c.topic, m.log_time, m.publish_time, m.data)
                for _, c, m in r.iter_messages(log_time_order=False)], meta


def test_every_cut_recovered_complete(tmp_path):
    raw = _write(tmp_path / "full.mcap")
    rng = np.random.default_rng(19)
    cuts = sorted(set(rng.integers(300, len(raw) - 1, 25).tolist())) + [len(raw) - 8]
    prev = -1
    for c in cuts:
        cut, out = tmp_path / "cut.mcap", tmp_path / "rec.mcap"
        cut.write_bytes(raw[:c])
        partial = bag.BagReader(cut)
        assert partial.truncated
        s = bag.recover(cut, out)
        assert s["messages"] == partial.count() and not s["source_complete"]
        msgs, meta = _standard_read(out)
        assert [(m.topic, m.log_time_ns, m.publish_time_ns, m.data) for m in partial.messages] == msgs
        counts = check_mcap_summary(out)
        assert sum(counts.values()) == len(msgs)
        assert meta["lauv_run"] == {"scenario": "cut", "seed": "5"}
        assert meta[bag.RECOVER_RECORD]["source_bytes"] == str(c)
        back = bag.BagReader(out)
        assert back.complete and back.count() == partial.count()
        assert set(back.topics) == {"/lauv/x", "/lauv/y"} or len(msgs) == 0
        assert len(msgs) >= prev
        prev = len(msgs)
    assert prev == 3000          # cut inside the footer: every message is back


def test_recovering_a_complete_file_changes_nothing_but_adds_the_record(tmp_path):
    _write(tmp_path / "full.mcap")
    s = bag.recover(tmp_path / "full.mcap", tmp_path / "again.mcap")
    assert s["source_complete"] and s["messages"] == 3000
    assert _standard_read(tmp_path / "full.mcap")[0] == _standard_read(tmp_path / "again.mcap")[0]
    check_mcap_summary(tmp_path / "again.mcap")


def test_cut_uncompressed_chunk_gives_its_whole_records(tmp_path):
    raw = _write(tmp_path / "full.mcap", compression="none")
    full = bag.BagReader(tmp_path / "full.mcap").messages
    # cut in the middle of the third chunk record
    from mcap.reader import make_reader

    with open(tmp_path / "full.mcap", "rb") as f:
        ci = make_reader(f).get_summary().chunk_indexes[2]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[:ci.chunk_start_offset + ci.chunk_length // 2])
    partial = bag.BagReader(cut)
    assert partial.salvaged > 10
    assert [m.data for m in partial.messages] == [m.data for m in full[:partial.count()]]
    s = bag.recover(cut, tmp_path / "rec.mcap")
    assert s["salvaged_from_cut_chunk"] == partial.salvaged
    assert len(_standard_read(tmp_path / "rec.mcap")[0]) == partial.count()


def test_bad_input_is_one_line_exit_2(tmp_path):
    (tmp_path / "zip.mcap").write_bytes(b"PK\x03\x04 not mcap")
    with pytest.raises(bag.BagError, match="not an MCAP file"):
        bag.recover(tmp_path / "zip.mcap", tmp_path / "o.mcap")
    _write(tmp_path / "a.mcap", n=10)
    with pytest.raises(bag.BagError, match="must not be the input"):
        bag.recover(tmp_path / "a.mcap", tmp_path / "a.mcap")
    p = subprocess.run([LAUV, "recover", str(tmp_path / "zip.mcap"), str(tmp_path / "o.mcap")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "not an MCAP file" in p.stderr
    assert not (tmp_path / "o.mcap").exists()
    p = subprocess.run([LAUV, "recover", str(tmp_path / "a.mcap"), str(tmp_path / "b.mcap")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "10 messages on 2 channels" in p.stdout, p.stderr
