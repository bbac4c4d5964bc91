"""Model uncertainty and external disturbances for the PLANT only.

- ``perturb(p, relative, rng)``: the plant's coefficients (added mass, damping incl. cross
  terms, lift, fin gains) each scaled by an independent factor uniform in [1-rel, 1+rel]; the
  controllers and the observer keep the nominal ``VehicleParams``. Rigid-body data (m, W, B,
  inertia, r_G) and the thruster law are not perturbed. Factors > 0 keep every sign.
- additive body-frame disturbance tau_d(t) (6,) (N, N m): ``constant`` (= amplitude),
  ``step`` (0 before ``start_s``, amplitude from t >= start_s on; simulated time),
  ``sinusoidal`` (amplitude * sin(2 pi t / period + phase)), ``random`` (first-order
  Gauss-Markov per axis, stationary std = amplitude, time constant tau_s; exact discretisation
  as in current.py), or ``none``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lauv_msgs_py.core.errors import ParameterError

from .params import VehicleParams

ADDED_MASS_FIELDS = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")
DAMPING_FIELDS = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r", "Y_r", "Z_q", "M_w", "N_v",
                  "X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr", "Y_rr", "Z_qq", "M_ww", "N_vv")
LIFT_FIELDS = ("Y_uv", "Y_ur", "Z_uw", "Z_uq", "M_uw", "M_uq", "N_uv", "N_ur")
FIN_FIELDS = ("Y_uudr", "Z_uuds", "N_uudr", "M_uuds")
UNCERTAIN_FIELDS = ADDED_MASS_FIELDS + DAMPING_FIELDS + LIFT_FIELDS + FIN_FIELDS


def perturb(p: VehicleParams, relative: float, rng: np.random.Generator) -> VehicleParams:
    """A new VehicleParams with every UNCERTAIN_FIELDS coefficient times U(1-rel, 1+rel)."""
    if isinstance(relative, bool) or not isinstance(relative, (int, float)) or not 0.0 <= relative < 1.0:
        raise ParameterError("relative", relative, "must be in [0, 1)")
    if relative == 0.0:
        return p
    factors = rng.uniform(1.0 - relative, 1.0 + relative, size=len(UNCERTAIN_FIELDS))
    return p.replace(**{k: getattr(p, k) * float(f) for k, f in zip(UNCERTAIN_FIELDS, factors)})


def perturbation_factors(p_nominal: VehicleParams, p_perturbed: VehicleParams) -> dict:
    """Field -> perturbed/nominal ratio of the uncertain coefficients (for logs and tests)."""
    out = {}
    for k in UNCERTAIN_FIELDS:
        n = getattr(p_nominal, k)
        out[k] = getattr(p_perturbed, k) / n if n != 0.0 else 1.0
    return out


DISTURBANCE_KINDS = ("none", "constant", "sinusoidal", "random", "step")


@dataclass(frozen=True)
class DisturbanceParams:
    """Additive generalised force tau_d(t) on the plant, body frame FRD."""

    kind: str = "none"                                              # none|constant|sinusoidal|random|step
    amplitude: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)               # N, N m per axis [X..N]
    period_s: float = 20.0                                          # s, sinusoidal period
    phase_rad: float = 0.0                                          # rad, sinusoidal phase
    tau_s: float = 30.0                                             # s, random: correlation time
    start_s: float = 0.0                                            # s, step: switch-on time

    def __post_init__(self):
        if self.kind not in DISTURBANCE_KINDS:
            raise ParameterError("kind", self.kind, f"must be one of {DISTURBANCE_KINDS}")
        amp = tuple(float(a) for a in self.amplitude)
        if len(amp) != 6 or not all(math.isfinite(a) for a in amp):
            raise ParameterError("amplitude", self.amplitude, "must be 6 finite numbers [X, Y, Z, K, M, N]")
        object.__setattr__(self, "amplitude", amp)
        for k in ("period_s", "tau_s"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ParameterError(k, v, "must be > 0")
        if not math.isfinite(self.phase_rad):
            raise ParameterError("phase_rad", self.phase_rad, "must be finite")
        if not (isinstance(self.start_s, (int, float)) and math.isfinite(self.start_s) and self.start_s >= 0.0):
            raise ParameterError("start_s", self.start_s, "must be finite and >= 0")


def initial_disturbance(params: DisturbanceParams, rng: np.random.Generator | None = None) -> np.ndarray:
    """tau_d at t = 0 (random: drawn from the stationary distribution)."""
    amp = np.array(params.amplitude)
    if params.kind == "constant" or (params.kind == "step" and params.start_s <= 0.0):
        return amp
    if params.kind == "sinusoidal":
        return amp * math.sin(params.phase_rad)
    if params.kind == "random" and rng is not None:
        return amp * rng.standard_normal(6)
    return np.zeros(6)


def disturbance_step(tau_prev, t_next: float, dt: float, params: DisturbanceParams,
                     rng: np.random.Generator | None = None) -> np.ndarray:
    """tau_d (6,) at time t_next (s) given the previous value (random: Gauss-Markov step of dt)."""
    amp = np.array(params.amplitude)
    if params.kind == "none":
        return np.zeros(6)
    if params.kind == "constant":
        return amp
    if params.kind == "step":
        return amp if t_next >= params.start_s - 1e-9 else np.zeros(6)
    if params.kind == "sinusoidal":
        return amp * math.sin(2.0 * math.pi * t_next / params.period_s + params.phase_rad)
    a = math.exp(-dt / params.tau_s)
    noise = rng.standard_normal(6) if rng is not None else np.zeros(6)
    return a * np.asarray(tau_prev, dtype=float) + amp * math.sqrt(max(0.0, 1.0 - a * a)) * noise
