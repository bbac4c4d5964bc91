"""Baseline yaw-rate estimator for comparison with the sliding-mode observer.

``DerivativeBaseline``: the yaw rate is a first-order low-pass filtered numerical derivative
of the measured heading, r_k = r_{k-1} + a (wrap(psi_k - psi_{k-1}) / dt - r_{k-1}),
a = dt / (tau + dt); heading and everything else come from an inner ``Estimator``.
(The other baseline, Luenberger only, is the Estimator with ``switching_scale = 0``.)
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from lauv_msgs_py.core.gnc import wrap_angle


@dataclass(frozen=True)
class DerivativeState:
    inner: object                 # EstimatorState of the wrapped estimator
    psi_last: float | None = None  # rad, previous heading measurement
    t_last: float | None = None    # s
    r: float = 0.0                 # rad/s, filtered derivative

    @property
    def t(self) -> float:
        """s, time of the estimate (that of the wrapped estimator's state)."""
        return self.inner.t


class DerivativeBaseline:
    """Wraps an Estimator; replaces its yaw rate with the filtered heading derivative."""

    def __init__(self, estimator, tau_s: float = 0.3):
        self.inner = estimator
        self.tau_s = float(tau_s)   # s, low-pass time constant

    def initial(self, *a, **kw) -> DerivativeState:
        return DerivativeState(inner=self.inner.initial(*a, **kw))

    def command(self, s, t, *a, **kw):
        return replace(s, inner=self.inner.command(s.inner, t, *a, **kw))

    def predict(self, s, t):
        return replace(s, inner=self.inner.predict(s.inner, t))

    def depth(self, s, t, z):
        return replace(s, inner=self.inner.depth(s.inner, t, z))

    def dvl(self, s, t, v):
        return replace(s, inner=self.inner.dvl(s.inner, t, v))

    def gps(self, s, t, ne):
        return replace(s, inner=self.inner.gps(s.inner, t, ne))

    def imu(self, s, t, euler, rates=None):
        inner = self.inner.imu(s.inner, t, euler, rates)
        psi = float(np.asarray(euler, dtype=float)[2])
        if not np.isfinite(psi):
            return replace(s, inner=inner)
        r = s.r
        if s.psi_last is not None and t > s.t_last:
            dt = t - s.t_last
            a = dt / (self.tau_s + dt)
            r = r + a * (wrap_angle(psi - s.psi_last) / dt - r)
        return DerivativeState(inner=inner, psi_last=psi, t_last=float(t), r=r)

    def output(self, s):
        eta, nu, pose, twist = self.inner.output(s.inner)
        nu = nu.copy()
        nu[5] = s.r
        return eta, nu, pose, twist
