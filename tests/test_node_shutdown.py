"""Every node executable stops cleanly on a signal: SIGINT once, SIGINT twice 0.1-0.3 s apart,
or SIGINT to its whole process group (what a terminal's Ctrl-C under ``ros2 launch`` gives), and
SIGTERM the same ways. Each try starts the eight executables together as one running graph
(the simulator paces in real time, so callbacks are publishing when the signal lands), waits
until each has announced itself on ``graph/matched``, signals them all, and requires of each:
exit code 0 within 2 s of the first signal, no traceback and no shutdown error in its output
(a stop that the teardown watchdog of ``lauv_msgs_py.node_main.teardown`` had to end is printed
with its stacks and counted in the summary line);
the simulator's exit summary (lockstep-timeout count) is logged and the recorder's file is
complete (closed, with its summary)."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import time

import pytest

from conftest import BIN, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.faults, pytest.mark.slow]

TRIES = int(os.environ.get("LAUV_SHUTDOWN_TRIES", "21"))
EXIT_WITHIN_S = 2.0
LATE_S = 5.0            # how long a late process is still waited for (diagnosis only)
WAYS = ("once", "twice", "group")
NODES = ("lauv_simulator", "lauv_sensors", "lauv_observer", "lauv_heading_controller",
         "lauv_pitch_controller", "lauv_speed_controller", "lauv_recorder", "lauv_replay")
#: lines a clean stop never prints
BAD = ("Traceback", "failed to get subscription count", "context is invalid", "RCLError")


def _signal_of(i: int) -> signal.Signals:
    """SIGINT, except SIGTERM in every third group of three tries (all three ways)."""
    return signal.SIGTERM if (i // 3) % 3 == 2 else signal.SIGINT


def _command(node: str, tmp, i: int, mcap) -> list[str]:
    cmd = [str(BIN / node), "--ros-args", "-r", f"__ns:=/t{i}"]   # a namespace per try
    if node == "lauv_recorder":
        cmd += ["-p", f"output:={tmp / f'rec-{i}.mcap'}"]
    elif node == "lauv_replay":
        # loop one topic of a small recording, remapped away from the live graph's
        cmd += ["-p", f"input:={mcap}", "-p", "loop:=true", "-p", "topics:=truth/odometry",
                "-p", "remap:=truth/odometry:=replayed/odometry"]
    return cmd


def _send(p: subprocess.Popen, sig: signal.Signals, group: bool) -> None:
    if p.poll() is not None:
        return
    if group:
        os.killpg(p.pid, sig)
    else:
        p.send_signal(sig)


def test_every_node_exits_0_on_signals(rclpy_context, ros_env, tmp_path):
    from rclpy.node import Node
    from std_msgs.msg import String

    from lauv_bringup.processes import simulator_timeouts
    from lauv_bringup.synthetic import write_synthetic_run
    from lauv_msgs_py import matched
    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.spin import LeanExecutor

    mcap = tmp_path / "replay.mcap"
    write_synthetic_run(mcap)
    rng = random.Random(11)
    watcher = Node("shutdown_watcher", context=rclpy_context)
    seen: set[str] = set()

    def on_matched(m):
        got = matched.parse(m.data)
        if got is not None:
            seen.add(got[0])

    ex = LeanExecutor(watcher)
    failures = []
    exit_s = []
    watchdog = []      # stops ended by node_main.teardown's watchdog (exit 0, stacks logged)
    t_test = time.monotonic()
    try:
        for i in range(TRIES):
            way, sig = WAYS[i % 3], _signal_of(i)
            # a try's own topic: reports of the last try's stopping nodes may still be queued
            seen.clear()
            sub = watcher.create_subscription(String, f"/t{i}/{matched.TOPIC}", on_matched, matched.READER_QOS)
            procs = {}
            for node in NODES:
                log = open(tmp_path / f"{node}-{i}.log", "wb")
                procs[node] = subprocess.Popen(_command(node, tmp_path, i, mcap), env=ros_env, stdout=log,
                                               stderr=subprocess.STDOUT, start_new_session=True)
                log.close()
            try:
                up = wait_until(lambda: seen >= set(NODES) or any(p.poll() is not None for p in procs.values()),
                                60.0, lambda: ex.spin_once(0.05))
                assert up and seen >= set(NODES), (i, sorted(set(NODES) - seen),
                                                   {n: p.poll() for n, p in procs.items()})
                t0 = time.monotonic()
                for p in procs.values():
                    _send(p, sig, way == "group")
                if way == "twice":
                    time.sleep(rng.uniform(0.1, 0.3))
                    for p in procs.values():
                        _send(p, sig, False)
                # every exit time (a late one is still waited for a while, to tell slow from hung)
                t_exit = {}
                while len(t_exit) < len(procs) and time.monotonic() < t0 + EXIT_WITHIN_S + LATE_S:
                    for node, p in procs.items():
                        if node not in t_exit and p.poll() is not None:
                            t_exit[node] = time.monotonic() - t0
                    time.sleep(0.01)
                for node, p in procs.items():
                    dt = t_exit.get(node)
                    exit_s.append(dt if dt is not None else float("inf"))
                    text = (tmp_path / f"{node}-{i}.log").read_text(errors="replace")
                    bad = [b for b in BAD if b in text]
                    if "middleware teardown did not finish" in text or "Timeout (" in text:
                        watchdog.append((i, node, sig.name, way))
                        print(f"--- try {i} {node} {sig.name} {way}: teardown watchdog\n{text[-4000:]}")
                    if p.returncode != 0 or dt is None or dt > EXIT_WITHIN_S or bad:
                        failures.append((i, node, sig.name, way, p.returncode, dt, bad))
                        print(f"--- try {i} {node} {sig.name} {way}: rc {p.returncode} after {dt} s, {bad}\n"
                              f"{text[-3000:]}")
                sim_log = tmp_path / f"lauv_simulator-{i}.log"
                if procs["lauv_simulator"].returncode == 0 and simulator_timeouts(sim_log) is None:
                    failures.append((i, "lauv_simulator", sig.name, way, 0, None, ["no exit summary"]))
                if procs["lauv_recorder"].returncode == 0:
                    r = BagReader(tmp_path / f"rec-{i}.mcap")
                    if not r.complete or r.truncated:
                        failures.append((i, "lauv_recorder", sig.name, way, 0, None, ["file not complete"]))
            finally:
                watcher.destroy_subscription(sub)
                for p in procs.values():
                    if p.poll() is None:
                        os.killpg(p.pid, signal.SIGKILL)
                        p.wait()
    finally:
        watcher.destroy_node()
    n = TRIES * len(NODES)
    print(f"{TRIES} tries x {len(NODES)} nodes in {time.monotonic() - t_test:.0f} s: {len(failures)} failures "
          f"of {n}; exit after the first signal: median {sorted(exit_s)[len(exit_s) // 2]:.2f} s, "
          f"max {max(exit_s):.2f} s; {len(watchdog)} ended by the teardown watchdog {watchdog}")
    assert not failures, failures
