"""ros tier (in process, no DDS traffic needed): lauv_sensors publishes, per truth message, what
is due at its stamp, stamped with it, in the order gps, dvl, depth, imu; DVL at 5 Hz and GPS at
1 Hz by stamp; the message covariances are the noise variances; seeded output repeats."""
import numpy as np
import pytest

from lauv_dynamics.core.sensors import specific_force
from lauv_msgs_py import converters
from lauv_msgs_py.core.gnc import wrap_angle

pytestmark = pytest.mark.ros


def _run(ctx, n=300, depth=0.07, **overrides):
    from rclpy.parameter import Parameter

    from rclpy.serialization import deserialize_message

    from lauv_dynamics.nodes.sensors import SensorsNode

    params = [Parameter(k, value=v) for k, v in overrides.items()]
    node = SensorsNode(context=ctx, parameter_overrides=params)
    out = []
    for name, pub in (("gps", node.pub_gps), ("dvl", node.pub_dvl), ("depth", node.pub_depth), ("imu", node.pub_imu)):
        pub.publish = (lambda m, name=name, t=pub.msg_type:
                       out.append((name, deserialize_message(m, t) if isinstance(m, bytes) else m)))
    eta = np.array([3.0, -2.0, depth, 0.02, -0.01, 1.0])
    nu = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.01])
    try:
        for k in range(n):
            node._on_truth(converters.odometry_cdr_from_eta_nu(eta, nu, converters.ns_to_stamp(k * 20_000_000)))
    finally:
        node.destroy_node()
    return out


def test_order_rates_stamps(rclpy_context):
    out = _run(rclpy_context, n=400, gps_fix_delay_s=1.0)      # 8 s of 50 Hz truth, surfaced
    order = {"gps": 0, "dvl": 1, "depth": 2, "imu": 3}
    by_stamp = {}
    for name, m in out:
        by_stamp.setdefault(converters.stamp_to_ns(m.header.stamp), []).append(name)
    assert len(by_stamp) == 400
    for t, names in by_stamp.items():
        assert [order[n] for n in names] == sorted(order[n] for n in names)
        assert names[-2:] == ["depth", "imu"]
    counts = {n: sum(1 for m, _ in out if m == n) for n in order}
    assert counts["imu"] == counts["depth"] == 400
    assert counts["dvl"] == 40                     # 5 Hz over 8 s
    assert counts["gps"] == 7                      # 1 Hz from t = 1 s (fix delay) to 7 s
    gps_t = sorted(converters.stamp_to_ns(m.header.stamp) for n, m in out if n == "gps")
    assert gps_t[0] == 1_000_000_000


def test_covariances_match_noise(rclpy_context):
    out = _run(rclpy_context, n=1500, depth=5.0)
    imu = [converters.imu_to_arrays(m) for n, m in out if n == "imu"]
    yaw_err = np.array([wrap_angle(d.euler[2] - 1.0) for d in imu])
    assert np.var(yaw_err) == pytest.approx(imu[-1].euler_cov[2, 2], rel=0.15)
    acc = np.array([d.accel for d in imu[1:]])
    assert np.var(acc[:, 0]) == pytest.approx(imu[-1].accel_cov[0, 0], rel=0.15)
    x = np.r_[3.0, -2.0, 5.0, 0.02, -0.01, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.01]
    f_true = specific_force(x, np.zeros(3))         # constant velocity: gravity + omega x v
    np.testing.assert_allclose(acc.mean(axis=0), f_true, atol=0.005)
    depth = np.array([converters.depth_from_fluid_pressure(m) for n, m in out if n == "depth"])
    dvar = converters.depth_variance_from_fluid_pressure(next(m for n, m in out if n == "depth"))
    assert np.var(depth) == pytest.approx(dvar, rel=0.15) and dvar == pytest.approx(0.02 ** 2)
    dvl = [converters.velocity_from_dvl(m) for n, m in out if n == "dvl"]
    v = np.array([d[0] for d in dvl])
    assert all(d[2] for d in dvl)
    assert np.var(v[:, 0]) == pytest.approx(dvl[0][1][0, 0], rel=0.3)
    assert not any(n == "gps" for n, _ in out)     # submerged: no GPS


def test_seeded_repeatable(rclpy_context):
    a = _run(rclpy_context, n=20, seed=5)
    b = _run(rclpy_context, n=20, seed=5)
    c = _run(rclpy_context, n=20, seed=6)
    ya = [converters.imu_to_arrays(m).omega for n, m in a if n == "imu"]
    yb = [converters.imu_to_arrays(m).omega for n, m in b if n == "imu"]
    yc = [converters.imu_to_arrays(m).omega for n, m in c if n == "imu"]
    np.testing.assert_array_equal(ya, yb)
    assert not np.allclose(ya, yc)


def test_dead_reckoning_never_fixes(rclpy_context):
    out = _run(rclpy_context, n=400, nav_mode="dead_reckoning", gps_fix_delay_s=0.0)
    assert not any(n == "gps" for n, _ in out)


def test_noise_off_exact_with_zero_covariance(rclpy_context):
    out = _run(rclpy_context, n=10, depth=5.0, noise=False)
    d = [converters.imu_to_arrays(m) for n, m in out if n == "imu"]
    np.testing.assert_allclose(d[-1].euler, [0.02, -0.01, 1.0], atol=1e-12)
    assert np.all(d[-1].euler_cov == 0) and np.all(d[-1].omega_cov == 0)
