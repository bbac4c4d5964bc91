"""The real-time tier: the whole graph as processes in REAL time, started like a user does
(`lauv up`, and the README's by-hand recipe line by line), observer in the loop, for 70 s of
simulated time: `lauv up` once on the machine as it is and once beside a CPU-bound busy loop, the
by-hand recipe once, and `lauv up --rt-priority 20` (the chain under SCHED_FIFO) beside a busy
loop where that is permitted. It asserts behaviour, not speed:

- nav/odometry >= 95 % of the sensors/imu messages, no gap over 100 ms from the first estimate on,
  both in the arrival times at this test's own subscriber and in the DDS source timestamps (as
  the observer published them);
- yaw RMS of the estimate against the truth <= 0.5 deg, depth estimate error <= 0.3 m after
  settling; the vehicle reaches the commanded heading and depth;
- zero stale-estimate events in every controller, and every node exits 0 on the stop.
"""
from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lauv_bringup.core.rtstats import angle_rms_deg, stream_figures

pytestmark = [pytest.mark.realtime, pytest.mark.slow]

BIN = Path(sys.executable).parent
SIM_S = 70.0          # simulated seconds after the first estimate
STEP_AT_S = 10.0      # heading 0 -> 90 deg and depth 0 -> 2 m at this simulated time
SETTLE_S = 5.0        # estimation figures from the first estimate + this


def _busy_loop(env) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", "while True: pass"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _collector(context):
    """A plain rclpy node of the test: truth, nav and imu subscribers, setpoint publishers."""
    from rclpy.node import Node
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64

    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    node = Node("rt_collector", namespace="/lauv", context=context, start_parameter_services=False)
    data = {"truth": {}, "nav": [], "imu": [], "nav_src": []}
    be = qos_profile(topics.QOS_STREAM)

    def on_truth(m):
        eta, _, _, _ = conv.eta_nu_from_odometry(m)
        data["truth"][conv.stamp_to_ns(m.header.stamp)] = (eta[5], eta[2])

    def on_nav(m, info):
        eta, _, _, _ = conv.eta_nu_from_odometry(m)
        data["nav"].append((time.monotonic(), conv.stamp_to_ns(m.header.stamp), eta[5], eta[2]))
        data["nav_src"].append(info["source_timestamp"] * 1e-9)   # the observer's publish time

    def on_imu(m):
        data["imu"].append(time.monotonic())

    node.create_subscription(Odometry, topics.TRUTH_ODOMETRY, on_truth, be)
    node.create_subscription(Odometry, topics.NAV_ODOMETRY, on_nav, be)
    node.create_subscription(Imu, topics.SENSOR_IMU, on_imu, be)
    pubs = {t: node.create_publisher(Float64, t, qos_profile(topics.QOS_SETPOINT))
            for t in topics.SETPOINT_TOPICS}
    return node, data, pubs, Float64


README = Path(__file__).resolve().parents[1] / "README.md"


def readme_by_hand_commands() -> list[list[str]]:
    """The README's "drive it by hand" node commands, exactly as written there (the block between
    the ``by-hand:start`` / ``by-hand:end`` comments), without the trailing ``&``."""
    import shlex

    text = README.read_text()
    block = text.split("<!-- by-hand:start -->", 1)[1].split("<!-- by-hand:end -->", 1)[0]
    cmds = []
    for line in block.splitlines():
        line = line.strip()
        if line.startswith("lauv_"):
            cmds.append(shlex.split(line.rstrip("&").strip()))
    return cmds


class _LauvUp:
    """The graph as `lauv up` starts it."""

    def __init__(self, env, domain, out: Path, rt_priority: int = 0):
        self.out = out
        self.p = subprocess.Popen([str(BIN / "lauv"), "up", "--out", str(out), "--domain-id", str(domain),
                                   "--rt-priority", str(rt_priority)],
                                  env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  start_new_session=True)

    def alive(self) -> bool:
        return self.p.poll() is None

    def stop(self) -> tuple[bool, str]:
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGINT)
        try:
            text = self.p.communicate(timeout=40)[0].decode(errors="replace")
        except subprocess.TimeoutExpired:
            os.killpg(self.p.pid, signal.SIGKILL)
            text = self.p.communicate()[0].decode(errors="replace")
        return self.p.returncode == 0 and "every node exited 0" in text, text

    def log(self, node: str) -> str:
        return (self.out / f"{node}.log").read_text(errors="replace")


