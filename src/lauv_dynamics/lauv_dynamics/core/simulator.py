"""The lauv_simulator node's per-period logic without ROS: set-up from the node's parameter values
and one control period of the plant (also used by the in-process twin, ``lauv_bringup.core.twin``).

Set-up order (it fixes the draws of the one seeded generator): ``rng = default_rng(seed)``, the
plant perturbation (``uncertainty.perturb``), the current (``current.initial_current``), the
disturbance (``uncertainty.initial_disturbance``), then the initial state: at the surface
(``model.floating_depth``) or at ``initial_depth_m``, roll/pitch/heading in degrees (heading
wrapped to [-pi, pi]), body velocity over ground = surge through the water + the current.
Period k (t_k = k period_ns, integer ns): ``substeps`` RK4 steps of dt = period / substeps, each
after one step of the current (Gauss-Markov) and of the disturbance at the step's end time.
Commands: non-finite ones are refused by the caller; others are saturated to +/-fin_max_rad
(rudder, elevator) and [0, rpm_max] (propeller). NED/FRD, SI.
"""
from __future__ import annotations

import contextlib
import math

import numpy as np

from lauv_msgs_py.core.errors import ParameterError

from . import current as cur
from . import uncertainty as unc
from .actuators import actuator_step_floats
from .model import ALL_TERMS, Environment, consts, environment_parts, floating_depth
from .params import VehicleParams
from .plant import NonFiniteStateError, PlantState, drifting_velocity, rk4_floats, step


def current_params_from(v: dict, tau_s: float | None = None, speed_sigma: float | None = None,
                        direction_sigma_rad: float | None = None) -> cur.CurrentParams:
    """CurrentParams from the node's values (``current_*``; degrees -> radians)."""
    return cur.CurrentParams(
        speed_mps=v["current_speed_mps"], direction_rad=math.radians(v["current_direction_deg"]),
        tau_s=v["current_tau_s"] if tau_s is None else tau_s,
        speed_sigma_mps=v["current_speed_sigma_mps"] if speed_sigma is None else speed_sigma,
        direction_sigma_rad=(math.radians(v["current_direction_sigma_deg"]) if direction_sigma_rad is None
                             else direction_sigma_rad))


