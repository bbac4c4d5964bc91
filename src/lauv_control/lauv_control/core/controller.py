"""Axis controllers the nodes run: reference filter + the selected law (+ depth outer loop).

- ``AttitudeController(axis, gains, params, law)``: ``update(x, setpoint_rad, dt) -> fin``;
  the setpoint (heading: any real, wrapped) goes through the reference filter, whose output
  the law (smc|mss|dsc|pid) tracks. ``set_law(name)`` switches at run time (the new law
  starts from a reset state; the reference continues).
- ``PitchDepthController``: mode ``"depth"`` (depth setpoint, m, -> DepthLoop -> pitch
  reference limited to +/-15 deg) or ``"pitch"`` (direct pitch setpoint, rad); same laws.
``AxisGains`` bundles every law's gains for one axis, so switching laws needs no reload.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from lauv_msgs_py.core.errors import ParameterError

from .common import HEADING, LAWS, PITCH, RefSample, check_axis
from .depth import DepthGains, DepthLoop
from .dsc import DscLaw
from .mss import MssGains, MssLaw
from .pid import PidGains, PidLaw
from .reference import ReferenceFilter, ReferenceGains
from .smc import SmcGains, SmcLaw


@dataclass(frozen=True)
class AxisGains:
    """All gains of one axis: reference filter and each law (MSS and DSC share MssGains)."""

    reference: ReferenceGains = field(default_factory=ReferenceGains)
    smc: SmcGains = field(default_factory=SmcGains)
    mss: MssGains = field(default_factory=MssGains)
    dsc: MssGains = field(default_factory=MssGains)
    pid: PidGains = field(default_factory=PidGains)


def check_law(name: str) -> str:
    if name not in LAWS:
        raise ParameterError("law", name, f"unknown law, expected one of {'|'.join(LAWS)}")
    return name


def make_law(name: str, axis: str, gains: AxisGains, params):
    """A fresh law object of ``name`` for ``axis``."""
    check_law(name)
    if name == "smc":
        return SmcLaw(axis, gains.smc, params)
    if name == "mss":
        return MssLaw(axis, gains.mss, params)
    if name == "dsc":
        return DscLaw(axis, gains.dsc, params)
    return PidLaw(axis, gains.pid, params)


class AttitudeController:
    """Reference filter + law for heading or pitch; explicit state in the filter and the law."""

    def __init__(self, axis: str, gains: AxisGains, params, law: str = "smc"):
        self.axis = check_axis(axis)
        self.gains = gains
        self.params = params
        self.filter = ReferenceFilter(gains.reference, angle=(axis == HEADING))
        self.law = make_law(law, axis, gains, params)
        self.ref = RefSample(0.0)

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

    def set_water_speed(self, u_mps) -> None:
        """Surge speed through the water (m/s, from speed.SurgeModel) for the model; None = measured."""
        self.law.model.water_speed = None if u_mps is None else float(u_mps)

    def update(self, x, setpoint: float, dt: float) -> float:
        if not self.filter.initialised:
            i = 5 if self.axis == HEADING else 4
            self.filter.reset(float(x[i]))
        self.ref = self.filter.update(setpoint, dt)
        return self.law.update(x, self.ref, dt)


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
