"""Topic names, QoS profiles and frame ids of the LAUV node graph (docs/design.md).

Names are relative, so they resolve under the node namespace (default ``/lauv``) and stay
remappable. QoS profiles are plain descriptions (no rclpy here); ``lauv_msgs_py.qos`` turns
them into ``rclpy.qos.QoSProfile`` objects.

Setpoint meanings (marine, as the topics document):
- ``setpoint/heading``: compass heading, rad (0 = north, +pi/2 = east); any real value, wrapped.
- ``setpoint/depth``: depth, m, positive down; selects depth mode.
- ``setpoint/pitch``: pitch, rad, nose-up positive; direct pitch mode until the next depth setpoint.
- ``setpoint/speed``: surge speed through the water, m/s.
"""
from __future__ import annotations

from dataclasses import dataclass

DEFAULT_NAMESPACE = "/lauv"

SETPOINT_HEADING = "setpoint/heading"
SETPOINT_DEPTH = "setpoint/depth"
SETPOINT_PITCH = "setpoint/pitch"
SETPOINT_SPEED = "setpoint/speed"
ACTUATOR_RUDDER = "actuators/rudder"        # std_msgs/Float64, commanded fin angle, rad
ACTUATOR_ELEVATOR = "actuators/elevator"    # std_msgs/Float64, commanded fin angle, rad
ACTUATOR_PROPELLER = "actuators/propeller"  # std_msgs/Float64, commanded propeller speed, rpm
TRUTH_ODOMETRY = "truth/odometry"           # nav_msgs/Odometry, ground truth (ENU/FLU)
SENSOR_IMU = "sensors/imu"                  # sensor_msgs/Imu
SENSOR_DEPTH = "sensors/depth"              # sensor_msgs/FluidPressure
SENSOR_DVL = "sensors/dvl"                  # geometry_msgs/TwistWithCovarianceStamped
SENSOR_GPS = "sensors/gps"                  # sensor_msgs/NavSatFix
NAV_ODOMETRY = "nav/odometry"               # nav_msgs/Odometry, the observer's estimate
CLOCK = "/clock"                            # rosgraph_msgs/Clock, absolute name
DIAGNOSTICS = "/diagnostics"                # diagnostic_msgs/DiagnosticArray, absolute (docs/diagnostics.md)
#: controller internals, std_msgs/Float64MultiArray, layout in lauv_control.core.internals
CONTROL_HEADING_STATE = "control/heading/state"   # lauv_heading_controller
CONTROL_PITCH_STATE = "control/pitch/state"       # lauv_pitch_controller (pitch and depth loop)
CONTROL_SPEED_STATE = "control/speed/state"       # lauv_speed_controller

FRAME_WORLD = "odom"        # ENU world frame on the wire
FRAME_BODY = "base_link"    # FLU body frame on the wire
FRAME_IMU = "base_link"
FRAME_DVL = "base_link"
FRAME_GPS = "base_link"

SETPOINT_TOPICS = (SETPOINT_HEADING, SETPOINT_DEPTH, SETPOINT_PITCH, SETPOINT_SPEED)
ACTUATOR_TOPICS = (ACTUATOR_RUDDER, ACTUATOR_ELEVATOR, ACTUATOR_PROPELLER)
SENSOR_TOPICS = (SENSOR_IMU, SENSOR_DEPTH, SENSOR_DVL, SENSOR_GPS)
CONTROL_STATE_TOPICS = (CONTROL_HEADING_STATE, CONTROL_PITCH_STATE, CONTROL_SPEED_STATE)


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile described without rclpy: reliability, durability, history depth."""

    reliable: bool
    transient_local: bool
    depth: int


#: setpoints: a node started late still gets the last one
QOS_SETPOINT = QosSpec(reliable=True, transient_local=True, depth=1)
#: actuator commands: reliable so lockstep never loses a command
QOS_ACTUATOR = QosSpec(reliable=True, transient_local=False, depth=10)
#: state and sensor streams
QOS_STREAM = QosSpec(reliable=True, transient_local=False, depth=50)
#: /clock as rclpy's time source subscribes to it
QOS_CLOCK = QosSpec(reliable=False, transient_local=False, depth=1)
#: /diagnostics: reliable, volatile, depth 10 (every node writes it, one status per second)
QOS_DIAGNOSTICS = QosSpec(reliable=True, transient_local=False, depth=10)

#: (topic, type name, QoS) of every topic of the design, used by the recorder and the runner
TOPIC_TABLE = (
    (SETPOINT_HEADING, "std_msgs/msg/Float64", QOS_SETPOINT),
    (SETPOINT_DEPTH, "std_msgs/msg/Float64", QOS_SETPOINT),
    (SETPOINT_PITCH, "std_msgs/msg/Float64", QOS_SETPOINT),
    (SETPOINT_SPEED, "std_msgs/msg/Float64", QOS_SETPOINT),
    (ACTUATOR_RUDDER, "std_msgs/msg/Float64", QOS_ACTUATOR),
    (ACTUATOR_ELEVATOR, "std_msgs/msg/Float64", QOS_ACTUATOR),
    (ACTUATOR_PROPELLER, "std_msgs/msg/Float64", QOS_ACTUATOR),
    (TRUTH_ODOMETRY, "nav_msgs/msg/Odometry", QOS_STREAM),
    (SENSOR_IMU, "sensor_msgs/msg/Imu", QOS_STREAM),
    (SENSOR_DEPTH, "sensor_msgs/msg/FluidPressure", QOS_STREAM),
    (SENSOR_DVL, "geometry_msgs/msg/TwistWithCovarianceStamped", QOS_STREAM),
    (SENSOR_GPS, "sensor_msgs/msg/NavSatFix", QOS_STREAM),
    (NAV_ODOMETRY, "nav_msgs/msg/Odometry", QOS_STREAM),
    (CONTROL_HEADING_STATE, "std_msgs/msg/Float64MultiArray", QOS_STREAM),
    (CONTROL_PITCH_STATE, "std_msgs/msg/Float64MultiArray", QOS_STREAM),
    (CONTROL_SPEED_STATE, "std_msgs/msg/Float64MultiArray", QOS_STREAM),
    (CLOCK, "rosgraph_msgs/msg/Clock", QOS_CLOCK),
    (DIAGNOSTICS, "diagnostic_msgs/msg/DiagnosticArray", QOS_DIAGNOSTICS),
)
