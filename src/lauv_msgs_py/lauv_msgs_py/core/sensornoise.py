"""The noise figures of the sensor suite, declared once for the two nodes that use them.

The lauv_sensors node adds white noise of these standard deviations to its measurements (the
TRUE noise); the lauv_observer node assumes them (R of its covariance propagation, the GPS and
DVL weights of its navigation filter). Both nodes declare them from :class:`SensorNoise`, so they
have the same names, units, ranges and defaults; ``config/lauv_sensors.yaml`` and
``config/lauv_observer.yaml`` may still override each node's values separately (e.g. an observer
that assumes a noisier AHRS than the simulated one). SI fields, radians; the parameters of the
angles are in degrees (:func:`lauv_msgs_py.core.schema.param`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from . import schema
from .errors import ParameterError
from .schema import param

__all__ = ["SensorNoise", "noise_table"]


@dataclass(frozen=True)
class SensorNoise:
    """1-sigma white-noise figures of the AHRS, gyro, pressure sensor, DVL and GPS (>= 0)."""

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

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                    or not math.isfinite(v) or v < 0.0:
                raise ParameterError(f.name, v, "must be a finite number >= 0")
            object.__setattr__(self, f.name, float(v))


def noise_table(read_only: bool) -> dict:
    """The parameter table of :class:`SensorNoise` (:func:`lauv_msgs_py.core.schema.table_of`),
    every entry ``read_only`` as the declaring node needs (the sensors fix their noise at start,
    the observer takes changes at run time)."""
    return {k: (d, desc, rng, bool(read_only)) for k, (d, desc, rng, _) in schema.table_of(SensorNoise).items()}
