"""lauv_sensors: the LAUV sensor suite as a ROS 2 node (core: lauv_dynamics.core.sensors).

Driven by ``truth/odometry`` (no timers): on every truth message it publishes what is due at
that stamp, stamped with the truth stamp, in the order ``sensors/gps`` (NavSatFix, only while
the antenna is above water, after the fix delay, in nav_mode ``gps``; at gps_rate_hz),
``sensors/dvl`` (TwistWithCovarianceStamped, body velocity over ground; invalid beyond its
altitude range; at dvl_rate_hz), ``sensors/depth`` (FluidPressure) and ``sensors/imu`` (Imu:
AHRS orientation, rates with gyro bias random walk, specific force), the last two on every
truth message. Covariances in the messages are those of the noise added (see the core).
Acceleration for the specific force: finite difference of the truth body velocity between
consecutive truth messages. Seeded (``seed``); ``noise`` false or ``noise_scale`` 0 = exact sensors.
``lockstep`` is declared for uniformity: this node behaves the same either way.
"""
from __future__ import annotations

import math

import numpy as np
import rclpy
import rclpy.exceptions
import rclpy.logging
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix

from lauv_msgs_py import converters, diagnostics
from lauv_msgs_py.parameters import declare_table
from lauv_msgs_py.core import lockstep, topics
from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.core.geodesy import GeoOrigin
from lauv_msgs_py.core.pressure import PressureParams
from lauv_msgs_py.qos import STREAM_QOS
from lauv_msgs_py.node_main import check_parameter_names, init_ros, node_ready, teardown
from lauv_msgs_py.spin import (LeanExecutor, exit_if_interrupted,
                               interrupted)

from ..core import sensors as S

NAME = lockstep.SENSORS
_D = math.pi / 180.0
# name: (default, description, (lo, hi) or None, read_only): lauv_msgs_py.parameters
PARAMS = {
    "lockstep": (False, "lockstep protocol flag (no effect: output is always driven by truth)", None, True),
    "seed": (0, "seed of the sensor noise generator", (0, 2**31 - 1), True),
    "nav_mode": ("gps", "gps | dead_reckoning (no GPS fix is ever published)", None, True),
    "noise": (True, "sensor noise on (false = exact sensors, zero covariances)", None, True),
    "noise_scale": (1.0, "multiplies every noise std (0 = exact sensors, zero covariances)", (0.0, 100.0), True),
    "attitude_sigma_deg": (0.1, "AHRS roll/pitch noise std, deg", (0.0, 90.0), True),
    "yaw_sigma_deg": (0.5, "AHRS yaw noise std, deg", (0.0, 90.0), True),
    "gyro_sigma_deg_s": (0.05, "gyro white noise std, deg/s", (0.0, 90.0), True),
    "gyro_bias_sigma0_deg_s": (0.01, "initial gyro bias std, deg/s", (0.0, 90.0), True),
    "gyro_bias_walk_deg_s_sqrt_s": (0.001, "gyro bias random walk, deg/s/sqrt(s)", (0.0, 10.0), True),
    "accel_sigma_m_s2": (0.02, "accelerometer white noise std, m/s^2", (0.0, 100.0), True),
    "depth_sigma_m": (0.02, "pressure-sensor depth noise std, m", (0.0, 100.0), True),
    "dvl_rate_hz": (5.0, "DVL rate, Hz (decimated by truth stamp)", (0.01, 1000.0), True),
    "dvl_sigma_m_s": (0.01, "DVL velocity noise std per axis, m/s", (0.0, 10.0), True),
    "dvl_bottom_depth_m": (50.0, "flat sea-bottom depth, m", (0.0, 12000.0), True),
    "dvl_min_altitude_m": (0.3, "DVL minimum altitude for bottom lock, m", (0.0, 1000.0), True),
    "dvl_max_altitude_m": (80.0, "DVL maximum altitude for bottom lock, m", (0.0, 10000.0), True),
    "gps_rate_hz": (1.0, "GPS rate while fixed, Hz (decimated by truth stamp)", (0.01, 100.0), True),
    "gps_sigma_m": (1.5, "GPS horizontal noise std per axis, m", (0.0, 1000.0), True),
    "gps_vertical_sigma_m": (3.0, "GPS vertical noise std, m", (0.0, 1000.0), True),
    "gps_antenna_max_depth_m": (0.2, "antenna above water while the CB depth is below this, m", (-1.0, 10.0), True),
    "gps_fix_delay_s": (5.0, "time from surfacing to the first fix, s", (0.0, 3600.0), True),
    "yaw_bias_deg": (0.0, "constant AHRS heading bias, deg (not in the covariance)", (-10.0, 10.0), True),
    "gyro_bias_offset_deg_s": (0.0, "constant gyro bias on each axis, deg/s (added to the random bias)",
                               (-1.0, 1.0), True),
    "dvl_scale_factor": (0.0, "DVL scale-factor error k: v_dvl = (1 + k) v", (-0.1, 0.1), True),
    "origin_lat_deg": (41.185, "latitude of the NED origin, deg", (-89.0, 89.0), True),
    "origin_lon_deg": (-8.706, "longitude of the NED origin, deg", (-180.0, 180.0), True),
    "water_density": (1000.0, "density for depth -> pressure, kg/m^3 (as the plant)", (500.0, 2000.0), True),
    "atmospheric_pressure_pa": (101325.0, "surface pressure, Pa", (0.0, 200000.0), True),
}


