"""``lauv report RUN.mcap [--json] [--plots DIR]``: the docs/design.md metrics from a recording alone.

No ROS graph is needed: messages are decoded with ``rclpy.serialization`` and converted back to
NED/FRD with ``lauv_msgs_py.converters.eta_nu_from_odometry``; every metric is a function of
``lauv_control.core.metrics``.

Time base: truth and nav odometry by header stamp; setpoints and actuator commands by log time
(receive time on the recorder's clock, simulated time in simulation). The reference of an axis
is the last setpoint received at or before each truth sample (held between setpoints), from
the axis' first setpoint on. Pitch is exercised from a pitch setpoint until the next depth
setpoint, depth from a depth setpoint until the next pitch setpoint (the first such window is
evaluated). Errors are setpoint minus TRUE state; the observer block is nav minus truth
(position error = 3-D Euclidean norm). ``settling_time_s`` of a step that never settles is
reported as null (JSON has no infinity). Controller internals (``control/<axis>/state``, layout ``lauv_control.core.internals``) give the
reference trajectory x_d the laws track: ``tracking_*`` metrics are y (TRUE) against x_d, both
at the internals' estimate stamps (truth interpolated there), within the axis window; depth
has no reference filter, its x_d is the depth setpoint. Without internals they are null.
Step disturbance (the simulator's ``disturbance_kind`` ``step`` in the ``lauv_parameters``
record): ``disturbance_*`` of each exercised axis from the tracking error (x_d - y, or the
setpoint error without internals), recovery band ``DISTURBANCE_TOL``. Observer NEES: the
fraction of samples inside the two-sided 95 % chi-square bounds (3 dof) for attitude
(roll, pitch, yaw errors) and position, against the nav/odometry pose covariance. See
docs/metrics.md. ``diagnostics``: each node's worst recorded ``/diagnostics`` level,
``diagnostics_worst``: the first status at that level (docs/diagnostics.md). Timing: ``real_time_factor`` (simulated / wall time
between the first and last message) and ``messages_dropped`` come from the recorder's
``lauv_recorder`` record (null if absent); ``control_period_jitter_ms_p99`` is the 99th
percentile of |interval - median interval| of the actuator log times, ms. ``seed`` and
``software_version`` are the ``lauv_run`` record's (null if absent). ``lauv run`` writes this
same dict as ``report.json``; its runner's own wall-clock figures are in ``timing.json`` under
other names (``runner_real_time_factor``, ``rudder_arrival_jitter_ms_p99``).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from lauv_msgs_py import bag as bagmod
from lauv_msgs_py.core import topics

from .rundata import DEFAULT_FIN_LIMIT_RAD, RunData, Series, _empty, held_reference
#: recovery band of the disturbance response, per axis (rad, rad, m): |deviation| <= tol
DISTURBANCE_TOL = {"heading": math.radians(0.25), "pitch": math.radians(0.25), "depth": 0.05}
#: an axis whose reference changes more often than this is a continuous reference (a sine):
#: its step metrics (overshoot, settling time) are null
MAX_STEPS = 50


class ReportError(bagmod.BagError):
    """The recording cannot give a report (one-line message)."""


# ------------------------------------------------------------------------- extraction
def _float_series(reader: bagmod.BagReader, rel: str) -> Series:
    topic = reader.find_topic(rel)
    if topic is None:
        return _empty()
    rows = [(m.log_time_ns / 1e9, float(msg.data)) for m, msg in reader.decoded(topic)]
    rows = [r for r in rows if math.isfinite(r[1])]
    if not rows:
        return _empty()
    a = np.asarray(rows, dtype=float)
    return Series(a[:, 0], a[:, 1])


def _odometry(reader: bagmod.BagReader, rel: str, with_cov: bool = False):
    """(eta Series, nu Series) in NED/FRD by header stamp; ``with_cov`` adds the (N, 6, 6) NED
    pose covariances."""
    from lauv_msgs_py.converters import eta_nu_from_odometry, stamp_to_ns

    topic = reader.find_topic(rel)
    none = (_empty(6), _empty(6)) + ((np.zeros((0, 6, 6)),) if with_cov else ())
    if topic is None:
        return none
    ts, etas, nus, covs = [], [], [], []
    for _, msg in reader.decoded(topic):
        try:
            eta, nu, pcov, _ = eta_nu_from_odometry(msg)
        except ValueError:
            continue  # a non-finite message is skipped (it never reached a consumer either)
        ts.append(stamp_to_ns(msg.header.stamp) / 1e9)
        etas.append(eta)
        nus.append(nu)
        covs.append(pcov)
    if not ts:
        return none
    t = np.asarray(ts)
    order = np.argsort(t, kind="stable")
    t = t[order]
    out = (Series(t, np.asarray(etas)[order]), Series(t, np.asarray(nus)[order]))
    return out + ((np.asarray(covs)[order],) if with_cov else ())


def _internals(reader: bagmod.BagReader, rel: str) -> dict:
    """{field: array} of a control/<axis>/state topic, sorted by ``stamp_s`` ({} if absent)."""
    from lauv_control.core.internals import unpack
    from lauv_msgs_py.core.errors import LauvValueError

    topic = reader.find_topic(rel)
    if topic is None:
        return {}
    rows = []
    for _, msg in reader.decoded(topic):
        if not msg.layout.dim:
            continue
        try:
            rows.append(unpack(msg.layout.dim[0].label, list(msg.data)))
        except LauvValueError:
            continue
    rows = [r for r in rows if math.isfinite(r.get("stamp_s", math.nan))]
    if not rows:
        return {}
    names = list(rows[0])
    cols = {n: np.asarray([r.get(n, math.nan) for r in rows], dtype=float) for n in names}
    order = np.argsort(cols["stamp_s"], kind="stable")
    return {n: v[order] for n, v in cols.items()}


def _diagnostics(reader: bagmod.BagReader) -> list:
    """(header stamp s, status name, level, message) of every recorded /diagnostics status."""
    topic = reader.find_topic(topics.DIAGNOSTICS)
    if topic is None:
        return []
    out = []
    for _, msg in reader.decoded(topic):
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        for st in msg.status:
            level = st.level[0] if isinstance(st.level, (bytes, bytearray)) else int(st.level)
            out.append((t, st.name, int(level), st.message))
    return out


def _simulator_parameters(reader: bagmod.BagReader) -> dict:
    """The lauv_simulator parameters of the run's ``lauv_parameters`` record ({} if absent)."""
    rec = reader.metadata.get(bagmod.PARAMETERS_RECORD, {})
    raw = rec.get("lauv_simulator")
    if raw is None:
        return {}
    if isinstance(raw, dict):
        return raw
    try:
        val = json.loads(raw)
    except (TypeError, ValueError):
        return {}
    return val if isinstance(val, dict) else {}


