"""What ``lauv report`` extracts from a recording and the plots draw: time series in NED/FRD, SI.

(:mod:`lauv_bringup.report` fills :class:`RunData` from ``run.mcap`` and computes the metrics;
:mod:`lauv_bringup.plots` draws it.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DEFAULT_FIN_LIMIT_RAD = math.radians(25.0)


@dataclass
class Series:
    """Time series: ``t`` (s) and values (N,) or (N, k)."""

    t: np.ndarray
    v: np.ndarray

    @property
    def empty(self) -> bool:
        return self.t.size == 0


def _empty(k: int = 0) -> Series:
    return Series(np.zeros(0), np.zeros((0, k)) if k else np.zeros(0))


@dataclass
class RunData:
    """Everything the report and the plots use, in NED/FRD, SI (s, m, rad)."""

    info: dict = field(default_factory=dict)
    recorder: dict = field(default_factory=dict)
    truth_eta: Series = field(default_factory=lambda: _empty(6))
    truth_nu: Series = field(default_factory=lambda: _empty(6))
    nav_eta: Series = field(default_factory=lambda: _empty(6))
    nav_nu: Series = field(default_factory=lambda: _empty(6))
    nav_pose_cov: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 6)))  # NED, per nav sample
    internals: dict = field(default_factory=dict)   # axis -> {field: array} (control/<axis>/state)
    simulator: dict = field(default_factory=dict)   # lauv_simulator parameters of the run (if recorded)
    setpoints: dict = field(default_factory=dict)   # name -> Series (heading, depth, pitch, speed)
    actuators: dict = field(default_factory=dict)   # name -> Series (rudder, elevator, propeller)
    t0: float = 0.0                                  # s, the time origin of the plots
    fin_limit_rad: float = DEFAULT_FIN_LIMIT_RAD
    #: /diagnostics statuses: (header stamp s, status name, level, message), in log-time order
    diagnostics: list = field(default_factory=list)
    messages_recorded: int = 0
    complete: bool = True


def held_reference(sp: Series, t: np.ndarray) -> np.ndarray:
    """Setpoint held from each log time on, sampled at ``t`` (NaN before the first one)."""
    idx = np.searchsorted(sp.t, t, side="right") - 1
    out = np.full(t.shape, np.nan)
    ok = idx >= 0
    out[ok] = sp.v[idx[ok]]
    return out