sensor_params_from = S.sensor_params_from


class SensorsNode(Node):
    """Truth in, noisy sensor messages out (order gps, dvl, depth, imu)."""

    def __init__(self, **kwargs):
        super().__init__(NAME, **kwargs)
        v = declare_table(self, PARAMS)
        self.sp = sensor_params_from(v)
        self.origin = GeoOrigin(lat_deg=v["origin_lat_deg"], lon_deg=v["origin_lon_deg"], alt_m=0.0)
        self.pressure = PressureParams(rho=v["water_density"], p_atm=v["atmospheric_pressure_pa"])
        self.suite = S.SensorSuite(self.sp, np.random.default_rng(int(v["seed"])))
        self.prev_ns = None       # stamp of the previous accepted truth message
        self.counts = {"truth": 0, "imu": 0, "depth": 0, "dvl": 0, "gps": 0, "rejected": 0}
        self.pub_gps = self.create_publisher(NavSatFix, topics.SENSOR_GPS, STREAM_QOS)
        self.pub_dvl = self.create_publisher(TwistWithCovarianceStamped, topics.SENSOR_DVL, STREAM_QOS)
        self.pub_depth = self.create_publisher(FluidPressure, topics.SENSOR_DEPTH, STREAM_QOS)
        self.pub_imu = self.create_publisher(Imu, topics.SENSOR_IMU, STREAM_QOS)
        self.create_subscription(Odometry, topics.TRUTH_ODOMETRY, self._on_truth, STREAM_QOS, raw=True)
        self.add_on_set_parameters_callback(lambda params: SetParametersResult(successful=True))
        self.diagnostics = diagnostics.attach(self, "sensors", self._diagnostics)
        self.get_logger().info(f"sensors ready: nav_mode={self.sp.nav_mode}, noise_scale={self.sp.noise_scale}, "
                               f"dvl {self.sp.dvl_rate_hz} Hz, gps {self.sp.gps_rate_hz} Hz, seed={v['seed']}")

    def _on_truth(self, raw: bytes) -> None:
        """One serialised truth/odometry (raw subscription: decoded without a message object)."""
        try:
            eta, nu, _, _, t_ns = converters.eta_nu_from_odometry_cdr(raw, covariances=False)
        except LauvValueError as e:
            self.counts["rejected"] += 1
            self.get_logger().warning(f"rejecting truth message: {e}", throttle_duration_sec=2.0)
            return
        if self.prev_ns is not None and t_ns <= self.prev_ns:
            self.counts["rejected"] += 1
            self.get_logger().warning("rejecting truth message with a non-increasing stamp", throttle_duration_sec=2.0)
            return
        self.prev_ns = t_ns
        self.counts["truth"] += 1
        stamp = converters.ns_to_stamp(t_ns)
        out = self.suite.step(t_ns, np.concatenate([eta, nu]))
        if out.gps is not None:
            pos, cov = out.gps
            self.pub_gps.publish(converters.navsatfix_from_ned(pos, stamp, self.origin, position_cov=cov))
            self.counts["gps"] += 1
        if out.dvl is not None:
            vel, cov, valid = out.dvl
            self.pub_dvl.publish(converters.dvl_from_velocity(vel, stamp, cov=cov, valid=valid))
            self.counts["dvl"] += 1
        depth, var = out.depth
        self.pub_depth.publish(converters.fluid_pressure_from_depth(depth, stamp, var, self.pressure))
        self.counts["depth"] += 1
        euler, omega, accel, ce, co, ca = out.imu
        self.pub_imu.publish(converters.imu_cdr_from_euler_rates(euler, omega, stamp, accel=accel, euler_cov=ce,
                                                                 omega_cov=co, accel_cov=ca))   # serialised
        self.counts["imu"] += 1

    def _diagnostics(self, w) -> None:
        """/diagnostics (docs/diagnostics.md): input and output rates (GPS reported only: it
        publishes at the surface), rejected truth messages."""
        c, f0 = self.counts, w.params.expected_rate_hz
        w.rate(topics.TRUTH_ODOMETRY, c["truth"], f0)
        w.rate(topics.SENSOR_IMU, c["imu"], f0)
        w.rate(topics.SENSOR_DEPTH, c["depth"], f0)
        w.rate(topics.SENSOR_DVL, c["dvl"], self.sp.dvl_rate_hz)
        w.rate(topics.SENSOR_GPS, c["gps"])
        w.events("rejected truth/odometry", c["rejected"])

    def summary(self) -> str:
        c = self.counts
        return (f"{c['truth']} truth messages -> {c['imu']} imu, {c['depth']} depth, {c['dvl']} dvl, "
                f"{c['gps']} gps; {c['rejected']} rejected")


def main(args=None) -> int:
    init_ros(args)   # signals only recorded (the loop ends at its next wake-up), local DDS
    node = None
    try:
        try:
            node = SensorsNode()
            check_parameter_names(node)
        except (ParameterError, LauvValueError, rclpy.exceptions.ParameterException) as e:
            rclpy.logging.get_logger(NAME).error(f"bad parameter: {e}")
            return 2
        node_ready(node)
        executor = LeanExecutor(node)
        try:
            while rclpy.ok() and not interrupted():
                executor.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
    finally:
        if node is not None:
            node.get_logger().info(node.summary())
        teardown(node, NAME)
    exit_if_interrupted(0)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
