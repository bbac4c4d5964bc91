"""Helpers of the fault-injection tests on a whole `lauv run`: a short lockstep scenario, the run
as a child process tagged for the left-behind check, the simulated time read from ``/clock`` on
the run's domain (so a fault is injected at a fixed simulated time, not after a wall delay), and
the pid of one node of the run."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

from conftest import tagged_processes

LAUV = str(Path(sys.executable).parent / "lauv")

#: lockstep timeout of the fault runs' simulator (overrides): a stop longer than this is a timeout
LOCKSTEP_TIMEOUT_S = 1.0

SCENARIO = """\
description: "faults: short lockstep run (heading and depth step at 1 s)"
duration_s: {duration}
nav: gps
seed: 3
initial: {{depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}}
conditions: {{uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 0.0}}
schedule:
  - {{t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}}
  - {{t_s: 1.0, heading_deg: 30.0, depth_m: 2.0}}
overrides: {{lauv_simulator: {{lockstep_timeout_s: {timeout}}}}}
"""


def write_scenario(directory: Path, duration_s: float) -> Path:
    path = directory / "faults_scenario.yaml"
    path.write_text(SCENARIO.format(duration=float(duration_s), timeout=LOCKSTEP_TIMEOUT_S))
    return path


class SimClock:
    """The latest ``/clock`` of a domain (simulated s), from a private rclpy context."""

    def __init__(self, domain: int):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rosgraph_msgs.msg import Clock

        from lauv_msgs_py.qos import CLOCK_QOS

        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("faults_clock_watch", context=self.ctx,
                                      start_parameter_services=False)
        self.t = None
        self.node.create_subscription(Clock, "/clock", self._on_clock, CLOCK_QOS)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)

    def _on_clock(self, msg) -> None:
        self.t = msg.clock.sec + 1e-9 * msg.clock.nanosec

    def wait_for(self, t_sim: float, timeout: float, alive) -> bool:
        """Spin until the clock reads >= t_sim (False on timeout or when ``alive()`` is false)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and alive():
            self.ex.spin_once(timeout_sec=0.01)
            if self.t is not None and self.t >= t_sim:
                return True
        return False

    def close(self) -> None:
        import rclpy

        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


class Run:
    """`lauv run SCENARIO --out DIR --domain-id N` as a child, every process it starts tagged."""

    def __init__(self, scenario: Path, out: Path, domain: int, *extra: str):
        self.tag = uuid.uuid4().hex
        self.out = out
        env = dict(os.environ, LAUV_TEST_TAG=self.tag)
        self.stdout = open(out.parent / f"{out.name}.stdout", "w+")
        self.stderr = open(out.parent / f"{out.name}.stderr", "w+")
        self.p = subprocess.Popen([LAUV, "run", str(scenario), "--out", str(out), "--domain-id",
                                   str(domain), *extra], env=env, stdout=self.stdout,
                                  stderr=self.stderr, text=True)

    def alive(self) -> bool:
        return self.p.poll() is None

    def pid_of(self, node: str) -> int | None:
        needle = f"bin/{node} ".encode()
        for pid, cmd in tagged_processes(self.tag):
            if needle in cmd + b" ":
                return pid
        return None

    def wait(self, timeout: float) -> int:
        try:
            return self.p.wait(timeout)
        finally:
            self.kill()

    def err(self) -> str:
        self.stderr.seek(0)
        return self.stderr.read()

    def kill(self) -> None:
        """Last resort of a failed test: the runner and everything it started."""
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()
        for pid, _ in tagged_processes(self.tag):
            try:
                os.kill(pid, signal.SIGCONT)
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

    def left_behind(self, timeout: float = 10.0) -> list:
        deadline = time.monotonic() + timeout
        while True:
            left = tagged_processes(self.tag)
            if not left or time.monotonic() > deadline:
                return left
            time.sleep(0.1)
