"""In-process closed loop: the three controllers on the plant core (lauv_dynamics.core.plant).

A composition of the twin's loop (``lauv_msgs_py.core.lockstep.run_periods``, ``feedback="truth"``, no
sensors, no observer), used by the tests and the benchmarks: feedback from the TRUE state, control at
1/dt_control (default 50 Hz) with ``substeps`` physics steps per control period (default 2,
i.e. 100 Hz RK4). Setpoint schedules are piecewise-constant lists of (t_start_s, value),
evaluated every period (the heading value is not wrapped); the per-period controller calls are
the nodes' (``core.step``).
The environment may be a function of time (slowly varying disturbance).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lauv_msgs_py.core.lockstep import Stages, run_periods
from lauv_dynamics.core import plant
from lauv_dynamics.core.model import Environment
from lauv_dynamics.core.thruster import steady_rpm
from lauv_msgs_py.core.gnc import X_D, X_PSI, X_U, X_V, X_W

from . import step as cstep
from .controller import AttitudeController, AxisGains, PitchDepthController
from .depth import DepthGains
from .speed import SpeedController, SpeedGains, SurgeModel


def schedule_value(schedule, t: float):
    """Value of a piecewise-constant schedule [(t0, v0), (t1, v1), ...] at time t."""
    v = schedule[0][1]
    for t0, val in schedule:
        if t >= t0 - 1e-9:
            v = val
    return v


@dataclass
class Result:
    """Samples at the control rate: t (K,), x (K, 12), cmd (K, 3), references (K,), the heading
    reference sample the law tracked (K, 3)."""

    t: np.ndarray
    x: np.ndarray
    cmd: np.ndarray
    heading_sp: np.ndarray
    pitch_sp: np.ndarray       # pitch setpoint (direct mode) or NaN
    depth_sp: np.ndarray       # depth setpoint (depth mode) or NaN
    theta_ref: np.ndarray      # pitch reference fed to the pitch law
    surface: np.ndarray = field(default_factory=lambda: np.zeros(0))   # heading law surface s
    heading_ref: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))   # (K, 3) x_d, rate, accel
    laws: dict = field(default_factory=dict)   # "heading" / "pitch": the law objects at the end


def initial_state(p, depth_m: float = 10.0, heading_rad: float = 0.0, speed_mps: float = 1.2,
                  current=None):
    """Submerged, level, moving at ``speed_mps`` through the water with the trim rpm.

    ``current`` (3,) NED m/s: the body velocity over ground then includes it (drifting with the
    water from the start, no artificial impact of the current at t = 0).
    """
    x = np.zeros(12)
    x[X_D] = depth_m
    x[X_PSI] = heading_rad
    x[X_U] = speed_mps
    if current is not None:
        c, s_ = math.cos(heading_rad), math.sin(heading_rad)
        cn, ce, cd = (float(a) for a in current)
        x[X_U] += c * cn + s_ * ce
        x[X_V] += -s_ * cn + c * ce
        x[X_W] += cd
    return plant.PlantState(x=x, actuators=np.array([0.0, 0.0, float(steady_rpm(speed_mps, p))]))


def run(duration_s: float, plant_params, ctrl_params, law: str = "smc",
        heading=None, depth=None, pitch=None, speed=((0.0, 1.2),),
        heading_gains: AxisGains | None = None, pitch_gains: AxisGains | None = None,
        depth_gains: DepthGains | None = None, speed_gains: SpeedGains | None = None,
        env=None, state=None, dt_control: float = 0.02, substeps: int = 2,
        water_speed_model: bool = True) -> Result:
    """Simulate; ``pitch`` schedule given -> direct pitch mode, else depth mode (``depth``)."""
    from .gains import default_heading_gains, default_pitch_gains
    hc = AttitudeController("heading", heading_gains or default_heading_gains(), ctrl_params, law)
    pc = PitchDepthController(pitch_gains or default_pitch_gains(), depth_gains or DepthGains(),
                              ctrl_params, law)
    sc = SpeedController(speed_gains or SpeedGains(), ctrl_params)
    state = state or initial_state(plant_params)
    surge = SurgeModel(ctrl_params)
    heading = heading or ((0.0, float(state.x[X_PSI])),)
    if pitch is None and depth is None:
        depth = ((0.0, float(state.x[X_D])),)
    n = int(round(duration_s / dt_control))
    K = n + 1
    T = np.zeros(K)
    X = np.zeros((K, 12))
    C = np.zeros((K, 3))
    H = np.zeros(K)
    P = np.full(K, np.nan)
    D = np.full(K, np.nan)
    TH = np.zeros(K)
    S = np.zeros(K)
    XD = np.zeros((K, 3))
    h = dt_control / substeps
    env_const = None if callable(env) else (env or Environment.calm())
    box = {"state": state, "rpm_prev": float(state.actuators[2])}

    def control(k, x):
        t = k * dt_control
        uw = cstep.water_speed(surge, box["rpm_prev"], dt_control) if water_speed_model else None
        hs = schedule_value(heading, t)
        if pitch is not None:
            mode, sp = "pitch", schedule_value(pitch, t)
            P[k] = sp
        else:
            mode, sp = "depth", schedule_value(depth, t)
            D[k] = sp
        el = cstep.pitch_command(pc, mode, sp, x, dt_control, uw)
        ru, _ = cstep.heading_command(hc, hs, x, dt_control, uw)
        rpm = sc.update(x, schedule_value(speed, t), dt_control)
        cmd = [ru, el, rpm]
        box["rpm_prev"] = rpm
        T[k], X[k], C[k], H[k], TH[k] = t, x, cmd, hs, pc.theta_ref
        S[k] = getattr(hc.law, "s", math.nan)
        XD[k] = hc.ref.value, hc.ref.rate, hc.ref.accel
        return cmd

    def step(k, cmd):
        t = k * dt_control
        envs = [env(t + i * h) for i in range(substeps)] if env_const is None else [env_const] * substeps
        box["state"] = plant.step_held(box["state"], cmd, h, plant_params, envs)   # = plant.step per substep

    run_periods(n, Stages(truth=lambda k: box["state"].x, control=control, step=step), feedback="truth")
    return Result(T, X, C, H, P, D, TH, S, XD, laws={"heading": hc.law, "pitch": pc.pitch.law})
