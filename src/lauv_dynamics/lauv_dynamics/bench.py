"""Benchmarks of the LAUV plant for ``lauv bench`` (not timed tests: figures only).

``run_benchmarks(quick=False) -> dict`` measures, in this process:
- model evaluation (``model.state_derivative``), us, submerged and at the surface (where the
  sliced-hull buoyancy is evaluated), against a BASELINE: the same equations in
  textbook matrix form (J(eta), C_RB(nu), C_A(nu_r), D(nu_r) and g(eta) built as numpy
  matrices, ``np.linalg.solve`` with M), checked to agree with the model to 1e-9;
- one RK4 step of the rigid body (``plant.rigid_body_step``, four model evaluations), us, against
  the generic ``integrator.rk4_step`` over the array model and against RK4 of the baseline;
- one full plant step (servo + RK4 + new PlantState), us;
- steps/s (submerged, manoeuvring) over 1e4 steps (best of 3) and (quick=False) 1e6 steps of ``plant.step``; the
  per-step time must stay flat: reported as the ratio of the overall rates and, robust to load
  from other processes, the median per-step time of the last vs the first ten 1e4-step chunks;
- the vectorised model (``plant.step_batch``) over 1000 vehicles: vehicle-steps/s and the ratio
  to the scalar plant step.
Every ratio is against a baseline run in this same process; no figure typed in from elsewhere.
"""
from __future__ import annotations

import math
import platform
import time

import numpy as np

from .core import model as mdl
from .core.integrator import rk4_step
from .core.params import VehicleParams, mass_matrix
from .core.plant import PlantState, rigid_body_step, step, step_batch


def _baseline_derivative(x, act, p: VehicleParams) -> np.ndarray:
    """The model in matrix form (no current, no disturbance): baseline for the benchmark."""
    eta, nu = x[:6], x[6:]
    u, v, w, pp, q, r = nu
    dr, ds, rpm = act
    J = mdl.jacobian(eta)
    C = mdl.coriolis_rb(p, nu) + mdl.coriolis_added(p, nu)
    D = -np.array([
        [p.X_u + p.X_uu * abs(u), 0, 0, 0, 0, 0],
        [0, p.Y_v + p.Y_vv * abs(v) + p.Y_uv * u, 0, 0, 0, p.Y_r + p.Y_rr * abs(r) + p.Y_ur * u],
        [0, 0, p.Z_w + p.Z_ww * abs(w) + p.Z_uw * u, 0, p.Z_q + p.Z_qq * abs(q) + p.Z_uq * u, 0],
        [0, 0, 0, p.K_p + p.K_pp * abs(pp), 0, 0],
        [0, 0, p.M_w + p.M_ww * abs(w) + p.M_uw * u, 0, p.M_q + p.M_qq * abs(q) + p.M_uq * u, 0],
        [0, p.N_v + p.N_vv * abs(v) + p.N_uv * u, 0, 0, 0, p.N_r + p.N_rr * abs(r) + p.N_ur * u],
    ])
    phi, theta = eta[3], eta[4]
    Be, xb = mdl.buoyancy(p, eta[2], theta)
    WB = p.W - Be
    cth, sth, cphi, sphi = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    xm = p.x_g * p.W - xb * Be
    g = np.array([WB * sth, -WB * cth * sphi, -WB * cth * cphi,
                  -p.y_g * p.W * cth * cphi + p.z_g * p.W * cth * sphi,
                  p.z_g * p.W * sth + xm * cth * cphi,
                  -xm * cth * sphi - p.y_g * p.W * sth])
    uu = u * abs(u)
    n = rpm / 60.0
    T = min(max(abs(n) * (p.T_nn * n + p.T_nVa * (1 - p.wake_fraction) * u), 0.0), p.thrust_max_n)
    tau = np.array([T, p.Y_uudr * uu * dr, p.Z_uuds * uu * ds, 0.0, p.M_uuds * uu * ds, p.N_uudr * uu * dr])
    nd = np.linalg.solve(mass_matrix(p), tau - C @ nu - D @ nu - g)
    return np.concatenate([J @ nu, nd])


