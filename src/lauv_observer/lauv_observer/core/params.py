"""Observer and navigation parameters: frozen dataclasses, SI units, validated on creation.

``ObserverParams.from_mapping`` reads the lauv_observer node's flat parameter values (``*_deg``
keys converted to radians there and only there); the fields marked with
:func:`lauv_msgs_py.core.schema.param` carry their node parameter's name, description and range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from lauv_msgs_py.core import schema
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.schema import param
from lauv_msgs_py.core.sensornoise import noise_field


def _number(key: str, value, lo: float = -math.inf, hi: float = math.inf,
            lo_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(key, value, "must be a number")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(key, value, "must be finite")
    if v < lo or v > hi or (lo_open and v <= lo):
        side = "(" if lo_open else "["
        raise ParameterError(key, value, f"must be in {side}{lo}, {hi}]")
    return v


def _poles(keys: tuple, values: tuple) -> tuple[float, ...]:
    """The poles ``values`` (node parameters ``keys``) as floats: negative real and distinct
    (pole placement); a ParameterError names the offending key."""
    out = []
    for key, v in zip(keys, values):
        x = _number(key, v)
        if x >= 0.0:
            raise ParameterError(key, v, "observer poles must be negative real numbers, 1/s")
        if x in out:
            raise ParameterError(key, v, "poles must be distinct (pole placement)")
        out.append(x)
    return tuple(out)


#: node parameter range of an observer pole, 1/s
_POLE = (-1e3, -1e-3)


def _pole(default: float, kind: str, i: int, sliding: bool) -> float:
    """The :func:`param` field of pole i (1-based) of observer ``kind``."""
    what = ("pole %d inside the boundary layer, eig(A - (L + K/Phi) C) (fixes the switching gain "
            "K = Phi (L_s - L); level s of the gain family moves pole_%d towards it)" % (i, i) if sliding
            else "Luenberger pole %d, eig(A - L C) (distinct from the others)" % i)
    return param(default, f"{what} of the {kind} observer, 1/s", _POLE)


@dataclass(frozen=True)
class SmoGains:
    """The gains shared by the sliding-mode observers (Slotine, Hedrick & Misawa 1987):
    ``SteeringGains`` and ``DivingGains`` add their poles and boundary layers.

    The poles place the Luenberger gain L (eig(A - L C) = ``poles``); the sliding poles the
    total linear gain inside the boundary layer, L + K/Phi, which fixes the switching gain
    K = switching_scale * Phi (L_sliding - L). switching_scale = 0 gives the plain Luenberger
    observer (the baseline). Node parameters: the field's name after ``steering_`` / ``diving_``.
    """

    switching_scale: float = param(1.0, "switching gain factor (0 = Luenberger only), -", (0.0, 100.0))
    model_error_rel: float = param(0.2, "relative bound on the model coefficients: F of the switching-gain "
                                   "rule K_rate >= F + eta, - (0 = eta only)", (0.0, 10.0))
    switching_margin: float = param(0.01, "eta of K_rate >= F + eta, rad/s^2", (0.0, 1e3),
                                    name="switching_margin_rad_s2")
    max_level: float = param(3.0, "largest level s of the gain family (poles + s (sliding_poles - poles)), -",
                             (0.0, 4.0))

    #: names of the pole fields, in the order of ``poles`` / ``sliding_poles`` (subclasses)
    _POLES = ()

    @property
    def poles(self) -> tuple:
        """1/s, the Luenberger poles (pole_1, pole_2, ...)."""
        return tuple(getattr(self, k) for k in self._POLES)

    @property
    def sliding_poles(self) -> tuple:
        """1/s, the poles inside the boundary layer (sliding_pole_1, ...)."""
        return tuple(getattr(self, "sliding_" + k) for k in self._POLES)

    def _check(self):
        """Validate the shared fields and the poles (ParameterError naming the field)."""
        _poles(self._POLES, self.poles)
        _poles(tuple("sliding_" + k for k in self._POLES), self.sliding_poles)
        for k in self._POLES:
            object.__setattr__(self, k, float(getattr(self, k)))
            object.__setattr__(self, "sliding_" + k, float(getattr(self, "sliding_" + k)))
        for key, hi in (("switching_scale", 100.0), ("model_error_rel", 10.0), ("switching_margin", 1e3),
                        ("max_level", 4.0)):
            object.__setattr__(self, key, _number(key, getattr(self, key), 0.0, hi))


@dataclass(frozen=True)
class SteeringGains(SmoGains):
    """Steering observer [v, r, psi, d_r] gains: the poles, the heading boundary layer, the
    gain level's innovation filter and dead zone, and the adaptation (``SmoGains``)."""

    _POLES = ("pole_1", "pole_2", "pole_3", "pole_4")

    pole_1: float = _pole(-0.8, "steering", 1, False)
    pole_2: float = _pole(-1.2, "steering", 2, False)
    pole_3: float = _pole(-2.0, "steering", 3, False)
    pole_4: float = _pole(-6.0, "steering", 4, False)
    sliding_pole_1: float = _pole(-2.0, "steering", 1, True)
    sliding_pole_2: float = _pole(-2.5, "steering", 2, True)
    sliding_pole_3: float = _pole(-3.0, "steering", 3, True)
    sliding_pole_4: float = _pole(-6.0, "steering", 4, True)
    boundary_layer_rad: float = param(0.5, "heading boundary layer half-width Phi, deg", (1e-3, 45.0),
                                      name="boundary_layer_deg", deg=True)
    innovation_tau_s: float = param(0.5, "low-pass time constant of the heading innovation that selects the "
                                    "gain level, s (0 = level from F only)", (0.0, 1e3))
    innovation_layer_rad: float = param(0.1, "|low-passed heading innovation| giving level 1, deg", (1e-4, 45.0),
                                        name="innovation_layer_deg", deg=True)
    model_noise_time_s: float = param(1e-3, "T of the yaw/sway model-error process noise F^2 T in the "
                                      "propagated covariance, s (0 = constant floor only)", (0.0, 10.0))
    deadzone_sigma: float = param(0.0, "dead zone of the gain level: the low-passed heading innovation minus "
                                  "this many of its noise standard deviations, - (0 = none)", (0.0, 100.0))
    noise_tau_s: float = param(0.0, "averaging time of the online heading-noise estimate (from innovation "
                               "differences) for that dead zone, s (0 = yaw_sigma_deg)", (0.0, 1e4))
    adapt: bool = param(True, "adapt the rudder effectiveness and the yaw damping (recursive least squares, "
                        "projected onto +-steering_model_error_rel)")
    adapt_random_walk: float = param(0.0, "random walk of the adapted relative parameters, 1/sqrt(s) "
                                     "(0 = constant parameters)", (0.0, 10.0))

    @property
    def boundary_layer(self) -> tuple:
        """rad, the boundary layer half-width Phi per output (psi,)."""
        return (self.boundary_layer_rad,)

    @property
    def innovation_layer(self) -> tuple:
        """rad, |filtered innovation| giving level 1, per output (psi,)."""
        return (self.innovation_layer_rad,)

    def __post_init__(self):
        self._check()
        for key, hi in (("boundary_layer_rad", 1e3), ("innovation_layer_rad", 1e3)):
            object.__setattr__(self, key, _number(key, getattr(self, key), 0.0, hi, lo_open=True))
        for key, hi in (("innovation_tau_s", 1e3), ("model_noise_time_s", 10.0), ("deadzone_sigma", 100.0),
                        ("noise_tau_s", 1e4), ("adapt_random_walk", 10.0)):
            object.__setattr__(self, key, _number(key, getattr(self, key), 0.0, hi))
        if not isinstance(self.adapt, (bool, np.bool_)):
            raise ParameterError("adapt", self.adapt, "must be a bool")
        object.__setattr__(self, "adapt", bool(self.adapt))


