"""Sensor models: noise statistics equal the covariances reported, GPS only when surfaced after
the fix delay, dead reckoning never fixes, seeded reproducibility, decimation by stamp."""

import numpy as np
import pytest

from lauv_dynamics.core import sensors as S
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import wrap_angle

pytestmark = pytest.mark.unit
SP = S.SensorParams()
NO_BIAS = S.SensorParams(gyro_bias_sigma0_rad_s=0.0)


def _x(z=5.0):
    x = np.zeros(12)
    x[2] = z
    x[3:6] = [0.1, -0.05, 3.1]
    x[6:12] = [1.2, 0.05, -0.02, 0.01, 0.02, -0.1]
    return x


def test_noise_matches_covariance():
    rng = np.random.default_rng(0)
    x = _x()
    b = np.zeros(3)
    e, o, a, d, v = [], [], [], [], []
    for _ in range(4000):
        eu, om, ac, ce, co, ca = S.imu_measure(x, np.zeros(3), b, 0.0, NO_BIAS, rng)
        e.append(wrap_angle(eu - x[3:6]))
        o.append(om - x[9:12])
        a.append(ac - S.specific_force(x, np.zeros(3)))
        dm, dv = S.depth_measure(x, SP, rng)
        d.append(dm - x[2])
        vv, cv, ok = S.dvl_measure(x, SP, rng)
        v.append(vv - x[6:9])
    for err, cov in ((np.array(e), ce), (np.array(o), co), (np.array(a), ca), (np.array(v), cv)):
        np.testing.assert_allclose(np.var(err, axis=0), np.diag(cov), rtol=0.1)
    assert np.var(d) == pytest.approx(dv, rel=0.1)


def test_specific_force_at_rest():
    x = np.zeros(12)
    np.testing.assert_allclose(S.specific_force(x, np.zeros(3)), [0, 0, -9.81])


def test_gyro_bias_random_walk_variance():
    rng = np.random.default_rng(1)
    B = np.zeros((2000, 3))
    for _ in range(100):
        B = S.gyro_bias_step(B, 0.1, SP, rng)
    # 10 s of walk: variance s_b^2 t
    assert np.var(B) == pytest.approx(SP.gyro_bias_walk_rad_s_sqrt_s ** 2 * 10.0, rel=0.1)
    b1 = S.gyro_bias_step(np.zeros(3), 0.1, SP, np.random.default_rng(5))
    b2 = S.gyro_bias_step(np.zeros(3), 0.1, SP, np.random.default_rng(5))
    np.testing.assert_array_equal(b1, b2)


def test_gps_only_surfaced_after_delay():
    st = S.GpsState()
    fixes = []
    for k in range(200):
        t = 0.1 * k
        z = 5.0 if t < 5 or t > 15 else 0.07        # surfaced between 5 and 15 s
        st, ok = S.gps_step(st, _x(z), t, SP)
        fixes.append((t, ok))
    ts = [t for t, ok in fixes if ok]
    assert ts and min(ts) == pytest.approx(5.0 + SP.gps_fix_delay_s, abs=0.11) and max(ts) <= 15.0
    dr = S.SensorParams(nav_mode="dead_reckoning")
    st = S.GpsState()
    assert not any(S.gps_step(st, _x(0.07), t, dr)[1] for t in np.arange(0, 30, 0.5))


def test_dvl_validity():
    assert S.dvl_valid(_x(5.0), SP)
    assert not S.dvl_valid(_x(49.9), SP)       # 0.1 m altitude < 0.3 m
    assert not S.dvl_valid(_x(-0.2), SP)       # out of the water


def test_seeded_and_noise_free():
    r1 = S.gps_measure(_x(), SP, np.random.default_rng(3))
    r2 = S.gps_measure(_x(), SP, np.random.default_rng(3))
    np.testing.assert_array_equal(r1[0], r2[0])
    exact = S.SensorParams(noise_scale=0.0)
    pos, cov = S.gps_measure(_x(), exact, np.random.default_rng(3))
    np.testing.assert_array_equal(pos, _x()[:3])
    assert np.all(cov == 0)


def test_decimation_by_stamp():
    last, n = -1, 0
    for k in range(500):                       # 10 s of 50 Hz truth
        ok, last = S.due(last, k * 20_000_000, 5.0)
        n += ok
    assert n == 50


def test_bad_params():
    with pytest.raises(ParameterError, match="nav_mode"):
        S.SensorParams(nav_mode="dr")
    with pytest.raises(ParameterError, match="gps_sigma_m"):
        S.SensorParams(gps_sigma_m=-1.0)
