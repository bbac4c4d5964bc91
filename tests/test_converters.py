"""lauv_msgs_py.converters (messages <-> NED/FRD arrays) and lauv_msgs_py.qos: known answers,
seeded round trips, covariance ordering and bad input. Message classes only, no ROS graph."""
from __future__ import annotations

import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, NavSatFix, NavSatStatus

from lauv_msgs_py import converters as cv
from lauv_msgs_py.core import geodesy, gnc
from lauv_msgs_py.core.errors import ConversionError
from lauv_msgs_py.core.geodesy import GeoOrigin
from lauv_msgs_py.core.pressure import PressureParams

pytestmark = pytest.mark.unit

PI = math.pi


def random_state(rng):
    eta = np.concatenate([rng.uniform(-500, 500, 3), rng.uniform(-PI, PI, 1),
                          rng.uniform(-1.5, 1.5, 1), rng.uniform(-PI, PI, 1)])
    eta[2] = abs(eta[2])
    nu = np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-1, 1, 3)])
    return eta, nu


def random_cov(rng, n=6):
    A = rng.normal(size=(n, n))
    return A @ A.T


# --- stamps --------------------------------------------------------------------------------

def test_stamps_known_answers():
    t = cv.sec_to_stamp(12.25)
    assert (t.sec, t.nanosec) == (12, 250_000_000)
    assert cv.stamp_to_sec(Time(sec=3, nanosec=500_000_000)) == 3.5
    assert cv.stamp_to_ns(Time(sec=3, nanosec=7)) == 3_000_000_007
    t = cv.ns_to_stamp(1_700_000_000_123_456_789)
    assert (t.sec, t.nanosec) == (1_700_000_000, 123_456_789)
    assert cv.stamp_to_ns(cv.sec_to_stamp(5)) == 5_000_000_000       # int seconds, exact
    assert cv.stamp_to_ns(cv.sec_to_stamp(0.1)) == 100_000_000       # rounded, not truncated
    for ns in (0, 1, 999_999_999, 20_000_000_001):
        assert cv.stamp_to_ns(cv.ns_to_stamp(ns)) == ns


def test_as_stamp_accepts_time_rclpy_time_and_seconds():
    from rclpy.time import Time as RclTime

    src = Time(sec=4, nanosec=2)
    out = cv.as_stamp(src)
    assert out == src and out is not src
    assert cv.stamp_to_ns(cv.as_stamp(RclTime(nanoseconds=1_500_000_000))) == 1_500_000_000
    assert cv.stamp_to_sec(cv.as_stamp(2.5)) == 2.5
    assert cv.stamp_to_ns(RclTime(nanoseconds=42)) == 42


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), "1.0", None, True])
def test_bad_seconds_raise(bad):
    with pytest.raises(ConversionError, match="stamp"):
        cv.sec_to_stamp(bad)


def test_bad_nanoseconds_and_stamp_types_raise():
    with pytest.raises(ConversionError, match="stamp"):
        cv.ns_to_stamp(-5)
    with pytest.raises(ConversionError, match="integer"):
        cv.ns_to_stamp(1.5)
    with pytest.raises(ConversionError, match="outside"):
        cv.ns_to_stamp(2**31 * 10**9)
    with pytest.raises(ConversionError, match="expected builtin_interfaces/Time"):
        cv.stamp_to_sec(1.0)


# --- Odometry -------------------------------------------------------------------------------

def test_odometry_known_answer_heading_east_at_depth():
    eta = [10.0, 20.0, 5.0, 0.0, 0.0, PI / 2]    # 10 m north, 20 m east, 5 m deep, heading east
    nu = [1.5, 0.2, 0.1, 0.0, 0.0, 0.05]          # surge, starboard sway, heave down, starboard turn
    msg = cv.odometry_from_eta_nu(eta, nu, 7.5)
    assert msg.header.frame_id == "odom" and msg.child_frame_id == "base_link"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (7, 500_000_000)
    p = msg.pose.pose.position
    assert (p.x, p.y, p.z) == (20.0, 10.0, -5.0)
    q = msg.pose.pose.orientation
    assert abs(q.w) == pytest.approx(1.0) and abs(q.z) == pytest.approx(0.0, abs=1e-15)  # ENU yaw 0
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    assert (lin.x, lin.y, lin.z) == (1.5, -0.2, -0.1)                                  # FLU body frame
    assert (ang.x, ang.y, ang.z) == (0.0, -0.0, -0.05)
    np.testing.assert_array_equal(msg.pose.covariance, np.zeros(36))


