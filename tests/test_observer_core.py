"""Sliding-mode observer core: observability, gains, switching term, parameters (no simulation)."""
import math
from dataclasses import replace as dc_replace

import numpy as np
import pytest

from lauv_dynamics.core import reduced
from lauv_dynamics.core.params import VehicleParams
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import STEER_PSI
from lauv_observer.core import smo
from lauv_observer.core.params import ObserverParams, SteeringGains

pytestmark = pytest.mark.unit

P = VehicleParams.default()
CFG = ObserverParams()


@pytest.mark.parametrize("u", [0.0, 0.6, 1.2, 1.6])
def test_steering_observable_from_heading(u):
    """rank [C; CA; CA^2] = 3 for (v, r, psi) with y = psi, and 4 with the yaw disturbance."""
    lin = reduced.steering_linear(P, u)
    assert smo.observability_rank(lin.A, smo.C_STEERING) == 3
    A, C = smo.augment(lin.A, smo.C_STEERING, 1)
    assert smo.observability_rank(A, C) == 4


@pytest.mark.parametrize("u", [0.0, 0.6, 1.2, 1.6])
def test_diving_observable_from_pitch_and_depth(u):
    lin = reduced.diving_linear(P, u)
    assert smo.observability_rank(lin.A, smo.C_DIVING) == 4
    A, C = smo.augment(lin.A, smo.C_DIVING, 1)
    assert smo.observability_rank(A, C) == 5


def test_depth_unobservable_from_pitch_alone_at_rest():
    """The rank test is not vacuous: at u = 0 pitch alone says nothing about z (rank 3 < 4)."""
    lin = reduced.diving_linear(P, 0.0)
    assert smo.observability_rank(lin.A, smo.C_DIVING[:1]) == 3
    with pytest.raises(ParameterError, match="not observable"):
        smo.luenberger_gain(lin.A, smo.C_DIVING[:1], (-1.0, -2.0, -3.0, -4.0))


@pytest.mark.parametrize("kind", ["steering", "diving"])
def test_gains_place_the_poles(kind):
    gains = CFG.steering if kind == "steering" else CFG.diving
    d = smo.design_at(kind, 1.2, P, gains)
    lin = reduced.steering_linear(P, 1.2) if kind == "steering" else reduced.diving_linear(P, 1.2)
    C = smo.C_STEERING if kind == "steering" else smo.C_DIVING
    A, C = smo.augment(lin.A, C, 1)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A - d.L @ C).real), np.sort(gains.poles), atol=1e-6)
    inside = d.L + d.K / d.phi[None, :]
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A - inside @ C).real),
                               np.sort(gains.sliding_poles), atol=1e-6)


def test_switching_term_is_bounded_and_zero_scale_is_luenberger():
    d = smo.design_at("steering", 1.2, P, CFG.steering)
    big = np.array([math.radians(60.0)])
    sw = smo.injection(big, d) - d.L @ big
    np.testing.assert_allclose(sw, d.K[:, 0])          # saturated: exactly K outside the layer
    tiny = np.array([1e-4])
    np.testing.assert_allclose(smo.injection(tiny, d), (d.L + d.K / d.phi) @ tiny)
    g0 = dc_replace(CFG.steering, switching_scale=0.0)
    d0 = smo.design_at("steering", 1.2, P, g0)
    np.testing.assert_array_equal(d0.K, 0.0)


def test_heading_innovation_wraps():
    x = np.array([0.0, 0.0, math.radians(179.0), 0.0])
    e = smo.steering_innovation(x, math.radians(-179.0))
    assert e[0] == pytest.approx(math.radians(2.0))


def test_correct_returns_new_array():
    d = smo.design_at("steering", 1.2, P, CFG.steering)
    x = np.array([0.1, 0.05, 0.3, 0.0])
    x0 = x.copy()
    y = smo.correct(x, np.array([0.01]), d, 0.02)
    assert y is not x
    np.testing.assert_array_equal(x, x0)


