"""lauv_heading_controller: setpoint/heading + nav/odometry -> actuators/rudder.

Heading setpoint: compass heading, rad, finite and |heading| <= ``heading_max_abs_deg`` (default
720 deg, two turns; larger values, e.g. 1e300, are rejected, counted and logged instead of
wrapped to an arbitrary angle), wrapped; the error is the smallest signed angle. Law smc|mss|dsc|pid (parameter ``law``, switchable at run time). Before the
first setpoint the node holds the heading it first measures. Rudder in rad, +/-fin_max_deg,
positive turns to port.
"""
from __future__ import annotations

from std_msgs.msg import Float64

from lauv_msgs_py.core import lockstep, topics
from lauv_msgs_py.qos import qos_profile

from ..core import internals, step
from ..core.controller import AttitudeController
from ..core.nodeparams import HEADING_PARAMS
from .attitude import AttitudeNode
from .base import run_node

NODE_NAME = lockstep.HEADING_CONTROLLER
PARAMS = HEADING_PARAMS


class HeadingNode(AttitudeNode):
    """Heading autopilot node."""

    NODE_NAME = NODE_NAME
    OUTPUT_TOPIC = topics.ACTUATOR_RUDDER
    AXIS = "heading"
    STATE_AXIS = "heading"
    STATE_TOPIC = topics.CONTROL_HEADING_STATE

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, PARAMS, **kwargs)
        self.setpoint = None
        self.has_setpoint = False   # a setpoint arrived (else: holding the first measured heading)
        self.create_subscription(Float64, topics.SETPOINT_HEADING, self._on_setpoint,
                                 qos_profile(topics.QOS_SETPOINT))
        self.get_logger().info(f"heading controller up: law={self.ctrl.law_name} lockstep={self.lockstep}")

    def make_controller(self, values: dict) -> None:
        self.ctrl = AttitudeController("heading", self.gains, self.vehicle, values["law"])

    def controller_law(self) -> str:
        return self.ctrl.law_name

    def set_law(self, name: str) -> None:
        self.ctrl.set_law(name)

    def reset_controller(self) -> None:
        self.ctrl.reset()

    def _on_setpoint(self, msg: Float64) -> None:
        if not self.check_setpoint(topics.SETPOINT_HEADING, msg.data):
            return
        self.setpoint = step.heading_setpoint(msg.data)
        self.has_setpoint = True

    def compute(self, x, dt: float) -> float:
        cmd, self.setpoint = step.heading_command(self.ctrl, self.setpoint, x, dt, self.water_speed(dt))
        return cmd


    def state_values(self, stamp_s: float, x, cmd: float) -> dict:
        mode = internals.HEADING_MODES["tracking" if self.has_setpoint else "none"]
        return internals.attitude_values(self.ctrl, stamp_s, self.setpoint, x, cmd, mode)


def main(args=None) -> int:
    return run_node(HeadingNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
