"""Unit tests of the control cores: gains validation, reference filter, angle wrapping,
anti-windup, signs, depth loop, speed loop, surge model, parameter mapping."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_control.core import config as C
from lauv_control.core.common import RefSample
from lauv_control.core.controller import AttitudeController, AxisGains, PitchDepthController, make_law
from lauv_control.core.depth import DepthGains, DepthLoop
from lauv_control.core.dsc import DscGains
from lauv_control.core.gains import default_heading_gains, default_pitch_gains
from lauv_control.core.laws import check_law, law_names
from lauv_control.core.mss import MssGains
from lauv_control.core.pid import PidGains
from lauv_control.core.reference import ReferenceFilter, ReferenceGains
from lauv_control.core.smc import SmcGains, switching_gain
from lauv_control.core.speed import SpeedController, SpeedGains, SurgeModel
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.thruster import steady_rpm, steady_speed
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.unit

P = VehicleParams.default()
LAWS = law_names()


def state(psi=0.0, theta=0.0, r=0.0, q=0.0, u=1.2, z=5.0):
    x = np.zeros(12)
    x[2], x[4], x[5], x[6], x[10], x[11] = z, theta, psi, u, q, r
    return x


@pytest.mark.parametrize("cls,key,value", [
    (SmcGains, "k", -1.0), (SmcGains, "phi", 0.0), (SmcGains, "lam", float("nan")),
    (SmcGains, "lam_i", -0.1), (MssGains, "k2", 0.0), (DscGains, "tau", -0.1),
    (PidGains, "kp_rate", 0.0), (PidGains, "ki_rate", -1.0), (ReferenceGains, "omega", 0.0),
    (ReferenceGains, "rate_max", math.radians(31.0)), (DepthGains, "theta_max", math.radians(16.0)),
    (DepthGains, "lookahead_m", 0.0), (SpeedGains, "i_max_rpm", 0.0),
])
def test_gains_validated(cls, key, value):
    with pytest.raises(ParameterError, match=key):
        cls(**{key: value})


def test_unknown_law_refused():
    with pytest.raises(ParameterError, match="smc\\|mss\\|dsc\\|pid"):
        check_law("lqr")
    with pytest.raises(ParameterError):
        AttitudeController("roll", default_heading_gains(), P)


def test_reference_filter_limits_and_wrap():
    g = ReferenceGains(omega=2.0, zeta=1.0, rate_max=math.radians(30.0), accel_max=math.radians(60.0))
    f = ReferenceFilter(g, angle=True)
    f.reset(math.radians(170.0))
    rates, vals = [], []
    for _ in range(600):
        s = f.update(math.radians(-170.0), 0.01)
        rates.append(s.rate)
        vals.append(s.value)
    assert max(abs(v) for v in rates) <= math.radians(30.0) + 1e-12
    assert min(rates) >= 0.0                          # always turns the short way (+20 deg)
    assert math.degrees(vals[-1]) == pytest.approx(-170.0, abs=0.05)
    # a 90 deg step in a plain (non-angle) filter settles and never exceeds the setpoint
    f2 = ReferenceFilter(ReferenceGains(), angle=False)
    f2.reset(0.0)
    out = [f2.update(1.0, 0.02).value for _ in range(2000)]
    assert max(out) <= 1.0 + 1e-9 and out[-1] == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("law", LAWS)
def test_heading_error_smallest_angle_and_sign(law):
    """At 170 deg with a -170 deg reference the law turns to starboard (rudder < 0)."""
    ctrl = make_law(law, "heading", default_heading_gains(), P)
    x = state(psi=math.radians(170.0))
    cmd = ctrl.update(x, RefSample(math.radians(-170.0)), 0.02)
    assert cmd < 0.0                                  # -rudder: heading increases (starboard)
    ctrl2 = make_law(law, "heading", default_heading_gains(), P)
    assert ctrl2.update(state(psi=0.3), RefSample(0.0), 0.02) > 0.0      # to port


@pytest.mark.parametrize("law", LAWS)
def test_pitch_sign(law):
    ctrl = make_law(law, "pitch", default_pitch_gains(), P)
    assert ctrl.update(state(theta=0.0), RefSample(math.radians(10.0)), 0.02) < 0.0   # nose up: -elevator


@pytest.mark.parametrize("law", LAWS)
def test_fin_limit_and_anti_windup(law):
    """A hopeless error for 60 s saturates the fin; the integral and the disturbance estimate
    stay bounded, so the command leaves saturation as soon as the error reverses (SMC: and
    reverses its sign within 2 s). (SMC: an error that the unsaturated fin does not reduce is, to the law,
    a disturbance; d_hat grows, at most gamma phi, until the fin saturates and then freezes, so
    the first command after the reversal is inside the limit but still of the old sign.)"""
    gains = default_heading_gains()
    ctrl = make_law(law, "heading", gains, P)
    x = state(psi=1.0)
    for _ in range(3000):
        cmd = ctrl.update(x, RefSample(0.0), 0.02)
        assert abs(cmd) <= math.radians(25.0) + 1e-12
    integ = {"smc": lambda c: gains.smc.lam_i * abs(c.sigma) <= gains.smc.sigma_max + 1e-12,
             "mss": lambda c: gains.mss.lam_i * abs(c.sigma) <= gains.mss.sigma_max + 1e-12,
             "dsc": lambda c: gains.dsc.lam_i * abs(c.sigma) <= gains.dsc.sigma_max + 1e-12,
             "pid": lambda c: gains.pid.ki_rate * abs(c.integral) <= gains.pid.i_max + 1e-12}[law]
    assert integ(ctrl)
    if law != "pid":
        g = getattr(gains, law)
        assert abs(ctrl.d_hat) <= g.d_margin * ctrl.model.authority(x, g.fin_max) + 1e-12
    cmd = ctrl.update(state(psi=-0.05), RefSample(0.0), 0.02)
    if law != "smc":
        assert cmd < 0.0                              # back out of saturation at once
        return
    assert abs(cmd) < math.radians(25.0) - 1e-3      # SMC: out of saturation at once ...
    cmds = [ctrl.update(state(psi=-0.05), RefSample(0.0), 0.02) for _ in range(100)]
    assert cmds[-1] < 0.0                             # ... and reversed within 2 s


def test_law_inputs_not_mutated():
    x = state(psi=0.2, r=0.01)
    x0 = x.copy()
    for law in LAWS:
        make_law(law, "heading", default_heading_gains(), P).update(x, RefSample(0.0), 0.02)
        make_law(law, "pitch", default_pitch_gains(), P).update(x, RefSample(0.1), 0.02)
    np.testing.assert_array_equal(x, x0)


def test_law_switch_keeps_reference():
    c = AttitudeController("heading", default_heading_gains(), P, "smc")
    for _ in range(50):
        c.update(state(), 1.0, 0.02)
    ref = c.filter.x
    c.set_law("dsc")
    assert c.law_name == "dsc" and c.filter.x == ref
    with pytest.raises(ParameterError):
        c.set_law("foo")


def test_depth_loop_sign_limit_and_windup():
    loop = DepthLoop(DepthGains())
    assert loop.update(state(z=0.0), 10.0, 0.02) == pytest.approx(-math.radians(15.0))  # dive: nose down
    assert loop.update(state(z=20.0), 10.0, 0.02) == pytest.approx(math.radians(15.0))  # climb: nose up
    loop.reset()
    for _ in range(10000):                            # saturated for 200 s: no windup
        loop.update(state(z=0.0), 50.0, 0.02)
    assert abs(loop.theta_i) <= DepthGains().theta_i_max
    # at the setpoint, level: zero reference apart from the (bounded) trim
    assert abs(DepthLoop(DepthGains()).update(state(z=10.0), 10.0, 0.02)) < 1e-9


def test_pitch_depth_modes():
    c = PitchDepthController(default_pitch_gains(), DepthGains(), P, "mss")
    c.update(state(z=2.0), "depth", 10.0, 0.02)
    assert c.theta_ref < 0.0
    c.update(state(z=2.0), "pitch", math.radians(5.0), 0.02)
    assert c.theta_ref == pytest.approx(math.radians(5.0))
    with pytest.raises(ParameterError):
        c.update(state(), "roll", 0.0, 0.02)


def test_speed_controller_feedforward_pi_and_limits():
    sc = SpeedController(SpeedGains(), P)
    assert sc.update(state(u=1.2), 1.2, 0.02) == pytest.approx(steady_rpm(1.2, P), rel=1e-3)
    assert sc.update(state(u=1.0), 1.2, 0.02) > steady_rpm(1.2, P)     # P action
    assert sc.update(state(u=1.2), 0.0, 0.02) == 0.0
    sc = SpeedController(SpeedGains(), P)
    for _ in range(5000):                              # stuck at 0 m/s wanting 2 m/s: saturated
        cmd = sc.update(state(u=0.0), 2.0, 0.02)
    assert cmd == P.rpm_max
    assert SpeedGains().ki * abs(sc.integral) <= SpeedGains().i_max_rpm + 1e-9


def test_surge_model_reaches_steady_speed():
    m = SurgeModel(P)
    m.reset(0.0, 0.0)
    for _ in range(3000):
        u = m.update(1100.0, 0.02)
    assert u == pytest.approx(steady_speed(1100.0, P), abs=2e-3)


def test_switching_gain_bound():
    assert switching_gain(0.2, 0.1, beta=1.0) == pytest.approx(0.3)
    with pytest.raises(ValueError):
        switching_gain(0.2, 0.1, beta=0.5)


def test_param_mapping_round_trip():
    for axis in ("heading", "pitch"):
        d = C.axis_param_defaults(axis)
        assert d["reference.rate_max_deg_s"] == pytest.approx(13.0 if axis == "heading" else 10.0)
        assert "smc.fin_max" not in d
        g = C.axis_gains_from(axis, d, math.radians(20.0))
        ref = default_heading_gains() if axis == "heading" else default_pitch_gains()
        assert g.smc.fin_max == pytest.approx(math.radians(20.0))
        assert g.reference == ref.reference and g.pid.kp_rate == ref.pid.kp_rate
    bad = dict(C.axis_param_defaults("heading"), **{"pid.rate_max_deg_s": -3.0})
    with pytest.raises(ParameterError, match="pid.rate_max_deg_s"):
        C.axis_gains_from("heading", bad, 0.4)
    with pytest.raises(ParameterError, match="depth.ki"):
        C.depth_gains_from({"depth.ki": "x"})
    assert isinstance(AxisGains(), AxisGains)