@dataclass(frozen=True)
class DivingGains(SmoGains):
    """Diving observer [w, q, theta, z, d_q] gains: the poles and the pitch and depth boundary
    layers (``SmoGains``)."""

    _POLES = ("pole_1", "pole_2", "pole_3", "pole_4", "pole_5")

    max_level: float = param(1.0, "largest level s of the gain family (poles + s (sliding_poles - poles)), -",
                             (0.0, 4.0))
    pole_1: float = _pole(-0.8, "diving", 1, False)
    pole_2: float = _pole(-2.0, "diving", 2, False)
    pole_3: float = _pole(-3.0, "diving", 3, False)
    pole_4: float = _pole(-4.0, "diving", 4, False)
    pole_5: float = _pole(-6.0, "diving", 5, False)
    sliding_pole_1: float = _pole(-1.6, "diving", 1, True)
    sliding_pole_2: float = _pole(-2.5, "diving", 2, True)
    sliding_pole_3: float = _pole(-3.0, "diving", 3, True)
    sliding_pole_4: float = _pole(-4.0, "diving", 4, True)
    sliding_pole_5: float = _pole(-6.0, "diving", 5, True)
    boundary_layer_pitch_rad: float = param(0.5, "pitch boundary layer half-width Phi_theta, deg", (1e-3, 45.0),
                                            name="boundary_layer_pitch_deg", deg=True)
    boundary_layer_depth_m: float = param(0.05, "depth boundary layer half-width Phi_z, m", (1e-4, 100.0))

    @property
    def boundary_layer(self) -> tuple:
        """(rad, m), the boundary layer half-widths Phi per output (theta, z)."""
        return (self.boundary_layer_pitch_rad, self.boundary_layer_depth_m)

    def __post_init__(self):
        self._check()
        for key in ("boundary_layer_pitch_rad", "boundary_layer_depth_m"):
            object.__setattr__(self, key, _number(key, getattr(self, key), 0.0, 1e3, lo_open=True))


