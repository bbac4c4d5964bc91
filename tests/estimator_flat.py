"""The estimator state under its former flat field names, for ``observer_main_reference``
(a verbatim copy of an older estimator cycle written against the flat ``EstimatorState``).

``FlatState`` is ``EstimatorState`` with read-only properties of the flat names (``steer`` is
``steering.x``, ``t_imu`` is ``sensors.t_imu``, ...); every state the production methods derive
from it stays a ``FlatState`` (``records.replace`` keeps the class). :func:`replace` applies flat
changes to the sub-records; :func:`flat` / :func:`nested` convert between the two classes (the
same field values, shared). Test support only."""
from __future__ import annotations

from dataclasses import fields

from lauv_observer.core import records
from lauv_observer.core.estimator import EstimatorState

#: flat name -> (EstimatorState field, field of that sub-record)
FLAT = {
    "steer": ("steering", "x"), "P_steer": ("steering", "P"), "e_filt": ("steering", "e_filt"),
    "e_floor": ("steering", "e_floor"), "noise_var": ("steering", "noise_var"),
    "e_last": ("steering", "e_last"), "adapt": ("steering", "adapt"), "sens": ("steering", "sens"),
    "P_adapt": ("steering", "P_adapt"),
    "dive": ("diving", "x"), "P_dive": ("diving", "P"),
    "roll": ("rolling", "x"), "P_roll": ("rolling", "P"),
    "u": ("actuators", "u"), "fins": ("actuators", "fins"), "cmd": ("actuators", "cmd"),
    "t_imu": ("sensors", "t_imu"), "t_depth": ("sensors", "t_depth"), "t_dvl": ("sensors", "t_dvl"),
    "t_gps": ("sensors", "t_gps"), "z_meas": ("sensors", "z_meas"), "v_dvl": ("sensors", "v_dvl"),
    "gyro": ("sensors", "gyro"),
    "innov_filt": ("innovation", "filt"), "bias_var": ("innovation", "var"),
    "dropped": ("health", "dropped"), "coast_events": ("health", "coast_events"),
}


def _getter(group: str, name: str):
    return property(lambda s: getattr(getattr(s, group), name))


class FlatState(EstimatorState):
    """``EstimatorState`` readable under the flat names of ``FLAT``."""


for _k, (_g, _n) in FLAT.items():
    setattr(FlatState, _k, _getter(_g, _n))


def _copy(cls, s):
    return cls(**{f.name: getattr(s, f.name) for f in fields(EstimatorState)})


def flat(s: EstimatorState) -> FlatState:
    """``s`` as a FlatState (the same field values)."""
    return _copy(FlatState, s)


def nested(s: FlatState) -> EstimatorState:
    """``s`` as a plain EstimatorState (the same field values)."""
    return _copy(EstimatorState, s)


def replace(s, /, **changes):
    """``records.replace`` with flat names too: each flat change goes to its sub-record."""
    top, groups = {}, {}
    for k, v in changes.items():
        if k in FLAT:
            g, n = FLAT[k]
            groups.setdefault(g, {})[n] = v
        else:
            top[k] = v
    for g, kw in groups.items():
        top[g] = records.replace(getattr(s, g), **kw)
    return records.replace(s, **top)
