"""lauv_observer node: parameters = `lauv config dump lauv_observer`, bad parameters, lockstep protocol."""
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ros

BIN = Path(sys.executable).parent


def test_declared_parameters_equal_config_dump(rclpy_context):
    from conftest import assert_declared_equal_dump
    from lauv_observer.nodes.observer import ObserverNode

    node = ObserverNode(context=rclpy_context)
    try:
        assert_declared_equal_dump(node, "lauv_observer")
    finally:
        node.destroy_node()


def test_bad_parameter_at_start_exits_2(ros_env):
    cmd = [str(BIN / "lauv_observer"), "--ros-args", "-p", "steering_pole_1:=0.0"]
    r = subprocess.run(cmd, env=ros_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "steering_pole_1" in r.stderr


@pytest.mark.parametrize("arg,key", [
    ("steering_model_error_rel:=-0.5", "steering_model_error_rel"),      # outside the ROS range
    ("steering_innovation_layer_deg:=0.0", "steering_innovation_layer_deg"),
    ("gyro_sigma_deg_s:=-1.0", "gyro_sigma_deg_s"),
])
def test_bad_new_setting_at_start_exits_2(ros_env, arg, key):
    cmd = [str(BIN / "lauv_observer"), "--ros-args", "-p", arg]
    r = subprocess.run(cmd, env=ros_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert key in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_runtime_parameter_change_validated(rclpy_context):
    from rclpy.parameter import Parameter

    from lauv_observer.nodes.observer import ObserverNode

    node = ObserverNode(context=rclpy_context)
    try:
        bad = node.set_parameters([Parameter("steering_sliding_pole_2", value=-2.0)])   # = sliding_pole_1
        assert not bad[0].successful and "steering_sliding_pole_2" in bad[0].reason and "distinct" in bad[0].reason
        bad = node.set_parameters([Parameter("nav_mode", value="sonar")])
        assert not bad[0].successful and "nav_mode" in bad[0].reason
        ok = node.set_parameters([Parameter("steering_switching_scale", value=0.0)])
        assert ok[0].successful
        assert node.cfg.steering.switching_scale == 0.0
    finally:
        node.destroy_node()


def test_lockstep_one_nav_per_imu_with_its_stamp(rclpy_context):
    """Lockstep: every sensors/imu gives exactly one nav/odometry stamped with the imu stamp,
    and a depth sample published just before the imu (same stamp) is applied first."""
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import FluidPressure, Imu

    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile
    from lauv_observer.nodes.observer import ObserverNode

    node = ObserverNode(context=rclpy_context, parameter_overrides=[Parameter("lockstep", value=True)])
    peer = __import__("rclpy").create_node("observer_peer", context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    ex.add_node(peer)
    qos = qos_profile(topics.QOS_STREAM)
    got = []
    peer.create_subscription(Odometry, topics.NAV_ODOMETRY, got.append, qos)
    pub_imu = peer.create_publisher(Imu, topics.SENSOR_IMU, qos)
    pub_depth = peer.create_publisher(FluidPressure, topics.SENSOR_DEPTH, qos)
    try:
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline and not (
                pub_imu.get_subscription_count() and pub_depth.get_subscription_count()
                and peer.count_publishers(topics.NAV_ODOMETRY)):
            ex.spin_once(timeout_sec=0.05)
        n = 20
        for k in range(1, n + 1):
            t = 0.02 * k
            pub_depth.publish(conv.fluid_pressure_from_depth(3.0, t))
            pub_imu.publish(conv.imu_from_euler_rates([0.0, 0.0, 0.5], [0.0, 0.0, 0.0], t))
            end = time.monotonic() + 5.0
            while len(got) < k and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.05)
        # bad data on the wire: NaN depth and a NaN quaternion (dropped, counted, nav stays finite)
        for k in range(n + 1, n + 4):
            t = 0.02 * k
            bad_depth = FluidPressure()
            bad_depth.header.stamp = conv.sec_to_stamp(t)
            bad_depth.fluid_pressure = float("nan")
            pub_depth.publish(bad_depth)
            imu = conv.imu_from_euler_rates([0.0, 0.0, 0.5], [0.0, 0.0, 0.0], t)
            imu.orientation.x = float("nan")
            pub_imu.publish(imu)
            end = time.monotonic() + 5.0
            while len(got) < k and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        stamps = [conv.stamp_to_sec(m.header.stamp) for m in got]
        assert len(got) == n + 3
        np.testing.assert_allclose(stamps, 0.02 * np.arange(1, n + 4), atol=1e-9)
        for m in got[n:]:
            e2, n2, p2, t2 = conv.eta_nu_from_odometry(m)
            assert all(np.all(np.isfinite(a)) for a in (e2, n2, p2, t2))
        assert node.state.health.dropped["imu"] == 3 and node.state.health.dropped["depth"] == 3
        got = got[:n]
        eta, nu, pose, twist = conv.eta_nu_from_odometry(got[-1])
        assert eta[2] > 0.0                      # depth correction applied (started at 0 m)
        assert math.isclose(eta[5], 0.5, abs_tol=0.05)
        assert pose[0, 0] > 0.0 and np.all(np.isfinite(pose))
    finally:
        ex.shutdown()
        peer.destroy_node()
        node.destroy_node()


def test_lockstep_estimate_does_not_depend_on_dvl_imu_arrival_order(rclpy_context):
    """The sensors node publishes DVL k just before IMU k, by another writer, so it can arrive
    on either side of IMU k. In lockstep the observer applies it after IMU k either way: two nodes
    fed the same samples, DVL before IMU in one and after it in the other, end bit-identical
    (before, the order changed the 9th digit of a `lauv run` report on a loaded machine)."""
    from rclpy.parameter import Parameter

    from lauv_msgs_py import converters as conv
    from lauv_observer.nodes.observer import DEPTH, DVL, IMU, ObserverNode

    nodes = [ObserverNode(context=rclpy_context, parameter_overrides=[Parameter("lockstep", value=True)])
             for _ in range(2)]
    try:
        for i, node in enumerate(nodes):
            imu_in, dvl_in = node._sensor(IMU, node._on_imu), node._sensor(DVL, node._on_dvl)
            depth_in = node._sensor(DEPTH, node._on_depth)
            for k in range(40):
                t = 0.02 * k
                imu = conv.imu_from_euler_rates([0.0, 0.01, 0.3 + 0.002 * k], [0.0, 0.0, 0.1], t)
                dvl = conv.dvl_from_velocity(np.array([1.0 + 0.001 * k, 0.05, 0.0]), t) if k % 5 == 0 else None
                depth_in(conv.fluid_pressure_from_depth(2.0, t))
                if dvl is not None and i == 0:
                    dvl_in(dvl)
                imu_in(imu)
                node._on_guard()                     # what the guard does when IMU k is in
                if dvl is not None and i == 1:
                    dvl_in(dvl)
        a, b = (n.state for n in nodes)
        assert a.sensors.t_dvl == b.sensors.t_dvl == pytest.approx(0.7) and a.sensors.t_imu == b.sensors.t_imu
        for name in ("steering", "diving", "rolling"):
            assert np.array_equal(getattr(a, name).x, getattr(b, name).x), name
        assert np.array_equal(a.actuators.fins, b.actuators.fins)
        assert a.actuators.u == b.actuators.u and np.array_equal(a.nav.s, b.nav.s) and np.array_equal(a.nav.P, b.nav.P)
    finally:
        for n in nodes:
            n.destroy_node()
