"""Model structure: energy conservation (C skew-symmetric in use), kinematics, batch = scalar,
pure functions (inputs never mutated), pitch singularity handling."""
import math

import numpy as np
import pytest

from lauv_dynamics.core import model as mdl
from lauv_dynamics.core.integrator import rk4_step
from lauv_dynamics.core.model import Environment, GimbalLockError, Terms
from lauv_dynamics.core.params import VehicleParams, mass_matrix
from lauv_dynamics.core.plant import PlantState, rigid_body_step, step, step_batch
from lauv_msgs_py.core.gnc import euler_to_rotation, skew

pytestmark = pytest.mark.unit
P = VehicleParams.default()
CONSERVATIVE = Terms(damping=False, lift=False, restoring=False, surface=False, fins=False,
                     thrust=False, current=False, disturbance=False)


def test_energy_conserved_60s_100hz():
    x = np.zeros(12)
    x[2] = 10.0
    x[6:] = [1.0, 0.3, -0.2, 0.5, 0.2, -0.3]
    x0 = x.copy()
    e0 = mdl.kinetic_energy(P, x[6:])
    worst = 0.0
    for _ in range(6000):
        x = rigid_body_step(x, [0.3, -0.2, 1500.0], 0.01, P, None, CONSERVATIVE)
        worst = max(worst, abs(mdl.kinetic_energy(P, x[6:]) - e0) / e0)
    print(f"energy: relative drift max {worst:.3e} over 60 s at 100 Hz (E0 = {e0:.4f} J)")
    assert worst < 1e-6
    assert not np.allclose(x[6:], x0[6:])   # the motion really exchanged energy between axes


def test_coriolis_skew_symmetric():
    rng = np.random.default_rng(1)
    for _ in range(20):
        nu = rng.normal(size=6)
        for C in (mdl.coriolis_rb(P, nu), mdl.coriolis_added(P, nu)):
            np.testing.assert_allclose(C, -C.T, atol=1e-14)
    # the fast evaluation uses the same C: M nu_dot = -(C_RB + C_A) nu with all else off
    x = np.zeros(12)
    x[6:] = rng.normal(size=6)
    nd = mdl.state_derivative(x, [0, 0, 0], P, None, CONSERVATIVE)[6:]
    C = mdl.coriolis_rb(P, x[6:]) + mdl.coriolis_added(P, x[6:])
    np.testing.assert_allclose(mass_matrix(P) @ nd, -C @ x[6:], atol=1e-12)


def test_kinematics_against_finite_differences_and_orthonormal():
    rng = np.random.default_rng(2)
    for _ in range(10):
        eta = np.r_[rng.normal(size=3), rng.uniform(-1.2, 1.2, 3)]
        nu = rng.normal(size=6)
        J = mdl.jacobian(eta)
        R = J[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        # eta(t+h) from rotating with nu: compare J nu to the derivative of R(eta(t)) motion
        x = np.r_[eta, nu]
        xd = mdl.state_derivative(x, [0, 0, 0], P, None, CONSERVATIVE)
        np.testing.assert_allclose(xd[:6], J @ nu, atol=1e-12)
        # R_dot = R S(omega): finite differences of R along eta_dot
        h = 1e-6
        Rp = euler_to_rotation(*(eta + h * xd[:6])[3:6])
        Rm = euler_to_rotation(*(eta - h * xd[:6])[3:6])
        np.testing.assert_allclose((Rp - Rm) / (2 * h), R @ skew(nu[3:]), atol=1e-7)


def test_gimbal_lock_raises():
    x = np.zeros(12)
    x[4] = math.pi / 2
    with pytest.raises(GimbalLockError):
        mdl.state_derivative(x, [0, 0, 0], P)
    with pytest.raises(GimbalLockError):
        mdl.jacobian(x[:6])


def test_batch_equals_scalar_and_fast_rk4_equals_generic():
    rng = np.random.default_rng(3)
    X = np.c_[rng.normal(size=(50, 3)) + [0, 0, 5], rng.uniform(-0.5, 0.5, (50, 3)), rng.normal(size=(50, 6)) * 0.5]
    X[:, 2] = rng.uniform(-0.2, 3.0, 50)       # some vehicles in the surface zone
    U = np.c_[rng.uniform(-0.4, 0.4, (50, 2)), rng.uniform(0, 1700, 50)]
    env = Environment(current_ned=[0.3, -0.2, 0.0], tau_disturbance=[1, 0, 0, 0, 0.1, 0])
    XB = mdl.state_derivative_batch(X, U, P, env)
    for i in range(50):
        np.testing.assert_allclose(XB[i], mdl.state_derivative(X[i], U[i], P, env), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(rigid_body_step(X[i], U[i], 0.01, P, env),
                                   rk4_step(mdl.state_derivative, X[i], 0.01, U[i], P, env), atol=1e-12)
    A = np.zeros((50, 3))
    X2, A2 = step_batch(X, A, U, 0.01, P, env)
    s = step(PlantState(x=X[7], actuators=A[7]), U[7], 0.01, P, env)
    np.testing.assert_allclose(X2[7], s.x, atol=1e-12)
    np.testing.assert_allclose(A2[7], s.actuators, atol=1e-12)


def test_inputs_never_mutated():
    x = np.r_[0, 0, 2, 0.1, 0.05, 1.0, 1.0, 0.1, 0.0, 0.0, 0.01, 0.02]
    u = np.array([0.1, -0.1, 900.0])
    xc, uc = x.copy(), u.copy()
    mdl.state_derivative(x, u, P)
    rigid_body_step(x, u, 0.01, P)
    rk4_step(mdl.state_derivative, x, 0.01, u, P)
    s0 = PlantState(x=x, actuators=[0, 0, 0])
    s1 = step(s0, u, 0.01, P)
    np.testing.assert_array_equal(x, xc)
    np.testing.assert_array_equal(u, uc)
    assert np.all(s0.actuators == 0) and not np.shares_memory(s0.x, s1.x)
    with pytest.raises(ValueError):
        s1.x[0] = 5.0   # frozen state arrays are read-only


def test_terms_sum_to_the_model():
    from lauv_dynamics.core.thruster import thrust

    rng = np.random.default_rng(4)
    for _ in range(10):
        x = np.r_[rng.normal(size=2), rng.uniform(0.2, 5.0), rng.uniform(-0.5, 0.5, 3), rng.normal(size=6) * 0.4]
        x[6] += 1.2
        act = np.array([rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(0, 1700)])
        nu = x[6:]
        tau = (mdl.damping_force(P, nu) + mdl.lift_force(P, nu) + mdl.fin_force(P, nu[0], act[0], act[1])
               - mdl.restoring_force(P, x[:6]) - (mdl.coriolis_rb(P, nu) + mdl.coriolis_added(P, nu)) @ nu)
        tau[0] += thrust(act[2], nu[0], P)
        np.testing.assert_allclose(mass_matrix(P) @ mdl.nu_dot(x[:6], nu, act, P), tau, atol=1e-9)
