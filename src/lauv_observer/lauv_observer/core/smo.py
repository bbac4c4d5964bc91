"""Sliding-mode observer for the LAUV steering and diving subsystems.

Slotine, Hedrick & Misawa (1987), "On sliding observers for nonlinear systems" (J. Dyn. Sys.
Meas. Control 109), in the practical form of Slotine & Li (1991, sec. 7.2 boundary layers)::

    x_hat_dot = f(x_hat, u_cmd) + L e + K sat(e / Phi),     e = y - C x_hat

- ``f``: the reduced nonlinear model of ``lauv_dynamics.core.reduced`` driven by the applied fin
  COMMANDS passed through the nominal servo model (the observer never sees the true fins),
  with the Euler kinematics of the other subsystem's estimates (Fossen 2021, eq. 2.41);
- states: steering x = [v, r, psi, d_r], diving x = [w, q, theta, z, d_q]; d_r, d_q are
  constant-acceleration disturbances (r_dot += d_r, q_dot += d_q) that absorb slowly varying
  model error (the +-20 % plant of scenario 2); with 3 / 4 poles they are left out;
- ``L``: a Luenberger gain placing eig(A - L C) of the linearisation at ``poles``;
- ``K sat(e/Phi)``: the switching term. Outside the boundary layer |e| > Phi it is the bounded
  discontinuous injection +-K that forces e onto the sliding surface e = 0 in finite time
  despite model error smaller than K; on the surface the equivalent injection makes the
  unmeasured states (rate, sway / heave) converge at the rate K_i / K_y, independently of the
  model error that is matched by the switching.

Why the boundary layer. With a pure sign(e) the injection flips between +K and -K at every
sample once e reaches zero: the measured estimate chatters by K dt, and that chatter is
integrated into the unmeasured states (the rate gets the +-K_r kicks, the sway the +-K_v
kicks), so their estimates are sheared into a high-frequency saw-tooth about the truth whose
amplitude depends on the sample time and on the sign of the measurement noise, not on its
size; a single noisy sample costs a full +-K. Replacing sign(e) by sat(e/Phi) makes the
injection continuous: inside |e| < Phi it is the linear high gain K/Phi (total gain
L_s = L + K/Phi, placed at ``sliding_poles``), which low-pass filters the noise instead of
shearing the state estimates, at the price of a residual error of order Phi instead of exact
sliding. Outside the layer the injection saturates at K, so outliers and large initial errors
cannot kick the rate estimates harder than K (robustness a linear observer of the same small-
error gain lacks).

Discretisation (measurement period dt): predict with RK4 of f (lauv_dynamics integrator), then inject
``x += dt (L e + K sat(e/Phi))`` with e the innovation of the new measurement.

Gains are re-designed per 0.05 m/s of estimated speed on the linearisation of
``reduced.steering_linear`` / ``diving_linear`` (augmented with the disturbance states).

Adaptation (``SteeringGains.adapt``): the two coefficients a constant disturbance state
cannot absorb, because their error follows the manoeuvre, are estimated as relative errors
theta = (rudder effectiveness, yaw damping), x_dot = f(x, u) + Phi(x, u) theta
(``steering_regressor``), by the adaptive observer of Zhang (2002, IEEE TAC 47(3)): the
sensitivity sens = d x_hat / d theta follows sens_dot = A sens + Phi and is corrected by the
gain actually applied, and theta by recursive least squares on the heading innovation
(innovation variance C P C^T + R), projected onto the a-priori box |theta_i| <= model_error_rel
(Ioannou & Sun 1996, secs. 4.3.6, 4.4; ``adapt_step``). Excitation gates it by itself: the
sensitivity is non-zero only while the rudder or the rate change (a constant error is the
disturbance state's), so it cannot drift on straight legs; and it is frozen while the
low-passed innovation is outside the boundary layer (start-up, reaching phase). The
covariance's model-error noise then uses the remaining parameter uncertainty for those terms
(``adapted_bounds``); the switching cap K_r >= F + eta keeps the a-priori F (robustness does not
rely on the adaptation). On by default (node parameter ``steering_adapt``): the
observer decision over a Monte Carlo set of +-20 % plants, the criteria and the
comparison with the plain and adapted Luenberger observers and the filtered derivative in
docs/observer_decision.md (``lauv_observer.core.decision``).

Dead zone of the gain level (``SteeringGains.deadzone_sigma``): the level follows
max(0, |e_filtered| - n sigma_f) / innovation_layer, sigma_f the standard deviation white
heading noise gives the low-passed innovation (sigma sqrt(a / (2 - a)), a the filter's
coefficient), sigma estimated online from the innovation differences, var(e_k - e_(k-1)) =
2 sigma^2 (``noise_tau_s``; else the configured heading noise): only an innovation bias that
noise cannot explain (model error) raises the switching gain; noise-free data has no dead zone.
Off by default (deadzone_sigma = 0): with n = 2 (and adaptation, without the surge coupling)
the SMO's yaw-rate RMS was below the Luenberger one on all of seeds 1..12 of scenario 2, but the
gain then stays at the Luenberger
level from start-up on, so the reported rate variance decays much slower than the error does
(nominal straight run: reported / empirical 8.3, tests/test_observer_covariance_gyro.py).

Observability: the rank of [C; C A; ...; C A^(n-1)] of the linearisation is checked
(``observability_rank``) for steering with y = psi and diving with y = (theta, z), with and
without the disturbance states (tests/test_observer_core.py).
"""
from __future__ import annotations

import hashlib
import math
import os
import tempfile
import zipfile
from bisect import bisect_left
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import scipy
from scipy.signal import place_poles

from lauv_dynamics.core import reduced
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.paths import cache_dir
from lauv_msgs_py.core.gnc import (DIVE_D, DIVE_Q, DIVE_THETA, DIVE_W, DIVE_Z, STEER_D, STEER_PSI, STEER_R, STEER_V,
                                   sat, wrap_angle)

from .params import SmoGains

