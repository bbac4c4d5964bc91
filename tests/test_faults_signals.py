"""faults: SIGKILL and SIGSTOP of each node of a lockstep `lauv run`, at a fixed simulated time
(read from /clock on the run's domain), on a short scenario whose simulator lockstep timeout is
1 s (tests/faults_run.py). The documented outcomes (docs/faults.md, `lauv` exit codes in
lauv_bringup/cli.py):

- SIGKILL of any node: exit 1 at once, the last stderr line ``node X exited with code -9 at
  t=T s``, no traceback, nothing left running, run.mcap readable (complete when the recorder
  survived, recovered up to the cut when the recorder was the one killed), truth recorded on the
  20 ms grid from t = 0 to the kill.
- SIGSTOP of every node in turn, 2 s each (longer than the lockstep timeout), then SIGCONT, the
  recorder last and until the other nodes have exited: the run completes every period, exit 3
  (lockstep timeouts: not deterministic) with the count on stderr equal to the simulator's; each
  controller's stop shows as its own actuator missing in the simulator's log; the recorder's
  losses (sequence gaps, and the tail published while it was stopped) are warned with their
  numbers.
"""
from __future__ import annotations

import json
import os
import re
import signal
import time

import pytest

from conftest import tagged_processes
from faults_run import LOCKSTEP_TIMEOUT_S, Run, SimClock, write_scenario
from lauv_msgs_py.core.lockstep import ACK_WINDOW

pytestmark = [pytest.mark.e2e, pytest.mark.faults]

NODES = ["lauv_simulator", "lauv_sensors", "lauv_observer", "lauv_heading_controller",
         "lauv_pitch_controller", "lauv_speed_controller", "lauv_recorder"]
PERIOD_NS = 20_000_000
T_KILL = 1.0
STOP_S = 2.0 * LOCKSTEP_TIMEOUT_S
#: how far the runner's time (its last truth) may trail the simulator's /clock: the ack window
LAG_S = (ACK_WINDOW + 1) * PERIOD_NS * 1e-9


def _truth(mcap):
    from lauv_msgs_py.bag import BagReader

    r = BagReader(mcap)
    t = r.find_topic("truth/odometry")
    stamps = [m.publish_time_ns for m in r.iter_messages([t])] if t else []
    return r, stamps


@pytest.mark.parametrize("node", NODES)
def test_sigkill_mid_run(node, tmp_path, ros_domain):
    scenario = write_scenario(tmp_path, duration_s=20.0)
    clock = SimClock(ros_domain)
    run = Run(scenario, tmp_path / "out", ros_domain)
    try:
        assert clock.wait_for(T_KILL, timeout=180, alive=run.alive), run.err()[-2000:]
        pid = run.pid_of(node)
        assert pid is not None

        os.kill(pid, signal.SIGKILL)
        t0 = time.monotonic()
        # the clock this subscriber last received: under load it can match the simulator late and
        # see its first /clock past T_KILL, so the bound below is taken from it, not from T_KILL
        t_kill = clock.t
        code = run.wait(timeout=60)
        stop_s = time.monotonic() - t0
    finally:
        clock.close()
        run.kill()
    err = run.err()
    last = err.strip().splitlines()[-1]
    print(f"\nSIGKILL {node} at t={t_kill:.2f} s: exit {code} after {stop_s:.1f} s; {last[:120]}")
    assert code == 1, err[-2000:]
    m = re.fullmatch(rf"lauv run: error: node {node} exited with code -9 at t=([0-9.]+) s: .*", last)
    assert m is not None, last
    if node == "lauv_recorder":
        # not in the lockstep loop: the run goes on at its own rate until the runner's process
        # check sees the death, so the bound is on wall time, not on simulated time
        assert t_kill - LAG_S <= float(m.group(1)) and stop_s <= 5.0, (m.group(1), stop_s)
    else:
        # the lockstep graph waits for it; the runner's time is the last truth it took, which
        # may trail the /clock the watcher saw by the ack window
        assert t_kill - LAG_S <= float(m.group(1)) <= t_kill + 1.0
    assert "Traceback" not in err
    assert run.left_behind() == []
    reader, stamps = _truth(tmp_path / "out" / "run.mcap")
    assert stamps == [k * PERIOD_NS for k in range(len(stamps))]      # 0, 20 ms, ... no hole
    if node == "lauv_recorder":
        assert not reader.complete and reader.truncated
        assert len(stamps) >= t_kill * 50 - 25          # at most the last 0.5 s before the kill lost
    else:
        assert reader.complete
        # truth 0 .. t_kill recorded to the end, but for the simulator's own last period: killed
        # between its /clock and its truth, it never published that truth
        assert len(stamps) >= round(t_kill * 50) + (node != "lauv_simulator")


