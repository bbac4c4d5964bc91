"""The LAUV plant: actuator servos + rigid body, advanced by fixed-step RK4.

``step(state, command, dt, p, env) -> PlantState``: the actuators move toward the (saturated)
command first (actuators.py), then the rigid body is integrated over dt with those actual
positions held (zero-order hold, integrator.rk4_step over model.state_derivative). Inputs are
never mutated; a non-finite result raises ``NonFiniteStateError`` (the caller keeps the last
good state). Pitch at +/-90 deg raises model.GimbalLockError (the LAUV never gets there).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lauv_msgs_py.core.errors import LauvValueError
from lauv_msgs_py.core.gnc import euler_to_rotation

from .actuators import actuator_step, actuator_step_floats
from .integrator import rk4_step
from .model import (ALL_TERMS, Environment, Terms, _derivative, _env_parts, _ScalarLib, consts,
                    floating_depth, state_derivative_batch)
from .params import VehicleParams


class NonFiniteStateError(LauvValueError):
    """The integrated state is NaN/inf (the step is rejected)."""


def _frozen(a, shape) -> np.ndarray:
    arr = np.array(a, dtype=float).reshape(shape)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class PlantState:
    """x (12,) = [eta (NED, rad), nu (FRD, m/s, rad/s)]; actuators (3,) = ACTUAL [rudder_rad, elevator_rad, rpm]."""

    x: np.ndarray = field(default_factory=lambda: np.zeros(12))
    actuators: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "x", _frozen(self.x, (12,)))
        object.__setattr__(self, "actuators", _frozen(self.actuators, (3,)))

    @classmethod
    def _of_lists(cls, x: list, actuators: list) -> "PlantState":
        """The state of x (12 floats) and actuators (3 floats), as ``__init__`` makes it."""
        obj = object.__new__(cls)
        xa = np.array(x)
        xa.setflags(write=False)
        aa = np.array(actuators)
        aa.setflags(write=False)
        object.__setattr__(obj, "x", xa)
        object.__setattr__(obj, "actuators", aa)
        return obj

    @property
    def eta(self) -> np.ndarray:
        return self.x[:6]

    @property
    def nu(self) -> np.ndarray:
        return self.x[6:]

    @classmethod
    def at_rest_surface(cls, heading_rad: float = 0.0, p: VehicleParams | None = None) -> "PlantState":
        """At rest, floating at the surface (CB at ``model.floating_depth``), level, heading given."""
        p = p or VehicleParams.default()
        x = np.zeros(12)
        x[2] = floating_depth(p)
        x[5] = heading_rad
        return cls(x=x, actuators=np.zeros(3))


def rigid_body_step(x, actuators, dt: float, p: VehicleParams, env: Environment | None = None,
                    terms: Terms = ALL_TERMS) -> np.ndarray:
    """x_next (12,) of the rigid body over dt with the actuators held.

    Classical RK4, the same arithmetic as ``integrator.rk4_step(model.state_derivative, ...)``
    (a test checks they agree to 1e-12) but on Python floats, without per-stage array overhead.
    """
    return np.array(_rigid_body_step_floats(np.asarray(x, dtype=float).tolist(),
                                            np.asarray(actuators, dtype=float).tolist(), dt, p, env, terms))


def _rigid_body_step_floats(x0: list, a: list, dt: float, p: VehicleParams, env, terms) -> list:
    """``rigid_body_step`` on lists of floats (x (12,), actuators (3,)) -> list (12,)."""
    vc, td = _env_parts(env)
    return rk4_floats(consts(p), x0, a, float(dt), vc, td, terms)


def rk4_floats(K, x0: list, a: list, h: float, vc, td, terms: Terms = ALL_TERMS) -> list:
    """One RK4 step of h (s) of the rigid body on floats: x0 (12,) and actuators a (3,) lists,
    ``K = model.consts(p)``, current vc (3,) / disturbance td (6,) lists or None (as
    ``model._env_parts`` gives them) -> list (12,)."""
    h2 = 0.5 * h
    f = _derivative
    k1 = f(K, _ScalarLib, x0, a, vc, td, terms)
    k2 = f(K, _ScalarLib, [xi + h2 * ki for xi, ki in zip(x0, k1)], a, vc, td, terms)
    k3 = f(K, _ScalarLib, [xi + h2 * ki for xi, ki in zip(x0, k2)], a, vc, td, terms)
    k4 = f(K, _ScalarLib, [xi + h * ki for xi, ki in zip(x0, k3)], a, vc, td, terms)
    h6 = h / 6.0
    return [xi + h6 * (b1 + 2.0 * (b2 + b3) + b4) for xi, b1, b2, b3, b4 in zip(x0, k1, k2, k3, k4)]


def step(state: PlantState, command, dt: float, p: VehicleParams, env: Environment | None = None,
         terms: Terms = ALL_TERMS) -> PlantState:
    """One physics step: servo toward ``command`` (3,), then RK4 of the rigid body over dt (s)."""
    act = actuator_step_floats(state.actuators.tolist(), command, dt, p)
    x = _rigid_body_step_floats(state.x.tolist(), act, dt, p, env, terms)
    if not all(map(math.isfinite, x)):
        raise NonFiniteStateError(f"non-finite state after step from x={state.x.tolist()}")
    return PlantState._of_lists(x, act)


def step_held(state: PlantState, command, dt: float, p: VehicleParams, envs, terms: Terms = ALL_TERMS) -> PlantState:
    """``len(envs)`` consecutive :func:`step` calls of dt (s) with the same ``command``, the
    environment of step i ``envs[i]`` (Environment or None): the same values, on floats between
    the steps (one PlantState at the end). A non-finite step raises NonFiniteStateError."""
    K = consts(p)
    h = float(dt)
    x, a = state.x.tolist(), state.actuators.tolist()
    for env in envs:
        vc, td = _env_parts(env)
        a = actuator_step_floats(a, command, dt, p)
        x_new = rk4_floats(K, x, a, h, vc, td, terms)
        if not all(map(math.isfinite, x_new)):
            raise NonFiniteStateError(f"non-finite state after step from x={x}")
        x = x_new
    return PlantState._of_lists(x, a)


def simulate(state: PlantState, command, duration_s: float, dt: float, p: VehicleParams,
             env: Environment | None = None, terms: Terms = ALL_TERMS, record_every: int = 1):
    """Run with a constant command; returns (t (K,), X (K, 12), final PlantState)."""
    n = int(round(duration_s / dt))
    ts, xs = [0.0], [state.x.copy()]
    for k in range(1, n + 1):
        state = step(state, command, dt, p, env, terms)
        if k % record_every == 0:
            ts.append(k * dt)
            xs.append(state.x.copy())
    return np.array(ts), np.array(xs), state


def step_batch(X, A, command, dt: float, p: VehicleParams, env: Environment | None = None,
               terms: Terms = ALL_TERMS):
    """N vehicles at once: X (N, 12), A (N, 3) actual actuators, command (N, 3) or (3,).

    Returns new (X, A); same physics as :func:`step` (vectorised model, same code).
    """
    A_new = actuator_step(A, np.broadcast_to(np.asarray(command, dtype=float), np.shape(A)), dt, p)
    X_new = rk4_step(state_derivative_batch, X, dt, A_new, p, env, terms)
    return X_new, A_new


def drifting_velocity(eta, surge_through_water_mps: float, current_ned) -> np.ndarray:
    """Body velocity nu (6,) of a vehicle moving at ``surge_through_water_mps`` relative to water
    that flows with the NED ``current_ned`` (m/s): nu = [u_r, 0, 0, 0, 0, 0] + [R^T v_c, 0]
    (design eq. 2.29 solved for nu with nu_r = [u_r, 0, ...]). A run started at rest in a
    current starts drifting with the water, as a real vehicle would, instead of being kicked
    by the current at t = 0."""
    nu = np.zeros(6)
    nu[0] = surge_through_water_mps
    nu[:3] += euler_to_rotation(*np.asarray(eta, dtype=float)[3:6]).T @ np.asarray(current_ned, dtype=float)
    return nu
