"""Observer and navigation parameters: frozen dataclasses, SI units, validated on creation.

``ObserverParams.from_mapping`` reads the lauv_observer node's flat parameter values (``*_deg``
keys converted to radians there and only there); the fields marked with
:func:`lauv_msgs_py.core.schema.param` carry their node parameter's name, description and range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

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


def _poles(key: str, value, n: int) -> tuple[float, ...]:
    try:
        seq = tuple(value)
    except TypeError:
        raise ParameterError(key, value, f"must be a list of {n} numbers") from None
    if len(seq) != n:
        raise ParameterError(key, value, f"must have {n} entries")
    out = tuple(_number(key, v) for v in seq)
    if any(p >= 0.0 for p in out):
        raise ParameterError(key, value, "observer poles must be negative real numbers, 1/s")
    if len(set(out)) != n:
        raise ParameterError(key, value, "poles must be distinct (pole placement)")
    return out


@dataclass(frozen=True)
class SmoGains:
    """Gains of one sliding-mode observer subsystem (Slotine, Hedrick & Misawa 1987).

    ``poles`` place the Luenberger gain L (eig(A - L C) = poles); ``sliding_poles`` the total
    linear gain inside the boundary layer, L + K/Phi, which fixes the switching gain
    K = switching_scale * Phi (L_sliding - L). switching_scale = 0 gives the plain Luenberger
    observer (the baseline). One pole per state: steering 4 = [v, r, psi, d_r] (3 without the
    disturbance state), diving 5 = [w, q, theta, z, d_q] (or 4).
    """

    poles: tuple             # 1/s, eigenvalues of A - L C (negative, distinct), one per state
    sliding_poles: tuple     # 1/s, eigenvalues of A - (L + K/Phi) C inside the boundary layer
    boundary_layer: tuple    # output units (rad, m), boundary layer half-width Phi per output
    switching_scale: float = 1.0  # -, multiplies K; 0 switches the sliding term off
    model_error_rel: float = 0.2  # -, relative bound on the model coefficients (F of the K rule)
    switching_margin: float = 0.01  # rad/s^2, eta of K_rate >= F + eta
    max_level: float = 3.0        # -, largest level s of the gain family (pole_path)
    innovation_tau_s: float = 0.5  # s, low-pass of the innovation that selects the level (0 = off)
    innovation_layer: tuple = ()   # output units, |e_filtered| giving level 1 (() = boundary_layer)
    model_noise_time_s: float = 1e-3  # s, T of the model-error process noise F^2 T (covariance; steering only)
    deadzone_sigma: float = 0.0     # -, dead zone of the gain level: |e_filtered| minus this many of its noise std
    noise_tau_s: float = 0.0        # s, averaging time of the online heading-noise estimate (0 = configured sigma)
    adapt: bool = False             # -, adapt rudder effectiveness and yaw damping (least squares, projected
                                    #    onto +-model_error_rel; steering only)
    adapt_random_walk: float = 0.0  # 1/sqrt(s), random walk of the adapted relative parameters

    def __post_init__(self):
        n = len(tuple(self.poles))
        object.__setattr__(self, "poles", _poles("poles", self.poles, n))
        object.__setattr__(self, "sliding_poles", _poles("sliding_poles", self.sliding_poles, n))
        try:
            bl = tuple(self.boundary_layer)
        except TypeError:
            raise ParameterError("boundary_layer", self.boundary_layer, "must be a list") from None
        object.__setattr__(self, "boundary_layer",
                           tuple(_number("boundary_layer", b, 0.0, 1e3, lo_open=True) for b in bl))
        object.__setattr__(self, "switching_scale",
                           _number("switching_scale", self.switching_scale, 0.0, 100.0))
        object.__setattr__(self, "model_error_rel",
                           _number("model_error_rel", self.model_error_rel, 0.0, 10.0))
        object.__setattr__(self, "switching_margin",
                           _number("switching_margin", self.switching_margin, 0.0, 1e3))
        object.__setattr__(self, "max_level", _number("max_level", self.max_level, 0.0, 4.0))
        object.__setattr__(self, "innovation_tau_s",
                           _number("innovation_tau_s", self.innovation_tau_s, 0.0, 1e3))
        object.__setattr__(self, "model_noise_time_s",
                           _number("model_noise_time_s", self.model_noise_time_s, 0.0, 10.0))
        object.__setattr__(self, "deadzone_sigma", _number("deadzone_sigma", self.deadzone_sigma, 0.0, 100.0))
        object.__setattr__(self, "noise_tau_s", _number("noise_tau_s", self.noise_tau_s, 0.0, 1e4))
        if not isinstance(self.adapt, (bool, np.bool_)):
            raise ParameterError("adapt", self.adapt, "must be a bool")
        object.__setattr__(self, "adapt", bool(self.adapt))
        object.__setattr__(self, "adapt_random_walk",
                           _number("adapt_random_walk", self.adapt_random_walk, 0.0, 10.0))
        il = tuple(self.innovation_layer) or bl
        object.__setattr__(self, "innovation_layer",
                           tuple(_number("innovation_layer", b, 0.0, 1e3, lo_open=True) for b in il))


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
    attitude_sigma_rad: float = param(0.005, "rad, heading error of the dead-reckoning noise when no "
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


# Defaults (the lauv_observer node parameters): the fast poles sit at the open-loop sway/yaw and
# heave/pitch modes (about -5.8 and -5.7 1/s at 1.2 m/s), so placing them costs no gain
# (no noise); the others trade heading-noise (0.5 deg AHRS) against model-error tracking.
# Steering adaptation on (the observer decision, docs/observer_decision.md); the diving SMO has none.
def _default_steering() -> SmoGains:
    return SmoGains(poles=(-0.8, -1.2, -2.0, -6.0), sliding_poles=(-2.0, -2.5, -3.0, -6.0),
                    boundary_layer=(math.radians(0.5),), innovation_layer=(math.radians(0.1),), adapt=True)


def _default_diving() -> SmoGains:
    return SmoGains(poles=(-0.8, -2.0, -3.0, -4.0, -6.0), sliding_poles=(-1.6, -2.5, -3.0, -4.0, -6.0),
                    boundary_layer=(math.radians(0.5), 0.05), max_level=1.0, innovation_tau_s=0.0)


@dataclass(frozen=True)
class ObserverParams:
    """Everything the estimator core needs besides the vehicle model."""

    steering: SmoGains = field(default_factory=_default_steering)
    diving: SmoGains = field(default_factory=_default_diving)
    navigation: NavigationParams = field(default_factory=NavigationParams)
    faults: FaultParams = field(default_factory=FaultParams)
    use_gyro: bool = param(False, "rates from the gyro instead of the observer estimate")
    roll_poles: tuple = param([-6.0, -7.0, -8.0], "poles of the linear roll observer [phi, p, d] from the AHRS roll, 1/s")
    surge_gain: float = param(0.0, "surge correction from DVL minus current, 1/s (0 = rpm model only, so the "
                              "current stays observable along the body x axis)", (0.0, 100.0))
    surge_coupling: bool = param(True, "surge model with the turn's Coriolis speed loss "
                                 "(m - Y_vdot) v r - (m - Z_wdot) w q")
    # nav/odometry covariance: propagated error covariance + these floors; R of the propagation
    heading_sigma_rad: float = param(0.02, "1-sigma floor added to the propagated heading variance, deg",
                                     (1e-6, 90.0), name="heading_sigma_deg", deg=True)
    pitch_sigma_rad: float = param(0.02, "1-sigma floor added to the propagated pitch variance (and to roll), deg",
                                   (1e-6, 90.0), name="pitch_sigma_deg", deg=True)
    rate_sigma_rad_s: float = param(0.02, "1-sigma floor added to the propagated q, r variances (and to p), deg/s",
                                    (1e-6, 90.0), name="rate_sigma_deg_s", deg=True)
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
        object.__setattr__(self, "roll_poles", _poles("roll_poles", self.roll_poles, 3))
        object.__setattr__(self, "surge_gain", _number("surge_gain", self.surge_gain, 0.0, 100.0))
        for key in ("heading_sigma_rad", "pitch_sigma_rad", "rate_sigma_rad_s",
                    "velocity_sigma_mps", "depth_floor_sigma_m", "heading_noise_rad", "pitch_noise_rad",
                    "depth_noise_m", "gyro_noise_rad_s"):
            object.__setattr__(self, key, _number(key, getattr(self, key), 0.0, 1e3, lo_open=True))
        if len(self.steering.poles) not in (3, 4) or len(self.steering.boundary_layer) != 1:
            raise ParameterError("steering_poles", self.steering.poles,
                                 "steering observer has 3 states (v, r, psi; 4 with the yaw "
                                 "disturbance) and 1 output (psi)")
        if len(self.diving.poles) not in (4, 5) or len(self.diving.boundary_layer) != 2:
            raise ParameterError("diving_poles", self.diving.poles,
                                 "diving observer has 4 states (w, q, theta, z; 5 with the pitch "
                                 "disturbance) and 2 outputs (theta, z)")

    @classmethod
    def from_mapping(cls, m: dict) -> "ObserverParams":
        """Build from the flat lauv_observer node parameter names (``lauv config dump lauv_observer``).

        A ParameterError names the node parameter (``steering_model_error_rel``, not the
        SmoGains field ``model_error_rel``); its value is in the node parameter's units.
        """
        def pop(key, default):
            return m.get(key, default)

        deg, rad = math.degrees, math.radians
        base = cls()

        def gains(prefix: str, g: SmoGains, layer_keys: tuple) -> SmoGains:
            """SmoGains ``g`` with the ``prefix``_* node parameters applied."""
            bl = []
            for (key, is_deg), default in zip(layer_keys, g.boundary_layer):
                v = _number(key, pop(key, deg(default) if is_deg else default), 0.0, 1e3, lo_open=True)
                bl.append(rad(v) if is_deg else v)
            kw = dict(
                poles=tuple(pop(prefix + "poles", g.poles)),
                sliding_poles=tuple(pop(prefix + "sliding_poles", g.sliding_poles)),
                boundary_layer=tuple(bl),
                switching_scale=pop(prefix + "switching_scale", g.switching_scale),
                model_error_rel=pop(prefix + "model_error_rel", g.model_error_rel),
                switching_margin=pop(prefix + "switching_margin_rad_s2", g.switching_margin),
                max_level=pop(prefix + "max_level", g.max_level))
            if prefix == "steering_":
                # only the steering observer selects its gain level from the innovation
                key = "steering_innovation_layer_deg"
                kw["innovation_tau_s"] = pop("steering_innovation_tau_s", g.innovation_tau_s)
                kw["model_noise_time_s"] = pop("steering_model_noise_time_s", g.model_noise_time_s)
                kw["deadzone_sigma"] = pop("steering_deadzone_sigma", g.deadzone_sigma)
                kw["noise_tau_s"] = pop("steering_noise_tau_s", g.noise_tau_s)
                kw["adapt"] = pop("steering_adapt", g.adapt)
                kw["adapt_random_walk"] = pop("steering_adapt_random_walk", g.adapt_random_walk)
                kw["innovation_layer"] = (rad(_number(key, pop(key, deg(g.innovation_layer[0])),
                                                      0.0, 1e3, lo_open=True)),)
            node_key = {"switching_margin": "switching_margin_rad_s2",
                        "innovation_layer": "innovation_layer_deg"}
            try:
                return replace(g, **kw)
            except ParameterError as e:
                key = prefix + node_key.get(e.key, e.key)
                value = m.get(key, e.value)
                raise ParameterError(key, value, e.reason) from None

        st = gains("steering_", base.steering, (("steering_boundary_layer_deg", True),))
        dv = gains("diving_", base.diving, (("diving_boundary_layer_pitch_deg", True),
                                            ("diving_boundary_layer_depth_m", False)))
        return schema.build(cls, m, steering=st, diving=dv, navigation=schema.build(NavigationParams, m),
                            faults=schema.build(FaultParams, m))


#: lauv_observer node parameters that are not ObserverParams fields
NON_CORE_KEYS = frozenset({"lockstep", "nav_mode", "origin_lat_deg", "imu_quaternion_tolerance",
                           "origin_lon_deg", "vehicle_file", "water_density", "atmospheric_pressure_pa",
                           "stamp_future_tolerance_s", "stamp_out_of_order_tolerance_s", "stamp_max_jump_s",
                           "stamp_confirm_count", "stamp_clock_offset_warn_s", "stamp_base_window_s"})


def observer_params_from(values: dict) -> ObserverParams:
    """ObserverParams from the lauv_observer node's parameter values (raises ParameterError naming the key)."""
    core = {k: v for k, v in values.items() if k not in NON_CORE_KEYS}
    for k in ("steering_poles", "steering_sliding_poles", "diving_poles", "diving_sliding_poles", "roll_poles"):
        if k in core:
            core[k] = [float(x) for x in core[k]]
    try:
        return ObserverParams.from_mapping(core)
    except ParameterError as e:
        key = e.key if e.key in values else next((k for k in values if k.endswith(e.key)), e.key)
        raise ParameterError(key, e.value, e.reason) from None