def test_odometry_quaternion_wire_order_is_xyzw():
    msg = cv.odometry_from_eta_nu([0, 0, 0, 0.0, 0.0, 0.0], np.zeros(6), 0.0)   # heading north
    q = msg.pose.pose.orientation
    # ENU yaw +90 deg: (x, y, z, w) = (0, 0, sin 45, cos 45)
    np.testing.assert_allclose([q.x, q.y, q.z, q.w], [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)], atol=1e-15)


def test_odometry_covariance_layout_row_major_enu():
    P = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])   # var north, east, down, phi, theta, psi
    P[0, 2] = P[2, 0] = 0.5                        # north-down
    T = np.diag([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    T[0, 1] = T[1, 0] = 0.05                       # u-v
    msg = cv.odometry_from_eta_nu(np.zeros(6), np.zeros(6), 0.0, pose_cov=P, twist_cov=T)
    c = np.array(msg.pose.covariance)
    assert c.shape == (36,)
    np.testing.assert_allclose(c[[0, 7, 14, 21, 28, 35]], [2.0, 1.0, 3.0, 4.0, 5.0, 6.0])  # x=east first
    assert c[1 * 6 + 2] == pytest.approx(-0.5)     # (y=north, z=up) = -(north, down)
    assert c[2 * 6 + 1] == pytest.approx(-0.5)
    t = np.array(msg.twist.covariance)
    assert t[1] == pytest.approx(-0.05) and t[6] == pytest.approx(-0.05)


def test_odometry_roundtrip_seeded():
    rng = np.random.default_rng(20261213)
    for _ in range(200):
        eta, nu = random_state(rng)
        P, T = random_cov(rng), random_cov(rng)
        eta2, nu2, P2, T2 = cv.eta_nu_from_odometry(cv.odometry_from_eta_nu(eta, nu, 1.0, P, T))
        np.testing.assert_allclose(eta2[:3], eta[:3], atol=1e-12)
        np.testing.assert_allclose(gnc.wrap_angle(eta2[3:] - eta[3:]), 0.0, atol=1e-9)
        np.testing.assert_allclose(nu2, nu, atol=1e-15)
        np.testing.assert_allclose(P2, P, atol=1e-12)
        np.testing.assert_allclose(T2, T, atol=1e-12)


def test_odometry_returns_new_arrays_and_leaves_inputs():
    eta = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    nu = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.1])
    P = np.eye(6)
    keep = eta.copy(), nu.copy(), P.copy()
    msg = cv.odometry_from_eta_nu(eta, nu, 0.0, pose_cov=P)
    out = cv.eta_nu_from_odometry(msg)
    for a, b in zip((eta, nu, P), keep):
        np.testing.assert_array_equal(a, b)
    out[0][:] = 0.0
    out[2][:] = 0.0
    assert msg.pose.pose.position.x == 2.0 and msg.pose.covariance[0] == 1.0


def test_odometry_normalises_quaternion_and_custom_frames():
    msg = cv.odometry_from_eta_nu([0, 0, 0, 0, 0, PI / 2], np.zeros(6), 0.0, frame_id="map",
                                  child_frame_id="lauv/base_link")
    assert msg.header.frame_id == "map" and msg.child_frame_id == "lauv/base_link"
    msg.pose.pose.orientation.w *= 3.0  # not unit any more
    eta, _, _, _ = cv.eta_nu_from_odometry(msg)
    assert eta[5] == pytest.approx(PI / 2)


