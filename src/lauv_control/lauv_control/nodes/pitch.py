"""lauv_pitch_controller: setpoint/depth | setpoint/pitch + nav/odometry -> actuators/elevator.

Depth mode (setpoint/depth, m, positive down, in [0, max_depth_m]): the depth loop turns the
depth error into a pitch reference limited to +/-15 deg for the selected pitch law. Pitch mode
(setpoint/pitch, rad, nose up, |pitch| <= pitch_max_deg): direct, until the next depth
setpoint. Before any setpoint the elevator is neutral. Elevator in rad, positive = nose down.
"""
from __future__ import annotations


from std_msgs.msg import Float64

from lauv_msgs_py.core import lockstep, topics
from lauv_msgs_py.qos import qos_profile

from ..core import internals, step
from ..core.config import depth_gains_from
from ..core.controller import PitchDepthController
from ..core.nodeparams import PITCH_PARAMS
from .attitude import AttitudeNode
from .base import run_node

NODE_NAME = lockstep.PITCH_CONTROLLER
PARAMS = PITCH_PARAMS


class PitchNode(AttitudeNode):
    """Pitch / depth autopilot node."""

    NODE_NAME = NODE_NAME
    OUTPUT_TOPIC = topics.ACTUATOR_ELEVATOR
    AXIS = "pitch"
    STATE_AXIS = "pitch"
    STATE_TOPIC = topics.CONTROL_PITCH_STATE

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, PARAMS, **kwargs)
        self.mode = None           # "depth" | "pitch" | None (no setpoint yet)
        self.setpoint = 0.0
        q = qos_profile(topics.QOS_SETPOINT)
        self.create_subscription(Float64, topics.SETPOINT_DEPTH, self._on_depth, q)
        self.create_subscription(Float64, topics.SETPOINT_PITCH, self._on_pitch, q)
        self.get_logger().info(f"pitch controller up: law={self.ctrl.pitch.law_name} lockstep={self.lockstep}")

    def validate(self, values: dict) -> None:
        super().validate(values)
        depth_gains_from(values)

    def apply(self, values: dict) -> None:
        dg = depth_gains_from(values)
        if dg != self.ctrl.depth.gains:
            self.make_controller(values)
        super().apply(values)

    def make_controller(self, values: dict) -> None:
        self.ctrl = PitchDepthController(self.gains, depth_gains_from(values), self.vehicle, values["law"])

    def controller_law(self) -> str:
        return self.ctrl.pitch.law_name

    def set_law(self, name: str) -> None:
        self.ctrl.set_law(name)

    def reset_controller(self) -> None:
        self.ctrl.reset()

    def _on_depth(self, msg: Float64) -> None:
        d = msg.data
        if not self.check_setpoint(topics.SETPOINT_DEPTH, d):
            return
        self.mode, self.setpoint = step.pitch_setpoint(self.ctrl, self.mode, "depth", d)

    def _on_pitch(self, msg: Float64) -> None:
        th = msg.data
        if not self.check_setpoint(topics.SETPOINT_PITCH, th):
            return
        self.mode, self.setpoint = step.pitch_setpoint(self.ctrl, self.mode, "pitch", th)

    def compute(self, x, dt: float) -> float:
        return step.pitch_command(self.ctrl, self.mode, self.setpoint, x, dt, self.water_speed(dt))


    def state_values(self, stamp_s: float, x, cmd: float) -> dict:
        if self.mode is None:
            return {"stamp_s": stamp_s, "mode": internals.PITCH_MODES[None], "command": cmd,
                    **internals.law_values(self.ctrl.pitch.law)}
        return internals.pitch_values(self.ctrl, stamp_s, self.mode, self.setpoint, x, cmd)


def main(args=None) -> int:
    return run_node(PitchNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
