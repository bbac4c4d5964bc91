"""Tracking and actuator metrics of the report (docs/design.md, "Report JSON"), defined once here.

Inputs are plain 1-D arrays of equal length: sample times ``t`` (s, non-decreasing), the
reference ``r(t)`` (piecewise constant: a setpoint schedule held between steps) and the
measured output ``y(t)`` (in the report: the TRUE state). Units are those of the arrays
(rad, m); the report converts to degrees. ``angle=True`` makes every difference the smallest
signed angle (``wrap_angle``), for heading: a 170 -> -170 deg step is a +20 deg step.

Definitions (error e = r - y, docs/design.md: setpoint minus true state):
- a *step* is a sample k > 0 where r changes: r[k] != r[k-1] (for angles: |wrap(r[k]-r[k-1])| > 1e-9);
  its size is Delta = r[k] - r[k-1] (wrapped for angles); it lasts until the next step or the
  end of the record. A *hold* is any constant-reference segment (the first one included).
- ``rms_error``: sqrt(mean(e^2)) over all samples (samples taken as equally spaced).
- ``max_abs_error``: max |e|.
- ``overshoot`` (absolute, e.g. ``overshoot_m``): per step max(0, max over the step of
  sign(Delta) (y - r[k])); the worst step. ``overshoot_pct``: the same divided by |Delta|, in %,
  worst step.
- ``settling_time_s``: per step, time from the step sample to the first sample after which
  |e| <= band * |Delta| (band = 2 %) holds until the next step (or the end of the record),
  provided at least ``min_dwell_s`` (default 2 s) of the step's samples follow that sample;
  ``math.inf`` (not settled) if the last sample of the step is outside the band, or if the
  response entered the band for good less than ``min_dwell_s`` before the step's last sample
  (too little data to say it stays); the worst step.
- ``steady_state_error``: per hold, mean |e| over the last ``window_s`` seconds of the hold
  (default 5 s; at most the last half of a shorter hold); the worst hold (optionally holds
  from the first step on only). ``steady_state_errors`` gives the per-hold list,
  ``steady_state_stats`` its worst and mean.
- tracking error against the reference trajectory x_d (the controller's filtered reference):
  ``rms_error`` / ``max_abs_error`` with r = x_d.
- ``disturbance_response`` (a step disturbance switched on at t_on): deviation
  d = e - e0 with e0 the mean error over the ``window_s`` before t_on (0 if none);
  ``peak`` = max |d| from t_on on, ``peak_time_s`` its time after t_on, ``recovery_time_s`` =
  time from t_on to the first sample after which |d| <= tol holds to the end (with
  ``min_dwell_s`` of data after it), ``math.inf`` if never.
- ``nees_fraction``: normalised estimation error squared eps_k = e_k^T P_k^-1 e_k (k-dof
  error e, covariance P) per sample; the fraction of samples with eps inside the two-sided
  ``p`` (95 %) chi-square interval [chi2_k((1-p)/2), chi2_k((1+p)/2)] (Bar-Shalom, Li &
  Kirubarajan 2001, sec. 5.4). A consistent filter gives a fraction near p. Samples whose P is
  not positive definite are excluded (counted in ``n_excluded``).
- ``total_variation_rate``: sum |diff(cmd)| / (t[-1] - t[0]) (rad/s for a fin command).
- ``saturation_pct``: 100 * share of samples with |cmd| >= limit - tol (tol default 1e-3 * limit).
Functions over steps return ``None`` when the record contains no step.
"""
from __future__ import annotations

import math

import numpy as np

from lauv_msgs_py.core.errors import LauvValueError
from lauv_msgs_py.core.gnc import wrap_angle

SETTLING_BAND = 0.02
SETTLE_MIN_DWELL_S = 2.0
NEES_PROBABILITY = 0.95
STEADY_WINDOW_S = 5.0
_ANGLE_TOL = 1e-9


def _check(t, *arrays):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise LauvValueError(f"metrics: t must be 1-D with >= 2 samples, got shape {t.shape}")
    out = [t]
    for a in arrays:
        a = np.asarray(a, dtype=float)
        if a.shape != t.shape:
            raise LauvValueError(f"metrics: array of shape {a.shape} does not match t {t.shape}")
        out.append(a)
    for a in out:
        if not np.all(np.isfinite(a)):
            raise LauvValueError("metrics: non-finite sample")
    if np.any(np.diff(t) < 0):
        raise LauvValueError("metrics: t must be non-decreasing")
    return out


def _diff(a, b, angle: bool):
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return wrap_angle(d) if angle else d


def error(r, y, angle: bool = False) -> np.ndarray:
    """Tracking error e = r - y (wrapped to [-pi, pi) if ``angle``)."""
    return _diff(r, y, angle)


def find_steps(r, angle: bool = False):
    """Steps of a piecewise-constant reference: list of (index k, size Delta, end index)."""
    r = np.asarray(r, dtype=float)
    d = _diff(r[1:], r[:-1], angle)
    idx = np.flatnonzero(np.abs(d) > (_ANGLE_TOL if angle else 0.0)) + 1
    ends = list(idx[1:]) + [r.size]
    return [(int(k), float(d[k - 1]), int(e)) for k, e in zip(idx, ends)]


