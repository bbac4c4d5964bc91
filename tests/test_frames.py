"""core.frames: known answers, independent checks against scipy, property-based round
trips over the whole attitude range away from the pitch singularity, and bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from lauv_msgs_py.core import frames, gnc
from lauv_msgs_py.core.errors import ConversionError

pytestmark = pytest.mark.unit

PI = math.pi
PROPS = settings(max_examples=300, derandomize=True, deadline=None, database=None)


def enu_rpy(q_wxyz):
    """(roll, pitch, yaw) of an ENU/FLU quaternion, extracted independently with scipy."""
    w, x, y, z = q_wxyz
    return Rotation.from_quat([x, y, z, w]).as_euler("ZYX")[::-1]


def same_rotation(q1, q2, tol=1e-12):
    return abs(abs(float(np.dot(q1, q2))) - 1.0) < tol


# --- known answers ------------------------------------------------------------------------------

def test_heading_east_is_enu_yaw_zero():
    q = frames.ned_euler_to_enu_quat([0.0, 0.0, PI / 2])
    assert same_rotation(q, [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(enu_rpy(q), [0.0, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("psi_ned, yaw_enu", [(0.0, PI / 2), (PI / 2, 0.0), (PI, -PI / 2),
                                              (-PI / 2, PI), (PI / 4, PI / 4), (-3 * PI / 4, -3 * PI / 4)])
def test_compass_heading_to_enu_yaw(psi_ned, yaw_enu):
    """north -> +pi/2, east -> 0, south -> -pi/2, west -> pi, north-east -> pi/4, south-west -> -3pi/4."""
    yaw = enu_rpy(frames.ned_euler_to_enu_quat([0.0, 0.0, psi_ned]))[2]
    assert abs(gnc.wrap_angle(yaw - yaw_enu)) < 1e-12


def test_north_velocity_is_enu_plus_y():
    np.testing.assert_allclose(frames.ned_to_enu([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0])
    np.testing.assert_allclose(frames.ned_to_enu([0.0, 2.0, 0.0]), [2.0, 0.0, 0.0])


def test_depth_five_is_enu_z_minus_five():
    np.testing.assert_allclose(frames.ned_to_enu([0.0, 0.0, 5.0]), [0.0, 0.0, -5.0])
    pos, _, _, _ = frames.eta_nu_to_enu([3.0, 4.0, 5.0, 0, 0, 0], np.zeros(6))
    np.testing.assert_allclose(pos, [4.0, 3.0, -5.0])


@pytest.mark.parametrize("psi", [PI / 2, 0.0, 1.0, -2.5])
def test_nose_up_pitch_is_negative_rotation_about_flu_y(psi):
    theta = 0.3
    q = frames.ned_euler_to_enu_quat([0.0, theta, psi])
    roll, pitch, _ = enu_rpy(q)
    assert pitch == pytest.approx(-theta, abs=1e-12)
    assert roll == pytest.approx(0.0, abs=1e-12)
    if psi == PI / 2:  # ENU yaw 0: the orientation is a pure rotation about y by -theta
        assert same_rotation(q, [math.cos(-theta / 2), 0.0, math.sin(-theta / 2), 0.0])
    # the FLU nose (x axis) points up in ENU
    nose = frames.quat_to_rotation(q) @ np.array([1.0, 0.0, 0.0])
    assert nose[2] == pytest.approx(math.sin(theta), abs=1e-12)


def test_starboard_down_roll_is_positive_flu_roll():
    phi = 0.2
    roll, pitch, _ = enu_rpy(frames.ned_euler_to_enu_quat([phi, 0.0, 0.7]))
    assert roll == pytest.approx(phi, abs=1e-12)
    assert pitch == pytest.approx(0.0, abs=1e-12)


def test_body_vectors_frd_to_flu():
    # starboard sway is FLU -y, heave down is FLU -z, a starboard turn (r > 0) is FLU yaw rate < 0
    np.testing.assert_allclose(frames.frd_to_flu([1.0, 0.5, 0.25]), [1.0, -0.5, -0.25])
    _, _, lin, ang = frames.eta_nu_to_enu(np.zeros(6), [1.0, 0.0, 0.0, 0.0, 0.0, 0.1])
    np.testing.assert_allclose(lin, [1.0, 0.0, 0.0])
    assert ang[2] == pytest.approx(-0.1)


@pytest.mark.parametrize("a, expected", [(0.0, 0.0), (PI, -PI), (-PI, -PI), (3 * PI / 2, -PI / 2),
                                         (-3 * PI / 2, PI / 2), (2 * PI, 0.0), (7.0, 7.0 - 2 * PI),
                                         (-100.0, -100.0 + 32 * PI)])
def test_wrap_angle_known(a, expected):
    assert gnc.wrap_angle(a) == pytest.approx(expected, abs=1e-12)


def test_wrap_angle_array_and_heading_step_across_180():
    out = gnc.wrap_angle(np.array([PI - 0.1 - (-PI + 0.1), 0.5, -0.5]))
    np.testing.assert_allclose(out, [2 * PI - 0.2 - 2 * PI, 0.5, -0.5], atol=1e-12)
    # setpoint 180 deg from 170 deg: error +10 deg, not -350
    assert gnc.wrap_angle(math.radians(180) - math.radians(170)) == pytest.approx(math.radians(10))
    assert gnc.wrap_angle(math.radians(-170) - math.radians(170)) == pytest.approx(math.radians(20))


def test_rotation_matches_scipy_zyx():
    rng = np.random.default_rng(2)
    for _ in range(50):
        phi, psi = rng.uniform(-PI, PI, 2)
        theta = rng.uniform(-1.5, 1.5)
        R = gnc.euler_to_rotation(phi, theta, psi)
        np.testing.assert_allclose(R, Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix(), atol=1e-12)
        w, x, y, z = frames.euler_to_quat(phi, theta, psi)
        assert same_rotation([w, x, y, z], np.roll(Rotation.from_matrix(R).as_quat(), 1))


def test_covariance_maps_known_answer():
    P = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])  # var(n), var(e), var(d), var(phi), var(theta), var(psi)
    P[0, 1] = P[1, 0] = 0.5                      # north-east covariance
    P[2, 4] = P[4, 2] = 0.25                     # depth-pitch covariance
    E = frames.pose_covariance_ned_to_enu(P)
    np.testing.assert_allclose(np.diag(E), [2.0, 1.0, 3.0, 4.0, 5.0, 6.0])
    assert E[0, 1] == pytest.approx(0.5)
    assert E[2, 4] == pytest.approx(0.25)  # z_up = -d and pitch_flu = -theta: product sign kept
    np.testing.assert_allclose(frames.pose_covariance_enu_to_ned(E), P)
    T = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    T[0, 1] = T[1, 0] = 0.3                      # u-v covariance flips sign with v -> -v
    F = frames.twist_covariance_frd_to_flu(T)
    assert F[0, 1] == pytest.approx(-0.3)
    np.testing.assert_allclose(np.diag(F), np.diag(T))


def test_functions_return_new_arrays_and_do_not_mutate():
    eta = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    nu = np.array([1.0, 0.1, 0.0, 0.0, 0.0, 0.05])
    eta0, nu0 = eta.copy(), nu.copy()
    pos, q, lin, ang = frames.eta_nu_to_enu(eta, nu)
    eta2, nu2 = frames.enu_to_eta_nu(pos, q, lin, ang)
    pos[:] = 0.0
    np.testing.assert_array_equal(eta, eta0)
    np.testing.assert_array_equal(nu, nu0)
    assert eta2 is not eta and not np.shares_memory(eta2, eta)


# --- property-based round trips ---------------------------------------------------------------

ANGLE = st.floats(-PI, PI - 1e-9, allow_nan=False)
PITCH = st.floats(-PI / 2 + 0.01, PI / 2 - 0.01, allow_nan=False)   # away from the singularity
COORD = st.floats(-1e4, 1e4, allow_nan=False)
RATE = st.floats(-10.0, 10.0, allow_nan=False)


@PROPS
@given(ANGLE, PITCH, ANGLE)
def test_euler_quat_roundtrip(phi, theta, psi):
    out = frames.quat_to_euler(frames.euler_to_quat(phi, theta, psi))
    np.testing.assert_allclose(gnc.wrap_angle(out - [phi, theta, psi]), 0.0, atol=1e-8)


@PROPS
@given(ANGLE, PITCH, ANGLE)
def test_ned_euler_enu_quat_roundtrip_and_unit_norm(phi, theta, psi):
    q = frames.ned_euler_to_enu_quat([phi, theta, psi])
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
    assert q[0] >= 0.0
    out = frames.enu_quat_to_ned_euler(q)
    np.testing.assert_allclose(gnc.wrap_angle(out - [phi, theta, psi]), 0.0, atol=1e-8)
    # the ENU/FLU Euler angles are (phi, -theta, pi/2 - psi)
    rpy = enu_rpy(q)
    np.testing.assert_allclose(gnc.wrap_angle(rpy - [phi, -theta, PI / 2 - psi]), 0.0, atol=1e-8)


@PROPS
@given(st.tuples(COORD, COORD, COORD, ANGLE, PITCH, ANGLE), st.tuples(*[RATE] * 6))
def test_eta_nu_roundtrip(eta, nu):
    eta2, nu2 = frames.enu_to_eta_nu(*frames.eta_nu_to_enu(eta, nu))
    np.testing.assert_allclose(eta2[:3], eta[:3], atol=1e-9)
    np.testing.assert_allclose(gnc.wrap_angle(eta2[3:] - np.array(eta[3:])), 0.0, atol=1e-8)
    np.testing.assert_allclose(nu2, nu, atol=1e-12)


@PROPS
@given(ANGLE, PITCH, ANGLE, st.tuples(RATE, RATE, RATE))
def test_body_velocity_rotates_consistently(phi, theta, psi, v):
    """R_b^n v in NED mapped to ENU equals R_flu^enu applied to the FLU vector."""
    v_ned = gnc.euler_to_rotation(phi, theta, psi) @ np.array(v)
    q = frames.ned_euler_to_enu_quat([phi, theta, psi])
    v_enu = frames.quat_to_rotation(q) @ frames.frd_to_flu(v)
    np.testing.assert_allclose(v_enu, frames.ned_to_enu(v_ned), atol=1e-9)


@PROPS
@given(st.lists(st.floats(-3, 3), min_size=36, max_size=36))
def test_covariance_maps_are_involutions_and_keep_psd(vals):
    A = np.array(vals).reshape(6, 6)
    P = A @ A.T
    for f in (frames.pose_covariance_ned_to_enu, frames.twist_covariance_frd_to_flu):
        Q = f(P)
        np.testing.assert_allclose(f(Q), P, atol=1e-12)
        assert np.linalg.eigvalsh(Q).min() > -1e-9
        np.testing.assert_allclose(np.trace(Q), np.trace(P), rtol=1e-12)


# --- bad input ------------------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [0, np.inf, 0], [0, 0, -np.inf]])
def test_non_finite_vectors_raise(bad):
    for f in (frames.ned_to_enu, frames.enu_to_ned, frames.frd_to_flu, frames.flu_to_frd):
        with pytest.raises(ConversionError, match="non-finite"):
            f(bad)


@pytest.mark.parametrize("bad", [[1.0, 2.0], [1, 2, 3, 4], 5.0, [[1, 2]]])
def test_wrong_shape_vectors_raise(bad):
    with pytest.raises(ConversionError, match="expected last dimension 3"):
        frames.ned_to_enu(bad)


def test_bad_eta_nu_quat_cov_raise_value_errors():
    with pytest.raises(ConversionError, match=r"eta: expected shape \(6,\)"):
        frames.eta_nu_to_enu(np.zeros(5), np.zeros(6))
    with pytest.raises(ConversionError, match="nu: non-finite"):
        frames.eta_nu_to_enu(np.zeros(6), [0, 0, 0, 0, np.nan, 0])
    with pytest.raises(ConversionError, match="zero norm"):
        frames.enu_quat_to_ned_euler([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ConversionError, match="quaternion: expected shape"):
        frames.quat_to_rotation([1.0, 0.0, 0.0])
    with pytest.raises(ConversionError, match="pose covariance"):
        frames.pose_covariance_ned_to_enu(np.eye(3))
    with pytest.raises(ValueError):  # ConversionError is a ValueError
        frames.twist_covariance_frd_to_flu(np.full((6, 6), np.inf))
