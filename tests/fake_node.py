"""A stand-in for every LAUV node, speaking the lockstep protocol of the brief on the docs/design.md
topics with trivial contents. Used to test ``lauv run``'s process management and lockstep
driver without the real nodes:  ``python fake_node.py <node_name> --ros-args ...``.

Environment ``FAKE_EXIT_AT=<node>:<t_s>``: that node exits with code 3 when the simulated time
of the message it handles reaches t_s (to test a dying node).
"""
import os
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from geometry_msgs.msg import TwistWithCovarianceStamped
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix
from std_msgs.msg import Float64, Float64MultiArray, UInt64
from lauv_msgs_py.core import lockstep
from lauv_msgs_py.matched import MatchReporter
from lauv_msgs_py.qos import qos_profile

REL = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
SP = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL)
ACTS = ("actuators/rudder", "actuators/elevator", "actuators/propeller")
STATES = ("control/heading/state", "control/pitch/state", "control/speed/state")


def _exit_at(name):
    node, _, t = os.environ.get("FAKE_EXIT_AT", "").partition(":")
    return float(t) if node == name and t else -1.0


def _t(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


class Fake(Node):
    def __init__(self, name):
        super().__init__(name)
        self.exit_at = _exit_at(name)
        self.lockstep = self.declare_parameter("lockstep", False).value
        if name == "lauv_sensors":
            self.imu = self.create_publisher(Imu, "sensors/imu", REL)
            self.depth = self.create_publisher(FluidPressure, "sensors/depth", REL)
            self.dvl = self.create_publisher(TwistWithCovarianceStamped, "sensors/dvl", REL)
            self.gps = self.create_publisher(NavSatFix, "sensors/gps", REL)
            self.create_subscription(Odometry, "truth/odometry", self.on_truth, REL)
        elif name == "lauv_observer":
            self.nav = self.create_publisher(Odometry, "nav/odometry", REL)
            self.create_subscription(Imu, "sensors/imu", self.on_imu, REL)
            self.create_subscription(FluidPressure, "sensors/depth", lambda m: None, REL)
            self.create_subscription(TwistWithCovarianceStamped, "sensors/dvl", lambda m: None, REL)
            self.create_subscription(NavSatFix, "sensors/gps", lambda m: None, REL)
            for t in ACTS:
                self.create_subscription(Float64, t, lambda m: None, QoSProfile(depth=10))
        elif name.endswith("_controller"):
            act, sps = {"lauv_heading_controller": (ACTS[0], ["heading"]),
                        "lauv_pitch_controller": (ACTS[1], ["depth", "pitch"]),
                        "lauv_speed_controller": (ACTS[2], ["speed"])}[name]
            self.sp = 0.0
            self.pub = self.create_publisher(Float64, act, QoSProfile(depth=10))
            self.state = self.create_publisher(Float64MultiArray, STATES[ACTS.index(act)], REL)
            for s in sps:
                self.create_subscription(Float64, f"setpoint/{s}", self.on_sp, SP)
            self.create_subscription(Odometry, "nav/odometry", self.on_nav, REL)
            if name != "lauv_speed_controller":
                self.create_subscription(Float64, ACTS[2], lambda m: None, QoSProfile(depth=10))
        elif name == "lauv_recorder":
            self.output = self.declare_parameter("output", "run.mcap").value
            self.count = 0
            for t, ty, q in (("truth/odometry", Odometry, REL), ("sensors/imu", Imu, REL),
                             ("sensors/depth", FluidPressure, REL), ("nav/odometry", Odometry, REL),
                             ("sensors/dvl", TwistWithCovarianceStamped, REL),
                             ("sensors/gps", NavSatFix, REL)):
                self.create_subscription(ty, t, self.on_any, q)
            for t in ACTS:
                self.create_subscription(Float64, t, self.on_any, QoSProfile(depth=10))
            for s in ("heading", "depth", "pitch", "speed"):
                self.create_subscription(Float64, f"setpoint/{s}", self.on_any, SP)
            for t in STATES:
                self.create_subscription(Float64MultiArray, t, self.on_any, REL)

    def check_exit(self, t):
        if 0.0 <= self.exit_at <= t:
            self.get_logger().error(f"fake failure at t={t:.2f} s (exit_at_s)")
            raise SystemExit(3)

    def on_truth(self, m):
        self.check_exit(_t(m.header.stamp))
        i = Imu()
        i.header = m.header
        self.imu.publish(i)
        d = FluidPressure()
        d.header = m.header
        self.depth.publish(d)

    def on_imu(self, m):
        self.check_exit(_t(m.header.stamp))
        o = Odometry()
        o.header = m.header
        self.nav.publish(o)

    def on_sp(self, m):
        self.sp = m.data

    def on_nav(self, m):
        self.check_exit(_t(m.header.stamp))
        self.pub.publish(Float64(data=self.sp))

    def on_any(self, m):
        self.count += 1


class FakeSim(Node):
    def __init__(self):
        super().__init__("lauv_simulator")
        self.exit_at = _exit_at("lauv_simulator")
        self.lockstep = self.declare_parameter("lockstep", False).value
        self.gate = self.declare_parameter("lockstep_gate", False).value
        self.rate = self.declare_parameter("control_rate_hz", 50.0).value
        self.timeout = self.declare_parameter("lockstep_timeout_s", 5.0).value
        self.speed = self.declare_parameter("speed_factor", 1.0).value
        self.truth = self.create_publisher(Odometry, "truth/odometry", REL)
        self.clock = self.create_publisher(Clock, "/clock", QoSProfile(depth=1))
        self.seen = [False] * 3
        self.ack = -1
        for i, t in enumerate(ACTS):
            self.create_subscription(Float64, t, lambda m, i=i: self._seen(i), QoSProfile(depth=10))
        self.ack_sub = self.create_subscription(UInt64, lockstep.ACK_TOPIC, self._ack,
                                                qos_profile(lockstep.QOS_ACK))
        self.timeouts = 0

    def _seen(self, i):
        self.seen[i] = True

    def _ack(self, m):
        self.ack = m.data

    def loop(self, ex):
        dt = 1.0 / self.rate
        # start only once the truth has its readers and (gated) the runner's ack writer matched
        while (self.truth.get_subscription_count() < 3 or (
                self.gate and self.ack_sub.get_publisher_count() == 0)) and rclpy.ok(context=self.context):
            ex.spin_once(timeout_sec=0.01)
        k = 0
        w0 = time.monotonic()
        while rclpy.ok(context=self.context):
            t = k * dt
            if 0.0 <= self.exit_at <= t:
                self.get_logger().error("fake simulator failure")
                raise SystemExit(3)
            stamp = Time(sec=int(t), nanosec=int(round((t - int(t)) * 1e9)) % 1000000000)
            self.clock.publish(Clock(clock=stamp))
            o = Odometry()
            o.header.stamp = stamp
            self.seen = [False] * 3
            self.truth.publish(o)
            if self.lockstep:
                deadline = time.monotonic() + self.timeout
                while not (all(self.seen) and (not self.gate or self.ack >= k)):
                    if time.monotonic() > deadline:
                        self.timeouts += 1
                        break
                    ex.spin_once(timeout_sec=0.01)
            else:
                target = w0 + (k + 1) * dt / max(self.speed, 1e-9) if self.speed > 0 else 0
                while time.monotonic() < target:
                    ex.spin_once(timeout_sec=max(0.0, target - time.monotonic()))
            k += 1


def main():
    name = sys.argv[1]
    rclpy.init(args=sys.argv[2:])
    try:
        if name == "lauv_simulator":
            from rclpy.executors import SingleThreadedExecutor

            n = FakeSim()
            MatchReporter(n)
            ex = SingleThreadedExecutor()
            ex.add_node(n)
            n.loop(ex)
        else:
            n = Fake(name)
            MatchReporter(n)
            rclpy.spin(n)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if name == "lauv_recorder":
            with open(n.output, "w") as f:
                f.write(f"fake recording: {n.count} messages\n")
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
