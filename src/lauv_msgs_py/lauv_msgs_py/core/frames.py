"""Frame conventions: NED/FRD inside the cores, ENU/FLU (REP-103/REP-105) on the wire.

Cores use Fossen/SNAME notation: earth frame NED (x north, y east, z down), body frame FRD
(x forward, y starboard, z down), ZYX Euler angles ``(phi, theta, psi)`` (roll, pitch, yaw),
rotation ``R_b^n = Rz(psi) Ry(theta) Rx(phi)`` (Fossen 2021, eq. 2.18). On the wire, poses are
in an ENU world frame (x east, y north, z up) with a FLU body frame (x forward, y left, z up).
Quaternions here are ``(w, x, y, z)`` arrays; message converters reorder them.

Known answers (tested): a heading of east (psi = pi/2 NED) is ENU yaw 0; north velocity is
ENU +y; depth 5 m is ENU z = -5; nose-up pitch (theta > 0) is a negative rotation about FLU y.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import ConversionError
from .gnc import euler_to_rotation, rotation_entries

#: NED -> ENU permutation (its own inverse): (n, e, d) -> (e, n, -d)
T_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: FRD -> FLU sign flip (its own inverse): (f, r, d) -> (f, -r, -d)
T_FRD_FLU = np.diag([1.0, -1.0, -1.0])
#: ZYX-Euler perturbation (dphi, dtheta, dpsi) NED/FRD -> (droll, dpitch, dyaw) ENU/FLU
T_EULER_NED_ENU = np.diag([1.0, -1.0, -1.0])


def as_finite(a, shape: tuple[int, ...] | None = None, name: str = "array") -> np.ndarray:
    """Return ``a`` as a new float array; raise ConversionError on NaN/inf or a wrong shape.

    ``shape`` may use -1 for "any length" in a dimension, e.g. ``(-1, 3)``.
    """
    arr = np.array(a, dtype=float)
    if shape is not None:
        ok = arr.ndim == len(shape) and all(s == -1 or s == d for s, d in zip(shape, arr.shape))
        if not ok:
            raise ConversionError(f"{name}: expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConversionError(f"{name}: non-finite value in {arr!r}")
    return arr


def _vec3(v, name: str) -> np.ndarray:
    arr = as_finite(v, name=name)
    if arr.shape[-1:] != (3,):
        raise ConversionError(f"{name}: expected last dimension 3, got shape {arr.shape}")
    return arr


def ned_to_enu(v) -> np.ndarray:
    """Earth-frame vector(s) NED -> ENU (positions, velocities); shape (..., 3)."""
    return _vec3(v, "ned vector") @ T_NED_ENU.T


def enu_to_ned(v) -> np.ndarray:
    """Earth-frame vector(s) ENU -> NED; shape (..., 3)."""
    return _vec3(v, "enu vector") @ T_NED_ENU.T


def frd_to_flu(v) -> np.ndarray:
    """Body-frame vector(s) FRD -> FLU (velocities, rates, forces); shape (..., 3)."""
    return _vec3(v, "frd vector") @ T_FRD_FLU.T


def flu_to_frd(v) -> np.ndarray:
    """Body-frame vector(s) FLU -> FRD; shape (..., 3)."""
    return _vec3(v, "flu vector") @ T_FRD_FLU.T


def rotation_to_euler(R) -> np.ndarray:
    """ZYX Euler angles ``(phi, theta, psi)`` from a rotation matrix (Fossen 2021, eq. 2.67)."""
    R = as_finite(R, (3, 3), "rotation")
    phi = math.atan2(R[2, 1], R[2, 2])
    theta = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    psi = math.atan2(R[1, 0], R[0, 0])
    return np.array([phi, theta, psi])


def euler_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` of ``R_b^n`` for ZYX Euler angles (Fossen 2021, eq. 2.69)."""
    c1, s1 = math.cos(psi / 2), math.sin(psi / 2)
    c2, s2 = math.cos(theta / 2), math.sin(theta / 2)
    c3, s3 = math.cos(phi / 2), math.sin(phi / 2)
    return np.array([
        c1 * c2 * c3 + s1 * s2 * s3,
        c1 * c2 * s3 - s1 * s2 * c3,
        c1 * s2 * c3 + s1 * c2 * s3,
        s1 * c2 * c3 - c1 * s2 * s3,
    ])