@pytest.mark.parametrize("eta, nu, kw, match", [
    ([0, 0, np.nan, 0, 0, 0], np.zeros(6), {}, "eta: non-finite"),
    (np.zeros(6), [0, 0, 0, np.inf, 0, 0], {}, "nu: non-finite"),
    (np.zeros(5), np.zeros(6), {}, r"eta: expected shape \(6,\)"),
    (np.zeros(6), np.zeros((2, 6)), {}, r"nu: expected shape \(6,\)"),
    (np.zeros(6), np.zeros(6), {"pose_cov": np.eye(3)}, "pose_cov: expected shape"),
    (np.zeros(6), np.zeros(6), {"twist_cov": np.full((6, 6), np.nan)}, "twist_cov: non-finite"),
    (np.zeros(6), np.zeros(6), {"pose_cov": -np.eye(6)}, "negative variance"),
])
def test_odometry_bad_input(eta, nu, kw, match):
    with pytest.raises(ConversionError, match=match):
        cv.odometry_from_eta_nu(eta, nu, 0.0, **kw)


def _odometry_fields(m):
    pp, tw = m.pose.pose, m.twist.twist
    vals = [pp.position.x, pp.position.y, pp.position.z, pp.orientation.x, pp.orientation.y,
            pp.orientation.z, pp.orientation.w, tw.linear.x, tw.linear.y, tw.linear.z,
            tw.angular.x, tw.angular.y, tw.angular.z]
    return (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id, m.child_frame_id,
            np.array(vals).tobytes(), np.asarray(m.pose.covariance).tobytes(),
            np.asarray(m.twist.covariance).tobytes())


def test_odometry_cdr_equals_the_message_path_seeded():
    """The raw codec: every field of the deserialised bytes equals the message odometry_from_eta_nu
    builds (bit for bit), the length equals serialize_message's, and the decoder returns the same
    arrays as eta_nu_from_odometry of the deserialised message (bit for bit), for frame ids of
    every length modulo the alignment."""
    from rclpy.serialization import deserialize_message, serialize_message

    rng = np.random.default_rng(11)
    for k in range(60):
        eta, nu = random_state(rng)
        covs = (random_cov(rng), random_cov(rng)) if k % 3 else (None, None)
        kw = {"frame_id": "o" * (k % 9), "child_frame_id": "b" * (k % 5)}
        msg = cv.odometry_from_eta_nu(eta, nu, 3.5 + 0.02 * k, *covs, **kw)
        ref = serialize_message(msg)
        raw = cv.odometry_cdr_from_eta_nu(eta, nu, 3.5 + 0.02 * k, *covs, **kw)
        assert len(raw) == len(ref)
        assert _odometry_fields(deserialize_message(raw, Odometry)) == _odometry_fields(msg)
        want = cv.eta_nu_from_odometry(deserialize_message(ref, Odometry))
        got = cv.eta_nu_from_odometry_cdr(ref)
        for a, b in zip(want, got[:4]):
            assert a.tobytes() == b.tobytes()
        assert got[4] == msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        eta2, nu2, pc, tc, _ = cv.eta_nu_from_odometry_cdr(raw, covariances=False)
        assert pc is None and tc is None
        assert eta2.tobytes() == want[0].tobytes() and nu2.tobytes() == want[1].tobytes()


def _imu_fields(m):
    o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
    vals = [o.x, o.y, o.z, o.w, w.x, w.y, w.z, a.x, a.y, a.z]
    return (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id, np.array(vals).tobytes(),
            np.asarray(m.orientation_covariance).tobytes(), np.asarray(m.angular_velocity_covariance).tobytes(),
            np.asarray(m.linear_acceleration_covariance).tobytes())