#: node parameter range of the navigation sigmas and the fault gates
_POS = (1e-9, 1e6)
#: NavigationParams bias-state fields (>= 0, 0 allowed) and their upper limits in the field's unit
_BIAS_FIELDS = {"heading_bias_sigma_rad": math.radians(10.0) * (1.0 + 1e-12), "dvl_scale_sigma": 0.2,
                    "bias_correlation_time_s": 1e6}


@dataclass(frozen=True)
class NavigationParams:
    """Horizontal navigation filter (position north/east and water current north/east)."""

    gps_sigma_m: float = noise_field("gps_sigma_m", read_only=False)      # m, the sensors' declaration
    gps_gate_m: float = param(25.0, "m, fixes further than this from the estimate ... (GPS jump gate)", _POS)
    gps_chi2_gate: float = param(13.82, "-, ... AND beyond this Mahalanobis d^2 (2 dof, 99.9 %) are rejected", _POS)
    gps_reset_count: int = param(5, "-, consecutive consistent rejected fixes that reset the position", (1, 1000))
    dvl_sigma_mps: float = noise_field("dvl_sigma_mps", read_only=False)  # m/s, the sensors' declaration
    model_velocity_sigma_mps: float = param(0.05, "m/s, 1-sigma water-velocity error of the model + rpm", _POS)
    model_velocity_tau_s: float = param(20.0, "s, correlation time of that error (process noise = sigma^2 tau)", _POS)
    current_random_walk: float = param(0.002, "m/s/sqrt(s), random walk of the water current", _POS)
    current_max_mps: float = param(3.0, "m/s, current estimates beyond this are clipped", _POS)
    initial_position_sigma_m: float = param(0.01, "m, 1-sigma of the initial position = the launch point (NED "
                                            "origin): how well that point is known, not an unknown start (a "
                                            "start away from the origin needs a wider value)", _POS)
    initial_current_sigma_mps: float = param(0.5, "m/s, 1-sigma of the initial (zero) current", _POS)
    dr_heading_sigma_rad: float = param(0.005, "rad, heading error of the dead-reckoning noise when no "
                                      "propagated heading variance is given", _POS)
    # bias states of the navigation filter (navigation.py): sigmas 0 = not modelled
    heading_bias_sigma_rad: float = param(0.0, "1-sigma of the AHRS heading bias b_psi, a state of the "
                                          "navigation filter (prior; estimated from GPS fixes): it turns the "
                                          "dead-reckoned velocity and the yaw, deg (0 = not modelled)",
                                          (0.0, 10.0), name="heading_bias_sigma_deg", deg=True)
    dvl_scale_sigma: float = param(0.0, "-, 1-sigma of the DVL scale-factor error k (v_dvl = (1 + k) v), a "
                                   "state of the navigation filter (prior; estimated from GPS fixes) (0 = not modelled)",
                                   (0.0, 0.2))
    bias_correlation_time_s: float = param(0.0, "s, correlation time of those biases, modelled as first-order "
                                           "Gauss-Markov processes of the sigmas above (an AHRS heading error "
                                           "changes with the heading and the vehicle's currents) (0 = random "
                                           "constants)", (0.0, 1e6))

    def __post_init__(self):
        pos = dict(lo=0.0, lo_open=True)
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "gps_reset_count":
                if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                    raise ParameterError(f.name, v, "must be an integer >= 1")
                continue
            if f.name in _BIAS_FIELDS:
                object.__setattr__(self, f.name, _number(f.name, v, 0.0, _BIAS_FIELDS[f.name]))
                continue
            object.__setattr__(self, f.name, _number(f.name, v, hi=1e6, **pos))


