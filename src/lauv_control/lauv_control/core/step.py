"""The controller nodes' per-period logic without ROS (one home: the nodes and the in-process twin
``lauv_bringup.core.twin`` call these, so the two cannot drift).

- ``period_dt``: dt of a period = the difference of consecutive estimate stamps (s); one nominal
  period for the first estimate or a difference outside (0, 10 periods).
- ``water_speed``: surge through the water from the propeller command (``speed.SurgeModel``,
  one update per period), None before any propeller command.
- heading: a setpoint is wrapped to [-pi, pi]; before the first one the heading first measured is
  held; the command is the AttitudeController's (reference filter + law) with the water speed set.
- pitch/depth: a depth setpoint (m, down) in a mode other than depth resets the depth loop; a
  pitch setpoint (rad) selects pitch mode; before any setpoint the elevator is 0 (neutral).
- speed: the SpeedController's command.
Setpoint values are validated before (``setpoints.check``).
"""
from __future__ import annotations

from lauv_msgs_py.core.gnc import wrap_angle


def period_dt(prev_stamp: float | None, stamp: float, period: float) -> float:
    """dt (s) of the period whose estimate is stamped ``stamp`` (s)."""
    dt = period if prev_stamp is None else stamp - prev_stamp
    if not 0.0 < dt < 10.0 * period:
        dt = period
    return dt


def water_speed(surge, rpm, dt: float):
    """Surge speed through the water, m/s, after one SurgeModel update with ``rpm`` (None: None)."""
    if rpm is None:
        return None
    return surge.update(rpm, dt)


def heading_setpoint(value: float) -> float:
    """A validated heading setpoint (rad), wrapped."""
    return wrap_angle(float(value))


def heading_command(ctrl, setpoint, x, dt: float, u_water) -> tuple[float, float]:
    """(rudder rad, setpoint held): ``setpoint`` None = hold the measured heading x[5]."""
    if setpoint is None:
        setpoint = float(x[5])
    ctrl.set_water_speed(u_water)
    return ctrl.update(x, setpoint, dt), setpoint


def pitch_setpoint(ctrl, mode, topic_mode: str, value: float) -> tuple[str, float]:
    """(mode, setpoint) after a validated setpoint of ``topic_mode`` 'depth' | 'pitch'."""
    if topic_mode == "depth" and mode != "depth":
        ctrl.depth.reset()
    return topic_mode, float(value)


def pitch_command(ctrl, mode, setpoint: float, x, dt: float, u_water) -> float:
    """Elevator, rad (0 before any setpoint: ``mode`` None)."""
    ctrl.set_water_speed(u_water)
    if mode is None:
        return 0.0
    return ctrl.update(x, mode, setpoint, dt)