def test_imu_cdr_equals_the_message_path_seeded():
    """imu_cdr_from_euler_rates: the deserialised bytes equal, field by field and bit for bit, the
    message imu_from_euler_rates builds, with and without orientation, acceleration and
    covariances, for frame ids of every length modulo the alignment; same length as
    serialize_message's."""
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import Imu

    rng = np.random.default_rng(12)
    for k in range(48):
        euler = rng.uniform(-0.5, 0.5, 3) if k % 4 else None
        omega = rng.normal(0.0, 0.1, 3)
        accel = rng.normal(0.0, 1.0, 3) if k % 3 else None
        cov = (lambda: random_cov(rng)[:3, :3]) if k % 2 else (lambda: None)
        kw = {"accel": accel, "euler_cov": cov(), "omega_cov": cov(), "accel_cov": cov(),
              "frame_id": "i" * (k % 9)}
        msg = cv.imu_from_euler_rates(euler, omega, 7.25 + 0.02 * k, **kw)
        raw = cv.imu_cdr_from_euler_rates(euler, omega, 7.25 + 0.02 * k, **kw)
        assert len(raw) == len(serialize_message(msg))
        assert _imu_fields(deserialize_message(raw, Imu)) == _imu_fields(msg)


def test_odometry_cdr_bad_buffers():
    raw = cv.odometry_cdr_from_eta_nu(np.zeros(6), np.zeros(6), 1.0)
    with pytest.raises(ConversionError, match="truncated"):
        cv.eta_nu_from_odometry_cdr(raw[:-8])
    with pytest.raises(ConversionError, match="little-endian"):
        cv.eta_nu_from_odometry_cdr(b"\x00\x00" + raw[2:])
    bad = bytearray(raw)
    bad[-8 * 85:-8 * 84] = np.array([np.nan]).tobytes()     # position x
    with pytest.raises(ConversionError, match="position"):
        cv.eta_nu_from_odometry_cdr(bytes(bad))
    with pytest.raises(ConversionError, match="zero norm"):
        cv.eta_nu_from_odometry_cdr(cv.odometry_cdr_from_eta_nu(np.zeros(6), np.zeros(6), 1.0)[:-8 * 82]
                                    + np.zeros(4).tobytes() + raw[-8 * 78:])


def test_odometry_bad_messages():
    good = cv.odometry_from_eta_nu(np.zeros(6), np.zeros(6), 0.0)
    msg = cv.odometry_from_eta_nu(np.zeros(6), np.zeros(6), 0.0)
    msg.pose.pose.position.y = float("nan")
    with pytest.raises(ConversionError, match="position"):
        cv.eta_nu_from_odometry(msg)
    msg = cv.odometry_from_eta_nu(np.zeros(6), np.zeros(6), 0.0)
    msg.twist.twist.angular.z = float("inf")
    with pytest.raises(ConversionError, match="angular"):
        cv.eta_nu_from_odometry(msg)
    msg = Odometry()
    msg.pose.pose.orientation.w = 0.0
    with pytest.raises(ConversionError, match="zero norm"):
        cv.eta_nu_from_odometry(msg)
    msg = cv.odometry_from_eta_nu(np.zeros(6), np.zeros(6), 0.0)
    msg.pose.covariance[3] = float("nan")
    with pytest.raises(ConversionError, match="pose covariance"):
        cv.eta_nu_from_odometry(msg)
    with pytest.raises(ConversionError, match="expected nav_msgs/Odometry"):
        cv.eta_nu_from_odometry(NavSatFix())
    assert cv.eta_nu_from_odometry(good)[0].shape == (6,)


# --- NavSatFix -------------------------------------------------------------------------------