def test_sigstop_each_node_in_turn(tmp_path, ros_domain):

    duration = 1.0 + len(NODES) + 1.0
    scenario = write_scenario(tmp_path, duration_s=duration)
    clock = SimClock(ros_domain)
    run = Run(scenario, tmp_path / "out", ros_domain)
    stopped = []
    try:
        for i, node in enumerate(NODES):
            t_stop = 1.0 + i
            assert clock.wait_for(t_stop, timeout=180, alive=run.alive), (node, run.err()[-2000:])
            pid = run.pid_of(node)
            assert pid is not None, node
            if node == "lauv_recorder":
                others = {run.pid_of(n) for n in NODES if n != node}
            os.kill(pid, signal.SIGSTOP)
            stopped.append((node, clock.t))
            if node != "lauv_recorder":
                time.sleep(STOP_S)
            else:   # stopped until the run is over and every other node has exited
                deadline = time.monotonic() + 120
                while time.monotonic() < deadline and others & {p for p, _ in tagged_processes(run.tag)}:
                    time.sleep(0.05)
            os.kill(pid, signal.SIGCONT)
        code = run.wait(timeout=240)
    finally:
        clock.close()
        run.kill()
    err = run.err()
    out = tmp_path / "out"
    timing = json.loads((out / "timing.json").read_text())
    report = json.loads((out / "report.json").read_text())
    n_timeouts = timing["lockstep_timeouts"]
    rec_log = (out / "lauv_recorder.log").read_text()
    lost = {t: int(n) for t, n in re.findall(r"(/\S+): received \d+, written \d+, LOST (\d+)", rec_log)}
    written = {t: int(n) for t, n in re.findall(r"(/\S+): received \d+, written (\d+)", rec_log)}
    print(f"\nSIGSTOP {STOP_S:.0f} s each, at t = {[round(t, 2) for _, t in stopped]}: exit {code}, "
          f"{n_timeouts} lockstep timeouts, recorder lost {lost}")
    assert code == 3, err[-2000:]
    assert "Traceback" not in err
    assert run.left_behind() == []
    # each of the five nodes of the lockstep loop held a period longer than the timeout
    assert n_timeouts >= 5
    assert f"the simulator counted {n_timeouts} lockstep timeouts" in err
    assert f"lauv_simulator]: simulated {duration:.2f} s" in (out / "lauv_simulator.log").read_text()
    # every truth message published (0 .. duration, each period once) is in the file or missing
    # with a warning: the recorder's gaps while stopped counted per topic (sequence numbers), the
    # tail published while it was stopped and not delivered (the writers gone) from the count
    reader, stamps = _truth(out / "run.mcap")
    assert reader.complete
    n_periods = int(round(duration * 50)) + 1
    truth_topic = "/lauv/truth/odometry"
    assert len(stamps) == written[truth_topic]
    assert len(set(stamps)) == len(stamps) and all(s % PERIOD_NS == 0 for s in stamps)
    assert stamps == sorted(stamps) and stamps[0] == 0
    assert len(stamps) + lost.get(truth_topic, 0) < n_periods   # the tail went by while it was stopped
    assert f"warning: run.mcap holds {len(stamps)} of the run's {n_periods} truth messages" in err
    dropped = report["timing"]["messages_dropped"] or 0
    assert sum(lost.values()) == dropped
    assert (f"warning: the recorder lost {dropped} messages" in err) == (dropped > 0)
    # which actuator each controller's stop held: its own topic alone in the simulator's log
    sim_log = (out / "lauv_simulator.log").read_text()
    for topic in ("actuators/rudder", "actuators/elevator", "actuators/propeller"):
        assert f"waiting for ['{topic}']" in sim_log, topic
