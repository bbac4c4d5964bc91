"""Common machinery of the three controller nodes (messages and parameters only; the laws are
in ``lauv_control.core``).

- subscribes ``nav/odometry`` (the ESTIMATE; tests remap it to truth/odometry), decoded with
  ``lauv_msgs_py.converters.eta_nu_from_odometry`` into x = [eta, nu] NED/FRD;
- publishes one command per control period: a timer at ``control_rate_hz`` in ROS time, or in
  ``lockstep`` exactly one command per nav/odometry message: its callback only queues the
  message and triggers a guard condition, whose callback computes and publishes, so setpoints
  and propeller commands delivered in the same executor batch are applied first whatever the
  subscription order (the result of a lockstep run must not depend on process timing);
- stale estimate (no nav/odometry for ``stale_timeout_s`` of ROS time): neutral command (fins 0,
  propeller 0), logged once, the controller state reset; recovers when data returns;
- setpoints are validated by the subclass; a rejected one is logged (throttled) and the last
  valid one kept.
"""
from __future__ import annotations

import math

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64

from lauv_dynamics.core.params import VehicleParams, load_vehicle
from lauv_msgs_py import converters as conv
from lauv_msgs_py.core import topics
from lauv_msgs_py.core.errors import LauvValueError, ParameterError
from lauv_msgs_py.qos import qos_profile


def frange(lo: float, hi: float):
    return [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]


#: parameters every controller node has: name -> (default, description, range, read_only)
BASE_PARAMS = {
    "lockstep": (False, "one command per nav/odometry message (issue 7 lockstep protocol)", None, True),
    "control_rate_hz": (50.0, "command rate without lockstep, Hz (ROS time)", frange(0.1, 1000.0), True),
    "stale_timeout_s": (0.5, "no nav/odometry for this long (ROS time): neutral command, s",
                        frange(0.01, 60.0), False),
    "vehicle_file": ("", "vehicle YAML of the controller's model ('' = built-in LAUV defaults)", None, True),
}