def test_navsatfix_known_answer_and_roundtrip():
    o = GeoOrigin(41.185, -8.706, 0.0)
    msg = cv.navsatfix_from_ned([1000.0, -500.0, 0.3], 2.0, o, position_cov=np.diag([1.0, 4.0, 9.0]))
    rm, rn = geodesy.radii_of_curvature(math.radians(41.185))
    assert msg.latitude == pytest.approx(41.185 + math.degrees(1000.0 / rm), abs=1e-12)
    assert msg.longitude == pytest.approx(-8.706 - math.degrees(500.0 / (rn * math.cos(math.radians(41.185)))),
                                          abs=1e-12)
    assert msg.altitude == pytest.approx(-0.3)
    assert msg.status.status == NavSatStatus.STATUS_FIX and msg.status.service == NavSatStatus.SERVICE_GPS
    assert msg.position_covariance_type == NavSatFix.COVARIANCE_TYPE_KNOWN
    np.testing.assert_allclose(np.array(msg.position_covariance)[[0, 4, 8]], [4.0, 1.0, 9.0])  # E, N, U
    assert msg.header.frame_id == "base_link"
    np.testing.assert_allclose(cv.ned_from_navsatfix(msg, o), [1000.0, -500.0, 0.3], atol=1e-9)
    np.testing.assert_allclose(cv.navsatfix_covariance_ned(msg), np.diag([1.0, 4.0, 9.0]))
    north, east, down = cv.ned_from_navsatfix(msg, o)
    assert north == pytest.approx(1000.0)


def test_navsatfix_roundtrip_seeded():
    rng = np.random.default_rng(5)
    o = GeoOrigin(-33.9, 151.2, 12.0)
    for ned in rng.uniform(-3000, 3000, size=(100, 3)):
        np.testing.assert_allclose(cv.ned_from_navsatfix(cv.navsatfix_from_ned(ned, 0.0, o), o), ned, atol=1e-9)


def test_navsatfix_no_fix_and_unknown_covariance():
    msg = cv.navsatfix_from_ned([0.0, 0.0, 3.0], 0.0, status=NavSatStatus.STATUS_NO_FIX)
    assert not cv.navsatfix_has_fix(msg)
    assert msg.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN
    assert cv.navsatfix_covariance_ned(msg) is None
    with pytest.raises(ConversionError, match="without a fix"):
        cv.ned_from_navsatfix(msg)
    np.testing.assert_allclose(cv.ned_from_navsatfix(msg, require_fix=False), [0.0, 0.0, 3.0], atol=1e-9)
    with pytest.raises(ConversionError, match="status"):
        cv.navsatfix_from_ned([0.0, 0.0, 0.0], 0.0, status=7)


@pytest.mark.parametrize("lat, lon, alt, match", [
    (90.5, 0.0, 0.0, "latitude outside"), (-90.01, 0.0, 0.0, "latitude outside"),
    (-120.0, 0.0, 0.0, "latitude outside"), (0.0, 181.0, 0.0, "longitude outside"),
    (float("nan"), 0.0, 0.0, "non-finite"), (0.0, 0.0, float("inf"), "non-finite"),
])
def test_navsatfix_bad_messages(lat, lon, alt, match):
    msg = NavSatFix(latitude=lat, longitude=lon, altitude=alt)
    msg.status.status = NavSatStatus.STATUS_FIX
    with pytest.raises(ConversionError, match=match):
        cv.ned_from_navsatfix(msg)


def test_navsatfix_bad_input():
    with pytest.raises(ConversionError, match="shape"):
        cv.navsatfix_from_ned([0.0, 0.0], 0.0)
    with pytest.raises(ConversionError, match="non-finite"):
        cv.navsatfix_from_ned([0.0, np.nan, 0.0], 0.0)
    with pytest.raises(ConversionError, match="position_cov"):
        cv.navsatfix_from_ned([0.0, 0.0, 0.0], 0.0, position_cov=np.eye(2))


# --- FluidPressure ---------------------------------------------------------------------------

def test_fluid_pressure_known_answer_and_roundtrip():
    msg = cv.fluid_pressure_from_depth(10.0, 1.0, 0.0004)
    assert msg.fluid_pressure == pytest.approx(101325.0 + 1000.0 * 9.81 * 10.0)   # Pa, absolute
    assert msg.variance == pytest.approx(0.0004 * 9810.0 ** 2)                    # Pa^2
    assert cv.depth_from_fluid_pressure(msg) == pytest.approx(10.0, abs=1e-12)
    assert cv.depth_variance_from_fluid_pressure(msg) == pytest.approx(0.0004)
    sea = PressureParams(rho=1025.0)
    msg = cv.fluid_pressure_from_depth(15.0, 0.0, 0.0, sea)
    assert cv.depth_from_fluid_pressure(msg, sea) == pytest.approx(15.0, abs=1e-12)
    rng = np.random.default_rng(9)
    for d in rng.uniform(-0.5, 100.0, 50):
        assert cv.depth_from_fluid_pressure(cv.fluid_pressure_from_depth(d, 0.0)) == pytest.approx(d, abs=1e-9)