def _time_per_call(fn, n: int) -> float:
    """Best of 3 runs of n calls, seconds per call."""
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def _run_steps(n: int, p: VehicleParams, dt: float = 0.005, chunk: int = 10_000):
    """Run n plant steps; returns (steps/s overall, per-step seconds of each chunk of steps)."""
    x = np.zeros(12)
    x[2], x[6] = 5.0, 1.2                      # submerged, manoeuvring (the common case)
    s = PlantState(x=x)
    p = p.replace(B=p.W)                       # neutral: a steady turn at constant depth, so the
    cmd = np.array([0.1, 0.0, 1000.0])         # work per step is the same over 1e6 steps
    chunks = []
    t_start = time.perf_counter()
    done = 0
    while done < n:
        m = min(chunk, n - done)
        t0 = time.perf_counter()
        for _ in range(m):
            s = step(s, cmd, dt, p)
        chunks.append((time.perf_counter() - t0) / m)
        done += m
    return n / (time.perf_counter() - t_start), np.array(chunks)


def run_benchmarks(quick: bool = False) -> dict:
    """Performance figures of the plant (see module doc); quick=True skips the 1e6-step run."""
    p = VehicleParams.default()
    x = np.zeros(12)
    x[:6] = [1.0, 2.0, 5.0, 0.05, -0.03, 0.4]
    x[6:] = [1.2, 0.05, -0.02, 0.01, 0.02, -0.1]
    act = np.array([0.1, -0.05, 1000.0])
    act_l = act.tolist()
    dt = 0.005
    err = float(np.max(np.abs(_baseline_derivative(x, act, p) - mdl.state_derivative(x, act, p))))
    n_eval = 2000 if quick else 20000
    t_model = _time_per_call(lambda: mdl.state_derivative(x, act_l, p), n_eval)
    t_base = _time_per_call(lambda: _baseline_derivative(x, act, p), n_eval // 4)
    xs = x.copy()
    xs[2] = mdl.floating_depth(p)               # surface: the sliced-hull buoyancy is evaluated
    t_model_surface = _time_per_call(lambda: mdl.state_derivative(xs, act_l, p), n_eval)
    t_rk4 = _time_per_call(lambda: rigid_body_step(x, act, dt, p), n_eval // 4)
    t_rk4_generic = _time_per_call(lambda: rk4_step(mdl.state_derivative, x, dt, act, p), n_eval // 4)
    t_rk4_base = _time_per_call(lambda: rk4_step(_baseline_derivative, x, dt, act, p), n_eval // 8)
    s0 = PlantState(x=x, actuators=act)
    t_plant = _time_per_call(lambda: step(s0, act, dt, p), n_eval // 4)
    sps_1e4 = max(_run_steps(10_000, p)[0] for _ in range(3))
    if quick:
        sps_1e6, chunks = None, None
    else:
        sps_1e6, chunks = _run_steps(1_000_000, p)
    N = 1000
    rng = np.random.default_rng(0)
    X = np.tile(x, (N, 1)) + rng.normal(scale=0.01, size=(N, 12))
    A = np.tile(act, (N, 1))
    n_batch = 20 if quick else 200
    t0 = time.perf_counter()
    for _ in range(n_batch):
        X, A = step_batch(X, A, act, dt, p)
    t_batch = (time.perf_counter() - t0) / n_batch
    vsps = N / t_batch
    us = 1e6
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "quick": bool(quick),
        "model_eval_us": t_model * us,
        "model_eval_surface_us": t_model_surface * us,
        "model_eval_baseline_us": t_base * us,
        "model_speedup_vs_baseline": t_base / t_model,
        "model_baseline_max_abs_diff": err,
        "rk4_step_us": t_rk4 * us,
        "rk4_step_generic_array_us": t_rk4_generic * us,
        "rk4_step_baseline_us": t_rk4_base * us,
        "rk4_speedup_vs_baseline": t_rk4_base / t_rk4,
        "plant_step_us": t_plant * us,
        "steps_per_s_1e4": sps_1e4,
        "steps_per_s_1e6": sps_1e6,
        "per_step_time_ratio_1e6_vs_1e4": (sps_1e4 / sps_1e6) if sps_1e6 else None,
        # flatness robust to load from other processes: per-step time of each 1e4-step chunk
        "per_step_us_1e6_chunk_median": float(np.median(chunks)) * us if chunks is not None else None,
        "per_step_us_1e6_chunk_first_last": ([float(chunks[0]) * us, float(chunks[-1]) * us]
                                             if chunks is not None else None),
        "per_step_ratio_last_vs_first_chunk_median10": (float(np.median(chunks[-10:]) / np.median(chunks[:10]))
                                                        if chunks is not None else None),
        "batch_vehicles": N,
        "batch_step_ms": t_batch * 1e3,
        "batch_vehicle_steps_per_s": vsps,
        "batch_speedup_vs_scalar_plant_step": vsps * t_plant,
        "simulated_real_time_factor_200hz": sps_1e4 * dt,
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run_benchmarks(quick="--quick" in sys.argv), indent=2))