@pytest.mark.parametrize("kw,key", [
    (dict(pole_2=2.0), "pole_2"),
    (dict(pole_2=-1.0), "pole_2"),                       # = pole_1: not distinct
    (dict(sliding_pole_3=0.0), "sliding_pole_3"),
    (dict(boundary_layer_rad=0.0), "boundary_layer_rad"),
    (dict(switching_scale=-1.0), "switching_scale"),
])
def test_bad_gains_raise_named_parameter_error(kw, key):
    base = dict(pole_1=-1.0, pole_2=-2.0, pole_3=-3.0, pole_4=-4.0, boundary_layer_rad=0.01)
    base.update(kw)
    with pytest.raises(ParameterError, match=key):
        SteeringGains(**base)


def test_from_mapping_converts_degrees_and_names_the_bad_pole():
    cfg = ObserverParams.from_mapping({"steering_boundary_layer_deg": 1.0, "heading_floor_sigma_deg": 2.0,
                                       "diving_pole_5": -7, "roll_pole_2": -9.0})
    assert cfg.steering.boundary_layer == (math.radians(1.0),)
    assert cfg.heading_sigma_rad == pytest.approx(math.radians(2.0))
    assert cfg.diving.poles == (-0.8, -2.0, -3.0, -4.0, -7.0) and cfg.roll_poles == (-6.0, -9.0, -8.0)
    for key, value in (("steering_pole_3", -1.2), ("diving_sliding_pole_1", 0.5), ("roll_pole_3", -6.0)):
        with pytest.raises(ParameterError) as ei:
            ObserverParams.from_mapping({key: value})
        assert ei.value.key == key


def test_from_mapping_switching_level_and_noise_settings():
    cfg = ObserverParams.from_mapping({
        "steering_model_error_rel": 0.3, "steering_switching_margin_rad_s2": 0.02,
        "steering_max_level": 2.0, "steering_innovation_tau_s": 1.0, "steering_innovation_layer_deg": 0.2,
        "diving_model_error_rel": 0.1, "diving_switching_margin_rad_s2": 0.05, "diving_max_level": 0.5,
        "yaw_sigma_deg": 1.0, "attitude_sigma_deg": 0.2, "depth_sigma_m": 0.03, "gyro_sigma_deg_s": 0.1})
    st, dv = cfg.steering, cfg.diving
    assert (st.model_error_rel, st.switching_margin, st.max_level, st.innovation_tau_s) == (0.3, 0.02, 2.0, 1.0)
    assert st.innovation_layer[0] == pytest.approx(math.radians(0.2))
    assert (dv.model_error_rel, dv.switching_margin, dv.max_level) == (0.1, 0.05, 0.5)
    assert cfg.heading_noise_rad == pytest.approx(math.radians(1.0))
    assert cfg.pitch_noise_rad == pytest.approx(math.radians(0.2))
    assert cfg.gyro_noise_rad_s == pytest.approx(math.radians(0.1))
    assert cfg.depth_noise_m == 0.03
    base = ObserverParams()
    assert ObserverParams.from_mapping({}) == base


@pytest.mark.parametrize("key,value", [
    ("steering_model_error_rel", -0.1), ("diving_model_error_rel", 11.0),
    ("steering_switching_margin_rad_s2", -1.0), ("diving_max_level", 5.0),
    ("steering_innovation_tau_s", -0.5), ("steering_innovation_layer_deg", 0.0), ("steering_model_noise_time_s", -1.0),
    ("yaw_sigma_deg", 0.0), ("gyro_sigma_deg_s", float("nan")), ("depth_sigma_m", -0.01),
    ("diving_boundary_layer_depth_m", 0.0), ("steering_switching_scale", "x"),
])
def test_from_mapping_bad_value_names_the_node_parameter(key, value):
    with pytest.raises(ParameterError) as ei:
        ObserverParams.from_mapping({key: value})
    assert ei.value.key == key