def test_fluid_pressure_bad_input():
    for bad in (np.nan, np.inf, [1.0, 2.0]):
        with pytest.raises(ConversionError):
            cv.fluid_pressure_from_depth(bad, 0.0)
    with pytest.raises(ConversionError, match="variance"):
        cv.fluid_pressure_from_depth(1.0, 0.0, -1.0)
    for p in (float("nan"), 0.0, -10.0):
        with pytest.raises(ConversionError):
            cv.depth_from_fluid_pressure(FluidPressure(fluid_pressure=p))
    with pytest.raises(ConversionError, match="expected sensor_msgs/FluidPressure"):
        cv.depth_from_fluid_pressure(Odometry())


# --- Imu ---------------------------------------------------------------------------------------

def test_imu_known_answer_at_rest_heading_east():
    msg = cv.imu_from_euler_rates([0.0, 0.0, PI / 2], [0.0, 0.0, 0.1], 3.0, accel=[0.0, 0.0, -9.81],
                                  euler_cov=np.diag([1e-4, 2e-4, 3e-4]), omega_cov=np.eye(3) * 1e-6)
    q = msg.orientation
    assert abs(q.w) == pytest.approx(1.0)                     # ENU yaw 0
    assert msg.angular_velocity.z == pytest.approx(-0.1)      # starboard turn: FLU yaw rate negative
    assert msg.linear_acceleration.z == pytest.approx(9.81)   # specific force at rest: +g up in FLU
    np.testing.assert_allclose(np.array(msg.orientation_covariance)[[0, 4, 8]], [1e-4, 2e-4, 3e-4])
    data = cv.imu_to_arrays(msg)
    np.testing.assert_allclose(data.euler, [0.0, 0.0, PI / 2], atol=1e-12)
    np.testing.assert_allclose(data.omega, [0.0, 0.0, 0.1])
    np.testing.assert_allclose(data.accel, [0.0, 0.0, -9.81])
    np.testing.assert_allclose(data.euler_cov, np.diag([1e-4, 2e-4, 3e-4]))


def test_imu_roundtrip_seeded_with_covariances():
    rng = np.random.default_rng(13)
    for _ in range(100):
        eta, nu = random_state(rng)
        acc = rng.normal(size=3)
        C = [random_cov(rng, 3) for _ in range(3)]
        d = cv.imu_to_arrays(cv.imu_from_euler_rates(eta[3:], nu[3:], 0.0, acc, *C))
        np.testing.assert_allclose(gnc.wrap_angle(d.euler - eta[3:]), 0.0, atol=1e-9)
        np.testing.assert_allclose(d.omega, nu[3:], atol=1e-15)
        np.testing.assert_allclose(d.accel, acc, atol=1e-15)
        for got, want in zip((d.euler_cov, d.omega_cov, d.accel_cov), C):
            np.testing.assert_allclose(got, want, atol=1e-12)


def test_imu_fields_not_provided():
    msg = cv.imu_from_euler_rates(None, [0.1, 0.2, 0.3], 0.0)
    assert msg.orientation_covariance[0] == -1.0 and msg.linear_acceleration_covariance[0] == -1.0
    assert msg.angular_velocity_covariance[0] == 0.0             # provided, covariance unknown
    d = cv.imu_to_arrays(msg)
    assert d.euler is None and d.accel is None and d.euler_cov is None and d.accel_cov is None
    np.testing.assert_allclose(d.omega, [0.1, 0.2, 0.3])