def fin_limit_from_config() -> float:
    """Fin limit (rad) of config/lauv.yaml (the default if absent)."""
    return _fin_limit_of("")


def _fin_limit(reader: bagmod.BagReader) -> float:
    return _fin_limit_of(reader.metadata.get(bagmod.VEHICLE_RECORD, {}).get("yaml", ""))


def _fin_limit_of(text: str) -> float:
    import yaml

    if not text:
        try:
            from lauv_msgs_py.core.paths import config_dir

            text = (config_dir() / "lauv.yaml").read_text()
        except (FileNotFoundError, OSError):
            text = ""
    try:
        data = yaml.safe_load(text) or {}
        return math.radians(float(data["vehicle"]["fin_max_deg"]))
    except (KeyError, TypeError, ValueError, yaml.YAMLError):
        return DEFAULT_FIN_LIMIT_RAD


def load_run(path: str | Path, partial: bool = False) -> RunData:
    """Read a recording into :class:`RunData`; raises ReportError (one line) on bad input."""
    try:
        reader = bagmod.BagReader(path)
    except bagmod.BagError as exc:
        raise ReportError(str(exc)) from None
    if reader.truncated and not partial:
        raise ReportError(f"{path} is truncated ({reader.count()} messages recoverable; the "
                          "recorder did not stop cleanly): use --partial to report on them")
    if reader.profile and reader.profile != bagmod.PROFILE:
        raise ReportError(f"{path} is MCAP with profile '{reader.profile}', not ros2")
    truth = reader.find_topic(topics.TRUTH_ODOMETRY)
    if truth is None or reader.count(truth) < 2:
        raise ReportError(f"{path} has no truth/odometry (needed for every metric)")
    data = RunData(info=reader.run_info(), recorder=reader.recorder_info(),
                   messages_recorded=reader.count(), complete=reader.complete)
    data.truth_eta, data.truth_nu = _odometry(reader, topics.TRUTH_ODOMETRY)
    data.nav_eta, data.nav_nu, data.nav_pose_cov = _odometry(reader, topics.NAV_ODOMETRY, with_cov=True)
    for name, rel in (("heading", topics.CONTROL_HEADING_STATE), ("pitch", topics.CONTROL_PITCH_STATE),
                      ("speed", topics.CONTROL_SPEED_STATE)):
        data.internals[name] = _internals(reader, rel)
    data.simulator = _simulator_parameters(reader)
    for name, rel in (("heading", topics.SETPOINT_HEADING), ("depth", topics.SETPOINT_DEPTH),
                      ("pitch", topics.SETPOINT_PITCH), ("speed", topics.SETPOINT_SPEED)):
        data.setpoints[name] = _float_series(reader, rel)
    for name, rel in (("rudder", topics.ACTUATOR_RUDDER), ("elevator", topics.ACTUATOR_ELEVATOR),
                      ("propeller", topics.ACTUATOR_PROPELLER)):
        data.actuators[name] = _float_series(reader, rel)
    data.diagnostics = _diagnostics(reader)
    data.t0 = float(data.truth_eta.t[0]) if not data.truth_eta.empty else 0.0
    data.fin_limit_rad = _fin_limit(reader)
    return data


