"""Bias states of the navigation filter: AHRS heading bias b_psi and DVL scale factor k.

Core checks on hand-computable inputs (``lauv_observer.core.navigation``):

- a straight dead-reckoning leg of length L over ground: the cross-track variance grows by exactly
  (L sigma_b)^2 and the along-track one by (L sigma_k)^2 over the 4-state filter's, with
  cov(e, b_psi) = -L sigma_b^2 (G constant, so the sum of G P_bb G^T terms is (sum G) P_bb (sum G)^T);
- a GPS fix is the full 6-state Joseph update of [s, b]; the DVL current update that with the
  b rows of the gain 0 (Schmidt); fixes on a turning leg find the true b;
- Gauss-Markov b: P_bb stays the prior, the leg's variance is the discrete sum of its correlations;
- zero sigmas: no consider block (the 4-state code path) and the outputs' yaw-position covariance 0;
- a short realistic-sensor twin run: attitude and position NEES fractions inside [0.85, 1] with
  the considered sigmas, and far outside without them.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lauv_msgs_py.core.errors import ParameterError
from lauv_observer.core import navigation as nav
from lauv_observer.core.params import NavigationParams

pytestmark = pytest.mark.unit

SIG_B = math.radians(1.0)
SIG_K = 0.005


def _params(sb=SIG_B, sk=SIG_K) -> NavigationParams:
    return NavigationParams(heading_bias_sigma_rad=sb, dvl_scale_sigma=sk)


def _leg(p: NavigationParams, v=(1.2, 0.0), dt=0.02, n=5000) -> nav.NavState:
    s = nav.NavState.initial((0.0, 0.0), p)
    for _ in range(n):
        s = nav.predict(s, np.array(v), dt, p, over_ground=True)
    return s


def test_straight_leg_cross_track_sigma_grows_as_distance_times_heading_bias_sigma():
    dt, n, speed = 0.02, 5000, 1.2
    L = speed * dt * n                                    # 120 m north
    base = _leg(NavigationParams(), dt=dt, n=n)
    cons = _leg(_params(), dt=dt, n=n)
    assert base.P_xb is None
    d = cons.P - base.P
    # east = cross-track (heading bias), north = along-track (scale factor)
    assert d[1, 1] == pytest.approx((L * SIG_B) ** 2, rel=1e-9)
    assert d[0, 0] == pytest.approx((L * SIG_K) ** 2, rel=1e-9)
    assert abs(d[0, 1]) < 1e-12 and np.allclose(d[2:, :], 0.0, atol=1e-15)
    assert cons.P_xb[1, 0] == pytest.approx(-L * SIG_B ** 2, rel=1e-9)
    assert cons.P_xb[0, 1] == pytest.approx(-L * SIG_K ** 2, rel=1e-9)
    assert math.sqrt(cons.P[1, 1]) > 0.99 * L * SIG_B      # 2.09 m after 120 m: the bias dominates
    # heading east instead: the roles of the axes swap
    east = _leg(_params(), v=(0.0, speed), dt=dt, n=n)
    base_e = _leg(NavigationParams(), v=(0.0, speed), dt=dt, n=n)
    assert east.P[0, 0] - base_e.P[0, 0] == pytest.approx((L * SIG_B) ** 2, rel=1e-9)
    assert east.P_xb[0, 0] == pytest.approx(L * SIG_B ** 2, rel=1e-9)


def test_water_relative_dead_reckoning_has_no_scale_factor_term():
    p = _params()
    s = nav.NavState.initial((0.0, 0.0), p)
    b = nav.NavState.initial((0.0, 0.0), NavigationParams())
    for _ in range(1000):
        s = nav.predict(s, np.array([1.0, 0.0]), 0.02, p, over_ground=False)
        b = nav.predict(b, np.array([1.0, 0.0]), 0.02, NavigationParams(), over_ground=False)
    assert s.P[0, 0] == pytest.approx(b.P[0, 0], rel=1e-12)     # along-track: no k
    assert s.P[1, 1] - b.P[1, 1] == pytest.approx((20.0 * SIG_B) ** 2, rel=1e-9)
    assert np.all(s.P_xb[:, 1] == 0.0)


def _full_joseph(state: nav.NavState, H, Hb, R, estimate_b: bool):
    """The 6-state [s, b] Kalman update in Joseph form, the b rows of the gain set to 0 unless
    ``estimate_b`` (the Schmidt filter): (K, P_xx, P_xb, P_bb)."""
    Pf = np.block([[state.P, state.P_xb], [state.P_xb.T, state.P_bb]])
    Hf = np.hstack([H, Hb])
    Kf = Pf @ Hf.T @ np.linalg.inv(Hf @ Pf @ Hf.T + R)
    if not estimate_b:
        Kf[4:, :] = 0.0
    A = np.eye(6) - Kf @ Hf
    Pn = A @ Pf @ A.T + Kf @ R @ Kf.T
    return Kf, Pn[:4, :4], Pn[:4, 4:], Pn[4:, 4:]


def test_gps_fix_estimates_b_and_the_current_update_treats_it_as_a_consider_parameter():
    p = _params()
    s = _leg(p, v=(0.8, 0.9), n=3000)
    s = dataclasses.replace(s, s=np.array([96.0, 108.0, 0.1, -0.2]), b=np.array([0.004, -0.001]))
    # GPS fix (b not in z): the full Kalman update of [s, b]
    z = np.array([97.0, 107.0])
    H = np.hstack([np.eye(2), np.zeros((2, 2))])
    K, Pxx, Pxb, Pbb = _full_joseph(s, H, np.zeros((2, 2)), p.gps_sigma_m ** 2 * np.eye(2), True)
    g, ok = nav.update_gps(s, z, p)
    assert ok
    y = z - s.s[:2]
    np.testing.assert_allclose(g.P, Pxx, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(g.P_xb, Pxb, rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(g.P_bb, Pbb, rtol=1e-10, atol=1e-18)
    np.testing.assert_allclose(g.s, s.s + K[:4] @ y, rtol=1e-12)
    np.testing.assert_allclose(g.b, s.b + K[4:] @ y, rtol=1e-12)
    assert g.P_bb[0, 0] < s.P_bb[0, 0]
    # current measurement from the DVL (b in z: H_b = [J (v_g - v_w), v_g]): b not updated
    vg, vw = np.array([0.8, 0.9]), np.array([0.75, 0.6])
    dt = 0.2
    c = nav.update_current(s, vg, vw, p, dt)
    zc = vg - vw
    Hc = np.hstack([np.zeros((2, 2)), np.eye(2)])
    Hb = np.array([[-zc[1], vg[0]], [zc[0], vg[1]]])
    sig2 = (p.model_velocity_sigma_mps ** 2 + p.dvl_sigma_mps ** 2) * max(1.0, p.model_velocity_tau_s / dt)
    K, Pxx, Pxb, Pbb = _full_joseph(s, Hc, Hb, sig2 * np.eye(2), False)
    np.testing.assert_allclose(c.P, Pxx, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(c.P_xb, Pxb, rtol=1e-9, atol=1e-16)
    np.testing.assert_array_equal(Pbb, s.P_bb)
    assert c.P_bb is s.P_bb and c.b is s.b
    np.testing.assert_allclose(c.s, s.s + K[:4] @ (zc - s.s[2:] - Hb @ s.b), rtol=1e-12)


def test_gps_fixes_on_a_turning_leg_find_the_true_biases():
    """Truth: constant b_psi = 0.75 deg, k = 0.005; the filter dead-reckons the DVL velocity
    (1 + k) R(b_psi) v and gets a 1.5 m fix every second, heading +-90 deg every 60 s."""
    p = _params(sb=math.radians(0.75), sk=0.005)
    b_true, k_true = math.radians(0.75), 0.005
    rng = np.random.default_rng(7)
    s = nav.NavState.initial((0.0, 0.0), p)
    x = np.zeros(2)
    dt, U = 0.02, 1.2
    for i in range(int(600.0 / dt)):
        t = i * dt
        psi = math.radians((0.0, 90.0, 180.0, 270.0)[int(t // 60.0) % 4])
        v = U * np.array([math.cos(psi), math.sin(psi)])
        cb, sb = math.cos(b_true), math.sin(b_true)
        v_m = (1.0 + k_true) * np.array([cb * v[0] - sb * v[1], sb * v[0] + cb * v[1]])
        x = x + v * dt
        s = nav.predict(s, v_m, dt, p, over_ground=True)
        if i % 50 == 49:
            s, ok = nav.update_gps(s, x + p.gps_sigma_m * rng.standard_normal(2), p)
            assert ok
    sig = np.sqrt(np.diag(s.P_bb))
    assert sig[0] < 0.2 * p.heading_bias_sigma_rad and sig[1] < 0.5 * p.dvl_scale_sigma
    assert abs(s.b[0] - b_true) < 3.0 * sig[0] and abs(s.b[1] - k_true) < 3.0 * sig[1]
    assert abs(s.b[0] - b_true) < 0.3 * b_true
    # a sign error in G or in the velocity correction drives the estimate away from the truth
    assert s.b[0] > 0.0


def test_gauss_markov_biases_keep_the_prior_and_decorrelate_the_leg():
    tau, dt, n, speed = 50.0, 0.02, 5000, 1.2
    p = dataclasses.replace(_params(), bias_correlation_time_s=tau)
    base = _leg(NavigationParams(), dt=dt, n=n)
    s = _leg(p, dt=dt, n=n)
    np.testing.assert_allclose(s.P_bb, np.diag([SIG_B ** 2, SIG_K ** 2]), rtol=1e-12)
    # var of the sum of n steps of a stationary discrete Gauss-Markov b: sigma^2 dt^2 v^2
    # (n + 2 sum_m (n - m) phi^m)
    phi = math.exp(-dt / tau)
    m = np.arange(1, n)
    gm = n + 2.0 * float(np.sum((n - m) * phi ** m))
    assert s.P[1, 1] - base.P[1, 1] == pytest.approx((SIG_B * dt * speed) ** 2 * gm, rel=1e-9)
    assert s.P[1, 1] - base.P[1, 1] < 0.7 * (SIG_B * speed * dt * n) ** 2    # less than the constant's


def test_reset_by_rejected_fixes_decorrelates_the_position_from_b():
    p = _params()
    s0 = _leg(p, v=(0.8, 0.9), n=2000)
    assert np.all(s0.P_xb[:2] != 0.0)
    far = s0.s[:2] + np.array([200.0, 0.0])
    s = s0
    for _ in range(p.gps_reset_count):
        s, _ = nav.update_gps(s, far, p)
    assert s.position_resets == 1
    assert np.all(s.P_xb[:2] == 0.0)
    np.testing.assert_array_equal(s.P_xb[2:], s0.P_xb[2:])
    assert s.P[0, 0] == p.gps_sigma_m ** 2


def test_zero_sigmas_keep_the_four_state_filter_and_the_output_blocks():
    from lauv_dynamics.core.params import vehicle_from_parameter
    from lauv_observer.core.estimator import Estimator
    from lauv_observer.core.params import ObserverParams

    assert nav.NavState.initial((0.0, 0.0), NavigationParams()).P_xb is None
    # one sigma alone switches the block on
    assert nav.NavState.initial((0.0, 0.0), _params(sk=0.0)).P_bb[1, 1] == 0.0
    vp = vehicle_from_parameter("")
    for cfg, on in ((ObserverParams(), False),
                    (dataclasses.replace(ObserverParams(), navigation=_params()), True)):
        est = Estimator(vp, cfg)
        s = est.initial(0.0, eta=[0.0, 0.0, 2.0, 0.0, 0.0, 0.3], u=1.2)
        assert (s.nav.P_xb is not None) == on
        # the navigation state of a 40 m leg north-east (the estimator's output reads it)
        s = dataclasses.replace(s, nav=_leg(cfg.navigation, v=(0.8, 0.9), n=2000))
        eta, _, pose, _ = est.output(s)
        base_yaw = cfg.heading_sigma_rad ** 2 + est._covs(s)[0][2, 2]
        assert eta[5] == s.steering.x[2]
        if on:
            assert pose[5, 5] == pytest.approx(base_yaw + SIG_B ** 2, rel=1e-12)
            s_b = dataclasses.replace(s, nav=dataclasses.replace(s.nav, b=np.array([0.01, 0.0])))
            assert est.output(s_b)[0][5] == pytest.approx(s.steering.x[2] - 0.01, abs=1e-15)
            np.testing.assert_array_equal(pose[:2, 5], -s.nav.P_xb[:2, 0])
            assert abs(pose[1, 5]) > 0.0 and np.all(np.linalg.eigvalsh(pose) > -1e-15)
        else:
            assert s.nav.P_xb is None and pose[5, 5] == base_yaw
            assert np.all(pose[:2, 5] == 0.0)


@pytest.mark.parametrize("key,value", [("heading_bias_sigma_deg", -0.1), ("dvl_scale_sigma", 0.5),
                                       ("bias_correlation_time_s", -1.0)])
def test_bad_bias_parameter_names_the_key(key, value):
    from lauv_observer.core.params import observer_params_from

    with pytest.raises(ParameterError) as e:
        observer_params_from({key: value})
    assert e.value.key == key


def test_realistic_sensor_twin_nees_in_bounds_only_with_the_considered_sigmas():
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.twinrun import run_twin

    sc = load_scenario("heading_submerged_dr_realistic").with_changes(seed=2, duration_s=20.0)
    assert sc.overrides["lauv_observer"] == {"heading_bias_sigma_deg": 0.75, "dvl_scale_sigma": 0.005,
                                             "bias_correlation_time_s": 200.0}
    obs = run_twin(sc, None, write=False)["report"]["observer"]
    assert 0.85 <= obs["nees_attitude_fraction_in_95"] <= 1.0
    assert 0.85 <= obs["nees_position_fraction_in_95"] <= 1.0
    off = run_twin(dataclasses.replace(sc, overrides={}), None, write=False)["report"]["observer"]
    assert off["nees_attitude_fraction_in_95"] < 0.5
