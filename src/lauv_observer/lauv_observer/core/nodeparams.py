"""The observer node's parameter table (pure; format :mod:`lauv_msgs_py.core.schema`): the
entries of the dataclasses with :func:`lauv_msgs_py.core.schema.param` fields come from them
(:mod:`lauv_observer.core.params`, :class:`lauv_msgs_py.core.stamps.StampGateParams`,
:class:`lauv_msgs_py.core.pressure.PressureParams`, shared with the sensors node); the sliding-mode
gains (two parameters per tuple field, per observer) and the node's own are written here."""
from __future__ import annotations

import math

from lauv_msgs_py.core import schema
from lauv_msgs_py.core.geodesy import ORIGIN_PARAMS
from lauv_msgs_py.core.pressure import PressureParams
from lauv_msgs_py.core.stamps import StampGateParams

from .params import FaultParams, NavigationParams, ObserverParams

_BASE = ObserverParams()
PARAMS = {
    "lockstep": (False, "one nav/odometry per imu message (the lockstep protocol, lauv_msgs_py.core.lockstep)", None, True),
    "nav_mode": ("gps", "gps: use GPS fixes at the surface; dead_reckoning: ignore them", None, False),
    **ORIGIN_PARAMS,                                    # origin_lat_deg, origin_lon_deg
    "vehicle_file": ("", "vehicle YAML of the observer's model ('' = config/lauv.yaml)", None, True),
    **schema.table_of(PressureParams),                  # water_density, atmospheric_pressure_pa
    "steering_poles": (list(_BASE.steering.poles), "Luenberger poles of the steering observer [v, r, psi, d_r], 1/s", None, False),
    "steering_sliding_poles": (list(_BASE.steering.sliding_poles), "poles inside the boundary layer (fix the switching gain), 1/s", None, False),
    "steering_boundary_layer_deg": (math.degrees(_BASE.steering.boundary_layer[0]), "heading boundary layer half-width, deg", (1e-3, 45.0), False),
    "steering_switching_scale": (_BASE.steering.switching_scale, "switching gain factor (0 = Luenberger only)", (0.0, 100.0), False),
    "diving_poles": (list(_BASE.diving.poles), "Luenberger poles of the diving observer [w, q, theta, z, d_q], 1/s", None, False),
    "diving_sliding_poles": (list(_BASE.diving.sliding_poles), "poles inside the boundary layer, 1/s", None, False),
    "diving_boundary_layer_pitch_deg": (math.degrees(_BASE.diving.boundary_layer[0]), "pitch boundary layer half-width, deg", (1e-3, 45.0), False),
    "diving_boundary_layer_depth_m": (_BASE.diving.boundary_layer[1], "depth boundary layer half-width, m", (1e-4, 100.0), False),
    "diving_switching_scale": (_BASE.diving.switching_scale, "switching gain factor (0 = Luenberger only)", (0.0, 100.0), False),
    # switching-gain level (SmoGains; K_rate >= scale (F + eta), smo.design_for_bound)
    "steering_model_error_rel": (_BASE.steering.model_error_rel, "relative bound on the steering model "
                                 "coefficients: F of the switching-gain rule K_r >= F + eta, - (0 = eta only)", (0.0, 10.0), False),
    "steering_switching_margin_rad_s2": (_BASE.steering.switching_margin, "eta of K_r >= F + eta, rad/s^2", (0.0, 1e3), False),
    "steering_max_level": (_BASE.steering.max_level, "largest level s of the steering gain family "
                           "(poles + s (sliding_poles - poles)), -", (0.0, 4.0), False),
    "steering_innovation_tau_s": (_BASE.steering.innovation_tau_s, "low-pass time constant of the heading "
                                  "innovation that selects the gain level, s (0 = level from F only)", (0.0, 1e3), False),
    "steering_innovation_layer_deg": (math.degrees(_BASE.steering.innovation_layer[0]),
                                      "|low-passed heading innovation| giving level 1, deg", (1e-4, 45.0), False),
    "steering_model_noise_time_s": (_BASE.steering.model_noise_time_s, "T of the yaw/sway model-error process "
                                    "noise F^2 T in the propagated covariance, s (0 = constant floor only)", (0.0, 10.0), False),
    "steering_deadzone_sigma": (_BASE.steering.deadzone_sigma, "dead zone of the gain level: the low-passed "
                                "heading innovation minus this many of its noise standard deviations, - (0 = none)",
                                (0.0, 100.0), False),
    "steering_noise_tau_s": (_BASE.steering.noise_tau_s, "averaging time of the online heading-noise estimate "
                             "(from innovation differences) for that dead zone, s (0 = heading_noise_deg)",
                             (0.0, 1e4), False),
    "steering_adapt": (_BASE.steering.adapt, "adapt the rudder effectiveness and the yaw damping (recursive "
                       "least squares, projected onto +-steering_model_error_rel)", None, False),
    "steering_adapt_random_walk": (_BASE.steering.adapt_random_walk, "random walk of the adapted relative "
                                   "parameters, 1/sqrt(s) (0 = constant parameters)", (0.0, 10.0), False),
    "diving_model_error_rel": (_BASE.diving.model_error_rel, "relative bound on the diving model "
                               "coefficients: F of K_q >= F + eta, - (0 = eta only)", (0.0, 10.0), False),
    "diving_switching_margin_rad_s2": (_BASE.diving.switching_margin, "eta of K_q >= F + eta, rad/s^2", (0.0, 1e3), False),
    "diving_max_level": (_BASE.diving.max_level, "largest level s of the diving gain family, -", (0.0, 4.0), False),
}
# the top-level ObserverParams fields, the navigation filter and the fault gates: from their
# dataclass fields (lauv_observer.core.params)
PARAMS.update(schema.table_of(ObserverParams))
PARAMS.update(schema.table_of(NavigationParams))
PARAMS.update(schema.table_of(FaultParams))

# stamp gates (lauv_msgs_py.core.stamps.StampGateParams fields)
PARAMS.update(schema.table_of(StampGateParams))
PARAMS["imu_quaternion_tolerance"] = (0.01, "IMU orientations whose quaternion norm differs from 1 by more "
                                      "are rejected (counted, logged), not normalised", (1e-9, 1.0), False)
PARAMS["stamp_base_window_s"] = (1.0, "without lockstep: depth/DVL/GPS stamps further from the estimate's "
                                 "time are rejected, s", (1e-3, 1e6), True)