def test_from_mapping_adaptation_and_dead_zone_settings():
    cfg = ObserverParams.from_mapping({"steering_adapt": True, "steering_adapt_random_walk": 0.01,
                                       "steering_deadzone_sigma": 1.5, "steering_noise_tau_s": 2.0})
    st = cfg.steering
    assert (st.adapt, st.adapt_random_walk, st.deadzone_sigma, st.noise_tau_s) == (True, 0.01, 1.5, 2.0)


@pytest.mark.parametrize("key,value", [
    ("steering_adapt", 1), ("steering_adapt_random_walk", -0.1), ("steering_deadzone_sigma", -1.0),
    ("steering_noise_tau_s", float("inf")),
])
def test_adaptation_bad_value_names_the_node_parameter(key, value):
    with pytest.raises(ParameterError) as ei:
        ObserverParams.from_mapping({key: value})
    assert ei.value.key == key


def test_steering_regressor_is_the_fin_and_yaw_damping_terms():
    """x_dot(theta) - x_dot(0) = Phi theta: the model with rudder effectiveness (1 + theta_0)
    and yaw damping (1 + theta_1) equals the nominal one plus the regressor times theta."""
    x = np.array([0.05, 0.2, 0.3, 0.0])
    rudder, u = 0.2, 1.2
    th = np.array([0.1, -0.15])
    scaled = P.replace(Y_uudr=P.Y_uudr * 1.1, N_uudr=P.N_uudr * 1.1,
                       N_r=P.N_r * 0.85, N_ur=P.N_ur * 0.85, N_rr=P.N_rr * 0.85)
    f_true = smo.steering_f(x, rudder, u, 0.0, 0.0, 0.0, scaled)
    f_adapt = smo.steering_f(x, rudder, u, 0.0, 0.0, 0.0, P, th)
    assert np.allclose(f_adapt, f_true, atol=1e-12)
    assert np.allclose(smo.steering_regressor(x, rudder, u, P)[2:], 0.0)


def test_adapt_step_is_projected_and_pure():
    """theta stays in the +-bound box whatever the innovation; P shrinks; inputs untouched."""
    theta, P_th = np.array([0.19, -0.1]), smo.initial_adapt_covariance(0.2)
    sens = np.array([[0.0, 0.0], [0.5, -0.2], [1.0, 0.3], [0.0, 0.0]])
    G = np.array([[0.1], [1.0], [2.0], [0.5]])
    C = smo.C_STEERING_AUG(4)
    args = (theta.copy(), P_th.copy(), sens.copy())
    th, P_new, dx, sens_new = smo.adapt_step(theta, P_th, sens, np.array([0.5]), G, C,
                                             [[1e-4]], 0.2, 0.0, 0.02)
    assert np.all(np.abs(th) <= 0.2) and th[0] == pytest.approx(0.2)
    assert np.allclose(dx, sens @ (th - theta))
    assert np.trace(P_new) < np.trace(P_th)
    assert np.allclose(sens_new, sens - 0.02 * G @ (C @ sens))
    for a, b in zip(args, (theta, P_th, sens)):
        assert np.array_equal(a, b)
    th2, P2, dx2, _ = smo.adapt_step(theta, P_th, sens, np.array([0.5]), G, C, [[1e-4]], 0.2, 0.01,
                                     0.02, update=False)
    assert np.array_equal(th2, theta) and not dx2.any()
    assert np.allclose(P2, P_th + 0.01 ** 2 * 0.02 * np.eye(2))


