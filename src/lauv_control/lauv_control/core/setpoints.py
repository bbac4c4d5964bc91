"""Which setpoints the controller nodes accept (pure, no rclpy): one rule per setpoint topic,
used by the nodes on every message and by ``lauv run`` on a scenario's schedule at load.

A rule compares a setpoint (SI, wire units: rad, m, m/s) with a limit that is a parameter of
the consuming node (its default in the node's parameter table, ``lauv_control.core.nodeparams``;
an override in ``config/<node>.yaml``):

| topic            | node                    | accepted                                   |
|------------------|-------------------------|--------------------------------------------|
| setpoint/heading | lauv_heading_controller | finite, abs(heading) <= heading_max_abs_deg |
| setpoint/pitch   | lauv_pitch_controller   | finite, abs(pitch) <= pitch_max_deg         |
| setpoint/depth   | lauv_pitch_controller   | finite, 0 <= depth <= max_depth_m           |
| setpoint/speed   | lauv_speed_controller   | finite, 0 <= speed <= max_speed_mps         |

A rejection has a reason (:data:`NOT_FINITE` or :data:`OUT_OF_RANGE`, the key the nodes count
it under) and a text naming the limit.
"""
from __future__ import annotations

import math
from typing import Mapping

from lauv_msgs_py.core import topics

NOT_FINITE = "not finite"
OUT_OF_RANGE = "out of range"

#: setpoint topic -> (node, limit parameter)
LIMITS = {
    topics.SETPOINT_HEADING: ("lauv_heading_controller", "heading_max_abs_deg"),
    topics.SETPOINT_PITCH: ("lauv_pitch_controller", "pitch_max_deg"),
    topics.SETPOINT_DEPTH: ("lauv_pitch_controller", "max_depth_m"),
    topics.SETPOINT_SPEED: ("lauv_speed_controller", "max_speed_mps"),
}


def check(topic: str, value, params: Mapping[str, object]) -> tuple[str, str] | None:
    """None if the setpoint ``value`` on ``topic`` is accepted with the node parameters
    ``params`` (at least the topic's limit), else (reason, text)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return NOT_FINITE, "not finite"
    name = LIMITS[topic][1]
    lim = float(params[name])
    v = float(value)
    if topic == topics.SETPOINT_HEADING:
        if abs(v) > math.radians(lim):
            return OUT_OF_RANGE, f"|heading| > {name} = {lim:g} deg"
    elif topic == topics.SETPOINT_PITCH:
        if abs(v) > math.radians(lim):
            return OUT_OF_RANGE, f"|pitch| > {name} = {lim:g} deg"
    elif not 0.0 <= v <= lim:
        unit = "m" if topic == topics.SETPOINT_DEPTH else "m/s"
        return OUT_OF_RANGE, f"outside [0, {name} = {lim:g}] {unit}"
    return None
