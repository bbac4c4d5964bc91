"""e2e: a short `lauv run` of the default scenario records /diagnostics of every node; the MCAP
channel decodes with the standard reader (mcap + mcap_ros2); the report (report.json, the same as
`lauv report` of the file) has each node's worst level.

What the default scenario gives (docs/diagnostics.md): every node OK except the heading
controller, which may be WARN: the 90 deg turn ordered at 2 s, while the vehicle dives to 5 m,
holds the rudder at its 25 deg limit for most of one status period (about 1.9 s in all, below
``saturation_error_s``, so never ERROR)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

from conftest import tagged_processes

pytestmark = pytest.mark.e2e

LAUV = str(Path(sys.executable).parent / "lauv")
DURATION_S = 12.0
NODES = ("lauv_simulator", "lauv_sensors", "lauv_observer", "lauv_heading_controller",
         "lauv_pitch_controller", "lauv_speed_controller", "lauv_recorder")


def test_short_default_run_worst_level_per_node(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from lauv_bringup.report import report_from_mcap

    tag = uuid.uuid4().hex
    env = dict(os.environ, LAUV_TEST_TAG=tag)
    domain = 232        # above the ros tier (1-200) and test_e2e_run.py (201-231)
    p = subprocess.run([LAUV, "run", "default", "--duration", str(DURATION_S), "--out", str(tmp_path),
                        "--json", "--domain-id", str(domain)], capture_output=True, text=True, env=env,
                       timeout=600)
    assert tagged_processes(tag) == []
    assert p.returncode == 0, p.stderr[-2000:]
    rep = json.loads(p.stdout)
    assert report_from_mcap(tmp_path / "run.mcap")["diagnostics_worst"] == rep["diagnostics_worst"]

    levels = rep["diagnostics"]
    assert set(levels) == set(NODES), levels
    worst = rep["diagnostics_worst"]
    for node in NODES:
        # one status per simulated second (the first at 1 s, the last may miss the stop)
        assert DURATION_S - 2 <= worst[node]["statuses"] <= DURATION_S + 1, (node, worst[node])
        if node == "lauv_heading_controller":
            assert levels[node] in ("OK", "WARN"), worst[node]
            if levels[node] == "WARN":
                assert worst[node]["message"].startswith("WARN: commands at the limit"), worst[node]
        else:
            assert levels[node] == "OK", (node, worst[node])

    # the standard reader decodes every status; names, hardware id and some keys
    statuses = []
    with open(tmp_path / "run.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _, msg in reader.iter_decoded_messages(topics=["/diagnostics"]):
            assert schema.name == "diagnostic_msgs/msg/DiagnosticArray"
            statuses += [(s.name, s.level, s.hardware_id, {kv.key: kv.value for kv in s.values})
                         for s in msg.status]
    assert sum(w["statuses"] for w in worst.values()) == len(statuses)
    assert {s[0] for s in statuses} == {f"{n}: {w}" for n, w in zip(NODES, (
        "plant", "sensors", "estimator", "control", "control", "control", "recording"))}
    assert all(s[2] == "lauv" and s[1] in (0, 1) for s in statuses)
    last = {s[0].split(":")[0]: s[3] for s in statuses}
    assert last["lauv_simulator"]["lockstep timeouts"] == "0"
    assert float(last["lauv_observer"]["sensors/imu rate (Hz)"]) == pytest.approx(50.0, rel=0.05)
    assert last["lauv_observer"]["navigation mode"] in ("gps", "dead_reckoning")
    assert float(last["lauv_observer"]["heading innovation RMS / heading noise"]) < 3.0
    assert last["lauv_recorder"]["messages lost (sequence gaps)"] == "0"
