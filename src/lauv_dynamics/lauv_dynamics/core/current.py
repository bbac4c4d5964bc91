"""Ocean current: constant or slowly varying (first-order Gauss-Markov), irrotational, in NED.

Convention: ``direction_rad`` is the compass direction the water flows TOWARD (oceanographic
convention; 0 = flowing north, pi/2 = flowing east), so the NED current velocity is
v_c = V [cos(beta), sin(beta), 0]. The current is horizontal, uniform in space and enters the
model only through the relative velocity nu_r = nu - [R^T v_c, 0] (design eqs. 2.29, 2.62-2.65;
model.py); its angular velocity is zero (irrotational).

Gauss-Markov (Fossen 2021, sec. 8.3 / eq. 8.xx "V_dot + mu V = w"): speed and direction
each follow x_dot = -(x - x_mean)/tau + w, discretised exactly:
x_{k+1} = x_mean + a (x_k - x_mean) + sigma sqrt(1 - a^2) n_k, a = exp(-dt/tau), n_k ~ N(0, 1),
so sigma is the stationary standard deviation; the speed is kept in [0, 2 V_mean + 3 sigma].
``tau_s = 0`` (or both sigmas 0) gives a constant current.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lauv_msgs_py.core.errors import ParameterError


def _num(key, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParameterError(key, v, "must be a finite number")
    return float(v)


@dataclass(frozen=True)
class CurrentParams:
    """Mean current and its slow variation."""

    speed_mps: float = 0.0            # m/s, mean speed (>= 0)
    direction_rad: float = 0.0        # rad, compass direction the water flows TOWARD
    tau_s: float = 0.0                # s, Gauss-Markov time constant (0 = constant current)
    speed_sigma_mps: float = 0.0      # m/s, stationary std of the speed
    direction_sigma_rad: float = 0.0  # rad, stationary std of the direction

    def __post_init__(self):
        for k in ("speed_mps", "direction_rad", "tau_s", "speed_sigma_mps", "direction_sigma_rad"):
            object.__setattr__(self, k, _num(k, getattr(self, k)))
        for k in ("speed_mps", "tau_s", "speed_sigma_mps", "direction_sigma_rad"):
            if getattr(self, k) < 0.0:
                raise ParameterError(k, getattr(self, k), "must be >= 0")
        if self.speed_mps > 5.0:
            raise ParameterError("speed_mps", self.speed_mps, "must be <= 5 m/s")

    @property
    def varying(self) -> bool:
        return self.tau_s > 0.0 and (self.speed_sigma_mps > 0.0 or self.direction_sigma_rad > 0.0)


@dataclass(frozen=True)
class CurrentState:
    """Present current speed (m/s) and flow-toward direction (rad)."""

    speed_mps: float
    direction_rad: float


def current_ned(speed_mps: float, direction_rad: float) -> np.ndarray:
    """NED current velocity (3,), m/s, of a current flowing TOWARD compass ``direction_rad``."""
    return np.array([speed_mps * math.cos(direction_rad), speed_mps * math.sin(direction_rad), 0.0])


def initial_current(params: CurrentParams) -> CurrentState:
    """The mean current."""
    return CurrentState(params.speed_mps, params.direction_rad)


def current_step(state: CurrentState, dt: float, params: CurrentParams,
                 rng: np.random.Generator | None) -> CurrentState:
    """Advance the Gauss-Markov current by dt (s); constant current returns the mean state."""
    if not params.varying or rng is None:
        return initial_current(params)
    a = math.exp(-dt / params.tau_s)
    s = math.sqrt(max(0.0, 1.0 - a * a))
    n1, n2 = rng.standard_normal(2)
    speed = params.speed_mps + a * (state.speed_mps - params.speed_mps) + params.speed_sigma_mps * s * n1
    speed = min(max(speed, 0.0), 2.0 * params.speed_mps + 3.0 * params.speed_sigma_mps)
    direction = (params.direction_rad + a * (state.direction_rad - params.direction_rad)
                 + params.direction_sigma_rad * s * n2)
    return CurrentState(speed, direction)


def state_ned(state: CurrentState) -> np.ndarray:
    """NED velocity (3,) of a CurrentState."""
    return current_ned(state.speed_mps, state.direction_rad)