@dataclass(frozen=True)
class FaultParams:
    """Measurement validity ranges and sensor time-outs."""

    imu_timeout_s: float = param(0.5, "s, IMU older than this: coast on the model", _POS)
    dvl_timeout_s: float = param(1.0, "s, DVL older than this: dead reckon on model + rpm", _POS)
    depth_timeout_s: float = param(1.0, "s, depth older than this: coast on the model", _POS)
    max_abs_rate_rad_s: float = param(5.0, "rad/s, gyro values beyond are dropped", _POS)
    max_abs_velocity_mps: float = param(5.0, "m/s, DVL components beyond are dropped", _POS)
    max_depth_m: float = param(500.0, "m, depth beyond (or above -max_altitude) is dropped", _POS)
    min_depth_m: float = param(-5.0, "m, depth above this (negative = above water) is dropped", (-1000.0, 0.0))
    max_gap_s: float = param(1.0, "s, longer time steps are split / clipped in prediction", _POS)
    coast_angle_growth: float = param(0.01, "rad/sqrt(s), attitude variance grows by this^2 per s while coasting", _POS)
    coast_rate_growth: float = param(0.02, "rad/s/sqrt(s), rate variance growth while coasting", _POS)
    coast_depth_growth: float = param(0.05, "m/sqrt(s), depth variance growth while the depth is silent", _POS)

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "min_depth_m":
                object.__setattr__(self, f.name, _number(f.name, v, -1e3, 0.0))
            else:
                object.__setattr__(self, f.name, _number(f.name, v, 0.0, 1e6, lo_open=True))


# Defaults (the lauv_observer node parameters, SteeringGains / DivingGains): the fast poles sit
# at the open-loop sway/yaw and heave/pitch modes (about -5.8 and -5.7 1/s at 1.2 m/s), so
# placing them costs no gain (no noise); the others trade heading-noise (0.5 deg AHRS) against
# model-error tracking. Steering adaptation on (the observer decision, docs/observer_decision.md);
# the diving SMO has none.


#: the ObserverParams fields of the roll observer's poles
_ROLL_POLES = ("roll_pole_1", "roll_pole_2", "roll_pole_3")


