"""Dynamic surface control (Swaroop, Hedrick, Yip & Gerdes 2000) of heading or pitch.

MSS (mss.py) with a first-order filter on the virtual control instead of its analytic
derivative:
    tau z_dot + z = rate_v,   z(0) = rate_v(0)
    S2 = rate - z
    delta = [ z_dot - f_hat - k2 S2 - eta2 sat(S2/phi2) ] / b_hat,   z_dot = (rate_v - z) / tau
so no derivative of rate_v is needed (Swaroop et al. 2000, eqs. 9-12); the filter error
z - rate_v stays O(tau) and the closed loop is bounded for tau small enough. Gains: those of
MSS plus ``tau`` (``DscGains``). Explicit state: sigma, z, the axis model, last S1, S2.
"""
from __future__ import annotations

from dataclasses import dataclass

from lauv_msgs_py.core.schema import param

from .common import RefSample, check_positive
from .mss import MssGains, MssLaw


@dataclass(frozen=True)
class DscGains(MssGains):
    """DSC gains of one axis: the MSS gains and the filter time constant of the virtual rate."""

    tau: float = param(0.1, "s, filter time constant, tau z_dot + z = rate_v")

    def __post_init__(self):
        super().__post_init__()
        check_positive(self, "tau")


class DscLaw(MssLaw):
    """Dynamic surface controller; ``update(x, ref, dt) -> fin (rad)``."""

    name = "dsc"
    gains_type = DscGains

    def __init__(self, axis: str, gains: DscGains, params):
        super().__init__(axis, gains, params)
        self.z = None       # rad/s, filtered virtual rate

    def reset(self) -> None:
        super().reset()
        self.z = None

    def update(self, x, ref: RefSample, dt: float) -> float:
        rv, _, clipped, e = self._virtual_rate(x, ref)
        if self.z is None:
            self.z = rv
        # backward-Euler step of the first-order filter over dt
        a = dt / (self.gains.tau + dt)
        z_new = self.z + a * (rv - self.z)
        dz = (z_new - self.z) / dt if dt > 0 else 0.0
        self.z = z_new
        return self._fin(x, self.z, dz, e, clipped, dt)
