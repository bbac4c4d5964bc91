"""The control-law registry (lauv_control.core.laws): every consumer derives the law list from it,
and a law registered at test time (a PD law, not shipped) runs through make_law, the controllers,
the node parameter mapping, the closed loop, scenario and launch validation and the CLI choices
without touching any other file (docs/architecture.md)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from lauv_control.core import closedloop as CL
from lauv_control.core import config as C
from lauv_control.core import laws
from lauv_control.core.common import AxisModel, RefSample, angle_error, check_finite, check_positive
from lauv_control.core.controller import AttitudeController, AxisGains, PitchDepthController, make_law
from lauv_control.core.depth import DepthGains
from lauv_control.core.gains import default_heading_gains, default_pitch_gains
from lauv_dynamics.core.params import VehicleParams
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import clip

pytestmark = pytest.mark.unit

P = VehicleParams.default()


@dataclass(frozen=True)
class PdGains:
    """Gains of the throw-away PD law."""

    kp: float = 1.5             # rad fin per rad of angle error
    kd: float = 3.0             # rad fin per rad/s of rate error
    fin_max: float = math.radians(25.0)

    def __post_init__(self):
        check_finite(self)
        check_positive(self, "kp", "kd", "fin_max")


class PdLaw:
    """fin = sgn(b) clip(kp (angle_d - angle) + kd (rate_d - rate), fin_max)."""

    name = "pd_test"
    gains_type = PdGains

    def __init__(self, axis: str, gains: PdGains, params):
        self.gains = gains
        self.model = AxisModel(axis, params)
        _, b = self.model.accel([0.0] * 6 + [1.2, 0, 0, 0, 0, 0])
        self.sign = -1.0 if b < 0 else 1.0
        self.calls = 0

    def reset(self) -> None:
        self.calls = 0

    def update(self, x, ref: RefSample, dt: float) -> float:
        g, m = self.gains, self.model
        self.calls += 1
        u = -g.kp * angle_error(m.axis, m.angle(x), ref.value) + g.kd * (ref.rate - m.rate(x))
        return clip(self.sign * u, g.fin_max)


@pytest.fixture
def pd_law():
    laws.register(PdLaw)
    try:
        yield PdLaw.name
    finally:
        laws.unregister(PdLaw.name)
    assert PdLaw.name not in laws.law_names()


def test_shipped_laws_satisfy_the_protocol():
    assert laws.law_names()[0] == "smc" and len(laws.law_names()) == len(set(laws.law_names())) >= 4
    g = default_heading_gains()
    for name in laws.law_names():
        s = laws.law_spec(name)
        assert s.law.name == name and s.law.gains_type is s.gains_type
        law = make_law(name, "heading", g, P)
        assert isinstance(law, s.law) and type(law.gains) is s.gains_type and law.gains == g.law(name)
        assert isinstance(law.model, AxisModel)
        fin = law.update([0.0] * 5 + [0.2, 1.2, 0, 0, 0, 0, 0], RefSample(0.0), 0.02)
        assert math.isfinite(fin) and abs(fin) <= math.radians(25.0) + 1e-12
        law.reset()
    # DSC has its own gains type: tau is a DSC gain, not an MSS one
    assert "tau" in g.dsc.__dataclass_fields__ and "tau" not in g.mss.__dataclass_fields__
    assert "dsc.tau" in C.axis_param_defaults("pitch") and "mss.tau" not in C.axis_param_defaults("pitch")


def test_registry_refusals():
    with pytest.raises(ParameterError, match=r"law.*lqr.*" + r"\|".join(laws.law_names())):
        laws.law_spec("lqr")
    with pytest.raises(ValueError, match="already registered"):
        laws.register(laws.law_spec("smc").law)
    bad = type("Bad", (), {"name": "reference", "gains_type": PdGains})
    with pytest.raises(ValueError, match="identifier"):
        laws.register(bad)
    with pytest.raises(ValueError, match="gains_type"):
        laws.register(type("NoGains", (), {"name": "nogains"}))
    with pytest.raises(ParameterError, match="smc"):
        AxisGains(laws={"smc": PdGains()})          # wrong gains type for the law
    with pytest.raises(ParameterError, match="lqr"):
        AxisGains(laws={"lqr": PdGains()})          # not a law


def test_registered_law_runs_through_make_law_and_the_controllers(pd_law):
    g = default_heading_gains()
    assert pd_law in laws.law_names() and g.law(pd_law) == PdGains()
    law = make_law(pd_law, "heading", g.with_laws(pd_test=PdGains(kp=2.0)), P)
    assert isinstance(law, PdLaw) and law.gains.kp == 2.0
    # heading 0.1 rad right of the reference, at rest: PD fin = sgn(b) * -kp * 0.1 (clipped)
    x = [0.0] * 5 + [0.1, 1.2, 0, 0, 0, 0, 0]
    assert law.update(x, RefSample(0.0), 0.02) == pytest.approx(law.sign * -0.2)
    hc = AttitudeController("heading", g, P, "smc")
    hc.update(x, 0.0, 0.02)
    hc.set_law(pd_law)
    assert hc.law_name == pd_law and hc.update(x, 0.0, 0.02) == hc.law.update(x, hc.ref, 0.02)
    pc = PitchDepthController(default_pitch_gains(), DepthGains(), P, pd_law)
    assert math.isfinite(pc.update([0.0] * 2 + [5.0] + [0.0] * 3 + [1.2] + [0.0] * 5, "depth", 6.0, 0.02))


def test_registered_law_gets_node_parameters(pd_law):
    d = C.axis_param_defaults("heading")
    assert d["pd_test.kp"] == 1.5 and d["pd_test.kd"] == 3.0 and "pd_test.fin_max" not in d
    g = C.axis_gains_from("heading", dict(d, **{"pd_test.kp": 0.7}), math.radians(20.0))
    assert g.law(pd_law) == PdGains(kp=0.7, fin_max=math.radians(20.0))
    with pytest.raises(ParameterError, match="pd_test.kd"):
        C.axis_gains_from("heading", dict(d, **{"pd_test.kd": -1.0}), 0.4)


def test_registered_law_closes_the_loop(pd_law):
    """Nominal plant, true state, heading 0 -> 30 deg at 2 s: the PD law gets within 1 deg."""
    res = CL.run(30.0, P, P, pd_law, heading=((0.0, 0.0), (2.0, math.radians(30.0))), depth=((0.0, 5.0),),
                 state=CL.initial_state(P, depth_m=5.0))
    assert res.laws["heading"].calls == len(res.t)
    assert abs(math.degrees(res.x[-1, 5]) - 30.0) < 1.0
    assert abs(res.x[-1, 2] - 5.0) < 0.5


def test_registered_law_is_accepted_by_scenarios_launch_and_cli(pd_law):
    from lauv_bringup import cli
    from lauv_bringup.core import bringup, scenario

    sc = scenario.load_scenario("heading_all").with_changes(law=pd_law)
    assert sc.law == pd_law
    assert bringup.GraphOptions(law=pd_law).law == pd_law
    args = cli.build_parser().parse_args(["run", "heading_all", "--law", pd_law])
    assert args.law == pd_law
    assert cli.build_parser().parse_args(["campaign"]).laws == list(laws.law_names())
    with pytest.raises(scenario.ScenarioError, match="pd_other"):
        sc.with_changes(law="pd_other")
