"""Fixed-step integrators, separate from the model: ``f(x, *args) -> x_dot``, inputs never mutated."""
from __future__ import annotations

import numpy as np


def rk4_step(f, x, dt: float, *args) -> np.ndarray:
    """One classical Runge-Kutta 4 step of x_dot = f(x, *args) (inputs held over the step).

    Works for any array shape that ``f`` accepts (e.g. (12,) or (N, 12)); returns a new array.
    """
    x = np.asarray(x, dtype=float)
    h = float(dt)
    k1 = f(x, *args)
    k2 = f(x + 0.5 * h * k1, *args)
    k3 = f(x + 0.5 * h * k2, *args)
    k4 = f(x + h * k3, *args)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4_step_floats(f, x, dt: float, *args) -> list:
    """``rk4_step`` for a small system on Python floats: x a sequence of floats, ``f(x, *args)``
    returning a sequence of floats; returns a list. The same IEEE operations per element in the
    same order as ``rk4_step`` on arrays (x + (0.5 h) k, ..., x + (h / 6) (k1 + 2 k2 + 2 k3 + k4)),
    so the same values, without an array per stage."""
    h = float(dt)
    h2 = 0.5 * h
    k1 = f(x, *args)
    k2 = f([a + h2 * b for a, b in zip(x, k1)], *args)
    k3 = f([a + h2 * b for a, b in zip(x, k2)], *args)
    k4 = f([a + h * b for a, b in zip(x, k3)], *args)
    h6 = h / 6.0
    return [a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]


def euler_step(f, x, dt: float, *args) -> np.ndarray:
    """One forward-Euler step (baseline for benchmarks and convergence tests only)."""
    x = np.asarray(x, dtype=float)
    return x + float(dt) * f(x, *args)