class _ByHand:
    """The graph as the README's by-hand recipe starts it: one process per line."""

    def __init__(self, env, domain, out: Path):
        out.mkdir(parents=True, exist_ok=True)
        self.out = out
        self.procs = {}
        for cmd in readme_by_hand_commands():
            name = cmd[0]
            log = open(out / f"{name}.log", "wb")
            self.procs[name] = subprocess.Popen([str(BIN / name), *cmd[1:]], env=env, cwd=out,
                                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

    def alive(self) -> bool:
        return all(p.poll() is None for p in self.procs.values())

    def stop(self) -> tuple[bool, str]:
        for p in self.procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        codes = {}
        for name, p in self.procs.items():
            try:
                codes[name] = p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                codes[name] = p.wait()
        return all(c == 0 for c in codes.values()), f"exit codes {codes}"

    def log(self, node: str) -> str:
        return (self.out / f"{node}.log").read_text(errors="replace")


def test_readme_by_hand_recipe_is_the_whole_graph_on_sim_time():
    cmds = readme_by_hand_commands()
    names = [c[0] for c in cmds]
    assert names[:6] == ["lauv_simulator", "lauv_sensors", "lauv_observer", "lauv_heading_controller",
                         "lauv_pitch_controller", "lauv_speed_controller"]
    for c in cmds:
        if c[0] != "lauv_simulator":
            assert "use_sim_time:=true" in c, c


@pytest.mark.parametrize("start, load", [("lauv_up", "idle"), ("lauv_up", "busy_loop"), ("by_hand", "idle"),
                                         ("lauv_up_fifo", "busy_loop")])
def test_realtime_graph_keeps_rate_estimate_and_control(start, load, ros_env, ros_domain, rclpy_context, tmp_path):
    from lauv_bringup.core.bringup import rt_priority_problem
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.spin import LeanExecutor

    if start == "lauv_up_fifo" and rt_priority_problem(20):
        pytest.skip(f"lauv up --rt-priority 20: {rt_priority_problem(20)}")
    busy = _busy_loop(ros_env) if load == "busy_loop" else None
    if start == "by_hand":
        graph = _ByHand(ros_env, ros_domain, tmp_path / "graph")
    else:
        graph = _LauvUp(ros_env, ros_domain, tmp_path / "graph", rt_priority=20 if start == "lauv_up_fifo" else 0)
    node, data, pubs, Float64 = _collector(rclpy_context)
    ex = LeanExecutor(node, rclpy_context)
    try:
        deadline = time.monotonic() + 60.0
        while not data["nav"] and time.monotonic() < deadline:
            assert graph.alive(), "the graph exited at start"
            ex.spin_once(0.05)
        assert data["nav"], "no nav/odometry within 60 s of the start"
        # first setpoints: the vehicle cruises north at the surface
        for t, v in ((topics.SETPOINT_SPEED, 1.2), (topics.SETPOINT_HEADING, 0.0), (topics.SETPOINT_DEPTH, 0.0)):
            pubs[t].publish(Float64(data=v))
        t0_ns = data["nav"][0][1]
        stepped = False
        deadline = time.monotonic() + 3.0 * SIM_S + 30.0
        while time.monotonic() < deadline:
            ex.spin_once(0.05)
            sim = (data["nav"][-1][1] - t0_ns) * 1e-9
            if not stepped and sim >= STEP_AT_S:
                pubs[topics.SETPOINT_HEADING].publish(Float64(data=math.pi / 2))
                pubs[topics.SETPOINT_DEPTH].publish(Float64(data=2.0))
                stepped = True
            if sim >= SIM_S:
                break
            assert graph.alive(), "a node exited during the run"
        assert (data["nav"][-1][1] - t0_ns) * 1e-9 >= SIM_S, "the graph did not reach the end in time"
    finally:
        clean, stop_text = graph.stop()
        if busy is not None:
            busy.kill()
            busy.wait()
        ex.shutdown()
        node.destroy_node()

    nav = np.array([(w, s, y, z) for w, s, y, z in data["nav"]], dtype=float)
    fig = stream_figures(nav[:, 0], data["imu"])             # as this test's subscriber saw it
    src = stream_figures(data["nav_src"])                    # as the observer published it
    imu = stream_figures(data["imu"])                        # the sensors' stream the estimates answer
    rows = [(s, y, z, *data["truth"][int(s)]) for _, s, y, z in nav if int(s) in data["truth"]]
    est = np.array(rows, dtype=float)
    t = (est[:, 0] - t0_ns) * 1e-9
    settled = t >= SETTLE_S
    yaw_rms = angle_rms_deg(est[settled, 1], est[settled, 3])
    depth_err = float(np.max(np.abs(est[settled, 2] - est[settled, 4])))
    end = t >= SIM_S - 10.0
    heading_end = math.degrees(abs(math.remainder(float(np.mean(est[end, 3])) - math.pi / 2, 2 * math.pi)))
    depth_end = float(np.max(np.abs(est[end, 4] - 2.0)))
    summary = (f"{start}/{load}: nav {fig['rate_hz']:.2f} Hz, ratio {fig['ratio']:.3f}, largest gap "
               f"{fig['largest_gap_ms']:.1f} ms at this subscriber ({fig['largest_gap_at_s']:.2f} s after the "
               f"first), {src['largest_gap_ms']:.1f} ms as published ({src['largest_gap_at_s']:.2f} s), imu "
               f"{imu['largest_gap_ms']:.1f} ms ({imu['largest_gap_at_s']:.2f} s after the first imu), yaw RMS {yaw_rms:.3f} deg, depth err {depth_err:.3f} m, "
               f"heading at end {heading_end:.2f} deg off, depth at end {depth_end:.3f} m off")
    print(summary)
    (tmp_path / "figures.txt").write_text(summary + "\n")

    assert clean, stop_text
    assert len(est) >= 0.95 * len(nav), "nav stamps do not match the truth stamps (one time base)"
    assert fig["ratio"] >= 0.95, summary
    assert fig["largest_gap_ms"] <= 100.0 and src["largest_gap_ms"] <= 100.0, summary
    assert yaw_rms <= 0.5, summary
    assert depth_err <= 0.3, summary
    assert heading_end <= 3.0 and depth_end <= 0.3, summary
    for ctrl in ("lauv_heading_controller", "lauv_pitch_controller", "lauv_speed_controller"):
        log = graph.log(ctrl)
        m = re.findall(r"(\d+) stale events", log)
        assert m, f"{ctrl}: no exit summary with the stale-event count: {log[-500:]}"
        assert int(m[-1]) == 0, f"{ctrl}: {m[-1]} stale events"
        assert "Traceback" not in log