def test_adapted_bounds_start_at_rel_and_shrink_with_the_covariance():
    assert np.allclose(smo.adapted_bounds(smo.initial_adapt_covariance(0.2), 0.2), 0.2)
    assert np.allclose(smo.adapted_bounds(np.diag([0.01 ** 2 / 3.0, 1.0]), 0.2), (0.01, 0.2))
    F_full = smo.steering_error_bounds(0.1, 0.2, 1.2, 0.3, P, 0.2)
    F_adapt = smo.steering_error_bounds(0.1, 0.2, 1.2, 0.3, P, 0.2, 0.05, 0.05)
    assert F_adapt[0] < F_full[0] and F_adapt[1] < F_full[1]
    assert smo.steering_error_bounds(0.1, 0.2, 1.2, 0.3, P, 0.2, 0.2, 0.2) == pytest.approx(F_full)


@pytest.mark.parametrize("v,r,w,q", [(-0.05, 0.2, 0.0, 0.0), (0.08, -0.3, 0.0, 0.0), (0.0, 0.0, 0.05, 0.1),
                                     (0.0, 0.0, -0.04, 0.15)])
def test_surge_coupling_matches_the_plant_speed_loss(v, r, w, q):
    """The observer's surge model with ``surge_coupling``: the speed loss of a turn (v r) and a
    pitch manoeuvre (w q) equals the cross term of the 6-DOF plant's surge acceleration
    (lauv_dynamics model.nu_dot, rpm 0, fins 0: the mixed difference f(a, b) - f(a, 0) - f(0, b)
    + f(0, 0), which leaves out the plant's q^2 and w terms the reduced model has no place for)
    to 1 %; without it the model keeps the straight-line value."""
    from lauv_dynamics.core import model
    from lauv_observer.core.estimator import Estimator

    u = 1.2

    def plant(v_, w_, q_, r_):
        nu = np.array([u, v_, w_, 0.0, q_, r_])
        return model.nu_dot(np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0]), nu, np.zeros(3), P)[0]

    if w == 0.0:
        cross = plant(v, 0, 0, r) - plant(v, 0, 0, 0) - plant(0, 0, 0, r) + plant(0, 0, 0, 0)
    else:
        cross = plant(0, w, q, 0) - plant(0, w, 0, 0) - plant(0, 0, q, 0) + plant(0, 0, 0, 0)
    straight = Estimator(P, ObserverParams(surge_coupling=False))._surge_dot(u, 0.0, v, r, w, q)
    coupled = Estimator(P, CFG)._surge_dot(u, 0.0, v, r, w, q)
    assert straight == pytest.approx(Estimator(P, CFG)._surge_dot(u, 0.0))
    assert abs(cross) > 0.005                                # m/s^2, the term is not negligible
    assert coupled - straight == pytest.approx(cross, rel=0.01)


def test_surge_coupling_must_be_a_bool():
    assert ObserverParams.from_mapping({"surge_coupling": False}).surge_coupling is False
    with pytest.raises(ParameterError) as ei:
        ObserverParams.from_mapping({"surge_coupling": "yes"})
    assert ei.value.key == "surge_coupling"


def test_imu_not_newer_than_the_last_is_counted_not_applied():
    """An IMU sample stamped at or before the last accepted IMU (dt <= 0) is not applied and is
    counted in dropped['imu_stamp'] (it used to be skipped silently); a later one is applied."""
    from lauv_observer.core.estimator import Estimator

    est = Estimator(P, CFG)
    s = est.initial(t=10.0)
    s = est.imu(s, 10.02, [0.0, 0.0, 0.3])
    s1 = est.imu(s, 10.02, [0.0, 0.0, 0.9])                # same stamp
    s2 = est.imu(s1, 10.0, [0.0, 0.0, 0.9])                # older
    assert s2.health.dropped["imu_stamp"] == 2 and s2.health.dropped["imu"] == 0
    assert np.array_equal(s2.steering.x, s.steering.x) and s2.t == s.t == 10.02 and s2.sensors.t_imu == 10.02
    s3 = est.imu(s2, 10.04, [0.0, 0.0, 0.9])
    assert (s3.sensors.t_imu == 10.04 and s3.steering.x[STEER_PSI] > s.steering.x[STEER_PSI]
            and s3.health.dropped["imu_stamp"] == 2)
