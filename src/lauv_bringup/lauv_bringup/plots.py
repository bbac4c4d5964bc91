"""PNG figures of a recorded run (matplotlib, headless Agg backend).

Per exercised axis (heading, pitch, depth): reference, true and estimated value against time;
a zoom on the worst step's settling and the steady state; the error (setpoint - truth); the
fin command with its limits. Then the observer errors (yaw, yaw rate, position) and the XY
track (north up, east right) with the depth profile. Angles in degrees.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from lauv_bringup.rundata import RunData, held_reference  # noqa: E402
from lauv_msgs_py.core.gnc import wrap_angle  # noqa: E402

_AXES = {
    # name: (eta column, angle?, scale to display unit, display unit, fin command)
    "heading": (5, True, math.degrees(1.0), "deg", "rudder"),
    "pitch": (4, False, math.degrees(1.0), "deg", "elevator"),
    "depth": (2, False, 1.0, "m", "elevator"),
}


def _continuous(true, other, angle):
    """For angles: the true value unwrapped, and ``other`` shifted next to it (no +/-180 jumps)."""
    if not angle:
        return true, other
    tu = np.unwrap(true)
    return tu, tu + wrap_angle(other - true)


def _axis_figure(data: RunData, name: str, block: dict, out: Path) -> Path:
    col, angle, scale, unit, fin = _AXES[name]
    t_abs = data.truth_eta.t
    t = t_abs - data.t0
    y = data.truth_eta.v[:, col]
    r = held_reference(data.setpoints[name], t_abs)
    ok = np.isfinite(r)
    y_c, r_c = _continuous(y, np.where(ok, r, y), angle)
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), constrained_layout=True)
    a = ax[0]
    a.plot(t[ok], r_c[ok] * scale, "k--", lw=1.2, label="reference")
    a.plot(t, y_c * scale, "C0", lw=1.4, label="true")
    if not data.nav_eta.empty:
        tn = data.nav_eta.t
        yn = data.nav_eta.v[:, col]
        yt = np.interp(tn, t_abs, y_c)
        yn_c = yt + (wrap_angle(yn - np.interp(tn, t_abs, y)) if angle else yn - np.interp(tn, t_abs, y))
        a.plot(tn - data.t0, yn_c * scale, "C1", lw=1.0, alpha=0.8, label="estimated")
    a.set_title(f"{name}: reference, true and estimated")
    a.set_xlabel("time (s)")
    a.set_ylabel(f"{name} ({unit})")
    if name == "depth":
        a.invert_yaxis()
    a.grid(True, alpha=0.3)
    a.legend(loc="best")
    # zoom: the last step (or the whole record), settling and steady state
    a = ax[1]
    steps = np.flatnonzero(np.abs(np.diff(np.where(ok, r, np.nan))) > 1e-12) + 1
    if steps.size:
        k = steps[-1]
        ts = block.get("settling_time_s") or 10.0
        t_a, t_b = t[k] - 1.0, min(t[-1], t[k] + max(3.0 * ts, 10.0))
        ref_after = r_c[k] * scale
        step = abs(r_c[k] - r_c[k - 1]) * scale
        band = 0.02 * step
        sel = (t >= t_a) & (t <= t_b)
        a.plot(t[sel], r_c[sel] * scale, "k--", lw=1.2, label="reference")
        a.plot(t[sel], y_c[sel] * scale, "C0", lw=1.4, label="true")
        a.axhspan(ref_after - band, ref_after + band, color="C2", alpha=0.2, label="2 % band")
        a.set_title(f"{name}: settling and steady state after the step at {t[k]:.1f} s")
    else:
        a.plot(t, (y_c - r_c) * scale + r_c * scale, "C0")
        a.set_title(f"{name}: whole record (no step)")
    a.set_xlabel("time (s)")
    a.set_ylabel(f"{name} ({unit})")
    if name == "depth":
        a.invert_yaxis()
    a.grid(True, alpha=0.3)
    a.legend(loc="best")
    a = ax[2]
    e = (wrap_angle(r - y) if angle else r - y) * scale
    a.plot(t[ok], e[ok], "C3")
    a.set_title(f"{name} error (setpoint - true)")
    a.set_xlabel("time (s)")
    a.set_ylabel(f"error ({unit})")
    a.grid(True, alpha=0.3)
    a = ax[3]
    s = data.actuators.get(fin)
    if s is not None and not s.empty:
        a.plot(s.t - data.t0, np.degrees(s.v), "C4", lw=1.0, label=f"{fin} command")
        lim = math.degrees(data.fin_limit_rad)
        a.axhline(lim, color="k", ls=":", lw=0.8)
        a.axhline(-lim, color="k", ls=":", lw=0.8, label="limit")
        a.legend(loc="best")
    else:
        a.text(0.5, 0.5, f"no {fin} commands recorded", ha="center", transform=a.transAxes)
    a.set_title(f"{fin} command")
    a.set_xlabel("time (s)")
    a.set_ylabel(f"{fin} (deg)")
    a.grid(True, alpha=0.3)
    for i in (0, 2, 3):  # one time axis for the whole-record panels
        ax[i].set_xlim(t[0], t[-1])
    path = out / f"{name}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _observer_figure(data: RunData, out: Path) -> Path:
    tn = data.nav_eta.t
    tt = data.truth_eta.t
    psi = np.interp(tn, tt, np.unwrap(data.truth_eta.v[:, 5]))
    r = np.interp(tn, tt, data.truth_nu.v[:, 5])
    pos = np.column_stack([np.interp(tn, tt, data.truth_eta.v[:, c]) for c in range(3)])
    dp = data.nav_eta.v[:, :3] - pos
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), constrained_layout=True)
    ax[0].plot(tn - data.t0, np.degrees(wrap_angle(data.nav_eta.v[:, 5] - psi)), "C1")
    ax[0].set_ylabel("yaw error (deg)")
    ax[0].set_title("observer errors (estimate - truth)")
    ax[1].plot(tn - data.t0, np.degrees(data.nav_nu.v[:, 5] - r), "C1")
    ax[1].set_ylabel("yaw-rate error (deg/s)")
    for c, lab in enumerate(("north", "east", "down")):
        ax[2].plot(tn - data.t0, dp[:, c], lw=0.9, label=lab)
    ax[2].plot(tn - data.t0, np.linalg.norm(dp, axis=1), "k", lw=1.3, label="|error|")
    ax[2].set_ylabel("position error (m)")
    ax[2].legend(loc="best")
    for a in ax:
        a.set_xlabel("time (s)")
        a.grid(True, alpha=0.3)
        a.set_xlim(tn[0] - data.t0, tn[-1] - data.t0)
    path = out / "observer.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _track_figure(data: RunData, out: Path) -> Path:
    fig, ax = plt.subplots(1, 2, figsize=(12, 5.5), constrained_layout=True)
    e = data.truth_eta.v
    ax[0].plot(e[:, 1], e[:, 0], "C0", label="true")
    if not data.nav_eta.empty:
        ax[0].plot(data.nav_eta.v[:, 1], data.nav_eta.v[:, 0], "C1", lw=0.9, label="estimated")
    ax[0].plot(e[0, 1], e[0, 0], "go", label="start")
    ax[0].set_xlabel("east (m)")
    ax[0].set_ylabel("north (m)")
    ax[0].set_title("XY track")
    ax[0].set_aspect("equal", adjustable="datalim")
    ax[0].legend(loc="best")
    t = data.truth_eta.t - data.t0
    ax[1].plot(t, e[:, 2], "C0", label="true")
    if not data.nav_eta.empty:
        ax[1].plot(data.nav_eta.t - data.t0, data.nav_eta.v[:, 2], "C1", lw=0.9, label="estimated")
    sp = data.setpoints.get("depth")
    if sp is not None and not sp.empty:
        ref = held_reference(sp, data.truth_eta.t)
        ax[1].plot(t, ref, "k--", label="setpoint")
    ax[1].invert_yaxis()
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("depth (m, down)")
    ax[1].set_title("depth profile")
    ax[1].legend(loc="best")
    for a in ax:
        a.grid(True, alpha=0.3)
    path = out / "track.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def write_plots(data: RunData, report: dict, outdir: str | Path) -> list[Path]:
    """Write the figures into ``outdir`` (created); returns the PNG paths."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in ("heading", "pitch", "depth"):
        if report.get(name) is not None:
            paths.append(_axis_figure(data, name, report[name], out))
    if report.get("observer") is not None:
        paths.append(_observer_figure(data, out))
    paths.append(_track_figure(data, out))
    return paths
