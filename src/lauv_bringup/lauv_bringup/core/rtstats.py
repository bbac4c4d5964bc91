"""Figures of a real-time run from arrival times and stamps (pure, numpy only).

Used by ``lauv run --realtime`` / ``lauv bench`` (the runner's wall-clock samples) and by the
real-time test tier (its own subscriber's), so both compute the same figures the same way.
"""
from __future__ import annotations

import numpy as np

from lauv_msgs_py.core.gnc import wrap_angle


def stream_figures(arrivals_s, reference_arrivals_s=None) -> dict:
    """Rate and gaps of one message stream from its arrival times (s, one clock).

    Returns ``count``, ``rate_hz`` (messages - 1 over the span from the first to the last),
    ``largest_gap_ms`` (largest interval between consecutive arrivals, from the first message
    on), ``largest_gap_at_s`` (where it starts, s after the first message) and, with a reference stream (e.g. the IMU the estimates answer), ``ratio``: messages
    per reference message arriving in the same span."""
    a = np.sort(np.asarray(arrivals_s, dtype=float))
    out = {"count": int(a.size), "rate_hz": None, "largest_gap_ms": None, "largest_gap_at_s": None,
           "ratio": None}
    if a.size >= 2:
        span = float(a[-1] - a[0])
        out["rate_hz"] = (a.size - 1) / span if span > 0 else None
        d = np.diff(a)
        i = int(np.argmax(d))
        out["largest_gap_ms"] = float(d[i] * 1e3)
        out["largest_gap_at_s"] = float(a[i] - a[0])
        if reference_arrivals_s is not None:
            r = np.asarray(reference_arrivals_s, dtype=float)
            n_ref = int(np.count_nonzero((r >= a[0]) & (r <= a[-1])))
            out["ratio"] = (a.size / n_ref) if n_ref else None
    return out


def angle_rms_deg(est_rad, true_rad) -> float:
    """RMS of the wrapped angle difference est - true, deg."""
    d = np.atleast_1d(wrap_angle(np.asarray(est_rad, dtype=float) - np.asarray(true_rad, dtype=float)))
    return float(np.degrees(np.sqrt(np.mean(d * d)))) if d.size else float("nan")