class ControllerNode(Node):
    """Base class: parameters, estimate input, stale handling, timer/lockstep output."""

    OUTPUT_TOPIC = ""

    def __init__(self, name: str, params: dict, **kwargs):
        super().__init__(name, **kwargs)
        self.param_table = {**BASE_PARAMS, **params}
        for pname, (default, desc, rng, ro) in self.param_table.items():
            d = ParameterDescriptor(description=desc, read_only=ro)
            if rng is not None:
                d.floating_point_range = rng
            self.declare_parameter(pname, default, d)
        v = self.values()
        try:
            self.vehicle = load_vehicle(v["vehicle_file"]) if v["vehicle_file"] else VehicleParams.default()
        except (OSError, LauvValueError) as e:
            raise ParameterError("vehicle_file", v["vehicle_file"], str(e)) from None
        self.lockstep = bool(v["lockstep"])
        self.period = 1.0 / float(v["control_rate_hz"])
        self.stale_timeout = float(v["stale_timeout_s"])
        self.configure(v)              # subclass: build the controller (raises ParameterError)
        self.add_on_set_parameters_callback(self._on_set)

        self.x = None                  # latest estimate (12,)
        self.t_est = None              # ROS time (s) of its arrival
        self.t_prev_stamp = None       # stamp of the previous odometry (lockstep dt)
        self.t_prev_tick = None
        self.stale = True
        self.stale_logged = False
        self.n_commands = 0

        self.pub = self.create_publisher(Float64, self.OUTPUT_TOPIC, qos_profile(topics.QOS_ACTUATOR))
        self.create_subscription(Odometry, topics.NAV_ODOMETRY, self._on_odom, qos_profile(topics.QOS_STREAM))
        self.nav_queue = []            # lockstep: nav/odometry messages waiting for the guard
        if self.lockstep:
            self.guard = self.create_guard_condition(self._on_guard)
        else:
            self.create_timer(self.period, self._on_timer)

    # ------------------------------------------------------------------ parameters
    def values(self) -> dict:
        return {n: self.get_parameter(n).value for n in self.param_table}

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        vals = self.values()
        for p in params:
            vals[p.name] = p.value
        try:
            self.validate(vals)
        except (ParameterError, TypeError, ValueError) as e:
            return SetParametersResult(successful=False, reason=str(e))
        self.apply(vals)
        if "stale_timeout_s" in [p.name for p in params]:
            self.stale_timeout = float(vals["stale_timeout_s"])
        return SetParametersResult(successful=True)

    # subclass hooks
    def configure(self, values: dict) -> None:
        raise NotImplementedError

    def validate(self, values: dict) -> None:
        """Raise ParameterError if the values cannot be applied."""

    def apply(self, values: dict) -> None:
        """Apply validated runtime values."""

    def compute(self, x, dt: float) -> float:
        raise NotImplementedError

    def neutral(self) -> float:
        return 0.0

    def reset_controller(self) -> None:
        """Forget the controller state (called when the estimate goes stale)."""

    # ------------------------------------------------------------------ helpers
    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def reject(self, what: str, value, reason: str) -> None:
        self.get_logger().warning(f"rejected {what} = {value!r}: {reason}; keeping the last valid one",
                                  throttle_duration_sec=2.0)

    @staticmethod
    def finite(value) -> bool:
        return isinstance(value, (int, float)) and math.isfinite(value)

    # ------------------------------------------------------------------ input / output
    def _on_odom(self, msg: Odometry) -> None:
        if self.lockstep:
            self.nav_queue.append(msg)
            self.guard.trigger()
            return
        self._use_odom(msg)

    def _on_guard(self) -> None:
        queued, self.nav_queue = self.nav_queue, []
        for msg in queued:
            self._use_odom(msg)

    def _use_odom(self, msg: Odometry) -> None:
        try:
            eta, nu, _, _ = conv.eta_nu_from_odometry(msg)
            x = np.concatenate([eta, nu])
            if not np.all(np.isfinite(x)):
                raise LauvValueError("non-finite state")
        except LauvValueError as e:
            self.get_logger().warning(f"dropped nav/odometry: {e}", throttle_duration_sec=2.0)
            return
        self.x = x
        self.t_est = self.now()
        stamp = conv.stamp_to_sec(msg.header.stamp)
        if self.lockstep:
            dt = self.period if self.t_prev_stamp is None else stamp - self.t_prev_stamp
            self.t_prev_stamp = stamp
            if not 0.0 < dt < 10.0 * self.period:
                dt = self.period
            self._recover_if_stale()
            self._publish(self.compute(x, dt))

    def _recover_if_stale(self) -> None:
        if self.stale:
            if self.stale_logged:
                self.get_logger().info("nav/odometry is back: control resumed")
            self.stale = False
            self.stale_logged = False

    def _on_timer(self) -> None:
        now = self.now()
        dt = self.period if self.t_prev_tick is None else now - self.t_prev_tick
        self.t_prev_tick = now
        if not 0.0 < dt < 10.0 * self.period:
            dt = self.period
        fresh = self.t_est is not None and (now - self.t_est) <= self.stale_timeout and now >= self.t_est
        if not fresh:
            if not self.stale:
                self.reset_controller()
            self.stale = True
            if not self.stale_logged and self.t_est is not None:
                self.get_logger().warning(
                    f"nav/odometry stale (> {self.stale_timeout:.2f} s): neutral command")
                self.stale_logged = True
            self._publish(self.neutral())
            return
        self._recover_if_stale()
        self._publish(self.compute(self.x, dt))

    def _publish(self, value: float) -> None:
        self.pub.publish(Float64(data=float(value)))
        self.n_commands += 1


def run_node(cls, args=None) -> int:
    """main() of a controller node (see lauv_msgs_py.node_main.run_node)."""
    from lauv_msgs_py.node_main import run_node as _run

    return _run(cls, cls.NODE_NAME, args)
