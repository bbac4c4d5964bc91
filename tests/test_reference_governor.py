"""The heading reference filter's saturation governor (lauv_control.core.reference).

Filter level: off (g = 0, no measured rate, or the fin inside its limit) it is the plain filter;
with the fin at its limit along the reference's motion the spin-up stops within 1/g s, the
reference rate is pulled to the measured one, every change of x_d_ddot is a ramp of at most
g accel_max dt per update, deceleration is never held back.
Closed loop (lauv_control.core.closedloop, nominal plant, true-state feedback): a 90 deg step
through water slower than the design speed, where the full-rudder turn rate is below the
reference's rate limit: with the governor x_d stays with the vehicle for every law, the
sliding-mode laws track it within 1/3 of the PID's error, the settling against the setpoint
stays within 0.5 s of the plain filter's, and the rudder total variation within 1.5 x the PID's.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lauv_control.core import closedloop as CL
from lauv_control.core import metrics as M
from lauv_control.core.controller import AxisGains
from lauv_control.core.gains import default_heading_gains
from lauv_control.core.reference import ReferenceFilter, ReferenceGains
from lauv_dynamics.core.params import VehicleParams

pytestmark = pytest.mark.unit

P = VehicleParams.default()
R = math.radians
DT = 0.02
G = default_heading_gains().reference
SM_LAWS = ("smc", "mss", "dsc")
LAWS = SM_LAWS + ("pid",)


def _filters(gains=G, v0=R(10.0)):
    out = []
    for _ in range(2):
        f = ReferenceFilter(gains, angle=True)
        f.reset(0.0, v0)
        out.append(f)
    return out


def test_defaults_heading_on_pitch_off():
    assert G.governor_bandwidth == pytest.approx(2.0 * G.zeta * G.omega)
    from lauv_control.core.gains import default_pitch_gains
    assert default_pitch_gains().reference.governor_bandwidth == 0.0
    with pytest.raises(Exception):
        ReferenceGains(governor_bandwidth=-1.0)


def test_off_or_inside_the_limit_is_the_plain_filter():
    rng = np.random.default_rng(7)
    plain, gov = _filters()
    off, _ = _filters(dataclasses.replace(G, governor_bandwidth=0.0))
    for k in range(1500):
        sp = R(90.0) if k < 700 else R(-45.0)
        a = plain.update(sp, DT)
        b = gov.update(sp, DT, rate=float(rng.normal(0.0, 0.2)), fin_use=float(rng.uniform(-0.999, 0.999)))
        c = off.update(sp, DT, rate=0.1, fin_use=1.0)
        assert (b.value, b.rate, b.accel) == (a.value, a.rate, a.accel)
        assert (c.value, c.rate, c.accel) == (a.value, a.rate, a.accel)
        assert not gov.held


def test_saturated_spin_up_stops_and_rate_follows_the_vehicle():
    """Fin at its limit along the motion, vehicle at 6 deg/s, reference at 10 deg/s spinning up."""
    (f,) = _filters()[:1]
    g, jerk_dt = G.governor_bandwidth, G.governor_bandwidth * G.accel_max * DT
    r_meas = R(6.0)
    acc = [f.update(R(170.0), DT, rate=r_meas, fin_use=1.0).accel for _ in range(int(round(8.0 / g / DT)))]
    acc = np.array(acc)
    n_stop = int(math.ceil(1.0 / g / DT)) + 1
    assert acc[0] == pytest.approx(G.accel_max - jerk_dt)          # a ramp, not a step
    assert np.all(np.abs(np.diff(acc)) <= jerk_dt + 1e-12)
    assert np.all(acc[n_stop:] <= 1e-12)                             # no spin-up after 1/g s
    assert f.held
    assert abs(f.v - r_meas) <= R(0.1)                               # pulled to the measured rate
    # release: the fin comes off its limit -> the cap ramps back, the plain filter after 1/g s
    v0 = f.v
    rel = np.array([f.update(R(170.0), DT, rate=f.v, fin_use=0.9).accel for _ in range(int(round(2.0 / g / DT)))])
    assert np.all(np.diff(rel) <= jerk_dt + 1e-12)
    assert rel[-1] == pytest.approx(G.accel_max) and not f.held and f.v > v0


def test_fin_saturated_against_the_motion_or_braking_is_not_held():
    plain, gov = _filters()
    for _ in range(100):                    # fin at the limit, but pushing against the motion
        a = plain.update(R(170.0), DT)
        b = gov.update(R(170.0), DT, rate=0.0, fin_use=-1.0)
        assert (b.rate, b.accel) == (a.rate, a.accel)
    # close to the setpoint the reference decelerates: saturated or not, the same deceleration
    plain, gov = _filters(v0=R(13.0))
    for _ in range(50):
        a = plain.update(R(3.0), DT)
        b = gov.update(R(3.0), DT, rate=R(13.0), fin_use=1.0)
        assert a.accel < 0.0 and (b.rate, b.accel) == (a.rate, a.accel)


# --- closed loop: a turn the rudder cannot make at the reference's rate -----------------------

U_SLOW = 0.9      # m/s through the water: full rudder turns the nominal plant slower than rate_max
_RUN: dict = {}


def _turn(law: str, governor: bool):
    key = (law, governor)
    if key not in _RUN:
        hg = default_heading_gains()
        if not governor:
            hg = AxisGains(dataclasses.replace(hg.reference, governor_bandwidth=0.0), hg.laws)
        res = CL.run(25.0, P, P, law, heading=((0.0, 0.0), (5.0, R(90.0))), depth=((0.0, 2.0),),
                     speed=((0.0, U_SLOW),), heading_gains=hg, state=CL.initial_state(P, depth_m=2.0, speed_mps=U_SLOW))
        t, r, y = res.t, res.heading_sp, res.x[:, 5]
        e = np.degrees(np.angle(np.exp(1j * (y - res.heading_ref[:, 0]))))
        _RUN[key] = dict(ts=M.settling_times(t, r, y, angle=True)[0], os=M.overshoot_pct(t, r, y, angle=True),
                         tv=M.total_variation_rate(t, res.cmd[:, 0]), sat=M.saturation_pct(res.cmd[:, 0], P.fin_max_rad),
                         trk_rms=float(np.sqrt(np.mean(e ** 2))), trk_max=float(np.max(np.abs(e))))
    return _RUN[key]


def test_the_slow_turn_saturates_the_rudder():
    """Precondition: without the governor every law saturates the rudder and x_d runs away."""
    for law in LAWS:
        m = _turn(law, False)
        assert m["sat"] >= 15.0 and m["trk_max"] >= 10.0


@pytest.mark.parametrize("law", SM_LAWS)
def test_governor_keeps_x_d_with_the_vehicle(law):
    m, plain, pid = _turn(law, True), _turn(law, False), _turn("pid", True)
    print(f"\n{law} 90 deg at {U_SLOW} m/s: tracking RMS {m['trk_rms']:.3f} deg (max {m['trk_max']:.2f}; "
          f"plain filter {plain['trk_rms']:.2f}, PID {pid['trk_rms']:.2f}), settling {m['ts']:.2f} s "
          f"(plain {plain['ts']:.2f}), overshoot {m['os']:.2f} %, rudder TV {m['tv'] / pid['tv']:.2f} x PID")
    assert m["trk_max"] <= 1.0
    assert m["trk_rms"] <= pid["trk_rms"] / 3.0
    assert m["ts"] <= plain["ts"] + 0.5
    assert m["os"] <= 2.0
    assert m["tv"] <= 1.5 * pid["tv"]
    assert _turn("pid", True)["trk_max"] <= 0.5 * _turn("pid", False)["trk_max"]


def test_design_speed_turn_never_meets_the_governor():
    """At 1.2 m/s the 90 deg turn stays inside the rudder limit: identical with and without."""
    hg = default_heading_gains()
    off = AxisGains(dataclasses.replace(hg.reference, governor_bandwidth=0.0), hg.laws)
    kw = dict(heading=((0.0, 0.0), (5.0, R(90.0))), depth=((0.0, 2.0),), state=CL.initial_state(P, depth_m=2.0))
    a = CL.run(20.0, P, P, "smc", heading_gains=hg, **kw)
    b = CL.run(20.0, P, P, "smc", heading_gains=off, **kw)
    assert np.max(np.abs(a.cmd[:, 0])) < P.fin_max_rad
    assert np.array_equal(a.x, b.x) and np.array_equal(a.heading_ref, b.heading_ref)