#: output matrices: steering y = psi of x = [v, r, psi]; diving y = (theta, z) of x = [w, q, theta, z]
C_STEERING = np.array([[0.0, 0.0, 1.0]])
C_DIVING = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _identity_lru(maxsize: int, by_id: tuple):
    """``functools.lru_cache(maxsize)`` with a front table in which the positional arguments
    ``by_id`` (indices) are keyed by IDENTITY and the others by value: the frozen parameter
    records (VehicleParams, SmoGains) hash every field on each call, which costs more than the
    cached work. A hit in the front table returns what the lru cache returned for the same
    objects; ``cache_clear`` clears both, ``__wrapped__`` is the uncached function."""
    def deco(fn):
        cached = lru_cache(maxsize=maxsize)(fn)
        front: dict = {}
        ids = tuple(by_id)
        lo, hi = ids[0], ids[-1] + 1
        if ids != tuple(range(lo, hi)):
            raise ValueError("by_id: contiguous argument indices")

        def get(*args):
            key = args[:lo] + tuple(map(id, args[lo:hi])) + args[hi:]
            hit = front.get(key)
            if hit is not None:
                for i in ids:
                    if hit[0][i] is not args[i]:
                        break
                else:
                    return hit[1]
            res = cached(*args)
            if len(front) >= 4 * maxsize:
                front.clear()
            front[key] = (args, res)
            return res

        def cache_clear():
            front.clear()
            cached.cache_clear()

        get.cache_clear = cache_clear
        get.cache_info = cached.cache_info
        get.__wrapped__ = fn
        get.__doc__ = fn.__doc__
        get.__name__ = fn.__name__
        return get
    return deco


def _f64(a) -> np.ndarray:
    """``np.asarray(a, dtype=float)``; a float64 array is returned as it is without the call."""
    if type(a) is np.ndarray and a.dtype == np.float64:
        return a
    return np.asarray(a, dtype=float)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@lru_cache(maxsize=16)
def C_STEERING_AUG(n: int) -> np.ndarray:   # noqa: N802 (a matrix)
    """C of the steering observer with n states (3, or 4 with d_r); shared, read-only."""
    return _readonly(np.hstack([C_STEERING, np.zeros((1, n - 3))]))


@lru_cache(maxsize=16)
def C_DIVING_AUG(n: int) -> np.ndarray:     # noqa: N802
    """C of the diving observer with n states (4, or 5 with d_q); shared, read-only."""
    return _readonly(np.hstack([C_DIVING, np.zeros((2, n - 4))]))


def augment(A, C, row: int):
    """Append a constant disturbance acceleration d to state ``row`` (x_dot[row] += d, d_dot = 0)."""
    n = A.shape[0]
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[row, n] = 1.0
    Ca = np.hstack([C, np.zeros((C.shape[0], 1))])
    return Aa, Ca


def observability_matrix(A, C) -> np.ndarray:
    """O = [C; C A; ...; C A^(n-1)] of the pair (A, C) (Kalman rank test)."""
    A = np.asarray(A, dtype=float)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    blocks, M = [], C
    for _ in range(A.shape[0]):
        blocks.append(M)
        M = M @ A
    return np.vstack(blocks)


def observability_rank(A, C) -> int:
    """Numerical rank of the observability matrix (full rank n = observable)."""
    return int(np.linalg.matrix_rank(observability_matrix(A, C)))


def luenberger_gain(A, C, poles) -> np.ndarray:
    """Gain L (n, m) with eig(A - L C) = poles (pole placement on the dual pair (A', C'))."""
    A = np.asarray(A, dtype=float)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if observability_rank(A, C) < A.shape[0]:
        raise ParameterError("poles", tuple(poles), "the linearisation is not observable")
    return _place(A, C, poles)


def _placement_key(A: np.ndarray, C: np.ndarray, poles: np.ndarray) -> str:
    """Content key of one pole placement: the exact float64 bytes and shapes of its inputs and
    the scipy version (``place_poles`` is deterministic for the same inputs and version)."""
    h = hashlib.sha256(scipy.__version__.encode())
    for a in (A, C, poles):
        a = np.ascontiguousarray(a, dtype=np.float64)
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:32]


#: pole placements already computed, by :func:`_placement_key`; filled by use and by
#: :func:`load_placements`, written by :func:`save_placements`
_PLACED: dict = {}
_PLACED_NEW: set = set()
_PLACED_USED: set = set()
#: a stored table larger than this is rewritten with only this process's placements (campaigns
#: over perturbed plants would otherwise grow it without bound)
MAX_STORED_PLACEMENTS = 20000


def placement_cache_path() -> Path | None:
    """Where nodes keep the placements between runs (:func:`lauv_msgs_py.core.paths.cache_dir`),
    or None when caching is off (``LAUV_CACHE_DIR=off``)."""
    d = cache_dir()
    return None if d is None else d / f"smo-placements-scipy{scipy.__version__}.npz"


def _place(A: np.ndarray, C: np.ndarray, poles) -> np.ndarray:
    poles = np.asarray(poles, dtype=float)
    key = _placement_key(A, C, poles)
    L = _PLACED.get(key)
    _PLACED_USED.add(key)
    if L is None:
        L = _readonly(np.array(place_poles(A.T, C.T, poles).gain_matrix.T))
        _PLACED[key] = L
        _PLACED_NEW.add(key)
    return L


def load_placements(path) -> int:
    """Add the placements stored in ``path`` (an ``.npz`` written by :func:`save_placements`)
    to the in-process table; returns how many were read. A missing or unreadable file is an
    empty cache (0): it only saves time, the placements are recomputed."""
    try:
        with np.load(path, allow_pickle=False) as z:
            got = {k: _readonly(np.array(z[k], dtype=np.float64)) for k in z.files}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return 0
    for k, v in got.items():
        _PLACED.setdefault(k, v)
    return len(got)


def save_placements(path) -> bool:
    """Write every placement of the in-process table to ``path`` (atomically: a temporary file
    in the same directory, then a rename, so concurrent writers and readers never see half a
    file), when some were computed since the last load or save; returns True if written."""
    if not _PLACED_NEW:
        return False
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        load_placements(path)          # keep what others wrote meanwhile
        table = _PLACED
        if len(table) > MAX_STORED_PLACEMENTS:
            table = {k: _PLACED[k] for k in _PLACED_USED}
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **table)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return False
    _PLACED_NEW.clear()
    return True


