"""Reduced steering / diving models (lauv_dynamics.core.reduced): linearisation, signs, known figures."""
from __future__ import annotations

import numpy as np
import pytest

from lauv_dynamics.core import reduced as R

pytestmark = pytest.mark.unit

U = 1.2


@pytest.fixture(scope="module")
def p():
    from lauv_dynamics.core.params import VehicleParams
    return VehicleParams.default()


def _jac(f, x0, eps=1e-9):
    n = len(x0)
    J = np.zeros((n, n))
    for i in range(n):
        dx = np.zeros(n)
        dx[i] = eps
        J[:, i] = (f(x0 + dx) - f(x0 - dx)) / (2 * eps)
    return J


@pytest.mark.parametrize("cA", [False, True])
def test_linear_is_jacobian_of_nonlinear(p, cA):
    st = R.steering_linear(p, U, cA)
    J = _jac(lambda x: R.steering_rhs(x, 0.0, U, p, cA), np.zeros(3))
    np.testing.assert_allclose(st.A, J, atol=1e-6)
    eps = 1e-6
    Bn = (R.steering_rhs(np.zeros(3), eps, U, p, cA) - R.steering_rhs(np.zeros(3), -eps, U, p, cA)) / (2 * eps)
    np.testing.assert_allclose(st.B, Bn, atol=1e-8)
    dv = R.diving_linear(p, U, cA)
    J = _jac(lambda x: R.diving_rhs(x, 0.0, U, p, cA), np.zeros(4))
    np.testing.assert_allclose(dv.A, J, atol=1e-6)
    np.testing.assert_allclose(dv.d, R.diving_rhs(np.zeros(4), 0.0, U, p, cA), atol=1e-12)


def test_mass_matrices_match_parameter_totals(p):
    np.testing.assert_allclose(np.diag(R.steering_mass(p)), [34.0, 2.1])
    np.testing.assert_allclose(np.diag(R.diving_mass(p)), [34.0, 2.1])


def test_fin_signs(p):
    """Positive rudder -> yaw rate decreases (port); positive elevator -> nose down."""
    _, g = R.steering_accel(0.0, 0.0, U, p)
    assert g[1] < 0 and g[0] > 0
    _, g = R.diving_accel(0.0, 0.0, 0.0, U, p)
    assert g[1] < 0
    np.testing.assert_allclose(g[1], -3.84 * U * U / 2.1)


def test_linear_models_stable_and_values(p):
    st = R.steering_linear(p, U)
    assert np.all(np.linalg.eigvals(st.A[:2, :2]).real < 0)
    np.testing.assert_allclose(st.A[0, 0], (-23 - 20.6 * U) / 34.0)
    np.testing.assert_allclose(st.A[1, 1], (-9.7 - 1.53 * U) / 2.1)
    dv = R.diving_linear(p, U)
    assert np.all(np.linalg.eigvals(dv.A[:3, :3]).real < 0)
    np.testing.assert_allclose(dv.A[1, 2], -0.01 * 176.58 / 2.1)
    np.testing.assert_allclose(dv.d[0], -1.0 / 34.0)     # net buoyancy lifts (z decreasing)


def test_steady_turn_rate_full_rudder(p):
    """25 deg rudder at 1.2 m/s: ~25 deg/s linear, ~17 deg/s with quadratic damping (Munk moment on)."""
    st = R.steering_linear(p, U)
    xs = -np.linalg.solve(st.A[:2, :2], st.B[:2] * np.radians(25.0))
    assert -26.0 < np.degrees(xs[1]) < -24.0
    x = np.zeros(3)
    dt = 0.01
    for _ in range(3000):
        x = x + dt * R.steering_rhs(x, np.radians(25.0), U, p)
    assert -18.5 < np.degrees(x[1]) < -16.5
    # without the added-mass Coriolis terms: PARAMETERS.md's ~9 deg/s figure
    st0 = R.steering_linear(p, U, added_mass_coriolis=False)
    xs0 = -np.linalg.solve(st0.A[:2, :2], st0.B[:2] * np.radians(25.0))
    assert -9.5 < np.degrees(xs0[1]) < -8.5


def test_agrees_with_full_model(p):
    """Reduced right-hand sides equal model.nu_dot at trim thrust (roll/surge coupling aside)."""
    from lauv_dynamics.core import model, thruster
    n = thruster.steady_rpm(U, p)
    f, g = R.steering_accel(0.1, 0.05, U, p)
    nd = model.nu_dot([0, 0, 5, 0, 0, 0], [U, 0.1, 0, 0, 0, 0.05], [0.1, 0, n], p)
    np.testing.assert_allclose(f + 0.1 * g, nd[[1, 5]], rtol=0.02, atol=1e-4)
    f, g = R.diving_accel(0.1, 0.05, 0.0, U, p)
    nd = model.nu_dot([0, 0, 5, 0, 0, 0], [U, 0, 0.1, 0, 0.05, 0], [0, 0.1, n], p)
    np.testing.assert_allclose(f + 0.1 * g, nd[[2, 4]], rtol=0.02, atol=1e-4)


def test_inputs_not_mutated(p):
    x = np.array([0.1, 0.05, 0.3])
    x0 = x.copy()
    R.steering_rhs(x, 0.1, U, p)
    np.testing.assert_array_equal(x, x0)
    z = np.array([0.05, 0.02, 0.1, 3.0])
    z0 = z.copy()
    out = R.diving_rhs(z, 0.1, U, p)
    np.testing.assert_array_equal(z, z0)
    assert out[3] == pytest.approx(-U * np.sin(0.1) + 0.05 * np.cos(0.1))