class SimulatorCore:
    """Plant, current and disturbance of one run, from the lauv_simulator parameter values ``v``."""

    def __init__(self, v: dict, p_nominal: VehicleParams):
        ratio = v["physics_rate_hz"] / v["control_rate_hz"]
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ParameterError("physics_rate_hz", v["physics_rate_hz"],
                                 f"must be an integer multiple of control_rate_hz = {v['control_rate_hz']}")
        self.substeps = int(round(ratio))
        self.period_ns = int(round(1e9 / v["control_rate_hz"]))
        self.dt = self.period_ns * 1e-9 / self.substeps
        self.rng = np.random.default_rng(int(v["seed"]))
        self.p = unc.perturb(p_nominal, float(v["uncertainty"]), self.rng)
        self.current_params = current_params_from(v)
        self.current_state = cur.initial_current(self.current_params)
        amp = list(v["disturbance_amplitude"])
        try:
            self.dist_params = unc.DisturbanceParams(kind=v["disturbance_kind"], amplitude=tuple(amp),
                                                     period_s=v["disturbance_period_s"], tau_s=v["disturbance_tau_s"],
                                                     start_s=v["disturbance_start_s"])
        except ParameterError as e:
            raise ParameterError("disturbance_" + e.key, e.value, e.reason) from None
        self.tau_d = unc.initial_disturbance(self.dist_params, self.rng)
        self.state = self._initial_state(v)

    def _initial_state(self, v) -> PlantState:
        x = np.zeros(12)
        x[0], x[1] = v["initial_north_m"], v["initial_east_m"]
        x[2] = floating_depth(self.p) if v["start_at_surface"] else v["initial_depth_m"]
        x[3] = math.radians(v["initial_roll_deg"])
        x[4] = math.radians(v["initial_pitch_deg"])
        x[5] = math.remainder(math.radians(v["initial_heading_deg"]), 2 * math.pi)
        c = self.current_state
        x[6:] = drifting_velocity(x[:6], v["initial_surge_mps"], cur.current_ned(c.speed_mps, c.direction_rad))
        return PlantState(x=x, actuators=np.zeros(3))

    def set_current(self, speed_mps: float, direction_deg: float) -> None:
        """New mean current (run time); the Gauss-Markov state restarts at it."""
        c = self.current_params
        self.current_params = cur.CurrentParams(speed_mps=float(speed_mps), direction_rad=math.radians(direction_deg),
                                                tau_s=c.tau_s, speed_sigma_mps=c.speed_sigma_mps,
                                                direction_sigma_rad=c.direction_sigma_rad)
        self.current_state = cur.initial_current(self.current_params)

    def limits(self, i: int) -> tuple[float, float]:
        """Actuator i's command range (0 rudder, 1 elevator: rad; 2 propeller: rpm)."""
        return (-self.p.fin_max_rad, self.p.fin_max_rad) if i < 2 else (0.0, self.p.rpm_max)

    def saturate(self, i: int, val: float) -> tuple[float, bool]:
        """(command clipped to ``limits(i)``, was it out of range)."""
        lo, hi = self.limits(i)
        if lo <= val <= hi:
            return val, False
        return min(max(val, lo), hi), True

    def _environment_step(self, t_next: float, guard):
        """One substep of the environment ending at ``t_next`` (s): the current's step (under
        ``guard``) and the disturbance's, in the draw order of the seeded generator; returns the
        current's NED velocity (m/s), keeps the disturbance in ``self.tau_d``."""
        with guard:
            self.current_state = cur.current_step(self.current_state, self.dt, self.current_params, self.rng)
            vc = cur.state_ned(self.current_state)
        self.tau_d = unc.disturbance_step(self.tau_d, t_next, self.dt, self.dist_params, self.rng)
        return vc

    def step_period(self, k: int, command, lock=None) -> PlantState:
        """Integrate period k (from t_k) with ``command`` (3,); the new state (also kept).
        ``lock``: held around each step of the current (a run-time change of it may come from
        another thread), not around the integration.

        The substeps on floats (``plant.rk4_floats``; no PlantState / Environment per substep):
        the same operations as :meth:`step_period_reference` (``plant.step`` per substep), so
        the same values, the same draws and the same errors (a non-finite substep raises
        NonFiniteStateError and the state stays that of t_k)."""
        state = self.state
        t0 = k * self.period_ns * 1e-9
        guard = lock if lock is not None else contextlib.nullcontext()
        p, dt = self.p, self.dt
        K = consts(p)
        x, a = state.x.tolist(), state.actuators.tolist()
        for j in range(self.substeps):
            vc = self._environment_step(t0 + (j + 1) * self.dt, guard)
            vc_l, td_l = environment_parts(vc, self.tau_d)
            a = actuator_step_floats(a, command, dt, p)
            x_new = rk4_floats(K, x, a, dt, vc_l, td_l, ALL_TERMS)
            if not all(map(math.isfinite, x_new)):
                raise NonFiniteStateError(f"non-finite state after step from x={x}")
            x = x_new
        self.state = state = PlantState._of_lists(x, a)
        return state

    def step_period_reference(self, k: int, command, lock=None) -> PlantState:
        """:meth:`step_period` through ``plant.step`` and an ``Environment`` per substep (the
        reference the float path is tested against)."""
        state = self.state
        t0 = k * self.period_ns * 1e-9
        guard = lock if lock is not None else contextlib.nullcontext()
        for j in range(self.substeps):
            vc = self._environment_step(t0 + (j + 1) * self.dt, guard)
            env = Environment(current_ned=vc, tau_disturbance=self.tau_d)
            state = step(state, command, self.dt, self.p, env)
        self.state = state
        return state