@dataclass(frozen=True)
class SmoDesign:
    """Designed gains of one subsystem at one forward speed."""

    L: np.ndarray      # (n, m) Luenberger gain, 1/s per output unit
    K: np.ndarray      # (n, m) switching gain, state units / s
    phi: np.ndarray    # (m,) boundary layer half-widths, output units
    u: float           # m/s, forward speed of the design


def design(A, C, gains: SmoGains, u: float) -> SmoDesign:
    """L from ``gains.poles``; K = scale * Phi (L_s - L) with L_s from ``gains.sliding_poles``."""
    L = luenberger_gain(A, C, gains.poles)
    Ls = luenberger_gain(A, C, gains.sliding_poles)
    phi = np.asarray(gains.boundary_layer, dtype=float)
    K = gains.switching_scale * (Ls - L) * phi[None, :]
    return SmoDesign(L=L, K=K, phi=phi, u=float(u))


def injection(e, d: SmoDesign) -> np.ndarray:
    """Correction L e + K sat(e / Phi), state units / s; e (m,) innovation."""
    e = np.asarray(e, dtype=float)
    return d.L @ e + d.K @ sat(e / d.phi)


_U_QUANTUM = 0.05   # m/s: gains are re-designed when the speed estimate moves by this much


@_identity_lru(maxsize=256, by_id=(2, 3))
def _design_cached(kind: str, u_q: float, p, gains: SmoGains) -> SmoDesign:
    A, C = _linear_cached(kind, u_q, p, len(gains.poles))
    return design(A, C, gains, u_q)


#: levels s of the switching-gain family (fraction of the way from ``poles`` to ``sliding_poles``
#: of the poles inside the boundary layer; s > 1 extrapolates beyond the sliding poles)
SCALE_LEVELS = (0.0, 0.125, 0.25, 0.375, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0)


def pole_path(poles, sliding_poles, s: float) -> tuple:
    """Poles p(s) = poles + s (sliding_poles - poles), kept distinct (>= 0.02 1/s apart)."""
    a = np.asarray(poles, dtype=float)
    b = np.asarray(sliding_poles, dtype=float)
    out = a + float(s) * (b - a)
    order = np.argsort(out)
    for i in range(1, len(order)):
        if out[order[i]] - out[order[i - 1]] < 0.02:
            out[order[i]] = out[order[i - 1]] + 0.02
    return tuple(float(x) for x in out)


class GainFamily:
    """The designs K(s) of ``SCALE_LEVELS`` (up to ``gains.max_level``) at one speed bin.

    Indexable like a tuple; each level's pole placement runs the first time the level is
    asked for (a run mostly uses the lowest levels), so a new speed bin costs one or two
    placements instead of one per level. Every design is the same as an eager one.
    """

    def __init__(self, kind: str, u_q: float, p, gains: SmoGains):
        self._A, self._C = _linear_cached(kind, u_q, p, len(gains.poles))
        self._gains = gains
        self._u = float(u_q)
        self.L = luenberger_gain(self._A, self._C, gains.poles)
        self.phi = np.asarray(gains.boundary_layer, dtype=float)
        self.levels = tuple(lev for lev in _leading_levels(gains.max_level))
        self._designs: list = [None] * len(self.levels)
        self._k_rate: list = [None] * len(self.levels)

    def k_rate(self, i: int) -> float:
        """|K[1, 0]| of level i: the switching gain of the rate state, per output unit."""
        k = self._k_rate[i]
        if k is None:
            k = self._k_rate[i] = abs(float(self[i].K[1, 0]))
        return k

    def __len__(self) -> int:
        return len(self.levels)

    def __getitem__(self, i: int) -> SmoDesign:
        d = self._designs[i]
        if d is None:
            lev, g, L = self.levels[i], self._gains, self.L
            # the pair (A, C) passed the observability test of ``luenberger_gain`` in __init__
            Ls = L if lev == 0.0 else _place(self._A, self._C, pole_path(g.poles, g.sliding_poles, lev))
            d = self._designs[i] = SmoDesign(L=L, K=(Ls - L) * self.phi[None, :], phi=self.phi, u=self._u)
        return d

    def __iter__(self):
        return (self[i] for i in range(len(self)))


def _leading_levels(max_level: float):
    for lev in SCALE_LEVELS:
        if lev > max_level:
            break
        yield lev


@_identity_lru(maxsize=256, by_id=(2, 3))
def _family_cached(kind: str, u_q: float, p, gains: SmoGains) -> GainFamily:
    return GainFamily(kind, u_q, p, gains)


def warm_up_designs(kind: str, u_max: float, p, gains: SmoGains) -> int:
    """Design now every level of the gain family of every speed bin from 0 to ``u_max`` (m/s),
    in the cache a first use would fill (so the gains are the same); returns the number of
    levels designed. A real-time observer calls it before it runs, so that a new speed bin
    never stalls an estimate for the pole placements of its family."""
    n = 0
    for i in range(int(math.floor(max(0.0, float(u_max)) / _U_QUANTUM + 1e-9)) + 1):
        fam = _family_cached(kind, quantise_speed(i * _U_QUANTUM), p, gains)
        for j in range(len(fam)):
            fam[j]
            if j:
                fam.k_rate(j)
            n += 1
    return n


def design_for_bound(kind: str, u: float, bound: float, p, gains: SmoGains,
                     level: float | None = None) -> SmoDesign:
    """Switching gain meeting K_rate >= scale (F + eta) (Slotine & Li 1991, eq. 7.19).

    ``bound`` F (rad/s^2) bounds the model error of the rate equation (``*_error_bound``),
    eta = ``gains.switching_margin``, scale = ``gains.switching_scale``. K is taken along the
    pole-placement family K(s) = Phi (L(p(s)) - L) (``pole_path``): the smallest level s with
    |K_rate(s)| >= the requirement (the last level if none does). scale = 0 gives K = 0.
    """
    fam = _family_cached(kind, quantise_speed(u), p, gains)
    need = gains.switching_scale * (max(float(bound), 0.0) + gains.switching_margin)
    if need <= 0.0:
        return fam[0]
    last = len(fam) - 1
    # the first level >= level (levels ascend), else the last
    i_lev = last if level is None or level != level else min(bisect_left(fam.levels, level), last)
    # the first level meeting the requirement, or the last; then at most i_lev (levels above
    # i_lev are never needed, nor designed)
    for i in range(1, i_lev + 1):
        if fam.k_rate(i) >= need:
            return fam[i]
    return fam[i_lev]