def quat_to_rotation(q) -> np.ndarray:
    """Rotation matrix of a quaternion ``(w, x, y, z)`` (normalised first; Fossen 2021, eq. 2.72)."""
    q = as_finite(q, (4,), "quaternion")
    n = np.linalg.norm(q)
    if n < 1e-9:
        raise ConversionError(f"quaternion: zero norm {q!r}")
    w, x, y, z = q / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rotation_to_quat(R) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)``, w >= 0, of a rotation matrix (Shepperd's method)."""
    R = as_finite(R, (3, 3), "rotation")
    tr = np.trace(R)
    cands = np.array([tr, R[0, 0], R[1, 1], R[2, 2]])
    i = int(np.argmax(cands))
    if i == 0:
        w = 0.5 * math.sqrt(max(0.0, 1 + tr))
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
    elif i == 1:
        x = 0.5 * math.sqrt(max(0.0, 1 + 2 * R[0, 0] - tr))
        q = [(R[2, 1] - R[1, 2]) / (4 * x), x, (R[0, 1] + R[1, 0]) / (4 * x), (R[0, 2] + R[2, 0]) / (4 * x)]
    elif i == 2:
        y = 0.5 * math.sqrt(max(0.0, 1 + 2 * R[1, 1] - tr))
        q = [(R[0, 2] - R[2, 0]) / (4 * y), (R[0, 1] + R[1, 0]) / (4 * y), y, (R[1, 2] + R[2, 1]) / (4 * y)]
    else:
        z = 0.5 * math.sqrt(max(0.0, 1 + 2 * R[2, 2] - tr))
        q = [(R[1, 0] - R[0, 1]) / (4 * z), (R[0, 2] + R[2, 0]) / (4 * z), (R[1, 2] + R[2, 1]) / (4 * z), z]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def quat_to_euler(q) -> np.ndarray:
    """ZYX Euler angles ``(phi, theta, psi)`` of a quaternion ``(w, x, y, z)``."""
    return rotation_to_euler(quat_to_rotation(q))


def ned_euler_to_enu_quat(euler) -> np.ndarray:
    """NED/FRD ZYX Euler angles -> ENU/FLU orientation quaternion ``(w, x, y, z)``.

    ``R_flu^enu = T_ned_enu R_frd^ned T_frd_flu`` (both T are their own inverses).
    """
    e = as_finite(euler, (3,), "euler")
    R = T_NED_ENU @ euler_to_rotation(*e) @ T_FRD_FLU
    return rotation_to_quat(R)


def enu_quat_to_ned_euler(q) -> np.ndarray:
    """ENU/FLU orientation quaternion ``(w, x, y, z)`` -> NED/FRD ZYX Euler angles."""
    R = T_NED_ENU @ quat_to_rotation(q) @ T_FRD_FLU
    return rotation_to_euler(R)


def eta_nu_to_enu(eta, nu):
    """``(eta, nu)`` in NED/FRD -> (position ENU, quaternion ENU/FLU, linear FLU, angular FLU)."""
    eta = as_finite(eta, (6,), "eta")
    nu = as_finite(nu, (6,), "nu")
    return (ned_to_enu(eta[:3]), ned_euler_to_enu_quat(eta[3:]),
            frd_to_flu(nu[:3]), frd_to_flu(nu[3:]))


def enu_to_eta_nu(position, quat, linear, angular):
    """Inverse of :func:`eta_nu_to_enu`: returns new ``(eta, nu)`` arrays in NED/FRD."""
    eta = np.concatenate([enu_to_ned(position), enu_quat_to_ned_euler(quat)])
    nu = np.concatenate([flu_to_frd(linear), flu_to_frd(angular)])
    return eta, nu


def pose_covariance_ned_to_enu(cov) -> np.ndarray:
    """6x6 pose covariance (x, y, z, phi, theta, psi) NED -> ROS (x, y, z, roll, pitch, yaw) ENU/FLU."""
    cov = as_finite(cov, (6, 6), "pose covariance")
    P = np.zeros((6, 6))
    P[:3, :3] = T_NED_ENU
    P[3:, 3:] = T_EULER_NED_ENU
    return P @ cov @ P.T


def pose_covariance_enu_to_ned(cov) -> np.ndarray:
    """Inverse of :func:`pose_covariance_ned_to_enu` (the map is an involution)."""
    return pose_covariance_ned_to_enu(cov)


def twist_covariance_frd_to_flu(cov) -> np.ndarray:
    """6x6 twist covariance (u, v, w, p, q, r) FRD -> FLU (also its own inverse)."""
    cov = as_finite(cov, (6, 6), "twist covariance")
    P = np.zeros((6, 6))
    P[:3, :3] = T_FRD_FLU
    P[3:, 3:] = T_FRD_FLU
    return P @ cov @ P.T


# --- the wire round trips on floats (the in-process twin) -------------------------------------
#
# Each function below is one of the round trips above (NED/FRD -> ENU/FLU -> NED/FRD) written on
# Python floats with the same IEEE operations in the same order, so the same bits:
# - a product by one of the signed permutations T_NED_ENU / T_FRD_FLU / T_EULER_NED_ENU (numpy
#   matmul) is exact: element i is s_i v_pi(i) plus products by 0.0, summed into an accumulator
#   that starts at +0.0, i.e. s_i v_pi(i) + 0.0 (only the sign of a zero can change: -0.0 -> +0.0).
#   Two such products in a row, T applied twice (T T = I), give v + 0.0;
# - ``np.trace`` of a 3x3 is ((0.0 + R00) + R11) + R22; ``np.linalg.norm`` of a vector is
#   sqrt(v . v), the dot product taken with numpy (``ndarray.dot``) as there;
# - the rest (``euler_to_rotation``, Shepperd's method, ``quat_to_rotation``,
#   ``rotation_to_euler``) is scalar arithmetic, written here in the same order.
# tests/test_frames_floats.py checks the identities against the array functions bit for bit
# (signed zeros included).

def _check_finite(vals, name: str) -> None:
    if not all(map(math.isfinite, vals)):
        raise ConversionError(f"{name}: non-finite value in {list(vals)!r}")


def _enu_quat_floats(r00, r01, r02, r10, r11, r12, r20, r21, r22) -> list:
    """``rotation_to_quat`` of R_flu^enu = T_NED_ENU R T_FRD_FLU for R = R_frd^ned given by its
    entries (floats): (w, x, y, z), w >= 0."""
    # R_flu^enu (signed permutation of R's entries, each + 0.0)
    a00, a01, a02 = r10 + 0.0, -r11 + 0.0, -r12 + 0.0
    a10, a11, a12 = r00 + 0.0, -r01 + 0.0, -r02 + 0.0
    a20, a21, a22 = -r20 + 0.0, r21 + 0.0, r22 + 0.0
    tr = ((0.0 + a00) + a11) + a22
    i, m = 0, tr                       # np.argmax([tr, a00, a11, a22]): the first maximum
    if a00 > m:
        i, m = 1, a00
    if a11 > m:
        i, m = 2, a11
    if a22 > m:
        i = 3
    if i == 0:
        w = 0.5 * math.sqrt(max(0.0, 1 + tr))
        q = [w, (a21 - a12) / (4 * w), (a02 - a20) / (4 * w), (a10 - a01) / (4 * w)]
    elif i == 1:
        x = 0.5 * math.sqrt(max(0.0, 1 + 2 * a00 - tr))
        q = [(a21 - a12) / (4 * x), x, (a01 + a10) / (4 * x), (a02 + a20) / (4 * x)]
    elif i == 2:
        y = 0.5 * math.sqrt(max(0.0, 1 + 2 * a11 - tr))
        q = [(a02 - a20) / (4 * y), (a01 + a10) / (4 * y), y, (a12 + a21) / (4 * y)]
    else:
        z = 0.5 * math.sqrt(max(0.0, 1 + 2 * a22 - tr))
        q = [(a10 - a01) / (4 * z), (a02 + a20) / (4 * z), (a12 + a21) / (4 * z), z]
    qa = np.array(q)
    n = math.sqrt(qa.dot(qa))
    q = [v / n for v in q]
    return q if q[0] >= 0 else [-v for v in q]


def ned_euler_to_enu_quat_floats(phi: float, theta: float, psi: float) -> list:
    """:func:`ned_euler_to_enu_quat` of finite floats (same bits): [w, x, y, z]."""
    return _enu_quat_floats(*rotation_entries(phi, theta, psi))


def enu_quat_to_ned_euler_floats(w: float, x: float, y: float, z: float) -> list:
    """:func:`enu_quat_to_ned_euler` of finite floats (same bits): [phi, theta, psi]."""
    qa = np.array([w, x, y, z])
    n = math.sqrt(qa.dot(qa))
    if n < 1e-9:
        raise ConversionError(f"quaternion: zero norm {qa!r}")
    w, x, y, z = w / n, x / n, y / n, z / n
    # quat_to_rotation's entries that rotation_to_euler reads after T_NED_ENU (.) T_FRD_FLU:
    # R00 = b10, R10 = b00, R20 = -b20, R21 = b21, R22 = b22 (each + 0.0)
    b00 = 1 - 2 * (y * y + z * z)
    b10 = 2 * (x * y + z * w)
    b20 = 2 * (x * z - y * w)
    b21 = 2 * (y * z + x * w)
    b22 = 1 - 2 * (x * x + y * y)
    r00, r10, r20, r21, r22 = b10 + 0.0, b00 + 0.0, -b20 + 0.0, b21 + 0.0, b22 + 0.0
    return [math.atan2(r21, r22), -math.asin(max(-1.0, min(1.0, r20))), math.atan2(r10, r00)]


def enu_to_eta_nu_floats(position, quat, linear, angular):
    """:func:`enu_to_eta_nu` of floats (same bits): ``position`` (3), ``quat`` (w, x, y, z),
    ``linear``, ``angular`` (3 each) in ENU/FLU -> new ``(eta, nu)`` arrays in NED/FRD. Each
    linear entry is the signed permutation's ``+-v + 0.0``; the attitude goes through
    :func:`enu_quat_to_ned_euler_floats`. ConversionError for NaN/inf or a zero quaternion."""
    (px, py, pz), (vx, vy, vz), (wx, wy, wz) = position, linear, angular
    _check_finite((px, py, pz, *quat, vx, vy, vz, wx, wy, wz), "odometry")
    eta = np.array([py + 0.0, px + 0.0, -pz + 0.0, *enu_quat_to_ned_euler_floats(*quat)])
    nu = np.array([vx + 0.0, -vy + 0.0, -vz + 0.0, wx + 0.0, -wy + 0.0, -wz + 0.0])
    return eta, nu


def euler_round_trip_floats(phi: float, theta: float, psi: float) -> list:
    """NED/FRD Euler angles through the ENU/FLU quaternion and back, as
    ``enu_quat_to_ned_euler(ned_euler_to_enu_quat(euler))`` (same bits; finite input checked)."""
    _check_finite((phi, theta, psi), "euler")
    return enu_quat_to_ned_euler_floats(*_enu_quat_floats(*rotation_entries(phi, theta, psi)))


def body_round_trip_floats(v) -> list:
    """A body vector (3 floats) FRD -> FLU -> FRD, as ``flu_to_frd(frd_to_flu(v))``: v + 0.0."""
    _check_finite(v, "frd vector")
    return [a + 0.0 for a in v]


def eta_nu_round_trip_floats(x) -> list:
    """[eta, nu] (12 floats) through the Odometry frames and back, as
    ``enu_to_eta_nu(*eta_nu_to_enu(eta, nu))`` (same bits): positions and velocities + 0.0,
    the attitude through the quaternion (:func:`euler_round_trip_floats`)."""
    _check_finite(x, "eta/nu")
    return [x[0] + 0.0, x[1] + 0.0, x[2] + 0.0,
            *enu_quat_to_ned_euler_floats(*_enu_quat_floats(*rotation_entries(x[3], x[4], x[5]))),
            x[6] + 0.0, x[7] + 0.0, x[8] + 0.0, x[9] + 0.0, x[10] + 0.0, x[11] + 0.0]


def pose_covariance_round_trip(cov: np.ndarray) -> np.ndarray:
    """``pose_covariance_enu_to_ned(pose_covariance_ned_to_enu(cov))`` of a finite (6, 6) float
    array: the signed permutation applied twice, cov + 0.0 (same bits)."""
    cov = np.asarray(cov, dtype=float)
    if cov.shape != (6, 6):
        raise ConversionError(f"pose covariance: expected shape (6, 6), got {cov.shape}")
    _check_finite(cov.ravel().tolist(), "pose covariance")
    return cov + 0.0
