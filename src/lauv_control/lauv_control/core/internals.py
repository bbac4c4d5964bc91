"""Controller internals published each period on ``control/<axis>/state`` (one home of the layout).

Message: ``std_msgs/Float64MultiArray`` with ONE labelled dimension: ``layout.dim[0].label`` is
the comma-separated field list of the axis below, ``size == stride == len(fields)``,
``data_offset == 0``, and ``data`` holds the values in that order. A reader decodes by the
label (``unpack``), so a layout change never misreads an old recording. NaN = not applicable
(e.g. ``s`` of the PID law, ``s1``/``s2`` of SMC). Units SI: rad, rad/s, rad/s^2, m, rpm; NED/FRD
as inside the cores (heading: compass, rad in [-pi, pi); pitch: nose up; depth: down).

``heading`` (lauv_heading_controller) and ``pitch`` (lauv_pitch_controller) fields:

- ``stamp_s``: header stamp (s) of the nav/odometry estimate of the period (ROS time; simulated
  time under lockstep), the key to align with truth;
- ``setpoint``: the input of the reference filter (heading setpoint, or the pitch reference
  theta_ref: the pitch setpoint or the depth loop's output), rad;
- ``x_d``, ``x_d_rate``, ``x_d_accel``: the reference filter's output the law tracks (rad, rad/s,
  rad/s^2; ``lauv_control.core.reference``);
- ``y``, ``y_rate``: the estimated angle and rate the law used (rad, rad/s);
- ``s``: SMC sliding variable (rad/s); ``s1``, ``s2``: MSS/DSC surfaces (rad, rad/s);
- ``d_hat``: the adapted disturbance estimate of SMC/MSS/DSC (rad/s^2), NaN for PID;
- ``law``: index of the law in the registry's ``lauv_control.core.laws.law_names()`` (0 smc, 1 mss, 2 dsc, 3 pid);
- ``mode``: heading 0 = no setpoint yet (holding the first measured heading), 1 = tracking;
  pitch 0 = no setpoint yet (elevator neutral), 1 = depth mode, 2 = direct pitch mode;
- ``command``: the fin command published this period (rad).

``pitch`` adds ``depth_setpoint`` (m, NaN outside depth mode) and ``theta_i`` (the depth loop's
integral trim, rad). ``speed`` (lauv_speed_controller): ``stamp_s``, ``setpoint`` (m/s), ``y`` (the
estimated surge speed, m/s), ``integral`` (the PI integral of the surge error, m), ``mode``
(0 = stopped: setpoint <= 0, 1 = tracking), ``command`` (rpm).

Values are read from the laws' state attributes (read only; the laws' maths is not touched).
"""
from __future__ import annotations

import math

from lauv_msgs_py.core.errors import LauvValueError

from .common import HEADING
from .laws import law_names

NAN = math.nan

ATTITUDE_FIELDS = ("stamp_s", "setpoint", "x_d", "x_d_rate", "x_d_accel", "y", "y_rate", "s", "s1",
                   "s2", "d_hat", "law", "mode", "command")
FIELDS = {
    "heading": ATTITUDE_FIELDS,
    "pitch": ATTITUDE_FIELDS + ("depth_setpoint", "theta_i"),
    "speed": ("stamp_s", "setpoint", "y", "integral", "mode", "command"),
}
#: mode codes (the ``mode`` field)
HEADING_MODES = {"none": 0.0, "tracking": 1.0}
PITCH_MODES = {None: 0.0, "depth": 1.0, "pitch": 2.0}


def label(axis: str) -> str:
    """``layout.dim[0].label`` of an axis: its comma-separated field names."""
    return ",".join(FIELDS[axis])


def _opt(obj, name: str) -> float:
    v = getattr(obj, name, None)
    return NAN if v is None else float(v)


def law_values(law) -> dict:
    """s, s1, s2, d_hat of a law object (NaN where the law has no such quantity)."""
    name = getattr(law, "name", "")
    smc = name == "smc"
    sliding = name in ("mss", "dsc")
    return {"s": _opt(law, "s") if smc else NAN,
            "s1": _opt(law, "S1") if sliding else NAN,
            "s2": _opt(law, "S2") if sliding else NAN,
            "d_hat": _opt(law, "d_hat") if (smc or sliding) else NAN,
            "law": float(law_names().index(name)) if name in law_names() else NAN}


def attitude_values(ctrl, stamp_s: float, setpoint: float, x, command: float, mode: float) -> dict:
    """Field -> value of an ``AttitudeController`` after its ``update`` of this period."""
    ref = ctrl.ref
    i = 5 if ctrl.axis == HEADING else 4
    out = {"stamp_s": float(stamp_s), "setpoint": float(setpoint), "x_d": float(ref.value),
           "x_d_rate": float(ref.rate), "x_d_accel": float(ref.accel), "y": float(x[i]),
           "y_rate": float(x[i + 6]), "mode": float(mode), "command": float(command)}
    out.update(law_values(ctrl.law))
    return out


def pitch_values(pdc, stamp_s: float, mode, depth_setpoint, x, command: float) -> dict:
    """Field -> value of a ``PitchDepthController`` after its ``update`` (mode None: not run)."""
    out = attitude_values(pdc.pitch, stamp_s, pdc.theta_ref, x, command, PITCH_MODES[mode])
    out["depth_setpoint"] = float(depth_setpoint) if mode == "depth" else NAN
    out["theta_i"] = float(pdc.depth.theta_i)
    return out


def speed_values(ctrl, stamp_s: float, setpoint: float, x, command: float) -> dict:
    """Field -> value of a ``SpeedController`` after its ``update``."""
    return {"stamp_s": float(stamp_s), "setpoint": float(setpoint), "y": float(x[6]),
            "integral": float(ctrl.integral), "mode": 1.0 if setpoint > 0.0 else 0.0,
            "command": float(command)}


def pack(axis: str, values: dict) -> list[float]:
    """The ``data`` list of an axis in layout order (a missing field is NaN)."""
    return [float(values.get(k, NAN)) for k in FIELDS[axis]]


def unpack(label_text: str, data) -> dict:
    """Field -> value of one message from its label and data (LauvValueError if they disagree)."""
    names = [n for n in str(label_text).split(",") if n]
    if len(names) != len(data):
        raise LauvValueError(f"internals: label has {len(names)} fields, data {len(data)} values")
    return {n: float(v) for n, v in zip(names, data)}