def test_imu_bad_input():
    with pytest.raises(ConversionError, match="euler"):
        cv.imu_from_euler_rates([0.0, np.nan, 0.0], np.zeros(3), 0.0)
    with pytest.raises(ConversionError, match="omega"):
        cv.imu_from_euler_rates(np.zeros(3), np.zeros(4), 0.0)
    with pytest.raises(ConversionError, match="accel"):
        cv.imu_from_euler_rates(np.zeros(3), np.zeros(3), 0.0, accel=[0.0, np.inf, 0.0])
    msg = cv.imu_from_euler_rates(np.zeros(3), np.zeros(3), 0.0)
    msg.angular_velocity.x = float("nan")
    with pytest.raises(ConversionError, match="angular velocity"):
        cv.imu_to_arrays(msg)


# --- DVL -------------------------------------------------------------------------------------------

def test_dvl_known_answer_roundtrip_and_invalid():
    C = np.diag([1e-4, 2e-4, 3e-4])
    C[0, 1] = C[1, 0] = 5e-5
    msg = cv.dvl_from_velocity([1.2, 0.1, -0.05], 4.0, C)
    lin = msg.twist.twist.linear
    assert (lin.x, lin.y, lin.z) == (1.2, -0.1, 0.05)
    c6 = np.array(msg.twist.covariance).reshape(6, 6)
    assert c6[0, 1] == pytest.approx(-5e-5)
    np.testing.assert_array_equal(np.diag(c6)[3:], [-1.0, -1.0, -1.0])  # angular not measured
    v, cov, valid = cv.velocity_from_dvl(msg)
    np.testing.assert_allclose(v, [1.2, 0.1, -0.05])
    np.testing.assert_allclose(cov, C)
    assert valid
    v, _, valid = cv.velocity_from_dvl(cv.dvl_from_velocity([1.0, 0.0, 0.0], 0.0, valid=False))
    assert not valid
    np.testing.assert_array_equal(v, np.zeros(3))


def test_dvl_bad_input():
    with pytest.raises(ConversionError, match="velocity_frd"):
        cv.dvl_from_velocity([np.nan, 0.0, 0.0], 0.0)
    with pytest.raises(ConversionError, match="velocity_frd"):
        cv.dvl_from_velocity([0.0, 0.0], 0.0)
    msg = cv.dvl_from_velocity([1.0, 0.0, 0.0], 0.0)
    msg.twist.twist.linear.z = float("-inf")
    with pytest.raises(ConversionError, match="dvl velocity"):
        cv.velocity_from_dvl(msg)


# --- QoS -------------------------------------------------------------------------------------------

def test_qos_profiles_follow_the_specs():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    from lauv_msgs_py import qos
    from lauv_msgs_py.core import topics

    sp = qos.qos_profile(topics.QOS_SETPOINT)
    assert sp.reliability == ReliabilityPolicy.RELIABLE
    assert sp.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert sp.history == HistoryPolicy.KEEP_LAST and sp.depth == 1
    st = qos.qos_profile(topics.QOS_STREAM)
    assert st.durability == DurabilityPolicy.VOLATILE and st.depth == topics.QOS_STREAM.depth
    assert qos.qos_profile(topics.QOS_CLOCK).reliability == ReliabilityPolicy.BEST_EFFORT
    for name, _type, spec in topics.TOPIC_TABLE:
        p = qos.qos_for_topic(name)
        assert p.depth == spec.depth
        assert (p.reliability == ReliabilityPolicy.RELIABLE) == spec.reliable
        assert (p.durability == DurabilityPolicy.TRANSIENT_LOCAL) == spec.transient_local
    assert qos.qos_for_topic("/lauv/setpoint/depth").durability == DurabilityPolicy.TRANSIENT_LOCAL
    with pytest.raises(KeyError, match="not a topic"):
        qos.qos_for_topic("no/such/topic")
    with pytest.raises(TypeError):
        qos.qos_profile({"reliable": True})
    with pytest.raises(ValueError, match="depth"):
        qos.qos_profile(topics.QosSpec(True, False, 0))
