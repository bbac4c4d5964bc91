"""e2e: ``lauv run`` with the live view (``--foxglove``, here port 0) serves the running graph to a
WebSocket client, and the lockstep run records exactly what the same run without it records
(every estimate and command byte for byte, no lockstep timeout)."""
from __future__ import annotations

import json
import queue
import re
import struct
import sys
import threading
import time

import pytest

from lauv_msgs_py.core import topics

pytestmark = pytest.mark.e2e

websockets_sync = pytest.importorskip("websockets.sync.client")

DURATION_S = 6.0
COMPARED = (topics.NAV_ODOMETRY, topics.TRUTH_ODOMETRY, *topics.ACTUATOR_TOPICS)


def _run(out, domain: int, foxglove: bool):
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.run import RunOptions, run

    sc = load_scenario("ci_heading_depth").with_changes(duration_s=DURATION_S)
    opts = RunOptions(scenario=sc, out_dir=out, lockstep=True, speed_factor=0.0, domain_id=domain,
                      foxglove_port=0 if foxglove else None,
                      # the console script once installed; the module itself from the source tree
                      executables={"lauv_foxglove": [sys.executable, "-m", "lauv_bringup.foxglove_bridge"]})
    return run(opts)


def _recorded(mcap) -> dict[str, list[bytes]]:
    from lauv_msgs_py.bag import BagReader

    r = BagReader(mcap)
    assert r.complete
    return {t: [m.data for m in r.iter_messages([f"/lauv/{t}"])] for t in COMPARED}


def _watch(log, got: queue.Queue, stop: threading.Event):
    """Wait for the bridge's URL in its log, connect, subscribe to nav/odometry and view/truth,
    put (topic, log time, payload) of each message into ``got``."""
    from lauv_bringup.core.liveview import SUBPROTOCOL

    url = None
    while url is None and not stop.is_set():
        text = log.read_text(errors="replace") if log.is_file() else ""
        m = re.search(r"foxglove live view on (ws://[0-9.]+:\d+)", text)
        url = m.group(1) if m else time.sleep(0.05)
    if url is None:
        return
    with websockets_sync.connect(url, subprotocols=[SUBPROTOCOL], open_timeout=30, compression=None) as ws:
        ids: dict[int, str] = {}
        want = ("/lauv/nav/odometry", "/lauv/view/truth")
        while not stop.is_set():
            try:
                frame = ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the server stopped with the run
                return
            if isinstance(frame, str):
                op = json.loads(frame)
                if op.get("op") == "advertise":
                    subs = [{"id": len(ids) + i + 1, "channelId": c["id"]}
                            for i, c in enumerate(c for c in op["channels"] if c["topic"] in want)]
                    for s, c in zip(subs, [c for c in op["channels"] if c["topic"] in want]):
                        ids[s["id"]] = c["topic"]
                    if subs:
                        ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            elif frame[0] == 1:
                sub, ts = struct.unpack_from("<IQ", frame, 1)
                if sub in ids:
                    got.put((ids[sub], ts, bytes(frame[13:])))


def test_run_with_the_live_view_records_the_same_run(tmp_path, ros_domain):
    from mcap_ros2._dynamic import generate_dynamic

    from lauv_msgs_py.core.msgdef import full_definition

    plain = _run(tmp_path / "plain", ros_domain, foxglove=False)
    got: queue.Queue = queue.Queue()
    stop = threading.Event()
    watcher = threading.Thread(target=_watch, args=(tmp_path / "fox" / "lauv_foxglove.log", got, stop), daemon=True)
    watcher.start()
    try:
        fox = _run(tmp_path / "fox", ros_domain, foxglove=True)
    finally:
        stop.set()
        watcher.join(10)
    for res in (plain, fox):
        assert not res.timing.get("lockstep_timeouts"), res.timing
    a, b = _recorded(plain.mcap), _recorded(fox.mcap)
    from lauv_bringup.core.scenario import load_scenario

    periods = int(round(DURATION_S * load_scenario("ci_heading_depth").control_rate_hz))
    for t in COMPARED:
        assert len(a[t]) == len(b[t]) >= periods, (t, len(a[t]), len(b[t]), periods)
        assert a[t] == b[t], f"{t}: the live view changed the lockstep run"

    items = []
    while not got.empty():
        items.append(got.get())
    nav = [(ts, p) for topic, ts, p in items if topic == "/lauv/nav/odometry"]
    view = [json.loads(p) for topic, _, p in items if topic == "/lauv/view/truth"]
    assert nav and view, f"the client got {len(items)} messages"
    decode = generate_dynamic("nav_msgs/msg/Odometry", full_definition("nav_msgs/msg/Odometry"))["nav_msgs/msg/Odometry"]
    recorded = set(a[topics.NAV_ODOMETRY])
    for ts, payload in nav:
        assert payload in recorded                      # the very bytes the observer published
        msg = decode(payload)
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == ts
        assert 0 <= ts <= DURATION_S * 1e9 + 1
    assert all(0.0 <= v["t_s"] <= DURATION_S + 1e-9 and 0.0 <= v["heading_deg"] < 360.0 for v in view)
    log = (tmp_path / "fox" / "lauv_foxglove.log").read_text(errors="replace")
    assert re.search(r"stopped: \d+ messages forwarded, 0 rejected", log), log[-1500:]
