"""The noise figures of the sensor suite, declared once for the two nodes that use them.

The lauv_sensors node adds white noise of these standard deviations to its measurements (the
TRUE noise); the lauv_observer node assumes them (R of its covariance propagation, the GPS and
DVL weights of its navigation filter). Both nodes declare them from :class:`SensorNoise`, so they
have the same names, units, ranges and defaults (:func:`noise_field` puts one of them in a node's
parameter dataclass); ``config/lauv_sensors.yaml`` and
``config/lauv_observer.yaml`` may still override each node's values separately (e.g. an observer
that assumes a noisier AHRS than the simulated one). SI fields, radians; the parameters of the
angles are in degrees (:func:`lauv_msgs_py.core.schema.param`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from . import schema
from .schema import param

__all__ = ["SensorNoise", "noise_field"]


@dataclass(frozen=True)
class SensorNoise:
    """1-sigma white-noise figures of the AHRS, gyro, pressure sensor, DVL and GPS: the declaration
    (the nodes' dataclasses hold and validate the values: >= 0 in ``SensorParams``, > 0 in the
    observer's ``ObserverParams`` / ``NavigationParams``)."""

    attitude_sigma_rad: float = param(0.1, "AHRS roll/pitch noise std, deg (the sensors' noise; the observer's R)",
                                      (0.0, 90.0), name="attitude_sigma_deg", deg=True)
    yaw_sigma_rad: float = param(0.5, "AHRS yaw (heading) noise std, deg (the sensors' noise; the observer's R)",
                                 (0.0, 90.0), name="yaw_sigma_deg", deg=True)
    gyro_sigma_rad_s: float = param(0.05, "gyro white noise std, deg/s (the sensors' noise; the observer's r/q "
                                    "variance with use_gyro)", (0.0, 90.0), name="gyro_sigma_deg_s", deg=True)
    depth_sigma_m: float = param(0.02, "pressure-sensor depth noise std, m (the sensors' noise; the observer's R)",
                                 (0.0, 100.0))
    dvl_sigma_mps: float = param(0.01, "DVL velocity noise std per axis, m/s (the sensors' noise; the "
                                 "observer's DVL weight)", (0.0, 10.0))
    gps_sigma_m: float = param(1.5, "GPS horizontal noise std per axis, m (the sensors' noise; the "
                               "observer's GPS weight)", (0.0, 1000.0))


def noise_field(name: str, *, read_only: bool):
    """A dataclass field for the :class:`SensorNoise` field ``name`` in a node's own parameter
    dataclass: the same parameter entry (name, default, unit, description, range), ``read_only``
    as the declaring node needs (the sensors fix their noise at start, the observer takes changes
    at run time)."""
    f = SensorNoise.__dataclass_fields__[name]
    entry = dict(f.metadata[schema.META], read_only=bool(read_only))
    entry["name"] = entry["name"] or name          # the parameter keeps its name under any field name
    return dataclasses.field(default=f.default, metadata={schema.META: entry})
