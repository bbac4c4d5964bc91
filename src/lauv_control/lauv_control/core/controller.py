"""Axis controllers the nodes run: reference filter + the selected law (+ depth outer loop).

- ``AttitudeController(axis, gains, params, law)``: ``update(x, setpoint_rad, dt) -> fin``;
  the setpoint (heading: any real, wrapped) goes through the reference filter, whose output
  the law (one of ``law_names()``) tracks; the filter's saturation governor gets the measured
  rate and the previous command's fin use sgn(b) fin / fin_max (b: the fin effectiveness of the
  law's nominal model, fin_max: the law's fin limit), the same for every law. ``set_law(name)``
  switches at run time (the new law starts from a reset state; the reference continues).
- ``PitchDepthController``: mode ``"depth"`` (depth setpoint, m, -> DepthLoop -> pitch
  reference limited to +/-15 deg) or ``"pitch"`` (direct pitch setpoint, rad); same laws.
``AxisGains`` bundles every registered law's gains for one axis, so switching laws needs no reload.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import X_PSI, X_THETA

from .common import HEADING, PITCH, RefSample, check_axis
from .depth import DepthGains, DepthLoop
from .laws import law_names, law_spec
from .reference import ReferenceFilter, ReferenceGains


@dataclass(frozen=True)
class AxisGains:
    """All gains of one axis: the reference filter and each registered law's (``laws``: name ->
    gains, completed with the ``gains_type()`` defaults); ``g.<law>`` reads one law's gains."""

    reference: ReferenceGains = field(default_factory=ReferenceGains)
    laws: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        given = dict(self.laws)
        for name, g in given.items():
            if type(g) is not law_spec(name).gains_type:
                raise ParameterError(name, g, f"must be a {law_spec(name).gains_type.__name__}")
        full = {n: given[n] if n in given else law_spec(n).gains_type() for n in law_names()}
        object.__setattr__(self, "laws", MappingProxyType(full))

    def __getattr__(self, name: str):
        law_gains = self.__dict__.get("laws")
        if not name.startswith("_") and law_gains is not None and name in law_gains:
            return law_gains[name]
        raise AttributeError(name)

    def law(self, name: str):
        """The gains of law ``name`` (its defaults if it was registered after this object)."""
        g = self.laws.get(name)
        return g if g is not None else law_spec(name).gains_type()

    def with_laws(self, **gains) -> "AxisGains":
        """A copy with some laws' gains replaced."""
        return AxisGains(self.reference, {**self.laws, **gains})


def make_law(name: str, axis: str, gains: AxisGains, params):
    """A fresh law object of ``name`` for ``axis`` (from the registry, ``laws.py``)."""
    return law_spec(name).law(axis, gains.law(name), params)


class AttitudeController:
    """Reference filter + law for heading or pitch; explicit state in the filter and the law."""

    def __init__(self, axis: str, gains: AxisGains, params, law: str = "smc"):
        self.axis = check_axis(axis)
        self.gains = gains
        self.params = params
        self.filter = ReferenceFilter(gains.reference, angle=(axis == HEADING))
        self.law = make_law(law, axis, gains, params)
        self.ref = RefSample(0.0)
        self.fin_use = 0.0  # sgn(b) fin / fin_max of the last command (reference governor)

    @property
    def law_name(self) -> str:
        return self.law.name

    def set_law(self, name: str) -> None:
        if name != self.law.name:
            ws = self.law.model.water_speed
            self.law = make_law(name, self.axis, self.gains, self.params)
            self.law.model.water_speed = ws

    def reset(self) -> None:
        """Forget the reference (restarts from the measured angle) and the law state."""
        self.filter = ReferenceFilter(self.gains.reference, angle=(self.axis == HEADING))
        self.law.reset()
        self.fin_use = 0.0

    def set_water_speed(self, u_mps) -> None:
        """Surge speed through the water (m/s, from speed.SurgeModel) for the model; None = measured."""
        self.law.model.water_speed = None if u_mps is None else float(u_mps)

    def update(self, x, setpoint: float, dt: float) -> float:
        if not self.filter.initialised:
            i = X_PSI if self.axis == HEADING else X_THETA
            self.filter.reset(float(x[i]))
        m = self.law.model
        self.ref = self.filter.update(setpoint, dt, m.rate(x), self.fin_use)
        cmd = self.law.update(x, self.ref, dt)
        fin_max = getattr(self.law.gains, "fin_max", None)
        if fin_max and self.filter.gains.governor_bandwidth > 0.0:
            self.fin_use = (1.0 if m.accel(x)[1] > 0.0 else -1.0) * cmd / fin_max
        return cmd


class PitchDepthController:
    """Depth or direct-pitch control through one pitch AttitudeController."""

    def __init__(self, gains: AxisGains, depth_gains: DepthGains, params, law: str = "smc"):
        self.pitch = AttitudeController(PITCH, gains, params, law)
        self.depth = DepthLoop(depth_gains)
        self.theta_ref = 0.0

    def set_law(self, name: str) -> None:
        self.pitch.set_law(name)

    def set_water_speed(self, u_mps) -> None:
        self.pitch.set_water_speed(u_mps)

    def reset(self) -> None:
        self.pitch.reset()
        self.depth.reset()

    def update(self, x, mode: str, setpoint: float, dt: float) -> float:
        """mode "depth": setpoint in m (down); mode "pitch": setpoint in rad (nose up)."""
        if mode == "depth":
            self.theta_ref = self.depth.update(x, setpoint, dt)
        elif mode == "pitch":
            self.theta_ref = setpoint
        else:
            raise ParameterError("mode", mode, "must be 'depth' or 'pitch'")
        return self.pitch.update(x, self.theta_ref, dt)
