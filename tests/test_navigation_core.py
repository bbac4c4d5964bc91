"""Navigation filter (lauv_observer.core.navigation): covariance honesty, gating, reset, current."""
import math

import numpy as np
import pytest

from lauv_msgs_py.core.errors import ParameterError
from lauv_observer.core import navigation as nav
from lauv_observer.core.params import NavigationParams

pytestmark = pytest.mark.unit

P = NavigationParams()


def _pos_sigma(s):
    return math.sqrt(0.5 * np.trace(s.P[:2, :2]))


def test_covariance_grows_dead_reckoning_and_shrinks_at_fix():
    s = nav.NavState.initial((0.0, 0.0), P)
    s, ok = nav.update_gps(s, np.array([0.5, -0.3]), P)
    assert ok
    sig0 = _pos_sigma(s)
    sigmas = []
    for _ in range(60):  # 60 s of model dead reckoning at 1.2 m/s, 1 Hz steps
        s = nav.predict(s, np.array([1.2, 0.0]), 1.0, P, over_ground=False)
        sigmas.append(_pos_sigma(s))
    assert np.all(np.diff(sigmas) > 0.0), "covariance must grow monotonically while dead reckoning"
    assert sigmas[-1] > 3.0 * sig0
    s2, ok = nav.update_gps(s, s.position + np.array([1.0, 1.0]), P)
    assert ok and _pos_sigma(s2) < 0.5 * sigmas[-1]
    assert _pos_sigma(s2) <= P.gps_sigma_m * 1.01


def test_predict_does_not_mutate_input():
    s = nav.NavState.initial((1.0, 2.0), P)
    s_copy, P_copy = s.s.copy(), s.P.copy()
    nav.predict(s, np.array([1.0, 0.5]), 0.5, P, over_ground=False)
    nav.update_gps(s, np.array([3.0, 2.0]), P)
    np.testing.assert_array_equal(s.s, s_copy)
    np.testing.assert_array_equal(s.P, P_copy)


def test_gps_jump_of_50_m_rejected_and_counted():
    s = nav.NavState.initial((0.0, 0.0), P)
    rng = np.random.default_rng(3)
    for k in range(30):
        s = nav.predict(s, np.array([1.0, 0.0]), 1.0, P, over_ground=False)
        s, ok = nav.update_gps(s, np.array([k + 1.0, 0.0]) + rng.normal(0, 1.5, 2), P)
    before = s.position
    s, ok = nav.update_gps(s, before + np.array([50.0, 0.0]), P)
    assert not ok
    assert s.fixes_rejected == 1
    np.testing.assert_array_equal(s.position, before)


def test_consistent_rejected_fixes_reset_the_position():
    """A wrong estimate (e.g. a long dead-reckoning drift) is recovered after gps_reset_count fixes."""
    s = nav.NavState.initial((0.0, 0.0), P)
    s, _ = nav.update_gps(s, np.array([0.0, 0.0]), P)
    truth = np.array([200.0, -80.0])
    accepted = []
    for _ in range(P.gps_reset_count):
        s, ok = nav.update_gps(s, truth, P)
        accepted.append(ok)
    assert accepted == [False] * (P.gps_reset_count - 1) + [True]
    np.testing.assert_allclose(s.position, truth)


def test_current_estimated_from_fixes_at_the_surface():
    """No DVL: water velocity from the model, ground track from GPS -> the current."""
    rng = np.random.default_rng(7)
    c_true = np.array([0.0, 0.5])   # 0.5 m/s towards east, crossing a northward track
    v_water = np.array([1.2, 0.0])
    x = np.zeros(2)
    s = nav.NavState.initial((0.0, 0.0), P)
    for _ in range(120):
        for _ in range(10):          # 10 Hz prediction, 1 Hz fixes
            x = x + (v_water + c_true) * 0.1
            s = nav.predict(s, v_water, 0.1, P, over_ground=False)
        s, _ = nav.update_gps(s, x + rng.normal(0.0, P.gps_sigma_m, 2), P)
    err = float(np.linalg.norm(s.current - c_true))
    print(f"current estimate {s.current.round(3)} m/s, error {err:.3f} m/s after 120 s of fixes")
    assert err < 0.08


def test_current_from_dvl_difference():
    s = nav.NavState.initial((0.0, 0.0), P)
    for _ in range(100):
        s = nav.update_current(s, np.array([1.2, 0.5]), np.array([1.2, 0.0]), P, 0.2)
    np.testing.assert_allclose(s.current, [0.0, 0.5], atol=0.02)


@pytest.mark.parametrize("key,value", [("gps_sigma_m", -1.0), ("gps_gate_m", float("nan")),
                                       ("gps_reset_count", 0), ("dvl_sigma_mps", "x")])
def test_bad_navigation_parameters_named(key, value):
    with pytest.raises(ParameterError, match=key):
        NavigationParams(**{key: value})
