"""`lauv bench` figures of the plant: the function runs and returns sane, finite figures (no
timing assertions: speed figures are reported, not tested)."""
import math

import pytest

from lauv_dynamics.bench import run_benchmarks

pytestmark = pytest.mark.unit


def test_quick_benchmark_figures():
    r = run_benchmarks(quick=True)
    for k in ("model_eval_us", "rk4_step_us", "plant_step_us", "steps_per_s_1e4",
              "batch_vehicle_steps_per_s", "model_speedup_vs_baseline"):
        assert math.isfinite(r[k]) and r[k] > 0, k
    assert r["steps_per_s_1e6"] is None and r["batch_vehicles"] == 1000
    assert r["model_baseline_max_abs_diff"] < 1e-9     # the baseline computes the same model
    assert not any("remus" in k for k in r)            # no reference typed in from elsewhere