def steering_error_bounds(v: float, r: float, u: float, rudder: float, p, rel: float,
                          rel_fin: float | None = None, rel_damp: float | None = None) -> tuple:
    """(F_v, F_r): bounds of |v_dot - v_dot_hat| (m/s^2) and |r_dot - r_dot_hat| (rad/s^2).

    See ``steering_error_bound``; F_v is the same first-order bound through the sway row of
    M^-1 (without the added-inertia term). ``rel_fin`` / ``rel_damp`` (default rel): the
    relative bounds of the rudder terms (Y_uudr, N_uudr) and of the yaw damping moment
    ((N_r + N_ur u) r + N_rr |r| r), smaller than rel once they are adapted
    (``adapt_step``: the remaining parameter uncertainty).
    """
    rf = rel if rel_fin is None else rel_fin
    rd = rel if rel_damp is None else rel_damp
    uu = u * abs(u)
    Y = rel * (abs((p.Y_v + p.Y_uv * u) * v) + abs(p.Y_vv * v * v) + abs((p.Y_r + p.Y_ur * u) * r)
               + abs(p.Y_rr * r * r) + abs(p.X_udot * u * r)) + rf * abs(p.Y_uudr * uu * rudder)
    N = (rel * (abs((p.N_v + p.N_uv * u) * v) + abs(p.N_vv * v * v) + abs((p.Y_vdot - p.X_udot) * u * v))
         + rd * (abs((p.N_r + p.N_ur * u) * r) + abs(p.N_rr * r * r)) + rf * abs(p.N_uudr * uu * rudder))
    m00, m01, m10, m11 = _minv_abs(p, "steering")
    _, f1, _, g1 = reduced.steering_accel_floats(v, r, u, p)
    r_dot = f1 + g1 * rudder
    frac = abs(p.N_rdot) / (p.Izz - p.N_rdot)
    F_v = m00 * Y + m01 * N
    F_r = m10 * Y + m11 * N + rel * frac * abs(r_dot)
    return float(F_v), float(F_r)


@_identity_lru(maxsize=16, by_id=(0,))
def _steering_minv(p) -> np.ndarray:
    return np.linalg.inv(reduced.steering_mass(p))


@_identity_lru(maxsize=16, by_id=(0,))
def _diving_minv(p) -> np.ndarray:
    return np.linalg.inv(reduced.diving_mass(p))


@_identity_lru(maxsize=32, by_id=(0,))
def _minv_abs(p, kind: str) -> tuple:
    """|M^-1| of the steering or diving mass matrix, row-major, as floats (cached)."""
    minv = _steering_minv(p) if kind == "steering" else _diving_minv(p)
    return tuple(abs(float(a)) for a in minv.ravel())


def steering_error_bound(v: float, r: float, u: float, rudder: float, p, rel: float) -> float:
    """F >= |r_dot - r_dot_hat| (rad/s^2) for coefficient errors up to ``rel`` (relative).

    First-order bound of the yaw-acceleration error of ``reduced.steering_accel`` when every
    hydrodynamic coefficient (added mass, damping, lift, fin) is off by at most rel: rel times
    the sum of the magnitudes of the terms through M^-1, plus rel |r_dot_hat| times the added-
    inertia fraction (Slotine & Li 1991, sec. 7.1.3: F from the bounds on the parameters).
    """
    return steering_error_bounds(v, r, u, rudder, p, rel)[1]


def diving_error_bound(w: float, q: float, theta: float, u: float, elevator: float, p,
                       rel: float) -> float:
    """F >= |q_dot - q_dot_hat| (rad/s^2), as ``steering_error_bound`` for the diving model."""
    uu = u * abs(u)
    Z = (abs((p.Z_w + p.Z_uw * u) * w) + abs(p.Z_ww * w * w) + abs((p.Z_q + p.Z_uq * u) * q)
         + abs(p.Z_qq * q * q) + abs(p.X_udot * u * q) + abs(p.Z_uuds * uu * elevator))
    M = (abs((p.M_w + p.M_uw * u) * w) + abs(p.M_ww * w * w) + abs((p.M_q + p.M_uq * u) * q)
         + abs(p.M_qq * q * q) + abs((p.X_udot - p.Z_wdot) * u * w) + abs(p.M_uuds * uu * elevator))
    _, _, m10, m11 = _minv_abs(p, "diving")
    _, f1, _, g1 = reduced.diving_accel_floats(w, q, theta, u, p)
    q_dot = f1 + g1 * elevator
    frac = abs(p.M_qdot) / (p.Iyy - p.M_qdot)
    return float(rel * (m10 * Z + m11 * M + frac * abs(q_dot)))


def quantise_speed(u: float) -> float:
    """Speed rounded to the 0.05 m/s grid the gains are designed on (>= 0)."""
    return round(max(0.0, float(u)) / _U_QUANTUM) * _U_QUANTUM


def design_at(kind: str, u: float, p, gains: SmoGains) -> SmoDesign:
    """Gains of ``kind`` ('steering' or 'diving') at the speed u rounded to 0.05 m/s (cached)."""
    return _design_cached(kind, quantise_speed(u), p, gains)


def steering_regressor(x, rudder: float, u: float, p) -> np.ndarray:
    """Regressor Phi (n, 2) of the two adapted steering parameters (x_dot += Phi theta).

    theta = (relative error of the rudder effectiveness, relative error of the yaw damping):
    column 0 is the fin acceleration g rudder (``reduced.steering_accel``), column 1 the yaw
    damping moment ((N_r + N_ur u) r + N_rr |r| r) through the N column of M^-1; rows v, r
    (psi and d_r rows zero). Linear in theta, as an adaptive observer needs (Zhang 2002).
    """
    v, r = x[STEER_V], x[STEER_R]
    _, g = reduced.steering_accel(v, r, u, p)
    minv = _steering_minv(p)
    nd = (p.N_r + p.N_ur * u) * r + p.N_rr * abs(r) * r
    out = np.zeros((len(x), 2))
    out[:2, 0] = g * rudder
    out[:2, 1] = minv[:, 1] * nd
    return out


