"""Control: what the vehicle's fin authority allows, on the in-process closed loop
(lauv_control.core.closedloop, plant core, TRUE-state feedback; the model figures from
lauv_control.core.authority).

1. Disturbance margin: a constant yaw (pitch) moment up to 90 % of the one that saturates the
   rudder (elevator) in steady state is held by every sliding-mode law; the moment comes from
   the nominal reduced model (steady state at zero rate and angle held, full fin).
2. Heading reference filter derived from the turn authority: a 90 deg step settles (2 %) in
   <= 9 s nominal and <= 11 s under condition 4, overshoot <= 2 %, rudder total variation
   <= 1.5 x the PID's in the same run; also on the two +/-20 % plants of the Monte Carlo seeds
   1-10 that turn slowest at full rudder (with their Monte Carlo current direction).

Condition 4 is the one of the shipped ``*_all`` scenarios (config/scenarios, realised by
lauv_bringup.core.scenario.condition_parameters): plant coefficients perturbed by
``uncertainty`` with the scenario's seed, a constant current, and a sinusoidal pitch and yaw
moment; without sensor noise here (true-state feedback).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_bringup.core.scenario import list_scenarios
from lauv_bringup.montecarlo import draw_current_direction
from lauv_control.core import closedloop as CL
from lauv_control.core.authority import nomoto, saturating_moment, steady_turn, turn_rudder
from lauv_control.core import metrics as M
from lauv_control.core.common import AxisModel, adapt_disturbance
from lauv_control.core.gains import default_heading_gains
from lauv_dynamics.core.current import current_ned
from lauv_dynamics.core.model import Environment
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.uncertainty import perturb

pytestmark = pytest.mark.unit

P = VehicleParams.default()
FIN = P.fin_max_rad
SM_LAWS = ("smc", "mss", "dsc")
R = math.radians


# --- model figures --------------------------------------------------------------------------

def test_model_figures():
    """Full rudder turns the nominal plant at 17.4 deg/s at 1.2 m/s; it holds ~3.9 N m of yaw."""
    _, r = steady_turn(FIN)
    assert abs(math.degrees(r)) == pytest.approx(17.4, abs=0.05)
    assert abs(saturating_moment("heading")) == pytest.approx(3.92, abs=0.01)


# --- disturbance adaptation -----------------------------------------------------------------

def test_adaptation_outside_the_layer_bounded_rate_projection_and_freeze():
    phi, gamma, dt = 0.1, 10.0, 0.02
    assert adapt_disturbance(0.0, 0.05, phi, gamma, 1.0, dt, False) == pytest.approx(gamma * 0.05 * dt)
    # outside the layer: rate gamma phi, whatever |s|
    assert adapt_disturbance(0.0, 3.0, phi, gamma, 1.0, dt, False) == pytest.approx(gamma * phi * dt)
    assert adapt_disturbance(0.0, -3.0, phi, gamma, 1.0, dt, False) == pytest.approx(-gamma * phi * dt)
    assert adapt_disturbance(0.999, 3.0, phi, gamma, 1.0, dt, False) == 1.0      # projection
    assert adapt_disturbance(0.3, 3.0, phi, gamma, 1.0, dt, True) == 0.3         # fin saturated
    assert adapt_disturbance(0.3, 3.0, phi, 0.0, 1.0, dt, False) == 0.3          # gamma 0: off


@pytest.mark.parametrize("axis", ["heading", "pitch"])
def test_authority_bound_covers_the_saturating_moment(axis):
    """The projection bound d_margin * authority exceeds the d_hat that holds the saturating
    moment on the nominal plant (rate-equation acceleration, measured in the loop below)."""
    m = AxisModel(axis, P)
    x = CL.initial_state(P).x
    g = default_heading_gains().smc
    res = _hold("smc", axis, 0.9 * saturating_moment(axis))
    assert abs(res.laws[axis].d_hat) < m.authority(x, FIN) <= g.d_margin * m.authority(x, FIN)


_HOLD: dict = {}


def _hold(law: str, axis: str, moment: float, T: float = 40.0):
    key = (law, axis, round(moment, 6))
    if key not in _HOLD:
        tau = np.zeros(6)
        tau[5 if axis == "heading" else 4] = moment
        env = Environment(tau_disturbance=tau)
        if axis == "heading":
            _HOLD[key] = CL.run(T, P, P, law, heading=((0.0, 0.0),), depth=((0.0, 5.0),), env=env,
                                state=CL.initial_state(P, depth_m=5.0))
        else:
            _HOLD[key] = CL.run(T, P, P, law, pitch=((0.0, 0.0),), env=env,
                                state=CL.initial_state(P, depth_m=25.0))
    return _HOLD[key]


@pytest.mark.parametrize("axis", ["heading", "pitch"])
@pytest.mark.parametrize("law", SM_LAWS)
@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9])
def test_constant_moment_held_up_to_90pct_of_the_saturating_one(law, axis, fraction):
    """A constant moment of ``fraction`` x the saturating one from t = 0, angle held at 0: over
    the last 5 s of 40 s the angle error stays within 0.2 deg and the fin is inside its limit,
    carrying about ``fraction`` of it (no false equilibrium with spare fin)."""
    col, ang = (0, 5) if axis == "heading" else (1, 4)
    res = _hold(law, axis, fraction * saturating_moment(axis))
    last = res.t >= res.t[-1] - 5.0
    err = math.degrees(float(np.max(np.abs(res.x[last, ang]))))
    fin = float(np.max(np.abs(res.cmd[last, col])))
    print(f"\n{law} {axis} {fraction:.1f} x {saturating_moment(axis):.2f} N m: error {err:.3f} deg, "
          f"fin {math.degrees(fin):.1f} deg, d_hat {res.laws[axis].d_hat:.3f} rad/s^2")
    assert err <= 0.2
    assert fin < FIN - R(0.5)
    assert fin >= 0.8 * fraction * FIN


# --- heading reference filter ---------------------------------------------------------------

def test_reference_limits_derived_from_the_turn_authority():
    """rate_max <= 0.75 of the full-rudder turn rate; the Nomoto rudder at the end of the
    spin-up, delta_ss(rate_max) + T accel_max / K, <= 0.85 fin_max (gains.py)."""
    g = default_heading_gains().reference
    _, r_max = steady_turn(FIN)
    assert g.rate_max <= 0.75 * abs(r_max) + 1e-9
    K, T = nomoto()
    spin_up = abs(turn_rudder(g.rate_max)) + T * g.accel_max / abs(K)
    assert spin_up <= 0.85 * FIN
    assert g.zeta >= 1.0                 # x_d itself never overshoots


def _cond4():
    conds = {s.name: s for s in list_scenarios() if s.name.endswith("_all")}
    assert conds, "no *_all scenario (condition 4)"
    sc = next(iter(conds.values()))
    assert all(s.conditions == sc.conditions and s.seed == sc.seed for s in conds.values())
    return sc.conditions, sc.seed


def _env4(mc_seed: int | None = None):
    """(plant, env) of condition 4: the scenario's seed, or, with ``mc_seed`` i, the Monte Carlo
    draw of seed i (plant from seed i, current direction ``draw_current_direction(i)``)."""
    c, seed = _cond4()
    direction = c.current_direction_deg
    if mc_seed is not None:
        seed, direction = mc_seed, draw_current_direction(mc_seed)
    vc = current_ned(c.current_speed_mps, R(direction))
    amp, period = c.disturbance_n_m, c.disturbance_period_s

    def env(t):
        a = amp * math.sin(2.0 * math.pi * t / period)
        return Environment(current_ned=vc, tau_disturbance=np.array([0, 0, 0, 0, a, a]))
    return perturb(P, c.uncertainty, np.random.default_rng(seed)), env


def weakest_turn_seeds(n: int = 2, seeds=range(1, 11)) -> list:
    """The ``n`` Monte Carlo seeds whose +/-20 % plant has the lowest full-rudder turn rate
    at 1.2 m/s (the worst cases for a turn at the reference's rate limit)."""
    c, _ = _cond4()
    rate = {i: abs(steady_turn(FIN, perturb(P, c.uncertainty, np.random.default_rng(i)))[1]) for i in seeds}
    return sorted(seeds, key=rate.get)[:n]


STEP = ((0.0, 0.0), (5.0, R(90.0)))
_STEP: dict = {}


def _step(law: str, cond, heading_gains=None):
    """Metrics of the 90 deg step: cond 1 (nominal), 4 (the scenario's seed) or ("mc", i)."""
    key = (law, cond, heading_gains)
    if key not in _STEP:
        if cond == 1:
            pp, env = P, None
        else:
            pp, env = _env4(cond[1] if isinstance(cond, tuple) else None)
        cur = env(0.0).current_ned if env else None
        res = CL.run(30.0, pp, P, law, heading=STEP, depth=((0.0, 2.0),), env=env, heading_gains=heading_gains,
                     state=CL.initial_state(pp, depth_m=2.0, current=cur))
        t, r, y = res.t, res.heading_sp, res.x[:, 5]
        _STEP[key] = dict(ts=M.settling_times(t, r, y, angle=True)[0],
                          os=M.overshoot_pct(t, r, y, angle=True),
                          tv=M.total_variation_rate(t, res.cmd[:, 0]),
                          sat=M.saturation_pct(res.cmd[:, 0], FIN))
    return _STEP[key]


@pytest.mark.parametrize("cond,ts_max", [(1, 9.0), (4, 11.0)])
@pytest.mark.parametrize("law", SM_LAWS)
def test_90_deg_step_settling_overshoot_and_rudder_activity(law, cond, ts_max):
    m, pid = _step(law, cond), _step("pid", cond)
    print(f"\n{law} condition {cond}: 90 deg step settles in {m['ts']:.2f} s (PID {pid['ts']:.2f}), "
          f"overshoot {m['os']:.2f} %, rudder TV {m['tv']:.4f} rad/s = {m['tv'] / pid['tv']:.2f} x PID, "
          f"saturated {m['sat']:.1f} %")
    assert m["ts"] <= ts_max
    assert m["os"] <= 2.0
    assert m["tv"] <= 1.5 * pid["tv"]


@pytest.mark.parametrize("rank", [0, 1])
@pytest.mark.parametrize("law", SM_LAWS)
def test_90_deg_step_on_the_weakest_plants_of_the_monte_carlo(law, rank):
    """Condition 4 with the two +/-20 % plants of seeds 1-10 that turn slowest at full rudder
    (and their Monte Carlo current direction): settles in <= 11 s, overshoot <= 2 %, rudder TV
    <= 1.5 x the PID's."""
    seed = weakest_turn_seeds()[rank]
    m, pid = _step(law, ("mc", seed)), _step("pid", ("mc", seed))
    print(f"\n{law} condition 4 seed {seed}: 90 deg step settles in {m['ts']:.2f} s (PID {pid['ts']:.2f}), "
          f"overshoot {m['os']:.2f} %, rudder TV {m['tv'] / pid['tv']:.2f} x PID, saturated {m['sat']:.1f} %")
    assert m["ts"] <= 11.0
    assert m["os"] <= 2.0
    assert m["tv"] <= 1.5 * pid["tv"]
