"""lauv_speed_controller: setpoint/speed + nav/odometry -> actuators/propeller (rpm).

rpm = steady speed map (lauv_dynamics.core.thruster.steady_rpm) + PI on the surge error,
clipped to [0, rpm_max], with anti-windup (lauv_control.core.speed). Speed setpoints in
[0, max_speed_mps]; before the first one the propeller is off. Stale estimate (NEUTRAL, see
lauv_control.core.stale): ``stale_rpm`` (default 0 rpm: the positively buoyant LAUV floats up).
"""
from __future__ import annotations

from std_msgs.msg import Float64

from lauv_msgs_py.core import lockstep, topics
from lauv_msgs_py.qos import qos_profile

from ..core import internals
from ..core.config import speed_gains_from
from ..core.nodeparams import SPEED_PARAMS
from ..core.speed import SpeedController
from ..core.stale import check_stale_rpm
from .base import ControllerNode, run_node

NODE_NAME = lockstep.SPEED_CONTROLLER
PARAMS = SPEED_PARAMS


class SpeedNode(ControllerNode):
    """Propeller speed node."""

    NODE_NAME = NODE_NAME
    OUTPUT_TOPIC = topics.ACTUATOR_PROPELLER
    STATE_AXIS = "speed"
    STATE_TOPIC = topics.CONTROL_SPEED_STATE

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, PARAMS, **kwargs)
        self.setpoint = 0.0
        self.create_subscription(Float64, topics.SETPOINT_SPEED, self._on_setpoint,
                                 qos_profile(topics.QOS_SETPOINT))
        self.get_logger().info(f"speed controller up: lockstep={self.lockstep}")

    def configure(self, values: dict) -> None:
        self.ctrl = SpeedController(speed_gains_from(values), self.vehicle)
        self.safe_rpm = check_stale_rpm(values["stale_rpm"], self.vehicle.rpm_max)

    def validate(self, values: dict) -> None:
        speed_gains_from(values)
        check_stale_rpm(values["stale_rpm"], self.vehicle.rpm_max)

    def apply(self, values: dict) -> None:
        g = speed_gains_from(values)
        if g != self.ctrl.gains:
            self.ctrl = SpeedController(g, self.vehicle)
        self.safe_rpm = check_stale_rpm(values["stale_rpm"], self.vehicle.rpm_max)

    def saturated(self, value: float) -> bool:
        return value >= self.vehicle.rpm_max * (1.0 - 1e-9)

    def neutral(self) -> float:
        return self.safe_rpm

    def reset_controller(self) -> None:
        self.ctrl.reset()

    def _on_setpoint(self, msg: Float64) -> None:
        u = msg.data
        if not self.check_setpoint(topics.SETPOINT_SPEED, u):
            return
        self.setpoint = float(u)

    def compute(self, x, dt: float) -> float:
        return self.ctrl.update(x, self.setpoint, dt)


    def state_values(self, stamp_s: float, x, cmd: float) -> dict:
        return internals.speed_values(self.ctrl, stamp_s, self.setpoint, x, cmd)


def main(args=None) -> int:
    return run_node(SpeedNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