@_identity_lru(maxsize=16, by_id=(0,))
def _steering_minv_n(p) -> tuple:
    """(M^-1[0, 1], M^-1[1, 1]) of the steering mass matrix as floats (cached): the N column."""
    minv = _steering_minv(p)
    return float(minv[0, 1]), float(minv[1, 1])


def steering_regressor_floats(r: float, rudder: float, u: float, g0: float, g1: float, p) -> tuple:
    """The two non-zero rows of ``steering_regressor`` as floats (Phi_v0, Phi_v1, Phi_r0, Phi_r1),
    given the fin accelerations (g0, g1) of ``reduced.steering_accel_floats`` at u: the same
    products, so the same values."""
    m01, m11 = _steering_minv_n(p)
    nd = (p.N_r + p.N_ur * u) * r + p.N_rr * abs(r) * r
    return g0 * rudder, m01 * nd, g1 * rudder, m11 * nd


def steering_regressor_array(r: float, rudder: float, u: float, p, n: int) -> np.ndarray:
    """``steering_regressor`` (n, 2) built from ``steering_regressor_floats`` (the same values)."""
    k = reduced.speed_coefficients(p, u, "s")
    a, b, c, d = steering_regressor_floats(r, rudder, u, k[15], k[16], p)
    return np.array(((a, b), (c, d)) + _ZERO_ROWS[:n - 2])


_ZERO_ROWS = ((0.0, 0.0),) * 8


def steering_f(x, rudder: float, u: float, q: float, phi: float, theta: float, p,
               adapt=None) -> np.ndarray:
    """Steering prediction [v_dot, r_dot, psi_dot] (m/s^2, rad/s^2, rad/s).

    Dynamics from ``reduced.steering_accel``; heading kinematics with the estimated roll, pitch
    and pitch rate, psi_dot = (q sin phi + r cos phi) / cos theta (Fossen 2021, eq. 2.41).
    """
    v, r = x[STEER_V], x[STEER_R]
    f, g = reduced.steering_accel(v, r, u, p)
    psi_dot = (q * np.sin(phi) + r * np.cos(phi)) / max(np.cos(theta), 0.1)
    if adapt is not None:
        acc = f + g * rudder + steering_regressor(x, rudder, u, p)[:2] @ np.asarray(adapt, dtype=float)
        a0, a1 = acc[0], acc[1]
    else:   # element by element: the same IEEE operations as f + g * rudder
        a0, a1 = f[0] + g[0] * rudder, f[1] + g[1] * rudder
    if len(x) == 4:
        return np.array([a0, a1 + x[STEER_D], psi_dot, 0.0])
    return np.array([a0, a1, psi_dot])


def steering_f_floats(x, rudder: float, u: float, q: float, sphi: float, cphi: float, cth: float,
                      p) -> list:
    """``steering_f`` (without adaptation) on floats: x a sequence of 3 or 4 floats, the sines and
    cosines of the held roll and pitch given (sin phi, cos phi, max(cos theta, 0.1)); returns a
    list. The same IEEE operations in the same order, so the same values."""
    r = x[STEER_R]
    f0, f1, g0, g1 = reduced.steering_accel_floats(x[STEER_V], r, u, p)
    psi_dot = (q * sphi + r * cphi) / cth
    if len(x) == 4:
        return [f0 + g0 * rudder, f1 + g1 * rudder + x[STEER_D], psi_dot, 0.0]
    return [f0 + g0 * rudder, f1 + g1 * rudder, psi_dot]


def diving_f_floats(x, elevator: float, u: float, v: float, r: float, sphi: float, cphi: float,
                    p) -> list:
    """``diving_f`` on floats (x a sequence of 4 or 5 floats; sin / cos of the held roll given);
    returns a list, the same values as ``diving_f``."""
    w, q, theta = x[DIVE_W], x[DIVE_Q], x[DIVE_THETA]
    ct, st = math.cos(theta), math.sin(theta)
    f0, f1, g0, g1 = reduced.diving_accel_floats(w, q, theta, u, p, cos_theta=ct, sin_theta=st)
    z_dot = -u * st + v * ct * sphi + w * ct * cphi
    if len(x) == 5:
        return [f0 + g0 * elevator, f1 + g1 * elevator + x[DIVE_D], q * cphi - r * sphi, z_dot, 0.0]
    return [f0 + g0 * elevator, f1 + g1 * elevator, q * cphi - r * sphi, z_dot]


def diving_f(x, elevator: float, u: float, v: float, r: float, phi: float, p) -> np.ndarray:
    """Diving prediction [w_dot, q_dot, theta_dot, z_dot] (m/s^2, rad/s^2, rad/s, m/s).

    Dynamics from ``reduced.diving_accel``; kinematics theta_dot = q cos phi - r sin phi and
    z_dot = -u sin theta + v cos theta sin phi + w cos theta cos phi (Fossen 2021, eqs. 2.19, 2.41);
    ``u, v, w`` water-relative (the irrotational current here is horizontal).
    """
    w, q, theta = x[DIVE_W], x[DIVE_Q], x[DIVE_THETA]
    f, g = reduced.diving_accel(w, q, theta, u, p)
    ct, cphi, sphi = np.cos(theta), np.cos(phi), np.sin(phi)
    out = [f[0] + g[0] * elevator, f[1] + g[1] * elevator, q * cphi - r * sphi,
           -u * np.sin(theta) + v * ct * sphi + w * ct * cphi]
    if len(x) == 5:
        out[DIVE_Q] += x[DIVE_D]
        out.append(0.0)
    return np.array(out)


