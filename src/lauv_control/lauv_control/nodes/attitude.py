"""Shared part of the heading and pitch nodes: law selection, gains, water-speed model."""
from __future__ import annotations

import collections
import math

from std_msgs.msg import Float64

from lauv_msgs_py.core import topics
from lauv_msgs_py.qos import qos_profile

from ..core import step
from ..core.config import axis_gains_from
from ..core.laws import check_law
from ..core.speed import SurgeModel
from .base import ControllerNode


class AttitudeNode(ControllerNode):
    """Heading/pitch node base: law, gains, and the surge model fed by actuators/propeller."""

    AXIS = ""

    def build_gains(self, values: dict):
        check_law(values["law"])
        return axis_gains_from(self.AXIS, values, math.radians(float(values["fin_max_deg"])))

    def configure(self, values: dict) -> None:
        self.fin_max_deg = values["fin_max_deg"]      # the command limit (saturated())
        self.gains = self.build_gains(values)
        self.surge = SurgeModel(self.vehicle)
        self.rpm = None
        self.rpm_log = collections.deque(maxlen=64)   # lockstep: (index, rpm) of every command seen
        self.rpm_count = 0                            # propeller commands received
        self.nav_count = 0                            # lockstep: water_speed calls (one per nav)
        self.make_controller(values)
        self.create_subscription(Float64, topics.ACTUATOR_PROPELLER, self._on_rpm,
                                 qos_profile(topics.QOS_ACTUATOR))

    def validate(self, values: dict) -> None:
        self.build_gains(values)

    def saturated(self, value: float) -> bool:
        return abs(value) >= math.radians(float(self.fin_max_deg)) * (1.0 - 1e-9)

    def apply(self, values: dict) -> None:
        gains = self.build_gains(values)
        self.fin_max_deg = values["fin_max_deg"]
        if gains != self.gains:
            self.gains = gains
            self.make_controller(values)
            self.get_logger().info("gains changed: controller rebuilt")
        elif values["law"] != self.controller_law():
            self.set_law(values["law"])
            self.get_logger().info(f"law switched to {values['law']}")

    def _on_rpm(self, msg: Float64) -> None:
        if math.isfinite(msg.data):
            self.rpm = float(msg.data)
        self.rpm_log.append((self.rpm_count, self.rpm))
        self.rpm_count += 1
        if self.lockstep and self.deferred_since is not None:
            self.guard.trigger()

    def lockstep_ready(self) -> bool:
        """Period k (the next nav/odometry) needs propeller command k-1: it is published before
        nav k exists (the simulator has it before truth k), but by another writer, so it can
        reach this node after nav k. Waited for unless nothing publishes the propeller."""
        k = self.nav_count
        return (k == 0 or self.rpm_count >= k
                or self.count_publishers(topics.ACTUATOR_PROPELLER) == 0)

    def lockstep_awaited(self) -> str:
        return f"propeller command {self.nav_count - 1}"

    def _rpm_of_previous_period(self):
        """Lockstep: the propeller command of period k-1 while computing period k.

        The speed controller sends exactly one command per nav/odometry message. Command k-1
        was published before nav k (the simulator waited for it before it published truth k),
        and the guard waits for it to arrive here (lockstep_ready); command k, computed from the
        same nav k as this node, may or may not have arrived: using it would make the run depend
        on which process was faster. So period k always uses command k-1.
        """
        k = self.nav_count
        self.nav_count += 1
        for index, rpm in reversed(self.rpm_log):
            if index == k - 1:
                return rpm
        return self.rpm if k > 0 and self.rpm_count < k else None

    def water_speed(self, dt: float):
        """Surge speed through the water from the propeller command (None before any)."""
        rpm = self._rpm_of_previous_period() if self.lockstep else self.rpm
        return step.water_speed(self.surge, rpm, dt)

    # subclass: make_controller(values), controller_law(), set_law(name)
    def make_controller(self, values: dict) -> None:
        raise NotImplementedError
