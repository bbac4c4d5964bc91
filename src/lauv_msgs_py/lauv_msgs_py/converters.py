"""Message <-> numpy converters: the only module of lauv_msgs_py that uses rclpy message classes.

Cores work in NED/FRD with ``eta = [x, y, z, phi, theta, psi]``, ``nu = [u, v, w, p, q, r]``
(Fossen 2021, eq. 2.3); messages are REP-103/REP-105: ``nav_msgs/Odometry`` pose in the ENU
world frame ``odom``, orientation the ENU/FLU quaternion (x, y, z, w on the wire), twist in the
FLU body frame ``base_link`` (the child frame). All frame maths is ``core.frames``; geodesy is
``core.geodesy``; pressure is ``core.pressure``. Every decoder returns new arrays; every function
raises ``ConversionError`` (a ValueError) on NaN/inf, wrong shapes or out-of-range values.

Stamps: any ``stamp`` argument accepts a ``builtin_interfaces/Time``, an ``rclpy.time.Time`` or
a number of seconds (float or int); ``ns_to_stamp`` takes integer nanoseconds.
Covariance "not provided" follows sensor_msgs: element 0 = -1 (decoders then return None).
"""
from __future__ import annotations

import math
import struct
from typing import NamedTuple

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix, NavSatStatus

from .core import frames, geodesy, pressure, topics
from .core.errors import ConversionError
from .core.frames import as_finite
from .core.geodesy import DEFAULT_ORIGIN, GeoOrigin
from .core.pressure import DEFAULT_PRESSURE, PressureParams

__all__ = [
    "stamp_to_sec", "stamp_to_ns", "sec_to_stamp", "ns_to_stamp", "as_stamp",
    "odometry_from_eta_nu", "eta_nu_from_odometry", "odometry_cdr_from_eta_nu", "eta_nu_from_odometry_cdr",
    "navsatfix_from_ned", "ned_from_navsatfix", "navsatfix_covariance_ned", "navsatfix_has_fix",
    "fluid_pressure_from_depth", "depth_from_fluid_pressure", "depth_variance_from_fluid_pressure",
    "imu_from_euler_rates", "ImuData", "imu_to_arrays",
    "dvl_from_velocity", "velocity_from_dvl",
]

_NS = 1_000_000_000
_INT32_MAX = 2**31 - 1

# --- stamps ---------------------------------------------------------------------------------


