"""The controller nodes' parameters (pure): typed frozen dataclasses whose fields carry their
parameter entries (:func:`lauv_msgs_py.core.schema.param`), and the tables built from them (format
:mod:`lauv_msgs_py.core.schema`).

:data:`BASE_PARAMS` is what every controller node declares (:class:`ControllerSwitches`); :func:`attitude_params` the law,
fin limit and gains of the heading or pitch node; the gain entries come from the gain
dataclass fields (:mod:`lauv_control.core.config`; axis defaults in :mod:`lauv_control.core.gains`).
:data:`TABLES` is each node's complete table but its ``diagnostics.*`` block.
"""
from __future__ import annotations

from dataclasses import dataclass

from lauv_msgs_py.core import lockstep, schema
from lauv_msgs_py.core.schema import param

from .config import axis_param_table, depth_param_table, speed_param_table
from .laws import law_names

@dataclass(frozen=True)
class ControllerSwitches:
    """The parameters every controller node has (the node reads them as name -> value)."""

    lockstep: bool = param(False, "one command per nav/odometry message (the lockstep protocol, "
                           "lauv_msgs_py.core.lockstep)", read_only=True)
    control_rate_hz: float = param(50.0, "without lockstep: stale-policy watchdog rate, Hz (ROS time); the "
                                   "nominal period is also the dt of a first or out-of-range stamp step",
                                   (0.1, 1000.0), read_only=True)
    stale_hold_s: float = param(0.5, "newest fresh estimate older than this (s, by its stamp): hold the last "
                                "command (see lauv_control.core.stale)")
    stale_timeout_s: float = param(2.0, "newest fresh estimate older than this (s): fins neutral, propeller "
                                   "stale_rpm, controller reset (one stale event); must be > stale_hold_s")
    stamp_future_tol_s: float = param(1.0, "estimates stamped more than this ahead of the node clock (and of "
                                      "the newest accepted estimate) are rejected, s")
    publish_state: bool = param(True, "publish the controller internals on control/<axis>/state each period "
                                "(layout: lauv_control.core.internals)", read_only=True)
    vehicle_file: str = param("", "vehicle YAML of the controller's model ('' = config/lauv.yaml)", read_only=True)


@dataclass(frozen=True)
class AttitudeSwitches:
    """The law and fin limit of the heading and pitch nodes."""

    law: str = param("smc", f"control law: {'|'.join(law_names())} (switchable at run time)")
    fin_max_deg: float = param(25.0, "fin command limit, deg", (0.1, 25.0))


@dataclass(frozen=True)
class HeadingLimits:
    """The heading node's setpoint limit."""

    heading_max_abs_deg: float = param(720.0, "largest accepted |heading setpoint|, deg (accepted ones are "
                                       "wrapped); see lauv_control.core.setpoints", (180.0, 1.0e6))


@dataclass(frozen=True)
class PitchLimits:
    """The pitch node's setpoint limits."""

    max_depth_m: float = param(100.0, "deepest accepted depth setpoint, m", (0.1, 1000.0))
    pitch_max_deg: float = param(15.0, "largest accepted |pitch setpoint|, deg", (0.1, 45.0))


@dataclass(frozen=True)
class SpeedSwitches:
    """The speed node's setpoint limit and stale command."""

    max_speed_mps: float = param(2.0, "largest accepted speed setpoint, m/s", (0.1, 5.0))
    stale_rpm: float = param(0.0, "propeller command while the estimate is stale (NEUTRAL), rpm in "
                             "[0, rpm_max]; 0 lets the positively buoyant vehicle float up")


#: parameters every controller node has
BASE_PARAMS = schema.table_of(ControllerSwitches)


def attitude_params(axis: str) -> dict:
    """Law, fin limit and the gains of every law of the ``heading`` or ``pitch`` axis."""
    return {**schema.table_of(AttitudeSwitches), **axis_param_table(axis)}


HEADING_PARAMS = {**attitude_params("heading"), **schema.table_of(HeadingLimits)}
PITCH_PARAMS = {**attitude_params("pitch"), **schema.table_of(PitchLimits), **depth_param_table()}
SPEED_PARAMS = {**schema.table_of(SpeedSwitches), **speed_param_table()}

#: node -> its table (without diagnostics.*)
TABLES = {
    lockstep.HEADING_CONTROLLER: {**BASE_PARAMS, **HEADING_PARAMS},
    lockstep.PITCH_CONTROLLER: {**BASE_PARAMS, **PITCH_PARAMS},
    lockstep.SPEED_CONTROLLER: {**BASE_PARAMS, **SPEED_PARAMS},
}
