"""Closed-loop figures of the control laws on the plant core (lauv_dynamics.core.plant), true-state
feedback, seeded: SMC, MSS, DSC (and the PID baseline) at 1.2 m/s.

Conditions (docs/design.md): 1 nominal; 2 plant coefficients perturbed +/-20 % (uncertainty.perturb,
seed 1); 3 constant 0.5 m/s current toward east (crossing the initial northward track);
4 = 2 + 3 + a slowly varying 0.3 N m pitch and yaw disturbance moment (60 s period), as the
shipped scenarios ``*_all.yaml``. Runs are cached per module, so each is simulated once.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_control.core import closedloop as CL
from lauv_control.core import metrics as M
from lauv_control.core.laws import law_names
from lauv_dynamics.core.current import current_ned
from lauv_dynamics.core.model import Environment, floating_depth
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.plant import PlantState
from lauv_dynamics.core.uncertainty import perturb

pytestmark = pytest.mark.unit

P = VehicleParams.default()
D = math.degrees
R = math.radians
ALL_LAWS = law_names()
LAWS = tuple(n for n in ALL_LAWS if n != "pid")   # the model-based laws; PID is the baseline
FIN = P.fin_max_rad

# heading: 0 -> 90 -> -45 -> 180 deg (scenario order), 40 s holds for the limit-cycle check
HEADING = ((0.0, 0.0), (5.0, R(90.0)), (45.0, R(-45.0)), (85.0, R(180.0)))
HEADING_T = 125.0
# the scenario's own schedule (30 s holds), used for conditions 2-4
HEADING_SC = ((0.0, 0.0), (5.0, R(90.0)), (35.0, R(-45.0)), (65.0, R(180.0)))
HEADING_SC_T = 95.0
PITCH = ((0.0, 0.0), (5.0, R(10.0)), (35.0, R(-10.0)), (65.0, 0.0))
PITCH_T = 95.0
DEPTH = ((0.0, 0.0), (5.0, 5.0), (65.0, 15.0), (135.0, 2.0))
DEPTH_T = 205.0
DEPTH_SC = ((0.0, 0.0), (5.0, 5.0), (55.0, 15.0), (115.0, 2.0))
DEPTH_SC_T = 175.0


def plant_for(cond: int):
    return perturb(P, 0.2, np.random.default_rng(1)) if cond in (2, 4) else P


def env_for(cond: int):
    if cond == 1 or cond == 2:
        return None
    vc = current_ned(0.5, R(90.0))
    amp = 0.3 if cond == 4 else 0.0

    def env(t):
        a = amp * math.sin(2.0 * math.pi * t / 60.0)
        return Environment(current_ned=vc, tau_disturbance=np.array([0, 0, 0, 0, a, a]))
    return env


_CACHE: dict = {}


def run(kind: str, law: str, cond: int = 1):
    """Cached closed-loop run: kind heading|heading_sc|pitch|depth|depth_sc|wrap."""
    key = (kind, law, cond)
    if key in _CACHE:
        return _CACHE[key]
    pp, env = plant_for(cond), env_for(cond)
    cur = env(0.0).current_ned if env else None
    if kind in ("heading", "heading_sc"):
        sched, T = (HEADING, HEADING_T) if kind == "heading" else (HEADING_SC, HEADING_SC_T)
        res = CL.run(T, pp, P, law, heading=sched, depth=((0.0, 2.0),), env=env,
                     state=CL.initial_state(pp, depth_m=2.0, current=cur))
    elif kind == "wrap":
        res = CL.run(40.0, pp, P, law, heading=((0.0, R(170.0)), (5.0, R(-170.0))),
                     depth=((0.0, 5.0),), env=env,
                     state=CL.initial_state(pp, depth_m=5.0, heading_rad=R(170.0), current=cur))
    elif kind == "pitch":
        res = CL.run(PITCH_T, pp, P, law, pitch=PITCH, env=env,
                     state=CL.initial_state(pp, depth_m=25.0, current=cur))
    else:
        sched, T = (DEPTH, DEPTH_T) if kind == "depth" else (DEPTH_SC, DEPTH_SC_T)
        res = CL.run(T, pp, P, law, depth=sched, env=env,
                     state=CL.initial_state(pp, depth_m=floating_depth(pp), current=cur))
    _CACHE[key] = res
    return res


def hold_rms(t, r, y, angle=False, last_s=10.0):
    """RMS error over the last ``last_s`` seconds of every hold after a step (steady tracking)."""
    sel = np.zeros(t.shape, bool)
    for a, b in M.holds(r, angle)[1:]:
        sel[a:b] |= t[a:b] > t[b - 1] - last_s
    return float(np.sqrt(np.mean(M.error(r[sel], y[sel], angle) ** 2)))


def heading_metrics(res):
    t, r, y = res.t, res.heading_sp, res.x[:, 5]
    return dict(ts=M.settling_times(t, r, y, angle=True), hold_rms=D(hold_rms(t, r, y, True)),
                os=M.overshoot_pct(t, r, y, angle=True),
                sse=D(M.steady_state_error(t, r, y, angle=True)),
                rms=D(M.rms_error(t, r, y, angle=True)),
                tv=M.total_variation_rate(t, res.cmd[:, 0]),
                sat=M.saturation_pct(res.cmd[:, 0], FIN))


def depth_metrics(res):
    t, r, y = res.t, res.depth_sp, res.x[:, 2]
    return dict(ts=M.settling_times(t, r, y), os=M.overshoot(t, r, y), hold_rms=hold_rms(t, r, y),
                sse=M.steady_state_error(t, r, y, from_first_step=True),
                rms=M.rms_error(t, r, y), tv=M.total_variation_rate(t, res.cmd[:, 1]),
                sat=M.saturation_pct(res.cmd[:, 1], FIN))


def hold_fin_std_deg(res, schedule, T, col):
    """Fin command std (deg) over the last 20 s of every hold after a step."""
    ends = [t for t, _ in schedule[2:]] + [T]
    out = []
    for end in ends:
        sel = (res.t > end - 20.0) & (res.t <= end - 0.02)
        out.append(D(np.std(res.cmd[sel, col])))
    return out


# --- nominal ------------------------------------------------------------------------------

@pytest.mark.parametrize("law", LAWS)
def test_nominal_heading_steps(law):
    res = run("heading", law)
    m = heading_metrics(res)
    print(f"\n{law} nominal heading: settling {['%.1f' % v for v in m['ts']]} s, overshoot "
          f"{m['os']:.2f} %, steady {m['sse']:.3f} deg")
    assert m["ts"][0] <= 20.0                       # the 90 deg step
    assert max(m["ts"]) <= 25.0                     # the 135 deg steps too
    assert m["os"] <= 5.0
    assert m["sse"] <= 0.5
    stds = hold_fin_std_deg(res, HEADING, HEADING_T, 0)
    assert max(stds) <= 0.5, stds                   # no rudder limit cycle
    assert np.max(np.abs(res.cmd[:, 0])) <= FIN + 1e-12


@pytest.mark.parametrize("law", LAWS)
def test_heading_crossing_pi_turns_20_deg(law):
    """170 -> -170 deg is a 20 deg turn to starboard through 180, not 340 deg to port."""
    res = run("wrap", law)
    psi_unwrapped = np.unwrap(res.x[:, 5])
    assert np.degrees(psi_unwrapped[-1] - psi_unwrapped[0]) == pytest.approx(20.0, abs=0.5)
    assert np.degrees(psi_unwrapped.max() - psi_unwrapped[0]) <= 21.0     # <= 5 % overshoot
    assert np.degrees(psi_unwrapped.min() - psi_unwrapped[0]) >= -0.5     # never turns to port
    t, r, y = res.t, res.heading_sp, res.x[:, 5]
    assert M.settling_time_s(t, r, y, angle=True) <= 15.0


@pytest.mark.parametrize("law", LAWS)
def test_nominal_pitch_steps(law):
    res = run("pitch", law)
    t, r, y = res.t, res.pitch_sp, res.x[:, 4]
    os_ = M.overshoot_pct(t, r, y)
    ts = M.settling_times(t, r, y)
    sse = D(M.steady_state_error(t, r, y))
    print(f"\n{law} nominal pitch: settling {['%.1f' % v for v in ts]} s, overshoot {os_:.2f} %, "
          f"steady {sse:.3f} deg")
    assert os_ <= 5.0
    assert max(ts) <= 15.0
    assert sse <= 0.2
    assert max(hold_fin_std_deg(res, PITCH, PITCH_T, 1)) <= 0.5


@pytest.mark.parametrize("law", LAWS)
def test_nominal_depth_steps(law):
    res = run("depth", law)
    m = depth_metrics(res)
    print(f"\n{law} nominal depth: settling {['%.1f' % v for v in m['ts']]} s, overshoot "
          f"{m['os']:.3f} m, steady {m['sse']:.3f} m")
    assert m["os"] <= 0.5
    assert m["sse"] <= 0.1
    assert max(hold_fin_std_deg(res, DEPTH, DEPTH_T, 1)) <= 0.5
    assert np.max(np.abs(res.theta_ref)) <= R(15.0) + 1e-12   # pitch reference limit
    assert np.max(res.x[:, 2]) < 15.5 and np.max(np.abs(res.x[:, 4])) < R(20.0)


def test_depth_loop_sign_nose_down_to_dive():
    """Going deeper needs theta < 0 (NED z down), reached with positive (nose-down) elevator."""
    res = run("depth", "smc")
    k = np.searchsorted(res.t, 8.0)
    assert res.theta_ref[k] < R(-10.0)
    assert res.x[k, 4] < 0.0
    assert np.mean(res.cmd[np.searchsorted(res.t, 5.0):np.searchsorted(res.t, 6.0), 1]) > 0.0


# --- scenario 4 -----------------------------------------------------------------------------

@pytest.mark.parametrize("law", LAWS)
def test_scenario4_heading(law):
    m = heading_metrics(run("heading_sc", law, 4))
    print(f"\n{law} scenario 4 heading: settling {['%.1f' % v for v in m['ts']]} s, overshoot "
          f"{m['os']:.2f} %, steady {m['sse']:.3f} deg")
    # measured: overshoot 0.00-0.01 %, steady 0.04-0.05 deg (0.41-0.50 % and 0.61-0.74 deg
    # without the disturbance adaptation, gamma 0)
    assert m["ts"][0] <= 25.0
    assert m["os"] <= 10.0
    assert m["sse"] <= 0.2


@pytest.mark.parametrize("law", LAWS)
def test_scenario4_depth(law):
    m = depth_metrics(run("depth_sc", law, 4))
    print(f"\n{law} scenario 4 depth: overshoot {m['os']:.3f} m, steady {m['sse']:.3f} m")
    assert m["os"] <= 0.75
    assert m["sse"] <= 0.2


@pytest.mark.parametrize("law", LAWS)
def test_scenario4_pitch(law):
    """Pitch steps +10/-10/0 deg under condition 4 (the 60 s disturbance moment): measured
    overshoot 0.00 %, worst settling 5.9 s, steady error 0.04-0.06 deg (PID 1.07 %, 4.8 s,
    0.043 deg); without the disturbance adaptation (gamma 0) 6.6-8.4 %, never settled in the 2 %
    band, 0.69-0.83 deg."""
    res = run("pitch", law, 4)
    t, r, y = res.t, res.pitch_sp, res.x[:, 4]
    os_ = M.overshoot_pct(t, r, y, angle=True)
    ts = M.settling_times(t, r, y, angle=True)
    sse = D(M.steady_state_error(t, r, y, angle=True))
    print(f"\n{law} scenario 4 pitch: settling {['%.1f' % v for v in ts]} s, overshoot {os_:.2f} %, "
          f"steady {sse:.3f} deg")
    assert os_ <= 2.0
    assert max(ts) <= 10.0
    assert sse <= 0.15


# --- sliding condition ----------------------------------------------------------------------

@pytest.mark.parametrize("cond", [1, 2])
def test_sliding_condition_outside_boundary_layer(cond):
    """s s_dot <= -eta |s| along an SMC reaching phase (|s| > phi), eta = 0.1 rad/s^2 (gains.py)."""
    from lauv_control.core.gains import default_heading_gains
    g = default_heading_gains().smc
    pp = plant_for(cond)
    x = CL.initial_state(pp, depth_m=5.0).x.copy()
    x[11] = 0.35                                   # 20 deg/s yaw rate: s0 = 0.35 = 3.5 phi
    state = PlantState(x=x, actuators=CL.initial_state(pp, depth_m=5.0).actuators)
    res = CL.run(6.0, pp, P, "smc", heading=((0.0, 0.0),), depth=((0.0, 5.0),), state=state)
    s = res.surface
    sdot = np.diff(s) / np.diff(res.t)
    sm = 0.5 * (s[1:] + s[:-1])
    # skip the first 0.3 s: the fin servo (T = 0.1 s) has not yet reached the command
    outside = (np.abs(sm) > g.phi) & (res.t[1:] > 0.3) & (np.abs(res.cmd[1:, 0]) < FIN)
    # >= 5 samples (0.1 s) checked: the disturbance estimate also adapts outside the layer (at
    # gamma phi, smc.py), which shortens the reaching phase after the servo delay to ~0.15 s
    assert outside.sum() >= 5
    eta = 0.1
    assert np.all(sm[outside] * sdot[outside] <= -eta * np.abs(sm[outside]))
    # reaches the layer within |s0| / eta (+ servo delay) and stays in it
    t_in = res.t[np.argmax(np.abs(s) <= g.phi)]
    assert t_in <= 0.3 + abs(s[0]) / eta
    assert np.all(np.abs(s[res.t > t_in + 0.5]) <= g.phi)


def _pitch_hold(law: str, gamma: float, moment, T: float):
    from dataclasses import replace
    from lauv_control.core.gains import default_pitch_gains
    g = default_pitch_gains()
    g = g.with_laws(**{n: replace(g.laws[n], gamma=gamma) for n in LAWS})
    return CL.run(T, P, P, law, pitch=((0.0, 0.0),), pitch_gains=g,
                  env=lambda t: Environment(tau_disturbance=np.array([0, 0, 0, 0, moment(t), 0])),
                  state=CL.initial_state(P, depth_m=25.0))


@pytest.mark.parametrize("law", LAWS)
def test_disturbance_adaptation_identifies_a_constant_pitch_moment(law):
    """Constant 0.3 N m pitch moment, nominal plant, pitch held at 0 deg: the adapted d_hat
    (smc.py / mss.py) converges to the moment's pitch acceleration, M^-1[q, M] * 0.3 N m from the
    diving rows of the reduced mass matrix (0.1429 rad/s^2; measured equal to 4 digits)."""
    from lauv_dynamics.core import reduced
    d_true = float(np.linalg.inv(reduced.diving_mass(P))[1, 1] * 0.3)
    res = _pitch_hold(law, 10.0, lambda t: 0.3, 40.0)
    assert abs(res.laws["pitch"].d_hat / d_true - 1.0) <= 0.01
    assert D(float(np.max(np.abs(res.x[res.t >= 30.0, 4])))) <= 0.01


@pytest.mark.parametrize("law", LAWS)
def test_disturbance_adaptation_follows_a_slowly_varying_moment(law):
    """The *_all scenarios' 0.3 N m, 60 s sinusoidal pitch moment, pitch held at 0 deg: the
    integral of e alone lags it; with the adapted d_hat the error is a fraction of that.
    Measured mean |pitch error| over 20-120 s, gamma 10 / 0: smc 0.027 / 0.49 deg, mss and dsc
    0.023 / 0.41 deg."""
    moment = lambda t: 0.3 * math.sin(2.0 * math.pi * t / 60.0)   # noqa: E731
    errs = {}
    for gamma in (10.0, 0.0):
        res = _pitch_hold(law, gamma, moment, 120.0)
        errs[gamma] = D(float(np.mean(np.abs(res.x[res.t >= 20.0, 4]))))
    print(f"\n{law}: mean |pitch error| 20-120 s {errs[10.0]:.4f} deg with gamma, {errs[0.0]:.4f} without")
    assert errs[10.0] <= 0.05
    assert errs[0.0] >= 10.0 * errs[10.0]


def test_switching_gain_from_reachability():
    from lauv_control.core.gains import default_heading_gains
    from lauv_control.core.smc import switching_gain
    assert switching_gain(0.25, 0.1) == pytest.approx(0.35)
    k = switching_gain(0.25, 0.1, beta=1.2, u_eq_max=0.3)
    assert k == pytest.approx(1.2 * 0.35 + 0.2 * 0.3)
    assert default_heading_gains().smc.k >= k


# --- PID tuning and the comparison table ----------------------------------------------------

def test_pid_settling_within_10pct_of_smc():
    ts_smc = heading_metrics(run("heading", "smc"))["ts"][0]
    ts_pid = heading_metrics(run("heading", "pid"))["ts"][0]
    print(f"\nnominal 90 deg settling: SMC {ts_smc:.2f} s, PID {ts_pid:.2f} s")
    assert abs(ts_pid / ts_smc - 1.0) <= 0.10


def test_comparison_table(capsys):
    """Conditions 2, 3, 4: RMS error and fin total variation per law (printed)."""
    rows = []
    for cond in (2, 3, 4):
        for law in ALL_LAWS:
            h = heading_metrics(run("heading_sc", law, cond))
            d = depth_metrics(run("depth_sc", law, cond))
            rows.append((cond, law, h, d))
    lines = ["", "RMS = docs/design.md RMS of setpoint - truth over the run; hold = RMS over the last 10 s"
             " of each hold; TV = fin total variation rate",
             "cond law  | hdg RMS deg  hold deg  rudder TV rad/s  ts90 s | depth RMS m  hold m  "
             "elev TV rad/s  os m", "-" * 104]
    for cond, law, h, d in rows:
        lines.append(f"{cond:>4} {law:<4} | {h['rms']:11.2f}  {h['hold_rms']:8.3f}  {h['tv']:15.4f}  "
                     f"{h['ts'][0]:6.1f} | {d['rms']:11.3f}  {d['hold_rms']:6.3f}  {d['tv']:13.4f}  "
                     f"{d['os']:5.3f}")
    with capsys.disabled():
        print("\n".join(lines))
    for cond, law, h, d in rows:
        assert math.isfinite(h["rms"]) and math.isfinite(d["rms"])
        assert h["rms"] < 60.0 and d["rms"] < 6.0
        assert h["hold_rms"] < 1.5 and d["hold_rms"] < 0.2
        assert h["tv"] < 0.1 and d["tv"] < 0.1          # no chattering in any law