def holds(r, angle: bool = False):
    """Constant-reference segments as (start, end) index pairs, the first one included."""
    starts = [0] + [k for k, _, _ in find_steps(r, angle)]
    ends = starts[1:] + [len(r)]
    return list(zip(starts, ends))


def rms_error(t, r, y, angle: bool = False) -> float:
    """Root-mean-square of e = r - y over all samples."""
    t, r, y = _check(t, r, y)
    return float(np.sqrt(np.mean(error(r, y, angle) ** 2)))


def max_abs_error(t, r, y, angle: bool = False) -> float:
    """Maximum |r - y|."""
    t, r, y = _check(t, r, y)
    return float(np.max(np.abs(error(r, y, angle))))


def _overshoots(r, y, angle):
    out = []
    for k, delta, end in find_steps(r, angle):
        past = np.sign(delta) * _diff(y[k:end], r[k], angle)
        out.append((max(0.0, float(np.max(past))), abs(delta)))
    return out


def overshoot(t, r, y, angle: bool = False):
    """Worst absolute overshoot beyond the new setpoint over all steps (units of y); None if no step."""
    t, r, y = _check(t, r, y)
    os_ = _overshoots(r, y, angle)
    return max(o for o, _ in os_) if os_ else None


def overshoot_pct(t, r, y, angle: bool = False):
    """Worst overshoot relative to the step size, in percent; None if no step."""
    t, r, y = _check(t, r, y)
    os_ = _overshoots(r, y, angle)
    return max(100.0 * o / s for o, s in os_) if os_ else None


def settling_times(t, r, y, angle: bool = False, band: float = SETTLING_BAND,
                   min_dwell_s: float = SETTLE_MIN_DWELL_S) -> list:
    """Per-step settling time (s) into a band of ``band * |Delta|``; math.inf if not settled
    (outside at the step's end, or in the band for good for less than ``min_dwell_s``)."""
    t, r, y = _check(t, r, y)
    out = []
    for k, delta, end in find_steps(r, angle):
        out.append(_settle(t[k:end], np.abs(_diff(r[k:end], y[k:end], angle)),
                           band * abs(delta), min_dwell_s))
    return out


def _settle(t, dev, tol: float, min_dwell_s: float) -> float:
    """Time from t[0] to the first sample after which dev <= tol to the end, with at least
    ``min_dwell_s`` of data after it; math.inf otherwise."""
    outside = np.flatnonzero(dev > tol)
    if outside.size and outside[-1] == dev.size - 1:
        return math.inf
    i = 0 if outside.size == 0 else int(outside[-1]) + 1
    if t[-1] - t[i] < min_dwell_s - 1e-9:
        return math.inf
    return float(t[i] - t[0])


def settling_time_s(t, r, y, angle: bool = False, band: float = SETTLING_BAND,
                    min_dwell_s: float = SETTLE_MIN_DWELL_S):
    """Worst-step settling time (s), math.inf if a step never settles, None if no step."""
    ts = settling_times(t, r, y, angle, band, min_dwell_s)
    return max(ts) if ts else None


def steady_state_errors(t, r, y, angle: bool = False, window_s: float = STEADY_WINDOW_S,
                        from_first_step: bool = False) -> list:
    """Per hold: mean |e| over its last ``window_s`` seconds (at most its last half).

    ``from_first_step`` skips the hold before the first step (a start-up transient, or a
    vehicle floating at the surface under a 0 m depth setpoint it cannot reach).
    """
    t, r, y = _check(t, r, y)
    out = []
    hs = holds(r, angle)
    if from_first_step and len(hs) > 1:
        hs = hs[1:]
    for a, b in hs:
        if b - a < 1:
            continue
        dur = t[b - 1] - t[a]
        t0 = t[b - 1] - min(window_s, 0.5 * dur)
        sel = slice(a, b)
        mask = t[sel] >= t0
        e = np.abs(error(r[sel][mask], y[sel][mask], angle))
        out.append(float(np.mean(e)))
    return out


def steady_state_error(t, r, y, angle: bool = False, window_s: float = STEADY_WINDOW_S,
                       from_first_step: bool = False) -> float:
    """Worst hold's mean |e| over its last ``window_s`` seconds (see steady_state_errors)."""
    return max([0.0] + steady_state_errors(t, r, y, angle, window_s, from_first_step))


def steady_state_stats(t, r, y, angle: bool = False, window_s: float = STEADY_WINDOW_S,
                       from_first_step: bool = True) -> dict | None:
    """{"worst", "mean"} of the per-hold steady-state errors (by default the holds after the
    first step only); None if the record has no step (from_first_step) or no hold."""
    t, r, y = _check(t, r, y)
    if from_first_step and not find_steps(r, angle):
        return None
    errs = steady_state_errors(t, r, y, angle, window_s, from_first_step)
    if not errs:
        return None
    return {"worst": max(errs), "mean": float(np.mean(errs))}


