"""The twin's pieces without ROS: one SensorSuite (the GPS timer advances only when a fix is
published, as the sensors node does), and the twin deterministic and consistent with its schedule."""
import math

import numpy as np
import pytest

from lauv_dynamics.core import sensors as S

pytestmark = pytest.mark.unit


def test_gps_timer_advances_only_on_a_published_fix():
    sp = S.SensorParams(noise_scale=0.0, gps_fix_delay_s=0.5, gps_rate_hz=1.0)
    suite = S.SensorSuite(sp, np.random.default_rng(0))
    x_sub, x_up = np.zeros(12), np.zeros(12)
    x_sub[2], x_up[2] = 5.0, 0.0
    fixes = []
    for k in range(200):                       # 50 Hz; submerged until t = 0.9 s
        t_ns = k * 20_000_000
        out = suite.step(t_ns, x_sub if k < 45 else x_up)
        if out.gps is not None:
            fixes.append(t_ns / 1e9)
    # surfaced at 0.90 s, first fix after the 0.5 s delay (1.40 s), then one per new second
    assert fixes == pytest.approx([1.4, 2.0, 3.0]), fixes


def test_suite_first_sample_has_no_bias_step_and_zero_acceleration():
    sp = S.SensorParams()
    a, b = S.SensorSuite(sp, np.random.default_rng(3)), np.random.default_rng(3)
    bias0 = S.gyro_bias_initial(sp, b)
    out = a.step(0, np.zeros(12))
    np.testing.assert_array_equal(a.bias, bias0)
    f = S.specific_force(np.zeros(12), np.zeros(3))
    assert np.abs(out.imu[2] - f).max() < 5 * sp.accel_sigma_mps2


def test_twin_is_deterministic_and_follows_the_schedule():
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.twinrun import run_twin

    sc = load_scenario("ci_dead_reckoning").with_changes(duration_s=4.0)
    r1, r2 = run_twin(sc), run_twin(sc)
    assert r1["report"]["heading"] == r2["report"]["heading"]
    s = r1["series"]
    assert s.truth.shape == (201, 12) and s.t_truth[-1] == pytest.approx(4.0)
    # heading setpoint 90 deg at t = 2 s: logged at the period before, the rudder answers after it
    hd = r1["data"].setpoints["heading"]
    assert list(hd.t) == [0.0, 1.98] and hd.v[1] == pytest.approx(math.pi / 2)
    rud = s.actuators[:, 0]
    assert np.all(np.abs(rud[:100]) < 0.05) and np.abs(rud[101:]).max() > 0.1
    assert r1["data"].nav_eta.v[-1, 2] == pytest.approx(5.0, abs=0.5)
