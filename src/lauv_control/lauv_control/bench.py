"""Benchmarks of the control laws for ``lauv bench`` (figures only, no timing assertions).

``run_benchmarks(quick=False) -> dict``, measured in this process:
- one ``update`` of each heading law (smc, mss, dsc, pid) and of the depth+pitch controller,
  us (median of 7 repeats), with the ratio to the BASELINE, the model-free PID;
- one nominal reduced-model evaluation (``reduced.steering_accel``), us;
- the in-process closed loop (``core.closedloop.run``, the twin's ``lockstep`` with the three
  controllers on the true state + plant core at 50 Hz control / 100 Hz physics): simulated seconds per CPU second and the period, warm (best of two
  runs after a first, cold one, also reported), and the share of a control period spent in the
  three controllers.
"""
from __future__ import annotations

import math
import statistics
import time

import numpy as np

from lauv_dynamics.core import reduced
from lauv_dynamics.core.params import VehicleParams

from .core import closedloop as CL
from .core.common import RefSample
from .core.controller import AttitudeController, PitchDepthController, make_law
from .core.depth import DepthGains
from .core.gains import default_heading_gains, default_pitch_gains
from .core.laws import law_names


def _time_us(fn, n: int, repeats: int = 7) -> float:
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(runs)


def run_benchmarks(quick: bool = False) -> dict:
    p = VehicleParams.default()
    n = 500 if quick else 5000
    x = np.zeros(12)
    x[2], x[5], x[6], x[7], x[11] = 5.0, 0.3, 1.2, 0.05, 0.02
    ref = RefSample(0.5, 0.05, 0.01)
    out: dict = {"law_update_us": {}}
    g = default_heading_gains()
    for law in law_names():
        obj = make_law(law, "heading", g, p)
        out["law_update_us"][law] = _time_us(lambda: obj.update(x, ref, 0.02), n)
    base = out["law_update_us"]["pid"]
    out["law_update_ratio_to_pid"] = {k: v / base for k, v in out["law_update_us"].items()}
    hc = AttitudeController("heading", g, p, "smc")
    pc = PitchDepthController(default_pitch_gains(), DepthGains(), p, "smc")
    out["heading_controller_update_us"] = _time_us(lambda: hc.update(x, 1.0, 0.02), n)
    out["depth_controller_update_us"] = _time_us(lambda: pc.update(x, "depth", 10.0, 0.02), n)
    out["reduced_steering_accel_us"] = _time_us(lambda: reduced.steering_accel(0.05, 0.02, 1.2, p), n)
    sim_s = 10.0 if quick else 60.0
    cpu = []
    for _ in range(3):   # the first run cold (lazy designs and caches), the best of the others warm
        t0 = time.process_time()   # CPU of this (single-threaded) loop: a shared machine's
        CL.run(sim_s, p, p, "smc", heading=((0.0, 0.0), (1.0, math.radians(90.0))), depth=((0.0, 5.0),),
               state=CL.initial_state(p, depth_m=5.0))
        cpu.append(time.process_time() - t0)   # other work does not count
    warm = min(cpu[1:])
    out["closed_loop_sim_s_per_cpu_s"] = sim_s / warm
    period_us = warm / (sim_s / 0.02) * 1e6
    ctrl_us = out["heading_controller_update_us"] + out["depth_controller_update_us"]
    out["closed_loop_period_us"] = period_us
    out["closed_loop_period_us_cold"] = cpu[0] / (sim_s / 0.02) * 1e6
    out["controller_share_of_period"] = min(1.0, ctrl_us / period_us)
    return out


if __name__ == "__main__":
    import json
    print(json.dumps(run_benchmarks(quick=True), indent=2))
