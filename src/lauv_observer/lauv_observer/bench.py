"""Benchmarks of the estimator for ``lauv bench`` (figures only, no timing assertions).

``run_benchmarks(quick=False) -> dict`` measures, in this process:
- one estimator cycle (20 ms model prediction + IMU sliding-mode correction + depth), us, and
  the same for the BASELINE observer of the issue (switching gain 0, Luenberger only) and for
  the low-pass-filtered heading derivative (wrapping the estimator); ratios against the SMO;
- the same cycle without the steering adaptation (``steering_adapt`` false), and the ratio of
  the default (adaptive) cycle to it;
- a navigation-filter cycle (predict + GPS update), us;
- the gain design of one speed bin (two pole placements per subsystem), ms;
- the real-time factor of the estimator at 50 Hz (1 / (50 * cycle time)).
"""
from __future__ import annotations

import math
import platform
import time
from dataclasses import replace

import numpy as np

from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.thruster import steady_rpm

from .core import navigation as nav
from .core import smo
from .core.baselines import DerivativeBaseline
from .core.estimator import Estimator
from .core.params import NavigationParams, ObserverParams


def _cycle_time(obs, n: int) -> float:
    s = obs.initial(eta=np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0]), u=1.2)
    s = obs.command(s, 0.0, 0.1, -0.05, float(steady_rpm(1.2, VehicleParams.default())))
    s = obs.imu(s, 0.01, np.zeros(3))     # warm-up: gains of this speed bin designed here
    rng = np.random.default_rng(0)
    noise = rng.normal(0.0, 0.005, size=(n, 3))
    t0 = time.process_time()   # the loop's CPU: other work on a shared machine does not count
    for k in range(n):
        t = 0.02 * (k + 1)
        s = obs.depth(s, t, 5.0 + noise[k, 0])
        s = obs.imu(s, t, np.array([0.0, noise[k, 1], 0.3 * math.sin(0.1 * t) + noise[k, 2]]))
        obs.output(s)
    return (time.process_time() - t0) / n


def run_benchmarks(quick: bool = False) -> dict:
    """Performance figures of the observer (see module doc)."""
    p = VehicleParams.default()
    cfg = ObserverParams()
    cfg0 = replace(cfg, steering=replace(cfg.steering, switching_scale=0.0),
                   diving=replace(cfg.diving, switching_scale=0.0))
    n = 300 if quick else 3000
    best = lambda f: min(f() for _ in range(3))  # noqa: E731  best of 3 against load
    t_smo = best(lambda: _cycle_time(Estimator(p, cfg), n))
    t_lue = best(lambda: _cycle_time(Estimator(p, cfg0), n))
    cfg_na = replace(cfg, steering=replace(cfg.steering, adapt=False))
    t_na = best(lambda: _cycle_time(Estimator(p, cfg_na), n))
    t_der = best(lambda: _cycle_time(DerivativeBaseline(Estimator(p, cfg), 0.3), n))
    npar = NavigationParams()
    s = nav.NavState.initial((0.0, 0.0), npar)
    m = 2000 if quick else 20000
    t0 = time.perf_counter()
    for k in range(m):
        s = nav.predict(s, np.array([1.2, 0.1]), 0.02, npar, over_ground=False)
        s, _ = nav.update_gps(s, np.array([0.024 * k, 0.002 * k]), npar)
    t_nav = (time.perf_counter() - t0) / m
    k_design = 5 if quick else 40
    saved = dict(smo._PLACED)       # time real placements, not hits of the placement table
    smo._PLACED.clear()
    try:
        t0 = time.perf_counter()
        for i in range(k_design):
            smo._design_cached.__wrapped__("steering", 0.5 + 0.01 * i, p, cfg.steering)
            smo._design_cached.__wrapped__("diving", 0.5 + 0.01 * i, p, cfg.diving)
        t_design = (time.perf_counter() - t0) / k_design
    finally:
        smo._PLACED.update(saved)
    us = 1e6
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "quick": bool(quick),
        "estimator_cycle_us": t_smo * us,
        "estimator_cycle_luenberger_baseline_us": t_lue * us,
        "estimator_cycle_lpf_derivative_baseline_us": t_der * us,
        "estimator_cycle_without_adaptation_us": t_na * us,
        "adaptation_time_ratio": t_smo / t_na,
        "smo_vs_luenberger_time_ratio": t_smo / t_lue,
        "smo_vs_lpf_derivative_time_ratio": t_smo / t_der,
        "navigation_cycle_us": t_nav * us,
        "gain_design_per_speed_bin_ms": t_design * 1e3,
        "estimator_real_time_factor_50hz": 1.0 / (50.0 * t_smo),
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run_benchmarks(quick="--quick" in sys.argv), indent=2))