def steering_rk4_floats(x, dt: float, rudder: float, u: float, q: float, sphi: float, cphi: float,
                        cth: float, p, adapt=None) -> list:
    """One RK4 step of the steering model on floats: ``rk4_step_floats`` of ``steering_f_floats``
    (``adapt`` None) or ``steering_f_adapt_floats`` (``adapt`` the (2,) array theta) with
    ``reduced.steering_accel_floats`` written out and its speed coefficients fetched once (u is
    held over the step). Every stage and the result are the same IEEE operations in the same
    order, so the same values; x a sequence of 3 or 4 floats [v, r, psi(, d_r)], returns a list."""
    (yv, yr, yc, nv, nr, nc, nx, Y_vv, Y_rr, N_vv, N_rr, a, b, c_, d, g0, g1) = \
        reduced.speed_coefficients(p, u, "s")
    gr0, gr1 = g0 * rudder, g1 * rudder
    if adapt is not None:
        m01, m11 = _steering_minv_n(p)
        phi_buf = np.empty((2, 2))      # Phi[:2] of the stage (scratch: C order as in steering_f)
        phi_buf[0, 0], phi_buf[1, 0] = gr0, gr1
    aug = len(x) == 4
    h = float(dt)
    h2 = 0.5 * h

    def deriv(v, r, dr):
        av, ar = abs(v), abs(r)
        Y = yv * v + Y_vv * av * v + yr * r + Y_rr * ar * r - yc * r
        N = nv * v + N_vv * av * v + nr * r + N_rr * ar * r + nc * v - nx * r
        f0, f1 = a * Y + b * N, c_ * Y + d * N
        if adapt is None:
            a0, a1 = f0 + gr0, f1 + gr1
        else:
            # the regressor (``steering_regressor_floats``: nr = N_r + N_ur u) times theta
            nd = nr * r + N_rr * ar * r
            phi_buf[0, 1], phi_buf[1, 1] = m01 * nd, m11 * nd
            t0, t1 = (phi_buf @ adapt).tolist()     # the product of ``steering_f`` (BLAS gemv)
            a0, a1 = f0 + gr0 + t0, f1 + gr1 + t1
        if dr is not None:
            a1 = a1 + dr
        return a0, a1, (q * sphi + r * cphi) / cth

    v0, r0, p0 = x[STEER_V], x[STEER_R], x[STEER_PSI]
    d0 = x[STEER_D] if aug else None
    d2 = d0 + h2 * 0.0 if aug else None          # the stage values of d_r (d_r_dot = 0)
    d4 = d0 + h * 0.0 if aug else None
    k1 = deriv(v0, r0, d0)
    k2 = deriv(v0 + h2 * k1[0], r0 + h2 * k1[1], d2)
    k3 = deriv(v0 + h2 * k2[0], r0 + h2 * k2[1], d2)
    k4 = deriv(v0 + h * k3[0], r0 + h * k3[1], d4)
    h6 = h / 6.0
    out = [v0 + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
           r0 + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
           p0 + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])]
    if aug:
        out.append(d0 + h6 * (0.0 + 2.0 * 0.0 + 2.0 * 0.0 + 0.0))
    return out


def diving_rk4_floats(x, dt: float, elevator: float, u: float, v: float, r: float, sphi: float,
                      cphi: float, p) -> list:
    """One RK4 step of the diving model on floats: ``rk4_step_floats`` of ``diving_f_floats`` with
    ``reduced.diving_accel_floats`` written out and its speed coefficients fetched once; the same
    values. x a sequence of 4 or 5 floats [w, q, theta, z(, d_q)], returns a list."""
    (zw, zq, zc, mzg, wb, mw, mq, mc, mx, zgW, xgW, Z_ww, Z_qq, M_ww, M_qq, a, b, c_, d, g0, g1) = \
        reduced.speed_coefficients(p, u, "d")
    ge0, ge1 = g0 * elevator, g1 * elevator
    aug = len(x) == 5
    h = float(dt)
    h2 = 0.5 * h

    def deriv(w, q, theta, dq):
        ct, st = math.cos(theta), math.sin(theta)
        aw, aq = abs(w), abs(q)
        Z = zw * w + Z_ww * aw * w + zq * q + Z_qq * aq * q + zc * q + mzg * q * q + wb * ct
        M = (mw * w + M_ww * aw * w + mq * q + M_qq * aq * q + mc * w - mzg * q * w - mx * q
             - zgW * st - xgW * ct)
        a1 = c_ * Z + d * M + ge1
        if dq is not None:
            a1 = a1 + dq
        return a * Z + b * M + ge0, a1, q * cphi - r * sphi, -u * st + v * ct * sphi + w * ct * cphi

    w0, q0, t0, z0 = x[DIVE_W], x[DIVE_Q], x[DIVE_THETA], x[DIVE_Z]
    d0 = x[DIVE_D] if aug else None
    d2 = d0 + h2 * 0.0 if aug else None          # the stage values of d_q (d_q_dot = 0)
    d4 = d0 + h * 0.0 if aug else None
    k1 = deriv(w0, q0, t0, d0)
    k2 = deriv(w0 + h2 * k1[0], q0 + h2 * k1[1], t0 + h2 * k1[2], d2)
    k3 = deriv(w0 + h2 * k2[0], q0 + h2 * k2[1], t0 + h2 * k2[2], d2)
    k4 = deriv(w0 + h * k3[0], q0 + h * k3[1], t0 + h * k3[2], d4)
    h6 = h / 6.0
    out = [w0 + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
           q0 + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
           t0 + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
           z0 + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])]
    if aug:
        out.append(d0 + h6 * (0.0 + 2.0 * 0.0 + 2.0 * 0.0 + 0.0))
    return out


def steering_innovation(x, psi_meas: float) -> np.ndarray:
    """Heading innovation (1,), wrapped to [-pi, pi) so it is continuous across +-180 deg."""
    return np.array([wrap_angle(psi_meas - x[STEER_PSI])])


def diving_innovation(x, theta_meas: float | None, z_meas: float | None) -> np.ndarray:
    """Innovation (theta, z); a missing measurement contributes zero."""
    return np.array([0.0 if theta_meas is None else theta_meas - x[DIVE_THETA],
                     0.0 if z_meas is None else z_meas - x[DIVE_Z]])


def secant_gain(e, d: SmoDesign) -> np.ndarray:
    """G (n, m) with G e = L e + K sat(e/Phi) for this innovation (the gain actually applied)."""
    if d.phi.shape == (1,):
        # one output: the ratio on floats (the same operations), one broadcast product
        e0, ph = float(np.asarray(e, dtype=float).reshape(-1)[0]), float(d.phi[0])
        return d.L + d.K * (1.0 / ph if abs(e0) < ph else abs(1.0 / (1.0 if e0 == 0.0 else e0)))
    e = np.asarray(e, dtype=float)
    ratio = np.where(np.abs(e) < d.phi, 1.0 / d.phi, np.abs(1.0 / np.where(e == 0.0, 1.0, e)))
    return d.L + d.K * ratio[None, :]