def ns_to_stamp(ns: int) -> Time:
    """Integer nanoseconds (>= 0) -> new ``builtin_interfaces/Time``."""
    if isinstance(ns, bool) or not isinstance(ns, (int, np.integer)):
        raise ConversionError(f"stamp: nanoseconds must be an integer, got {ns!r}")
    ns = int(ns)
    if ns < 0 or ns // _NS > _INT32_MAX:
        raise ConversionError(f"stamp: {ns} ns is outside [0, 2^31) s")
    return Time(sec=ns // _NS, nanosec=ns % _NS)


def sec_to_stamp(sec: float) -> Time:
    """Seconds (float, >= 0) -> new ``builtin_interfaces/Time`` (rounded to the nanosecond)."""
    if isinstance(sec, bool) or not isinstance(sec, (int, float, np.integer, np.floating)):
        raise ConversionError(f"stamp: seconds must be a number, got {sec!r}")
    s = float(sec)
    if not math.isfinite(s):
        raise ConversionError(f"stamp: non-finite time {sec!r}")
    if isinstance(sec, (int, np.integer)):
        return ns_to_stamp(int(sec) * _NS)
    return ns_to_stamp(int(round(s * 1e9)))


def stamp_to_ns(stamp) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time`` (or ``rclpy.time.Time``)."""
    if isinstance(stamp, Time):
        return int(stamp.sec) * _NS + int(stamp.nanosec)
    ns = getattr(stamp, "nanoseconds", None)  # rclpy.time.Time
    if isinstance(ns, int):
        return ns
    raise ConversionError(f"stamp: expected builtin_interfaces/Time, got {type(stamp).__name__}")


def stamp_to_sec(stamp) -> float:
    """Seconds (float) of a ``builtin_interfaces/Time`` (or ``rclpy.time.Time``)."""
    return stamp_to_ns(stamp) / 1e9


def as_stamp(stamp) -> Time:
    """A new ``builtin_interfaces/Time`` from a Time message, an ``rclpy.time.Time`` or seconds."""
    if isinstance(stamp, Time):
        return Time(sec=stamp.sec, nanosec=stamp.nanosec)
    if hasattr(stamp, "nanoseconds") and hasattr(stamp, "to_msg"):
        return ns_to_stamp(int(stamp.nanoseconds))
    return sec_to_stamp(stamp)


# --- helpers ----------------------------------------------------------------------------------


def _cov(cov, n: int, name: str) -> np.ndarray:
    c = as_finite(cov, (n, n), name)
    if np.any(np.diag(c) < 0.0):
        raise ConversionError(f"{name}: negative variance on the diagonal {np.diag(c)!r}")
    return c


def _msg_cov(values, n: int, name: str) -> np.ndarray:
    arr = np.array(values, dtype=float)
    if arr.size != n * n:
        raise ConversionError(f"{name}: expected {n * n} elements, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ConversionError(f"{name}: non-finite value in message covariance")
    return arr.reshape(n, n)


def _vec(v) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _xyz(m, name: str) -> np.ndarray:
    return as_finite([m.x, m.y, m.z], (3,), name)


def _quat_wxyz(q, name: str) -> np.ndarray:
    return as_finite([q.w, q.x, q.y, q.z], (4,), name)


def _set_quat(dst, q_wxyz: np.ndarray) -> None:
    dst.w, dst.x, dst.y, dst.z = (float(c) for c in q_wxyz)


# --- Odometry ---------------------------------------------------------------------------------


def odometry_from_eta_nu(eta, nu, stamp, pose_cov=None, twist_cov=None,
                         frame_id: str = topics.FRAME_WORLD,
                         child_frame_id: str = topics.FRAME_BODY) -> Odometry:
    """``(eta, nu)`` NED/FRD (+ 6x6 covariances in the same order) -> ``nav_msgs/Odometry``.

    Pose: position ENU, orientation ENU/FLU quaternion; twist: FLU body frame (REP-105);
    covariances mapped by ``frames.pose_covariance_ned_to_enu`` / ``twist_covariance_frd_to_flu``
    and stored row-major (36). ``None`` covariances are sent as zeros (unknown).
    """
    pos, q, lin, ang, pc, tc = _odometry_fields(eta, nu, pose_cov, twist_cov)
    msg = Odometry()
    msg.header.stamp = as_stamp(stamp)
    msg.header.frame_id = str(frame_id)
    msg.child_frame_id = str(child_frame_id)
    p = msg.pose.pose.position
    p.x, p.y, p.z = _vec(pos)
    _set_quat(msg.pose.pose.orientation, q)
    t = msg.twist.twist
    t.linear.x, t.linear.y, t.linear.z = _vec(lin)
    t.angular.x, t.angular.y, t.angular.z = _vec(ang)
    msg.pose.covariance = np.ascontiguousarray(pc, dtype=np.float64).reshape(36)
    msg.twist.covariance = np.ascontiguousarray(tc, dtype=np.float64).reshape(36)
    return msg


def _odometry_fields(eta, nu, pose_cov, twist_cov):
    """Wire values of an Odometry: position ENU, quaternion (w, x, y, z), linear / angular FLU,
    pose / twist covariances 6x6 (ROS order)."""
    pos, q, lin, ang = frames.eta_nu_to_enu(eta, nu)
    pc = np.zeros((6, 6)) if pose_cov is None else frames.pose_covariance_ned_to_enu(_cov(pose_cov, 6, "pose_cov"))
    tc = np.zeros((6, 6)) if twist_cov is None else frames.twist_covariance_frd_to_flu(_cov(twist_cov, 6, "twist_cov"))
    return pos, q, lin, ang, pc, tc


def eta_nu_from_odometry(msg: Odometry):
    """``nav_msgs/Odometry`` -> new ``(eta, nu, pose_cov, twist_cov)`` arrays in NED/FRD.

    ``eta`` (6,) with Euler angles ZYX (psi in [-pi, pi]), ``nu`` (6,), covariances 6x6.
    The quaternion is normalised; a zero quaternion raises ConversionError.
    """
    if not isinstance(msg, Odometry):
        raise ConversionError(f"expected nav_msgs/Odometry, got {type(msg).__name__}")
    pp, tw = msg.pose.pose, msg.twist.twist
    eta, nu = frames.enu_to_eta_nu(_xyz(pp.position, "odometry position"),
                                   _quat_wxyz(pp.orientation, "odometry orientation"),
                                   _xyz(tw.linear, "odometry linear velocity"),
                                   _xyz(tw.angular, "odometry angular velocity"))
    pose_cov = frames.pose_covariance_enu_to_ned(_msg_cov(msg.pose.covariance, 6, "pose covariance"))
    twist_cov = frames.twist_covariance_frd_to_flu(_msg_cov(msg.twist.covariance, 6, "twist covariance"))
    return eta, nu, pose_cov, twist_cov


# --- Odometry as serialised CDR (raw publish / raw=True subscriptions) -------------------------
#
# nav_msgs/Odometry in CDR (XCDR1, the rmw default): 4-byte encapsulation header (0x00 0x01 =
# little endian), then, aligned relative to the byte after it: stamp (int32 sec, uint32 nanosec),
# frame_id and child_frame_id (uint32 length including the NUL, the bytes, NUL; 4-aligned), then,
# 8-aligned, 85 float64: position (3), orientation x y z w (4), pose covariance (36), linear (3),
# angular (3), twist covariance (36). The bytes of ``rclpy.serialization.serialize_message`` of the
# message built by ``odometry_from_eta_nu`` except the alignment padding (zeros here; Fast CDR leaves
# it unset), without building the message (tests/test_converters.py).

_CDR_LE = b"\x00\x01\x00\x00"
_ODOM_DOUBLES = 85
_ODOM_FORMAT = f"<{_ODOM_DOUBLES}d"


def _cdr_string(out: bytearray, text: str) -> None:
    b = text.encode("utf-8")
    out += b"\x00" * (-(len(out) - 4) % 4)
    out += struct.pack("<I", len(b) + 1) + b + b"\x00"


def odometry_cdr_from_eta_nu(eta, nu, stamp, pose_cov=None, twist_cov=None,
                             frame_id: str = topics.FRAME_WORLD,
                             child_frame_id: str = topics.FRAME_BODY) -> bytes:
    """As :func:`odometry_from_eta_nu`, but the serialised message (CDR bytes, little endian),
    ready for ``Publisher.publish(bytes)``; no message object is built."""
    pos, q, lin, ang, pc, tc = _odometry_fields(eta, nu, pose_cov, twist_cov)
    st = as_stamp(stamp)
    out = bytearray(_CDR_LE)
    out += struct.pack("<iI", st.sec, st.nanosec)
    _cdr_string(out, str(frame_id))
    _cdr_string(out, str(child_frame_id))
    out += b"\x00" * (-(len(out) - 4) % 8)
    vals = np.empty(_ODOM_DOUBLES)
    vals[0:3] = pos
    vals[3:6] = q[1:4]
    vals[6] = q[0]
    vals[7:43] = np.asarray(pc, dtype=np.float64).reshape(36)
    vals[43:46] = lin
    vals[46:49] = ang
    vals[49:85] = np.asarray(tc, dtype=np.float64).reshape(36)
    out += vals.astype("<f8", copy=False).tobytes()
    return bytes(out)


def _cdr_skip_string(data, off: int) -> int:
    off += -(off - 4) % 4
    (n,) = struct.unpack_from("<I", data, off)
    return off + 4 + n


def eta_nu_from_odometry_cdr(data, covariances: bool = True):
    """Serialised ``nav_msgs/Odometry`` (CDR bytes, as a ``raw=True`` subscription delivers it)
    -> ``(eta, nu, pose_cov, twist_cov, stamp_ns)``, NED/FRD, the same arrays as
    :func:`eta_nu_from_odometry` of the deserialised message; ``covariances`` False returns
    None for both covariances (not converted). ConversionError for a truncated or big-endian
    buffer, NaN/inf, a zero quaternion.
    """
    buf = memoryview(data)
    if len(buf) < 24 or bytes(buf[:2]) != b"\x00\x01":
        raise ConversionError("odometry CDR: not a little-endian CDR buffer")
    try:
        sec, nsec = struct.unpack_from("<iI", buf, 4)
        off = _cdr_skip_string(buf, 12)
        off = _cdr_skip_string(buf, off)
        off += -(off - 4) % 8
        if len(buf) < off + 8 * _ODOM_DOUBLES:
            raise struct.error("short buffer")
        v = struct.unpack_from(_ODOM_FORMAT, buf, off)     # 85 floats
    except (struct.error, ValueError) as e:
        raise ConversionError(f"odometry CDR: truncated message ({e})") from None
    try:   # the float path: the same bits as the array path below (tests/test_converters_fast.py)
        eta, nu = frames.enu_to_eta_nu_floats(v[0:3], (v[6], v[3], v[4], v[5]), v[43:46], v[46:49])
    except ConversionError:   # NaN/inf or a zero quaternion: the array path names the field
        eta, nu = frames.enu_to_eta_nu(as_finite(v[0:3], (3,), "odometry position"),
                                       as_finite([v[6], v[3], v[4], v[5]], (4,), "odometry orientation"),
                                       as_finite(v[43:46], (3,), "odometry linear velocity"),
                                       as_finite(v[46:49], (3,), "odometry angular velocity"))
    pose_cov = twist_cov = None
    if covariances:
        pose_cov = frames.pose_covariance_enu_to_ned(_msg_cov(v[7:43], 6, "pose covariance"))
        twist_cov = frames.twist_covariance_frd_to_flu(_msg_cov(v[49:85], 6, "twist covariance"))
    return eta, nu, pose_cov, twist_cov, int(sec) * _NS + int(nsec)


# --- NavSatFix --------------------------------------------------------------------------------


def navsatfix_from_ned(ned, stamp, origin: GeoOrigin = DEFAULT_ORIGIN, position_cov=None,
                       status: int = NavSatStatus.STATUS_FIX,
                       frame_id: str = topics.FRAME_GPS) -> NavSatFix:
    """Local NED position, m (3,) -> ``sensor_msgs/NavSatFix`` (deg, deg, m above WGS-84).

    ``position_cov``: 3x3 NED covariance, m^2, sent in the message's ENU order
    (COVARIANCE_TYPE_KNOWN); ``None`` sends COVARIANCE_TYPE_UNKNOWN. ``status`` is a
    ``NavSatStatus.STATUS_*`` value (NO_FIX = -1 for a fix the receiver cannot give).
    """
    p = as_finite(ned, (3,), "ned")
    lla = geodesy.ned_to_geodetic(p, origin)
    msg = NavSatFix()
    msg.header.stamp = as_stamp(stamp)
    msg.header.frame_id = str(frame_id)
    if int(status) not in (NavSatStatus.STATUS_NO_FIX, NavSatStatus.STATUS_FIX,
                           NavSatStatus.STATUS_SBAS_FIX, NavSatStatus.STATUS_GBAS_FIX):
        raise ConversionError(f"status: not a NavSatStatus value: {status!r}")
    msg.status.status = int(status)
    msg.status.service = NavSatStatus.SERVICE_GPS
    msg.latitude, msg.longitude, msg.altitude = _vec(lla)
    if position_cov is None:
        msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
    else:
        c = _cov(position_cov, 3, "position_cov")
        msg.position_covariance = np.ascontiguousarray(
            frames.T_NED_ENU @ c @ frames.T_NED_ENU.T, dtype=np.float64).reshape(9)
        msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_KNOWN
    return msg


def navsatfix_has_fix(msg: NavSatFix) -> bool:
    """True when the receiver reports a fix (status >= STATUS_FIX)."""
    return int(msg.status.status) >= NavSatStatus.STATUS_FIX


def ned_from_navsatfix(msg: NavSatFix, origin: GeoOrigin = DEFAULT_ORIGIN,
                       require_fix: bool = True) -> np.ndarray:
    """``sensor_msgs/NavSatFix`` -> new local NED position array ``(north, east, down)``, m.

    Raises ConversionError for latitude outside [-90, 90], longitude outside [-180, 180],
    NaN/inf, or (``require_fix``) a message without a fix.
    """
    if not isinstance(msg, NavSatFix):
        raise ConversionError(f"expected sensor_msgs/NavSatFix, got {type(msg).__name__}")
    if require_fix and not navsatfix_has_fix(msg):
        raise ConversionError(f"NavSatFix without a fix (status {msg.status.status})")
    return geodesy.geodetic_to_ned([msg.latitude, msg.longitude, msg.altitude], origin)


def navsatfix_covariance_ned(msg: NavSatFix):
    """3x3 NED position covariance, m^2, of a NavSatFix, or None if its type is UNKNOWN."""
    if msg.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN:
        return None
    c = _msg_cov(msg.position_covariance, 3, "position covariance")
    return frames.T_NED_ENU @ c @ frames.T_NED_ENU.T


# --- FluidPressure ----------------------------------------------------------------------------


def fluid_pressure_from_depth(depth_m: float, stamp, variance_m2: float = 0.0,
                              params: PressureParams = DEFAULT_PRESSURE,
                              frame_id: str = topics.FRAME_BODY) -> FluidPressure:
    """Depth, m positive down -> ``sensor_msgs/FluidPressure`` (absolute pressure, Pa).

    ``variance_m2`` is the DEPTH variance (m^2); the message carries ``(rho g)^2`` times it (Pa^2).
    """
    d = float(as_finite(depth_m, (), "depth_m"))
    msg = FluidPressure()
    msg.header.stamp = as_stamp(stamp)
    msg.header.frame_id = str(frame_id)
    msg.fluid_pressure = pressure.pressure_from_depth(d, params)
    msg.variance = pressure.pressure_variance_from_depth_variance(variance_m2, params)
    return msg


def depth_from_fluid_pressure(msg: FluidPressure, params: PressureParams = DEFAULT_PRESSURE) -> float:
    """``sensor_msgs/FluidPressure`` (Pa) -> depth, m positive down."""
    if not isinstance(msg, FluidPressure):
        raise ConversionError(f"expected sensor_msgs/FluidPressure, got {type(msg).__name__}")
    return pressure.depth_from_pressure(msg.fluid_pressure, params)


def depth_variance_from_fluid_pressure(msg: FluidPressure,
                                       params: PressureParams = DEFAULT_PRESSURE) -> float:
    """Depth variance, m^2, of a FluidPressure message (0 = unknown)."""
    return pressure.depth_variance_from_pressure_variance(msg.variance, params)


# --- Imu --------------------------------------------------------------------------------------


class ImuData(NamedTuple):
    """Decoded Imu in NED/FRD: ``euler`` (phi, theta, psi) rad, ``omega`` (p, q, r) rad/s FRD,
    ``accel`` specific force m/s^2 FRD; covariances 3x3 in the same order; None = not provided."""

    euler: np.ndarray | None
    omega: np.ndarray | None
    accel: np.ndarray | None
    euler_cov: np.ndarray | None
    omega_cov: np.ndarray | None
    accel_cov: np.ndarray | None


def _imu_cov(cov, T, provided: bool, name: str) -> np.ndarray:
    """The 9 message values of an Imu covariance: -1 first if not provided, zeros if unknown."""
    if not provided:
        c = np.zeros(9)
        c[0] = -1.0
    elif cov is None:
        c = np.zeros(9)
    else:
        c = (T @ _cov(cov, 3, name) @ T.T).reshape(9)
    return np.ascontiguousarray(c, dtype=np.float64)


def _imu_fields(euler, omega, accel, euler_cov, omega_cov, accel_cov):
    """The message values of :func:`imu_from_euler_rates`, ENU/FLU: quaternion (w, x, y, z) or
    None, orientation covariance (9), angular velocity (3), its covariance (9), linear
    acceleration (3, zeros if not provided), its covariance (9)."""
    q = frames.ned_euler_to_enu_quat(as_finite(euler, (3,), "euler")) if euler is not None else None
    co = _imu_cov(euler_cov, frames.T_EULER_NED_ENU, euler is not None, "euler_cov")
    w = frames.frd_to_flu(as_finite(omega, (3,), "omega"))
    cw = _imu_cov(omega_cov, frames.T_FRD_FLU, True, "omega_cov")
    a = frames.frd_to_flu(as_finite(accel, (3,), "accel")) if accel is not None else np.zeros(3)
    ca = _imu_cov(accel_cov, frames.T_FRD_FLU, accel is not None, "accel_cov")
    return q, co, w, cw, a, ca


def imu_from_euler_rates(euler, omega, stamp, accel=None, euler_cov=None, omega_cov=None,
                         accel_cov=None, frame_id: str = topics.FRAME_IMU) -> Imu:
    """AHRS output NED/FRD -> ``sensor_msgs/Imu`` ENU/FLU.

    ``euler``: (phi, theta, psi) rad, ZYX, NED/FRD (None: orientation not provided, cov[0] = -1);
    ``omega``: (p, q, r) rad/s FRD -> FLU; ``accel``: specific force FRD, m/s^2 (at rest
    (0, 0, -g)), sent FLU (at rest +g up), None = not provided. ``euler_cov`` maps with
    ``frames.T_EULER_NED_ENU``, the rate/acceleration covariances with ``T_FRD_FLU``.
    """
    q, co, w, cw, a, ca = _imu_fields(euler, omega, accel, euler_cov, omega_cov, accel_cov)
    msg = Imu()
    msg.header.stamp = as_stamp(stamp)
    msg.header.frame_id = str(frame_id)
    if q is not None:
        _set_quat(msg.orientation, q)
    msg.orientation_covariance = co
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = _vec(w)
    msg.angular_velocity_covariance = cw
    if accel is not None:
        msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = _vec(a)
    msg.linear_acceleration_covariance = ca
    return msg


#: sensor_msgs/Imu in CDR after the header: orientation x y z w (4), its covariance (9), angular
#: velocity (3), covariance (9), linear acceleration (3), covariance (9), 8-aligned
_IMU_DOUBLES = 37


def imu_cdr_from_euler_rates(euler, omega, stamp, accel=None, euler_cov=None, omega_cov=None,
                             accel_cov=None, frame_id: str = topics.FRAME_IMU) -> bytes:
    """As :func:`imu_from_euler_rates`, but the serialised message (CDR bytes, little endian,
    the layout of the Odometry section above), ready for ``Publisher.publish(bytes)``."""
    q, co, w, cw, a, ca = _imu_fields(euler, omega, accel, euler_cov, omega_cov, accel_cov)
    st = as_stamp(stamp)
    out = bytearray(_CDR_LE)
    out += struct.pack("<iI", st.sec, st.nanosec)
    _cdr_string(out, str(frame_id))
    out += b"\x00" * (-(len(out) - 4) % 8)
    vals = np.empty(_IMU_DOUBLES)
    if q is None:
        vals[0:4] = (0.0, 0.0, 0.0, 1.0)       # the message's default orientation
    else:
        vals[0:3] = q[1:4]
        vals[3] = q[0]
    vals[4:13] = co
    vals[13:16] = w
    vals[16:25] = cw
    vals[25:28] = a
    vals[28:37] = ca
    out += vals.astype("<f8", copy=False).tobytes()
    return bytes(out)


def _decode_cov(values, T, name):
    c = _msg_cov(values, 3, name)
    if c[0, 0] == -1.0:
        return None
    return T @ c @ T.T


#: reason of the ConversionError raised for a quaternion beyond the norm tolerance
NON_UNIT_QUATERNION = "non-unit quaternion"


def imu_to_arrays(msg: Imu, quat_tol: float | None = None) -> ImuData:
    """``sensor_msgs/Imu`` ENU/FLU -> :class:`ImuData` (new arrays, NED/FRD).

    ``quat_tol``: if given, an orientation whose quaternion norm differs from 1 by more than it
    raises ConversionError (reason :data:`NON_UNIT_QUATERNION`) instead of being normalised;
    a non-unit quaternion is not a rotation, so its attitude is not trusted."""
    if not isinstance(msg, Imu):
        raise ConversionError(f"expected sensor_msgs/Imu, got {type(msg).__name__}")
    euler_cov = _decode_cov(msg.orientation_covariance, frames.T_EULER_NED_ENU, "orientation covariance")
    omega_cov = _decode_cov(msg.angular_velocity_covariance, frames.T_FRD_FLU, "angular velocity covariance")
    accel_cov = _decode_cov(msg.linear_acceleration_covariance, frames.T_FRD_FLU, "acceleration covariance")
    has_q = float(msg.orientation_covariance[0]) != -1.0
    euler = None
    if has_q:
        q = _quat_wxyz(msg.orientation, "imu orientation")
        norm = float(np.linalg.norm(q))
        if quat_tol is not None and abs(norm - 1.0) > quat_tol:
            raise ConversionError(f"imu orientation: {NON_UNIT_QUATERNION} (norm {norm:.6g}, "
                                  f"|norm - 1| > {quat_tol:g}), not normalised")
        euler = frames.enu_quat_to_ned_euler(q)
    omega = (frames.flu_to_frd(_xyz(msg.angular_velocity, "imu angular velocity"))
             if float(msg.angular_velocity_covariance[0]) != -1.0 else None)
    has_a = float(msg.linear_acceleration_covariance[0]) != -1.0
    accel = frames.flu_to_frd(_xyz(msg.linear_acceleration, "imu acceleration")) if has_a else None
    return ImuData(euler, omega, accel, euler_cov, omega_cov, accel_cov)


# --- DVL (TwistWithCovarianceStamped) ----------------------------------------------------------


def dvl_from_velocity(velocity_frd, stamp, cov=None, valid: bool = True,
                      frame_id: str = topics.FRAME_DVL) -> TwistWithCovarianceStamped:
    """DVL bottom-track velocity over ground, m/s FRD (3,) -> TwistWithCovarianceStamped (FLU).

    ``cov``: 3x3 FRD velocity covariance, m^2/s^2 (None: zeros, unknown). The angular part is not
    measured: its covariance block is -1 on the diagonal. ``valid=False`` (no bottom lock / out of
    range) sends zero velocity with covariance element 0 = -1.
    """
    msg = TwistWithCovarianceStamped()
    msg.header.stamp = as_stamp(stamp)
    msg.header.frame_id = str(frame_id)
    v = frames.frd_to_flu(as_finite(velocity_frd, (3,), "velocity_frd"))
    c6 = np.zeros((6, 6))
    c6[3, 3] = c6[4, 4] = c6[5, 5] = -1.0
    if valid:
        l = msg.twist.twist.linear
        l.x, l.y, l.z = _vec(v)
        if cov is not None:
            c6[:3, :3] = frames.T_FRD_FLU @ _cov(cov, 3, "cov") @ frames.T_FRD_FLU.T
    else:
        c6[0, 0] = -1.0
    msg.twist.covariance = np.ascontiguousarray(c6, dtype=np.float64).reshape(36)
    return msg


def velocity_from_dvl(msg: TwistWithCovarianceStamped):
    """TwistWithCovarianceStamped (FLU) -> ``(velocity_frd (3,), cov_frd (3, 3), valid)``.

    ``valid`` is False when covariance element 0 is -1 (velocity then zeros, not a measurement).
    """
    if not isinstance(msg, TwistWithCovarianceStamped):
        raise ConversionError(f"expected TwistWithCovarianceStamped, got {type(msg).__name__}")
    c6 = _msg_cov(msg.twist.covariance, 6, "dvl covariance")
    valid = c6[0, 0] != -1.0
    v = frames.flu_to_frd(_xyz(msg.twist.twist.linear, "dvl velocity"))
    cov = frames.T_FRD_FLU @ c6[:3, :3] @ frames.T_FRD_FLU.T
    return v, cov, bool(valid)
