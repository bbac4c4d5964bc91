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
from lauv_msgs_py.core import lockstep, schema, topics
from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.core.geodesy import GeoOrigin
from lauv_msgs_py.core.pressure import PressureParams
from lauv_msgs_py.qos import STREAM_QOS
from lauv_msgs_py.node_main import check_parameter_names, init_ros, node_ready, teardown
from lauv_msgs_py.spin import (LeanExecutor, exit_if_interrupted,
                               interrupted)

from ..core import sensors as S
from ..core.nodeparams import SENSORS_PARAMS

NAME = lockstep.SENSORS
_D = math.pi / 180.0
PARAMS = SENSORS_PARAMS


sensor_params_from = S.sensor_params_from


class SensorsNode(Node):
    """Truth in, noisy sensor messages out (order gps, dvl, depth, imu)."""

    def __init__(self, **kwargs):
        super().__init__(NAME, **kwargs)
        v = declare_table(self, PARAMS)
        self.sp = sensor_params_from(v)
        self.origin = GeoOrigin(lat_deg=v["origin_lat_deg"], lon_deg=v["origin_lon_deg"], alt_m=0.0)
        self.pressure = schema.build(PressureParams, v)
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