def initial_adapt_covariance(rel: float) -> np.ndarray:
    """Prior covariance of the adapted relative parameters: uniform on [-rel, rel], variance
    rel^2 / 3 each, uncorrelated (the +-rel coefficient set of scenario 2)."""
    return np.eye(2) * (float(rel) ** 2 / 3.0)


def adapted_bounds(P_th, rel: float) -> np.ndarray:
    """Remaining relative bounds of the adapted parameters, min(rel, sqrt(3 P_ii)) (2,): the
    half-width of a uniform distribution of that variance, equal to rel for the prior."""
    d = np.sqrt(3.0 * np.clip(np.diag(np.asarray(P_th, dtype=float)), 0.0, None))
    return np.minimum(float(rel), d)


def adapt_step(theta, P_th, sens, e, G, C, R, bound: float, q_walk: float, dt: float,
               update: bool = True):
    """One recursive-least-squares step of the adaptive-observer parameters with projection.

    Innovation model e = C sens (theta - theta_hat) + n, cov(n) = R (Zhang 2002 adaptive
    observer, with the least-squares gain of Ioannou & Sun 1996 sec. 4.3.6 instead of a fixed
    one): S = C sens P C^T sens^T + R, K = P sens^T C^T / S, theta <- Proj(theta + K e) onto the
    box |theta_i| <= bound (sec. 4.4), P <- P - K C sens P + q_walk^2 dt I. The sensitivity
    sens = d x_hat / d theta is corrected like the error, sens <- (I - dt G C) sens, with G the
    gain actually applied (``secant_gain``). ``update`` False: only the sensitivity step (and
    the random walk of P). Returns (theta_new, P_new, dx, sens_new), dx = sens (theta_new -
    theta) the state step that goes with the parameter step. Inputs are not mutated.
    """
    theta, sens, P_th, G = _f64(theta), _f64(sens), _f64(P_th), _f64(G)
    if type(C) is not np.ndarray or C.ndim != 2:
        C = np.atleast_2d(C)
    H = C @ sens                                   # (m, p)
    walk = _eye(len(theta)) * ((q_walk ** 2) * dt)   # the same products as (q^2 dt) np.eye
    sens_new = sens - dt * (G @ H)
    if not update:
        return theta.copy(), P_th + walk, np.zeros(sens.shape[0]), sens_new
    S = H @ P_th @ H.T + np.atleast_2d(R)
    # one output: the inverse of the 1 x 1 S is the division 1 / S (LAPACK computes the same)
    K = P_th @ H.T @ (1.0 / S if S.shape == (1, 1) else np.linalg.inv(S))
    # np.clip as minimum(maximum(.)) (the same values, NaN included), without its Python layer
    th = np.minimum(np.maximum(theta + K @ _f64(e), -bound), bound)
    P_new = P_th - K @ H @ P_th + walk
    P_new = 0.5 * (P_new + P_new.T)
    dx = sens @ (th - theta)
    return th, P_new, dx, sens_new


def correct(x, e, d: SmoDesign, dt: float) -> np.ndarray:
    """Injection step x + dt (L e + K sat(e/Phi)) (new array)."""
    if d.L.shape[1] == 1:
        # one output: L e and K sat are one product per row, the same on floats
        e0 = float(e[0])
        s0 = e0 / float(d.phi[0])
        s0 = -1.0 if s0 < -1.0 else (1.0 if s0 > 1.0 else s0)
        return np.array([xi + dt * (li * e0 + ki * s0)
                         for xi, li, ki in zip(np.asarray(x, dtype=float).tolist(), d.L[:, 0].tolist(),
                                               d.K[:, 0].tolist())])
    return np.asarray(x, dtype=float) + dt * injection(e, d)



# ------------------------------------------------------------------ error covariance
#: process noise (state units / sqrt(s)) of the error covariance, steering [v, r, psi, d_r] and
#: diving [w, q, theta, z, d_q]: the model error the observer leaves, as a random walk
#: (steering: a floor; its sway and yaw-rate noise is mostly the state-dependent model-error
#: term, ``model_error_noise``)
#: and roll [phi, p, d] (the floors of the steering yaw channel [psi, r, d_r])
PROCESS_NOISE = {"steering": (0.0005, 2e-4, 1e-4, 0.001), "diving": (0.005, 2e-4, 1e-4, 0.002, 0.001),
                 "roll": (1e-4, 2e-4, 0.001)}
#: initial 1-sigma of the estimate errors (same order)
INITIAL_SIGMA = {"steering": (0.2, 0.05, 0.05, 0.1), "diving": (0.2, 0.05, 0.05, 0.5, 0.1),
                 "roll": (0.05, 0.05, 0.1)}


def _trim(kind: str, table: dict, n: int) -> np.ndarray:
    full = np.asarray(table[kind], dtype=float)
    m = {"steering": 3, "diving": 4}.get(kind, len(full))
    return full if n == len(full) else full[:m]


@lru_cache(maxsize=16)
def _process_q(kind: str, n: int) -> np.ndarray:
    """``PROCESS_NOISE`` squared (n,), shared read-only."""
    return _readonly(_trim(kind, PROCESS_NOISE, n) ** 2)


@lru_cache(maxsize=16)
def _eye(n: int) -> np.ndarray:
    return _readonly(np.eye(n))


_F_CACHE: dict = {}


def _transition(A, dt: float) -> np.ndarray:
    """F = I + A dt, cached for the (cached, read-only) linearisations A and the usual dt."""
    key = (id(A), dt)
    hit = _F_CACHE.get(key)
    if hit is not None and hit[0] is A:
        return hit[1]
    A_arr = np.asarray(A)
    F = np.eye(A_arr.shape[0]) + dt * A_arr
    if not A_arr.flags.writeable:          # only arrays that cannot change under the cache
        if len(_F_CACHE) > 512:
            _F_CACHE.clear()
        _F_CACHE[key] = (A, _readonly(F))
    return F


@_identity_lru(maxsize=256, by_id=(2,))
def _linear_cached(kind: str, u_q: float, p, n: int):
    """(A, C) of the subsystem's linearisation at u_q, augmented with a disturbance state when
    n is one more than the model's states (shared by the gain designs and the covariance)."""
    lin = reduced.steering_linear(p, u_q) if kind == "steering" else reduced.diving_linear(p, u_q)
    C = C_STEERING if kind == "steering" else C_DIVING
    A = lin.A
    if n == A.shape[0] + 1:
        A, C = augment(A, C, 1)
    return _readonly(A), C


