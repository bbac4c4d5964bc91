"""Figures of a real-time run from arrival times and stamps (pure, numpy only).

Used by ``lauv run`` / ``lauv bench`` (the runner's wall-clock and DDS source-timestamp samples,
:class:`Timing`; the sensor-to-actuator latency is defined in ``lauv_bringup.run``'s module doc)
and by the real-time test tier (its own subscriber's), so both compute the same figures the
same way.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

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


def header_stamp(raw: bytes) -> float:
    """Header stamp of a CDR-serialised message whose first field is std_msgs/Header."""
    sec, nsec = struct.unpack_from("<iI", raw, 4)
    return sec + 1e-9 * nsec


@dataclass
class Timing:
    """Wall-clock observations of the runner (perf_counter seconds)."""

    truth: list = field(default_factory=list)       # (wall, stamp)
    imu: list = field(default_factory=list)         # (wall, stamp)
    nav: list = field(default_factory=list)         # wall
    actuators: tuple = field(default_factory=lambda: ([], [], []))  # wall, per actuator topic
    #: DDS source timestamps (writer's system clock at publish, s) when paced: topic -> list of
    #: (source, stamp) for truth, imu and nav; (source,) for rudder
    src: dict = field(default_factory=lambda: {"truth": [], "imu": [], "nav": [], "rudder": []})
    acks: int = 0
    t_start_wall: float = 0.0   # first truth message
    t_end_wall: float = 0.0     # end reached
    t_start_sim: float = 0.0
    t_end_sim: float = 0.0


def latency_stats(timing: Timing, period_s: float) -> dict:
    """Rudder arrival jitter p99 (ms: 99th percentile of |interval - control period| of the
    runner's arrivals; not the report's ``control_period_jitter_ms_p99``, which is computed
    from the recorded log times), sensor-to-actuator latency p50/p99 (ms) and the
    nav/odometry stream's rate, largest gap (from the first estimate on) and messages per IMU
    message (``core.rtstats.stream_figures``), all from the runner's wall-clock arrivals."""
    out = {"rudder_arrival_jitter_ms_p99": None, "sensor_to_actuator_latency_ms_p50": None,
           "sensor_to_actuator_latency_ms_p99": None, "samples": 0}
    rud = np.asarray(timing.actuators[0], dtype=float)
    if rud.size > 10:
        d = np.diff(rud)
        out["rudder_arrival_jitter_ms_p99"] = float(np.percentile(np.abs(d - period_s), 99) * 1e3)
        out["control_period_ms_mean"] = float(d.mean() * 1e3)
    if len(timing.nav) > 10:
        nf = stream_figures(timing.nav, [w for w, _ in timing.imu] if timing.imu else None)
        out["nav_rate_hz"] = nf["rate_hz"]
        out["nav_largest_gap_ms"] = nf["largest_gap_ms"]
        out["nav_per_imu"] = nf["ratio"]
    if len(timing.src["nav"]) > 10:
        # the stream as the observer published it (DDS source timestamps): no subscriber's delay
        out["nav_largest_gap_ms_published"] = stream_figures([w for w, _ in timing.src["nav"]])["largest_gap_ms"]
    out.update(source_latency(timing.src))
    return out


def _pct(a, q: float) -> float:
    return float(np.percentile(a, q) * 1e3)


def source_latency(src: dict) -> dict:
    """Sensor-to-actuator latency (ms, p50/p90/p99/max) and its three hops (p50/p99) from DDS
    source timestamps (module doc): truth k -> imu stamped t_k (sensors), imu -> nav stamped
    t_k (observer), nav -> the first rudder command published after it (heading controller).
    Periods whose imu or estimate never arrived are left out (the rates say so)."""
    out = {"sensor_to_actuator_latency_ms_p50": None, "sensor_to_actuator_latency_ms_p99": None,
           "samples": 0}
    if min(len(src["truth"]), len(src["imu"]), len(src["nav"]), len(src["rudder"])) <= 10:
        return out
    by = {}
    for name in ("truth", "imu", "nav"):
        a = np.asarray(src[name], dtype=float)
        by[name] = {round(st * 1e6): w for w, st in a}     # stamp (us) -> source time
    rud = np.sort(np.asarray(src["rudder"], dtype=float))
    keys = sorted(set(by["truth"]) & set(by["imu"]) & set(by["nav"]))
    if not keys:
        return out
    tr = np.array([by["truth"][k] for k in keys])
    im = np.array([by["imu"][k] for k in keys])
    nv = np.array([by["nav"][k] for k in keys])
    i = np.searchsorted(rud, nv, side="left")
    ok = i < rud.size
    lat = rud[i[ok]] - tr[ok]
    if not lat.size:
        return out
    out.update({
        "sensor_to_actuator_latency_ms_p50": _pct(lat, 50),
        "sensor_to_actuator_latency_ms_p90": _pct(lat, 90),
        "sensor_to_actuator_latency_ms_p99": _pct(lat, 99),
        "sensor_to_actuator_latency_ms_max": float(lat.max() * 1e3),
        "samples": int(lat.size),
        "hop_truth_to_imu_ms_p50": _pct(im - tr, 50), "hop_truth_to_imu_ms_p99": _pct(im - tr, 99),
        "hop_imu_to_nav_ms_p50": _pct(nv - im, 50), "hop_imu_to_nav_ms_p99": _pct(nv - im, 99),
        "hop_nav_to_rudder_ms_p50": _pct(rud[i[ok]] - nv[ok], 50),
        "hop_nav_to_rudder_ms_p99": _pct(rud[i[ok]] - nv[ok], 99),
    })
    # where the tail is: p99 and max per 10 s of the run (start-up shows in the first window)
    t_rel = tr[ok] - tr[0]
    win = np.floor(t_rel / 10.0).astype(int)
    out["sensor_to_actuator_latency_ms_p99_max_per_10s"] = [
        [round(_pct(lat[win == w], 99), 2), round(float(lat[win == w].max() * 1e3), 2)]
        for w in range(int(win.max()) + 1) if np.any(win == w)]
    return out


def lockstep_breakdown(timing: Timing) -> dict:
    """Where a lockstep period's wall time goes (medians, ms): truth k -> all three commands k
    (sensors, observer, controllers), then commands -> truth k+1 (ack, simulator step)."""
    tr = np.asarray([w for w, _ in timing.truth], dtype=float)
    acts = [np.asarray(a, dtype=float) for a in timing.actuators]
    if tr.size < 10 or min(a.size for a in acts) < 10:
        return {}
    complete = np.max([a[np.minimum(np.searchsorted(a, tr), a.size - 1)] for a in acts], axis=0)
    ok = complete[:-1] >= tr[:-1]
    ok &= complete[:-1] <= tr[1:]
    chain = (complete[:-1] - tr[:-1])[ok]
    step = (tr[1:] - complete[:-1])[ok]
    if chain.size == 0:
        return {}
    return {"period_wall_ms_p50": float(np.median(np.diff(tr)) * 1e3),
            "truth_to_commands_ms_p50": float(np.median(chain) * 1e3),
            "commands_to_next_truth_ms_p50": float(np.median(step) * 1e3)}
