"""Thruster law (eq. 2.49) and its fit to the rpm/speed points; actuator servo limits."""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from lauv_dynamics.core.actuators import actuator_step, actuator_step_scalar
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.thruster import steady_rpm, steady_speed, surge_drag, thrust

pytestmark = pytest.mark.unit
P = VehicleParams.default()
YAML = Path(__file__).resolve().parents[1] / "config" / "lauv.yaml"


def test_fit_recorded_and_residuals():
    # the fit: exact solve of T_nn n^2 + T_nVa n (1-w) u = 2.4 u + 2.4 u^2 at the two points
    A, b = [], []
    for rpm, u in ((900, 1.0), (1150, 1.3)):
        n = rpm / 60
        A.append([n * n, n * (1 - P.wake_fraction) * u])
        b.append(2.4 * u + 2.4 * u * u)
    sol = np.linalg.solve(A, b)
    np.testing.assert_allclose([P.T_nn, P.T_nVa], sol, rtol=1e-5)
    res = np.array(A) @ [P.T_nn, P.T_nVa] - b
    print(f"thruster fit: T_nn = {P.T_nn}, T_nVa = {P.T_nVa}, residuals {res} N")
    assert np.all(np.abs(res) < 1e-4)
    text = YAML.read_text()
    assert re.search(r"residuals", text) and "T_nn = 0.124800" in text
    assert surge_drag(1.43, P) == pytest.approx(8.34, abs=0.01)


def test_steady_speed_map_roundtrip():
    assert steady_speed(900, P) == pytest.approx(1.0, rel=1e-4)
    assert steady_speed(1150, P) == pytest.approx(1.3, rel=1e-4)
    for u in (0.6, 1.0, 1.2, 1.5):
        assert steady_speed(steady_rpm(u, P), P) == pytest.approx(u, rel=1e-6)
    assert steady_rpm(0.0, P) == 0.0
    np.testing.assert_allclose(steady_rpm(np.array([1.0, 1.3]), P), [900, 1150], rtol=1e-4)


def test_thrust_limits():
    assert thrust(0.0, 1.0, P) == 0.0
    assert thrust(1700, 0.0, P) == P.thrust_max_n           # bollard thrust capped
    assert thrust(200, 1.5, P) == 0.0                        # no braking thrust
    assert thrust(900, 1.0, P) == pytest.approx(4.8, abs=1e-3)


def test_fin_servo_rate_and_angle_limits():
    a = np.zeros(3)
    dt = 0.001
    traj = []
    for _ in range(800):
        a = actuator_step(a, [1.0, -1.0, 5000.0], dt, P)
        traj.append(a.copy())
    traj = np.array(traj)
    rates = np.diff(traj[:, 0]) / dt
    assert rates.max() <= P.fin_rate_max_rad_s * (1 + 1e-9)
    assert traj[:, 0].max() <= P.fin_max_rad + 1e-12 and traj[:, 1].min() >= -P.fin_max_rad - 1e-12
    assert traj[-1, 0] > 0.99 * P.fin_max_rad
    assert traj[:, 2].max() <= P.rpm_max


def test_servo_first_order_time_constants():
    # small fin step: unsaturated first-order response, 63 % at one time constant
    a = np.zeros(3)
    dt = 0.001
    for _ in range(int(P.fin_time_constant_s / dt)):
        a = actuator_step(a, [0.01, 0.0, 1000.0], dt, P)
    assert a[0] / 0.01 == pytest.approx(1 - math.exp(-1), rel=1e-6)
    for _ in range(int(P.prop_time_constant_s / dt) - int(P.fin_time_constant_s / dt)):
        a = actuator_step(a, [0.01, 0.0, 1000.0], dt, P)
    assert a[2] / 1000.0 == pytest.approx(1 - math.exp(-1), rel=1e-6)
    np.testing.assert_allclose(actuator_step_scalar([0.1, -0.2, 300], [0.5, -0.5, -10], 0.01, P),
                               actuator_step([0.1, -0.2, 300], [0.5, -0.5, -10], 0.01, P), atol=1e-15)