@dataclass(frozen=True)
class ObserverParams:
    """Everything the estimator core needs besides the vehicle model."""

    steering: SteeringGains = field(default_factory=SteeringGains)
    diving: DivingGains = field(default_factory=DivingGains)
    navigation: NavigationParams = field(default_factory=NavigationParams)
    faults: FaultParams = field(default_factory=FaultParams)
    use_gyro: bool = param(False, "rates from the gyro instead of the observer estimate")
    roll_pole_1: float = param(-6.0, "pole 1 of the linear roll observer [phi, p, d] from the AHRS roll, 1/s", _POLE)
    roll_pole_2: float = param(-7.0, "pole 2 of the linear roll observer (distinct from the others), 1/s", _POLE)
    roll_pole_3: float = param(-8.0, "pole 3 of the linear roll observer (distinct from the others), 1/s", _POLE)
    surge_gain: float = param(0.0, "surge correction from DVL minus current, 1/s (0 = rpm model only, so the "
                              "current stays observable along the body x axis)", (0.0, 100.0))
    surge_coupling: bool = param(True, "surge model with the turn's Coriolis speed loss "
                                 "(m - Y_vdot) v r - (m - Z_wdot) w q")
    # nav/odometry covariance: propagated error covariance + these floors; R of the propagation
    heading_sigma_rad: float = param(0.02, "1-sigma floor added to the propagated heading variance, deg",
                                     (1e-6, 90.0), name="heading_floor_sigma_deg", deg=True)
    pitch_sigma_rad: float = param(0.02, "1-sigma floor added to the propagated pitch variance (and to roll), deg",
                                   (1e-6, 90.0), name="pitch_floor_sigma_deg", deg=True)
    rate_sigma_rad_s: float = param(0.02, "1-sigma floor added to the propagated q, r variances (and to p), deg/s",
                                    (1e-6, 90.0), name="rate_floor_sigma_deg_s", deg=True)
    velocity_sigma_mps: float = param(0.05, "u, v, w 1-sigma, added to the current-estimate variance, m/s",
                                      (1e-6, 10.0))
    depth_floor_sigma_m: float = param(0.005, "1-sigma floor added to the propagated depth variance (the "
                                       "observer's own, not the sensor noise depth_sigma_m), m", (1e-6, 100.0))
    # the sensor noise assumed by the propagation (R): the sensors node's declaration
    # (lauv_msgs_py.core.sensornoise; parameters yaw_sigma_deg, attitude_sigma_deg, depth_sigma_m,
    # gyro_sigma_deg_s; each must be > 0 here)
    heading_noise_rad: float = noise_field("yaw_sigma_rad", read_only=False)
    pitch_noise_rad: float = noise_field("attitude_sigma_rad", read_only=False)
    depth_noise_m: float = noise_field("depth_sigma_m", read_only=False)
    gyro_noise_rad_s: float = noise_field("gyro_sigma_rad_s", read_only=False)   # r/q variance with use_gyro

    def __post_init__(self):
        for key in ("use_gyro", "surge_coupling"):
            if not isinstance(getattr(self, key), bool):
                raise ParameterError(key, getattr(self, key), "must be a bool")
        for key, v in zip(_ROLL_POLES, _poles(_ROLL_POLES, self.roll_poles)):
            object.__setattr__(self, key, v)
        object.__setattr__(self, "surge_gain", _number("surge_gain", self.surge_gain, 0.0, 100.0))
        for key in ("heading_sigma_rad", "pitch_sigma_rad", "rate_sigma_rad_s",
                    "velocity_sigma_mps", "depth_floor_sigma_m", "heading_noise_rad", "pitch_noise_rad",
                    "depth_noise_m", "gyro_noise_rad_s"):
            object.__setattr__(self, key, _number(key, getattr(self, key), 0.0, 1e3, lo_open=True))

    @property
    def roll_poles(self) -> tuple:
        """1/s, the roll observer's poles (roll_pole_1, roll_pole_2, roll_pole_3)."""
        return (self.roll_pole_1, self.roll_pole_2, self.roll_pole_3)

    @classmethod
    def from_mapping(cls, m: dict) -> "ObserverParams":
        """Build from the flat lauv_observer node parameter names (``lauv config dump lauv_observer``):
        the SteeringGains / DivingGains fields under ``steering_`` / ``diving_``.

        A ParameterError names the node parameter (``steering_model_error_rel``, not the
        field ``model_error_rel``); its value is in the node parameter's units.
        """
        return schema.build(cls, m, steering=schema.build(SteeringGains, m, "steering_"),
                            diving=schema.build(DivingGains, m, "diving_"),
                            navigation=schema.build(NavigationParams, m), faults=schema.build(FaultParams, m))


#: lauv_observer node parameters that are not ObserverParams fields
NON_CORE_KEYS = frozenset({"lockstep", "nav_mode", "origin_lat_deg", "imu_quaternion_tolerance",
                           "origin_lon_deg", "vehicle_file", "water_density", "atmospheric_pressure_pa",
                           "stamp_future_tolerance_s", "stamp_out_of_order_tolerance_s", "stamp_max_jump_s",
                           "stamp_confirm_count", "stamp_clock_offset_warn_s", "stamp_base_window_s"})


def observer_params_from(values: dict) -> ObserverParams:
    """ObserverParams from the lauv_observer node's parameter values (raises ParameterError naming the key)."""
    core = {k: v for k, v in values.items() if k not in NON_CORE_KEYS}
    try:
        return ObserverParams.from_mapping(core)
    except ParameterError as e:
        key = e.key if e.key in values else next((k for k in values if k.endswith(e.key)), e.key)
        raise ParameterError(key, e.value, e.reason) from None
