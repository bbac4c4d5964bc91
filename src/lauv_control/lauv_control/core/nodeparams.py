"""The controller nodes' parameter tables (pure; format :mod:`lauv_msgs_py.core.schema`).

:data:`BASE_PARAMS` is what every controller node declares; :func:`attitude_params` the law,
fin limit and gains of the heading or pitch node; the gain entries come from the gain
dataclass fields (:mod:`lauv_control.core.config`; axis defaults in :mod:`lauv_control.core.gains`).
:data:`TABLES` is each node's complete table but its ``diagnostics.*`` block.
"""
from __future__ import annotations

from lauv_msgs_py.core import lockstep

from .config import axis_param_table, depth_param_table, speed_param_table
from .laws import law_names

#: parameters every controller node has
BASE_PARAMS = {
    "lockstep": (False, "one command per nav/odometry message (the lockstep protocol, lauv_msgs_py.core.lockstep)", None, True),
    "control_rate_hz": (50.0, "without lockstep: stale-policy watchdog rate, Hz (ROS time); the "
                        "nominal period is also the dt of a first or out-of-range stamp step",
                        (0.1, 1000.0), True),
    "stale_hold_s": (0.5, "newest fresh estimate older than this (s, by its stamp): hold the last "
                     "command (see lauv_control.core.stale)", None, False),
    "stale_timeout_s": (2.0, "newest fresh estimate older than this (s): fins neutral, propeller "
                        "stale_rpm, controller reset (one stale event); must be > stale_hold_s",
                        None, False),
    "stamp_future_tol_s": (1.0, "estimates stamped more than this ahead of the node clock (and of "
                           "the newest accepted estimate) are rejected, s", None, False),
    "publish_state": (True, "publish the controller internals on control/<axis>/state each period "
                      "(layout: lauv_control.core.internals)", None, True),
    "vehicle_file": ("", "vehicle YAML of the controller's model ('' = config/lauv.yaml)", None, True),
}


def attitude_params(axis: str) -> dict:
    """Law, fin limit and the gains of every law of the ``heading`` or ``pitch`` axis."""
    out = {
        "law": ("smc", f"control law: {'|'.join(law_names())} (switchable at run time)", None, False),
        "fin_max_deg": (25.0, "fin command limit, deg", (0.1, 25.0), False),
    }
    out.update(axis_param_table(axis))
    return out


HEADING_PARAMS = attitude_params("heading")
HEADING_PARAMS["heading_max_abs_deg"] = (720.0, "largest accepted |heading setpoint|, deg (accepted ones are "
                                         "wrapped); see lauv_control.core.setpoints", (180.0, 1.0e6), False)

PITCH_PARAMS = attitude_params("pitch")
PITCH_PARAMS["max_depth_m"] = (100.0, "deepest accepted depth setpoint, m", (0.1, 1000.0), False)
PITCH_PARAMS["pitch_max_deg"] = (15.0, "largest accepted |pitch setpoint|, deg", (0.1, 45.0), False)
PITCH_PARAMS.update(depth_param_table())

SPEED_PARAMS = {"max_speed_mps": (2.0, "largest accepted speed setpoint, m/s", (0.1, 5.0), False),
                "stale_rpm": (0.0, "propeller command while the estimate is stale (NEUTRAL), rpm in "
                              "[0, rpm_max]; 0 lets the positively buoyant vehicle float up", None, False)}
SPEED_PARAMS.update(speed_param_table())

#: node -> its table (without diagnostics.*)
TABLES = {
    lockstep.HEADING_CONTROLLER: {**BASE_PARAMS, **HEADING_PARAMS},
    lockstep.PITCH_CONTROLLER: {**BASE_PARAMS, **PITCH_PARAMS},
    lockstep.SPEED_CONTROLLER: {**BASE_PARAMS, **SPEED_PARAMS},
}