def linear_model(kind: str, u: float, p, n: int):
    """(A, C) of the (augmented, if n states) linearisation at the quantised speed (cached)."""
    return _linear_cached(kind, quantise_speed(u), p, int(n))


def initial_covariance(kind: str, n: int) -> np.ndarray:
    """Diagonal initial error covariance (``INITIAL_SIGMA`` squared)."""
    return np.diag(_trim(kind, INITIAL_SIGMA, n) ** 2)


def model_error_noise(bounds, n: int, noise_time_s: float) -> np.ndarray:
    """Process-noise intensity (n,) of the model error, (state units)^2 / s.

    The acceleration error of the model (the +-``model_error_rel`` coefficient error, bounded
    by ``bounds`` = (F_v, F_r), ``steering_error_bounds``) enters the two velocity states as
    white noise of intensity F^2 T, T = ``noise_time_s`` (``SteeringGains.model_noise_time_s``).
    T is small (1 ms by default) because the disturbance state and the switching term absorb
    almost all of the slowly varying error; it is calibrated so that the reported yaw-rate
    variance is within a factor 3 of the empirical one on the +-20 % plants (scenario 2,
    seeds 1..6) and on the nominal straight run (tests/test_observer_covariance_gyro.py).
    With adaptation the rudder and yaw-damping terms of F use the remaining parameter
    uncertainty (``adapted_bounds``) instead of model_error_rel.
    The term vanishes where the model is exact whatever the coefficients (straight and level,
    no fin), so the covariance is not inflated there by errors that cannot occur, and it
    grows in manoeuvres, where the coefficient error acts.
    """
    q = np.zeros(n)
    q[:2] = float(noise_time_s) * np.asarray(bounds, dtype=float) ** 2
    return q


def propagate_covariance(P, A, kind: str, dt: float, model_q=None) -> np.ndarray:
    """Prediction P <- F P F^T + (Q + Q_model) dt, F = I + A dt (discrete linear error dynamics).

    Q = ``PROCESS_NOISE`` squared; ``model_q`` (n,) the state-dependent model-error intensity
    (``model_error_noise``), or None.
    """
    P = np.asarray(P, dtype=float)
    F = _transition(A, dt)
    n = P.shape[0]
    q = _process_q(kind, n)
    if model_q is not None:
        q = q + np.asarray(model_q, dtype=float)
    # I * (q dt) is diag(q dt), zeros (+0.0) included, without np.diag's Python layer
    return F @ P @ F.T + _eye(n) * (q * dt)


def propagate_covariance_bounds(P, A, kind: str, dt: float, bounds, noise_time_s: float) -> np.ndarray:
    """``propagate_covariance(P, A, kind, dt, model_error_noise(bounds, n, noise_time_s))``, the
    same values: the diagonal (Q + Q_model) dt is formed on floats."""
    P = np.asarray(P, dtype=float)
    F = _transition(A, dt)
    n = P.shape[0]
    T = float(noise_time_s)
    q = _process_q(kind, n).tolist()
    b0, b1 = float(bounds[0]), float(bounds[1])
    # model_error_noise: T F^2 on the two velocity states, 0.0 (adds nothing) on the others
    qdt = [(q[0] + T * (b0 * b0)) * dt, (q[1] + T * (b1 * b1)) * dt] + [(qi + 0.0) * dt for qi in q[2:]]
    return F @ P @ F.T + _eye(n) * np.array(qdt)


def correct_covariance(P, d: SmoDesign, C, R, dt: float, used=None) -> np.ndarray:
    """Injection step of the error covariance with the equivalent gain G = L + K N.

    x <- x + dt G (y - C x), y = C x + n, cov(n) = R: the error e <- (I - dt G C) e - dt G n,
    so P <- M P M^T + dt^2 G R G^T with M = I - dt G C (the linear error dynamics, discrete).
    N_j = erf(Phi_j / sqrt(2 S_jj)) / Phi_j is the random-input describing function of
    sat(e/Phi) for a Gaussian innovation of variance S = C P C^T + R (statistical
    linearisation; 1/Phi inside the layer). ``used`` (m,) bool masks unmeasured outputs.
    """
    P = np.asarray(P, dtype=float)
    if type(C) is not np.ndarray or C.ndim != 2:
        C = np.atleast_2d(C)
    if type(R) is not np.ndarray or R.ndim != 2 or R.dtype != np.float64:
        R = np.atleast_2d(np.asarray(R, dtype=float))
    sel = _selection(C)
    if sel is None:
        S = np.diag(C @ P @ C.T + R).tolist()
    else:
        # C selects state sel[j] for output j: (C P C^T)_jj is P[sel_j, sel_j] exactly
        S = [P[k, k] + R[j, j] for j, k in enumerate(sel)]
    N = np.array([math.erf(ph / math.sqrt(2.0 * max(sj, 1e-30))) / ph for ph, sj in zip(d.phi.tolist(), S)])
    G = d.L + d.K * N[None, :]
    if used is not None and not all(used):     # (G * 1.0 is G: only a masked output changes G)
        G = G * np.asarray(used, dtype=float)[None, :]
    M = _eye(P.shape[0]) - dt * G @ C
    return M @ P @ M.T + dt * dt * G @ R @ G.T


_SEL_CACHE: dict = {}


def _selection(C) -> tuple | None:
    """(k_0, k_1, ...) when row j of C is the unit vector e_(k_j) (distinct k_j), else None;
    cached for read-only C (the shared ``C_*_AUG``)."""
    hit = _SEL_CACHE.get(id(C))
    if hit is not None and hit[0] is C:
        return hit[1]
    sel = []
    for row in np.asarray(C, dtype=float):
        nz = np.flatnonzero(row)
        if len(nz) != 1 or row[nz[0]] != 1.0 or not np.all(np.isfinite(row)):
            sel = None
            break
        sel.append(int(nz[0]))
    if sel is not None:
        sel = tuple(sel) if len(set(sel)) == len(sel) else None
    if not C.flags.writeable:
        if len(_SEL_CACHE) > 64:
            _SEL_CACHE.clear()
        _SEL_CACHE[id(C)] = (C, sel)
    return sel