def disturbance_response(t, e, t_on: float, tol: float, window_s: float = STEADY_WINDOW_S,
                         min_dwell_s: float = SETTLE_MIN_DWELL_S, angle: bool = False) -> dict | None:
    """Response of a tracking error ``e`` (r - y or x_d - y) to a step disturbance at ``t_on``.

    Returns {"peak", "peak_time_s", "recovery_time_s", "baseline"} (units of e, s; recovery
    math.inf if it never recovers to within ``tol`` of the baseline), None if no sample is at
    or after t_on.
    """
    t, e = _check(t, e)
    if angle:
        e = wrap_angle(e)
    if not math.isfinite(t_on) or not math.isfinite(tol) or tol <= 0:
        raise LauvValueError(f"metrics: need finite t_on and tol > 0, got {t_on}, {tol}")
    post = t >= t_on
    if not np.any(post):
        return None
    pre = (t < t_on) & (t >= t_on - window_s)
    e0 = float(np.mean(e[pre])) if np.any(pre) else 0.0
    tp, dev = t[post], np.abs(e[post] - e0)
    ip = int(np.argmax(dev))
    rec = _settle(np.concatenate([[t_on], tp]), np.concatenate([[0.0], dev]), tol, min_dwell_s)
    return {"peak": float(dev[ip]), "peak_time_s": float(tp[ip] - t_on),
            "recovery_time_s": rec, "baseline": e0}


def nees(err, cov) -> np.ndarray:
    """eps_k = e_k^T P_k^-1 e_k for errors (N, k) and covariances (N, k, k); NaN where P_k is
    not positive definite (or not finite)."""
    err = np.asarray(err, dtype=float)
    cov = np.asarray(cov, dtype=float)
    if err.ndim != 2 or cov.shape != err.shape + (err.shape[1],):
        raise LauvValueError(f"metrics: nees needs (N, k) errors and (N, k, k) covariances, got "
                             f"{err.shape} and {cov.shape}")
    out = np.full(err.shape[0], np.nan)
    for i in range(err.shape[0]):
        P, e = cov[i], err[i]
        if not (np.all(np.isfinite(P)) and np.all(np.isfinite(e))):
            continue
        try:
            L = np.linalg.cholesky(0.5 * (P + P.T))
        except np.linalg.LinAlgError:
            continue
        z = np.linalg.solve(L, e)
        out[i] = float(z @ z)
    return out


def nees_fraction(err, cov, p: float = NEES_PROBABILITY) -> dict | None:
    """{"fraction_in_bounds", "mean_nees", "lower", "upper", "dof", "n", "n_excluded"} of the
    NEES of (N, k) errors against (N, k, k) covariances; None if no sample has a positive
    definite covariance."""
    from scipy.stats import chi2

    eps = nees(err, cov)
    ok = np.isfinite(eps)
    if not np.any(ok):
        return None
    k = int(np.asarray(err).shape[1])
    lo, hi = float(chi2.ppf(0.5 * (1.0 - p), k)), float(chi2.ppf(0.5 * (1.0 + p), k))
    v = eps[ok]
    return {"fraction_in_bounds": float(np.mean((v >= lo) & (v <= hi))), "mean_nees": float(np.mean(v)),
            "lower": lo, "upper": hi, "dof": k, "n": int(v.size), "n_excluded": int(np.count_nonzero(~ok))}


def total_variation_rate(t, cmd) -> float:
    """Total variation of a command per unit time, sum |diff(cmd)| / duration (rad/s for fins)."""
    t, cmd = _check(t, cmd)
    dur = t[-1] - t[0]
    if dur <= 0:
        raise LauvValueError("metrics: zero duration")
    return float(np.sum(np.abs(np.diff(cmd))) / dur)


def saturation_pct(cmd, limit: float, tol: float | None = None) -> float:
    """Percent of samples with |cmd| >= limit - tol (tol default 1e-3 * limit)."""
    cmd = np.asarray(cmd, dtype=float)
    if cmd.size == 0 or not np.all(np.isfinite(cmd)):
        raise LauvValueError("metrics: empty or non-finite command")
    if not limit > 0:
        raise LauvValueError(f"metrics: limit must be > 0, got {limit}")
    tol = 1e-3 * limit if tol is None else tol
    return float(100.0 * np.mean(np.abs(cmd) >= limit - tol))


def tracking_metrics(t, r, y, angle: bool = False) -> dict:
    """All tracking metrics at once (units of y, percent, s); keys as docs/design.md less the unit."""
    return {"rms_error": rms_error(t, r, y, angle),
            "max_abs_error": max_abs_error(t, r, y, angle),
            "overshoot": overshoot(t, r, y, angle),
            "overshoot_pct": overshoot_pct(t, r, y, angle),
            "settling_time_s": settling_time_s(t, r, y, angle),
            "steady_state_error": steady_state_error(t, r, y, angle)}


def actuator_metrics(t, cmd, limit: float) -> dict:
    """Fin command total variation rate (rad/s) and saturation share (%)."""
    return {"tv_rad_s": total_variation_rate(t, cmd), "saturation_pct": saturation_pct(cmd, limit)}