# ---------------------------------------------------------------------------- metrics
def _window(own: Series, other: Series | None, t_end: float) -> tuple[float, float] | None:
    """[first own setpoint, first other-mode setpoint after it) or None if not exercised."""
    if own.empty:
        return None
    a = float(own.t[0])
    b = t_end
    if other is not None and not other.empty:
        later = other.t[other.t > a]
        if later.size:
            b = float(later[0])
    return a, b


def _none_if_inf(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _reference_trajectory(data: RunData, name: str):
    """(stamps, x_d) of an axis from the controller internals, or None: heading x_d; pitch x_d
    in direct pitch mode; depth the depth setpoint in depth mode (no reference filter);
    ``pitch_in_depth`` the pitch law's x_d in depth mode (the inner loop of the depth axis)."""
    from lauv_control.core.internals import PITCH_MODES

    src = data.internals.get("heading" if name == "heading" else "pitch") or {}
    if "stamp_s" not in src or "x_d" not in src:
        return None
    t = src["stamp_s"]
    if name == "heading":
        sel = src.get("mode", np.ones_like(t)) > 0
        v = src["x_d"]
    elif name in ("pitch", "pitch_in_depth"):
        mode = "pitch" if name == "pitch" else "depth"
        sel = src.get("mode", np.zeros_like(t)) == PITCH_MODES[mode]
        v = src["x_d"]
    else:
        sel = src.get("mode", np.zeros_like(t)) == PITCH_MODES["depth"]
        v = src.get("depth_setpoint", np.full(t.shape, np.nan))
    sel &= np.isfinite(v)
    if np.count_nonzero(sel) < 2:
        return None
    return t[sel], v[sel]


def _truth_at(data: RunData, col: int, t: np.ndarray, angle: bool) -> np.ndarray:
    v = data.truth_eta.v[:, col]
    if angle:
        v = np.unwrap(v)
    return np.interp(t, data.truth_eta.t, v)


def _axis(data: RunData, name: str, window, y_col: int, angle: bool, scale: float,
          fin: str | None) -> dict | None:
    from lauv_control.core import metrics as M

    if window is None:
        return None
    t_all = data.truth_eta.t
    a, b = window
    sel = (t_all >= a) & ((t_all <= b) if b >= t_all[-1] else (t_all < b))
    t = t_all[sel]
    if t.size < 2:
        return None
    y = data.truth_eta.v[sel, y_col]
    r = held_reference(data.setpoints[name], t)
    ok = np.isfinite(r)
    t, y, r = t[ok], y[ok], r[ok]
    if t.size < 2:
        return None
    steps_ok = len(M.find_steps(r, angle)) <= MAX_STEPS
    os_abs = M.overshoot(t, r, y, angle) if steps_ok else None
    sss = M.steady_state_stats(t, r, y, angle, from_first_step=True)
    out = {
        "rms_error": M.rms_error(t, r, y, angle) * scale,
        "max_abs_error": M.max_abs_error(t, r, y, angle) * scale,
        "overshoot_pct": M.overshoot_pct(t, r, y, angle) if steps_ok else None,
        "overshoot": None if os_abs is None else os_abs * scale,
        "settling_time_s": _none_if_inf(M.settling_time_s(t, r, y, angle)) if steps_ok else None,
        "steady_state_error": M.steady_state_error(t, r, y, angle) * scale,
        "sse_worst": None if sss is None else sss["worst"] * scale,
        "sse_mean": None if sss is None else sss["mean"] * scale,
        "tracking_rms": None, "tracking_max": None,
        "dist_peak": None, "dist_peak_time": None, "dist_recovery": None,
    }
    # tracking against the reference trajectory x_d of the controller internals
    err_t, err = t, M.error(r, y, angle)
    traj = _reference_trajectory(data, name)
    if traj is not None:
        ti, xd = traj
        m = (ti >= t[0]) & (ti <= t[-1])
        if np.count_nonzero(m) >= 2:
            ti, xd = ti[m], xd[m]
            yi = _truth_at(data, y_col, ti, angle)
            out["tracking_rms"] = M.rms_error(ti, xd, yi, angle) * scale
            out["tracking_max"] = M.max_abs_error(ti, xd, yi, angle) * scale
            err_t, err = ti, M.error(xd, yi, angle)
    if name == "depth":
        out.update(_inner_pitch_tracking(data, t[0], t[-1]))
    # step disturbance
    if str(data.simulator.get("disturbance_kind", "none")) == "step":
        t_on = float(data.simulator.get("disturbance_start_s", 0.0))
        resp = M.disturbance_response(err_t, err, t_on, DISTURBANCE_TOL[name], angle=angle)
        if resp is not None:
            out["dist_peak"] = resp["peak"] * scale
            out["dist_peak_time"] = resp["peak_time_s"]
            out["dist_recovery"] = _none_if_inf(resp["recovery_time_s"])
    if fin is not None:
        a = data.actuators.get(fin, _empty())
        m = (a.t >= t[0]) & (a.t <= t[-1]) if not a.empty else np.zeros(0, bool)
        if a.empty or np.count_nonzero(m) < 2:
            out["tv"], out["sat"] = None, None
        else:
            out["tv"] = M.total_variation_rate(a.t[m], a.v[m])
            out["sat"] = M.saturation_pct(a.v[m], data.fin_limit_rad)
    return out


def _inner_pitch_tracking(data: RunData, t0: float, t1: float) -> dict:
    """Depth axis: the pitch law's tracking of its own x_d (theta_ref of the depth loop through
    the pitch reference filter) in depth mode within [t0, t1], deg; None without internals.
    The depth loop (shared by every law) sets the depth response; this is what the law does."""
    from lauv_control.core import metrics as M

    out = {"inner_rms": None, "inner_max": None}
    traj = _reference_trajectory(data, "pitch_in_depth")
    if traj is None:
        return out
    ti, xd = traj
    m = (ti >= t0) & (ti <= t1)
    if np.count_nonzero(m) < 2:
        return out
    ti, xd = ti[m], xd[m]
    yi = _truth_at(data, 4, ti, False)
    deg = math.degrees(1.0)
    return {"inner_rms": M.rms_error(ti, xd, yi) * deg, "inner_max": M.max_abs_error(ti, xd, yi) * deg}


def _extra(block: dict, unit: str) -> dict:
    """The tracking, steady-state and disturbance keys of an axis block (docs/metrics.md)."""
    return {f"tracking_rms_error_{unit}": block["tracking_rms"],
            f"tracking_max_abs_error_{unit}": block["tracking_max"],
            f"steady_state_error_after_first_step_worst_{unit}": block["sse_worst"],
            f"steady_state_error_after_first_step_mean_{unit}": block["sse_mean"],
            f"disturbance_peak_{unit}": block["dist_peak"],
            "disturbance_peak_time_s": block["dist_peak_time"],
            "disturbance_recovery_time_s": block["dist_recovery"]}


def _nees(data: RunData, t: np.ndarray, m: np.ndarray) -> dict:
    """Attitude and position NEES fractions of the nav samples ``m`` (truth interpolated at t)."""
    from lauv_control.core import metrics as M

    out = {"nees_attitude_fraction_in_95": None, "nees_attitude_mean": None,
           "nees_position_fraction_in_95": None, "nees_position_mean": None}
    cov = data.nav_pose_cov
    if cov.shape[0] != data.nav_eta.t.size:
        return out
    cov = cov[m]
    nav = data.nav_eta.v[m]
    att_t = np.column_stack([_truth_at(data, c, t, angle=True) for c in (3, 4, 5)])
    att_e = (nav[:, 3:6] - att_t + np.pi) % (2.0 * np.pi) - np.pi
    pos_e = nav[:, 0:3] - np.column_stack([_truth_at(data, c, t, angle=False) for c in range(3)])
    for key, e, P in (("attitude", att_e, cov[:, 3:6, 3:6]), ("position", pos_e, cov[:, 0:3, 0:3])):
        res = M.nees_fraction(e, P)
        if res is not None:
            out[f"nees_{key}_fraction_in_95"] = res["fraction_in_bounds"]
            out[f"nees_{key}_mean"] = res["mean_nees"]
    return out


def _observer(data: RunData) -> dict | None:
    from lauv_control.core import metrics as M

    if data.nav_eta.empty or data.nav_eta.t.size < 2:
        return None
    tt = data.truth_eta.t
    t = data.nav_eta.t
    # up to the last complete control period (truth, estimate AND commands recorded): whether
    # the estimate of the final truth message made it into the file before the graph stopped
    # is a race, and must not change the numbers of a repeated lockstep run
    t_end = tt[-1]
    ends = [a.t[-1] for a in data.actuators.values() if a.t.size]
    if ends:
        t_end = min(t_end, min(ends))
    m = (t >= tt[0]) & (t <= t_end)
    t = t[m]
    if t.size < 2:
        return None
    nav_e, nav_n = data.nav_eta.v[m], data.nav_nu.v[m]

    def truth(col, arr, unwrap=False):
        v = arr.v[:, col]
        if unwrap:
            v = np.unwrap(v)
        return np.interp(t, tt, v)

    psi_t = truth(5, data.truth_eta, unwrap=True)
    th_t = truth(4, data.truth_eta)
    r_t = truth(5, data.truth_nu)
    pos_rms2 = 0.0
    for c in range(3):
        pos_rms2 += M.rms_error(t, nav_e[:, c], truth(c, data.truth_eta)) ** 2
    final = float(np.linalg.norm([nav_e[-1, c] - truth(c, data.truth_eta)[-1] for c in range(3)]))
    return {
        "yaw_rms_error_deg": math.degrees(M.rms_error(t, nav_e[:, 5], psi_t, angle=True)),
        "yaw_rate_rms_error_deg_s": math.degrees(M.rms_error(t, nav_n[:, 5], r_t)),
        "position_rms_error_m": math.sqrt(pos_rms2),
        "final_position_error_m": final,
        "pitch_rms_error_deg": math.degrees(M.rms_error(t, nav_e[:, 4], th_t)),
        **_nees(data, t, m),
    }


def control_jitter_ms_p99(actuators: dict) -> float | None:
    """99th percentile of |dt - median dt| over the actuator log-time intervals, ms."""
    devs = []
    for name in ("rudder", "elevator", "propeller"):
        s = actuators.get(name)
        if s is None or s.t.size < 3:
            continue
        dt_ns = np.diff(np.round(s.t * 1e9).astype(np.int64))  # exact: log times are ns
        devs.append(np.abs(dt_ns - np.median(dt_ns)))
    if not devs:
        return None
    return float(np.percentile(np.concatenate(devs), 99.0) / 1e6)


def _diagnostics_summary(data: RunData) -> dict:
    """``diagnostics``: node -> its worst /diagnostics level of the run (null without any status
    recorded); ``diagnostics_worst``: node -> the first status at that level (docs/diagnostics.md)."""
    from lauv_msgs_py.core import diagnostics as D

    nodes = D.summarise(data.diagnostics)
    if not nodes:
        return {"diagnostics": None, "diagnostics_worst": None}
    return {"diagnostics": {n: D.level_name(s.level) for n, s in nodes.items()},
            "diagnostics_worst": {n: s.as_dict() for n, s in nodes.items()}}


def compute_report(data: RunData) -> dict:
    """The docs/design.md report dict of a loaded run."""
    t_end = float(data.truth_eta.t[-1])
    sp = data.setpoints
    deg = math.degrees(1.0)
    h = _axis(data, "heading", _window(sp["heading"], None, t_end), 5, True, deg, "rudder")
    p = _axis(data, "pitch", _window(sp["pitch"], sp["depth"], t_end), 4, False, deg, "elevator")
    d = _axis(data, "depth", _window(sp["depth"], sp["pitch"], t_end), 2, False, 1.0, None)
    info = data.info
    rec = data.recorder

    def opt_float(v):
        try:
            return None if v is None else float(v)
        except (TypeError, ValueError):
            return None

    def opt_int(v):
        try:
            return None if v is None else int(v)
        except (TypeError, ValueError):
            return None

    return {
        "scenario": str(info.get("scenario", "unknown")),
        "law": str(info.get("law", "unknown")),
        "nav": str(info.get("nav", "unknown")),
        "seed": opt_int(info.get("seed")),
        "software_version": None if info.get("software_version") is None else str(info["software_version"]),
        "duration_s": float(t_end - data.truth_eta.t[0]),
        "heading": None if h is None else {
            "rms_error_deg": h["rms_error"], "max_abs_error_deg": h["max_abs_error"],
            "overshoot_pct": h["overshoot_pct"], "settling_time_s": h["settling_time_s"],
            "steady_state_error_deg": h["steady_state_error"],
            "rudder_tv_rad_s": h["tv"], "rudder_saturation_pct": h["sat"], **_extra(h, "deg")},
        "pitch": None if p is None else {
            "rms_error_deg": p["rms_error"], "max_abs_error_deg": p["max_abs_error"],
            "overshoot_pct": p["overshoot_pct"], "settling_time_s": p["settling_time_s"],
            "steady_state_error_deg": p["steady_state_error"],
            "elevator_tv_rad_s": p["tv"], "elevator_saturation_pct": p["sat"], **_extra(p, "deg")},
        "depth": None if d is None else {
            "rms_error_m": d["rms_error"], "max_abs_error_m": d["max_abs_error"],
            "overshoot_m": d["overshoot"], "settling_time_s": d["settling_time_s"],
            "steady_state_error_m": d["steady_state_error"], **_extra(d, "m"),
            "pitch_tracking_rms_error_deg": d["inner_rms"],
            "pitch_tracking_max_abs_error_deg": d["inner_max"]},
        "observer": _observer(data),
        **_diagnostics_summary(data),
        "timing": {
            "real_time_factor": opt_float(rec.get("real_time_factor")),
            "control_period_jitter_ms_p99": control_jitter_ms_p99(data.actuators),
            "messages_recorded": int(data.messages_recorded),
            "messages_dropped": opt_int(rec.get("messages_dropped")),
        },
    }


def report_from_mcap(path: str | Path, partial: bool = False) -> dict:
    """The docs/design.md report of a recording (raises ReportError, a one-line message)."""
    return compute_report(load_run(path, partial=partial))


# ----------------------------------------------------------------------------- output
_UNITS = {"_deg_s": "deg/s", "_deg": "deg", "_pct": "%", "_s": "s", "_m": "m", "_rad_s": "rad/s"}


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def format_table(report: dict) -> str:
    """The report as a plain-text table (one block per axis; '-' = not available)."""
    lines = [f"scenario {report.get('scenario')}   law {report.get('law')}   "
             f"nav {report.get('nav')}   duration {_fmt(report.get('duration_s'))} s"]
    for block in ("heading", "pitch", "depth", "observer", "diagnostics", "timing"):
        val = report.get(block)
        lines.append(f"{block}:")
        if val is None:
            lines.append("  (not exercised)")
            continue
        width = max(len(k) for k in val)
        for k, v in val.items():
            lines.append(f"  {k:<{width}}  {_fmt(v)}")
    return "\n".join(lines)


class _ArgParser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2, no usage dump
        raise ReportError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _ArgParser(prog="lauv report", description="Metrics (docs/design.md) of a recorded run.")
    p.add_argument("mcap", help="the recording (run.mcap)")
    p.add_argument("--json", action="store_true", help="print the report JSON instead of the table")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures into DIR")
    p.add_argument("--partial", action="store_true",
                   help="accept a truncated recording (report on the recoverable messages)")
    return p


def cli_main(argv=None) -> int:
    """``lauv report``: 0 on success, 2 (one line on stderr) on bad input."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        data = load_run(args.mcap, partial=args.partial)
        report = compute_report(data)
        if args.plots:
            from lauv_bringup import plots

            try:
                plots.write_plots(data, report, args.plots)
            except OSError as exc:
                raise ReportError(f"cannot write plots to {args.plots}: {exc.strerror}") from None
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    except ReportError as exc:
        print(f"lauv report: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - never a traceback for a bad file
        print(f"lauv report: error: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}",
              file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(format_table(report))
    return 0


if __name__ == "__main__":
    sys.exit(cli_main())
