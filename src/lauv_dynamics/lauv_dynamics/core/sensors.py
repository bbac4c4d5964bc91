"""Pure sensor models of the LAUV suite (seeded numpy Generator passed in; no global RNG).

All inputs are the TRUE state x = [eta (NED), nu (FRD)] at a time t (s). Outputs are in
NED/FRD; the node converts them with lauv_msgs_py.converters. Every model returns the
measurement AND the covariance of the noise it actually added (scaled by ``noise_scale``;
0 gives exact measurements with zero covariance).

- IMU/AHRS: Euler angles + white noise (roll/pitch sigma, yaw sigma; yaw wrapped), rates
  omega + b + white noise, with the gyro bias a random walk b_{k+1} = b_k + s_b sqrt(dt) n_k
  (b_0 ~ N(0, s_b0^2)); the rate covariance is sigma_g^2 + s_b0^2 + s_b^2 t (the bias variance
  reached at t, as the bias is part of the error). Specific force f = a_b - R^T [0, 0, g]
  (FRD; at rest (0, 0, -g)), with a_b = nu_dot_lin + omega x v the CB acceleration, + noise.
- depth: z + white noise (pressure sensor at the CB; the node converts depth -> Pa).
- DVL: bottom-track velocity over ground in the body frame, nu[:3] + white noise; valid only
  while the altitude (bottom_depth - z) is in [min_altitude, max_altitude] and the vehicle is
  submerged deeper than min_depth (transducers in the water).
- GPS: NED position + white noise (horizontal, vertical sigmas), only while the antenna is
  above water: depth of the CB z < antenna_max_depth_m (the surface model floats the stopped
  LAUV at z = 0.072 m); after each surfacing the first fix comes only after fix_delay_s;
  ``nav_mode = 'dead_reckoning'`` never gives a fix.
Deterministic sensor errors (default 0, so the exact and the noisy suites are unchanged; not
scaled by ``noise_scale``, not in the reported covariances: the estimator does not know them):
``yaw_bias_rad`` added to the AHRS heading (e.g. a residual magnetic-calibration error),
``gyro_bias_offset_rad_s`` added to the gyro bias on each axis, and ``dvl_scale_factor`` k with
v_dvl = (1 + k) v (a sound-speed or transducer-alignment scale error).
Rates: IMU and depth at every truth message; DVL and GPS decimated by stamp (``due``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from lauv_msgs_py.core import schema
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import wrap_angle
from lauv_msgs_py.core.schema import param
from lauv_msgs_py.core.sensornoise import noise_field

NAV_MODES = ("gps", "dead_reckoning")


#: signed fields (every other number must be >= 0)
_SIGNED = ("yaw_bias_rad", "gyro_bias_offset_rad_s", "dvl_scale_factor")


def _check_nonneg(obj):
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, str):
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParameterError(f.name, v, "must be a finite number")
        if v < 0.0 and f.name not in _SIGNED:
            raise ParameterError(f.name, v, "must be >= 0")
        object.__setattr__(obj, f.name, float(v))


@dataclass(frozen=True)
class SensorParams:
    """Noise levels, rates and validity ranges of the suite (SI, radians). The fields with a
    :func:`~lauv_msgs_py.core.schema.param` entry are lauv_sensors node parameters (``_deg``
    names in degrees); the noise figures shared with the observer are declared in
    :class:`lauv_msgs_py.core.sensornoise.SensorNoise` (parameter names in the comments)."""

    noise_scale: float = param(1.0, "multiplies every noise std (0 = exact sensors, zero covariances)",
                               (0.0, 100.0), read_only=True)
    attitude_sigma_rad: float = noise_field("attitude_sigma_rad", read_only=True)  # attitude_sigma_deg
    yaw_sigma_rad: float = noise_field("yaw_sigma_rad", read_only=True)  # yaw_sigma_deg
    gyro_sigma_rad_s: float = noise_field("gyro_sigma_rad_s", read_only=True)  # gyro_sigma_deg_s
    gyro_bias_sigma0_rad_s: float = param(0.01, "initial gyro bias std, deg/s", (0.0, 90.0), read_only=True,
                                          name="gyro_bias_sigma0_deg_s", deg=True)
    gyro_bias_walk_rad_s_sqrt_s: float = param(0.001, "gyro bias random walk, deg/s/sqrt(s)", (0.0, 10.0),
                                               read_only=True, name="gyro_bias_walk_deg_s_sqrt_s", deg=True)
    accel_sigma_mps2: float = param(0.02, "accelerometer white noise std, m/s^2", (0.0, 100.0), read_only=True)
    depth_sigma_m: float = noise_field("depth_sigma_m", read_only=True)
    dvl_rate_hz: float = param(5.0, "DVL rate, Hz (decimated by truth stamp)", (0.01, 1000.0), read_only=True)
    dvl_sigma_mps: float = noise_field("dvl_sigma_mps", read_only=True)
    dvl_bottom_depth_m: float = param(50.0, "flat sea-bottom depth, m", (0.0, 12000.0), read_only=True)
    dvl_min_altitude_m: float = param(0.3, "DVL minimum altitude for bottom lock, m", (0.0, 1000.0),
                                      read_only=True)
    dvl_max_altitude_m: float = param(80.0, "DVL maximum altitude for bottom lock, m", (0.0, 10000.0),
                                      read_only=True)
    dvl_min_depth_m: float = 0.0                # m, transducer must be below this depth
    gps_rate_hz: float = param(1.0, "GPS rate while fixed, Hz (decimated by truth stamp)", (0.01, 100.0),
                               read_only=True)
    gps_sigma_m: float = noise_field("gps_sigma_m", read_only=True)
    gps_vertical_sigma_m: float = param(3.0, "GPS vertical noise std, m", (0.0, 1000.0), read_only=True)
    gps_antenna_max_depth_m: float = param(0.2, "antenna above water while the CB depth is below this, m",
                                           (-1.0, 10.0), read_only=True)
    gps_fix_delay_s: float = param(5.0, "time from surfacing to the first fix, s", (0.0, 3600.0), read_only=True)
    nav_mode: str = param("gps", "gps | dead_reckoning (no GPS fix is ever published)", read_only=True)
    yaw_bias_rad: float = param(0.0, "constant AHRS heading bias, deg (not in the covariance)", (-10.0, 10.0),
                                read_only=True, name="yaw_bias_deg", deg=True)
    gyro_bias_offset_rad_s: float = param(0.0, "constant gyro bias on each axis, deg/s (added to the random bias)",
                                          (-1.0, 1.0), read_only=True, name="gyro_bias_offset_deg_s", deg=True)
    dvl_scale_factor: float = param(0.0, "DVL scale-factor error k: v_dvl = (1 + k) v", (-0.1, 0.1),
                                    read_only=True)

    def __post_init__(self):
        if self.nav_mode not in NAV_MODES:
            raise ParameterError("nav_mode", self.nav_mode, f"must be one of {NAV_MODES}")
        _check_nonneg(self)
        for k in ("dvl_rate_hz", "gps_rate_hz"):
            if getattr(self, k) <= 0.0:
                raise ParameterError(k, getattr(self, k), "must be > 0")
        if not -0.5 < self.dvl_scale_factor < 0.5:
            raise ParameterError("dvl_scale_factor", self.dvl_scale_factor, "must be in (-0.5, 0.5)")
        if self.dvl_min_altitude_m >= self.dvl_max_altitude_m:
            raise ParameterError("dvl_min_altitude_m", self.dvl_min_altitude_m, "must be < dvl_max_altitude_m")


def due(last_index: int, t_ns: int, rate_hz: float) -> tuple[bool, int]:
    """Decimation by stamp: (is a new period of 1/rate_hz started at t_ns?, its index).

    Index = floor(t * rate); due when it differs from ``last_index`` (start with -1).
    """
    idx = int((int(t_ns) * float(rate_hz)) // 1_000_000_000)
    return idx != last_index, idx


def _n(rng, k):
    return rng.standard_normal(k) if rng is not None else np.zeros(k)


def gyro_bias_initial(params: SensorParams, rng: np.random.Generator) -> np.ndarray:
    """b_0 (3,) rad/s."""
    return params.noise_scale * params.gyro_bias_sigma0_rad_s * _n(rng, 3)


def gyro_bias_step(bias, dt: float, params: SensorParams, rng: np.random.Generator) -> np.ndarray:
    """Random-walk step of the gyro bias (3,) (or (N, 3)) over dt (s): a new array."""
    b = np.asarray(bias, dtype=float)
    s = params.noise_scale * params.gyro_bias_walk_rad_s_sqrt_s * math.sqrt(max(dt, 0.0))
    if b.shape == (3,) and rng is not None:     # one vehicle: b_i + s n_i on floats (the same values)
        b0, b1, b2 = b.tolist()
        n = rng.standard_normal(3).tolist()
        return np.array([b0 + s * n[0], b1 + s * n[1], b2 + s * n[2]])
    return b + s * (rng.standard_normal(b.shape) if rng is not None else 0.0)


def specific_force(x, nu_dot_lin, g: float = 9.81) -> np.ndarray:
    """True specific force (3,) FRD, m/s^2: a_b - R^T [0, 0, g], a_b = nu_dot[:3] + omega x v.

    On floats: omega x v component by component as ``np.cross`` computes it (a1 b2 - a2 b1, ...),
    so the same values."""
    xs = np.asarray(x, dtype=float).tolist()
    phi, theta = xs[3], xs[4]
    v0, v1, v2, w0, w1, w2 = xs[6:12]
    n0, n1, n2 = np.asarray(nu_dot_lin, dtype=float).tolist()
    cth = math.cos(theta)
    return np.array([(n0 + (w1 * v2 - w2 * v1)) - g * -math.sin(theta),
                     (n1 + (w2 * v0 - w0 * v2)) - g * (cth * math.sin(phi)),
                     (n2 + (w0 * v1 - w1 * v0)) - g * (cth * math.cos(phi))])


_I3 = np.eye(3)
_I3.setflags(write=False)


def _n3(rng) -> list:
    """Three standard normals as floats (``_n(rng, 3)``: the same draws; zeros without rng)."""
    return rng.standard_normal(3).tolist() if rng is not None else [0.0, 0.0, 0.0]


def imu_measure(x, nu_dot_lin, bias, t: float, params: SensorParams, rng, g: float = 9.81):
    """(euler (3,), omega (3,), accel (3,), euler_cov, omega_cov, accel_cov) of the AHRS.

    euler = Theta + sigma_e n + [0, 0, yaw bias] (psi wrapped), omega = omega_true + b + offset
    + sigma_g n, accel = f + sigma_a n (:func:`specific_force`); per element on floats, in the
    order of the array expressions x + sigma * n (so the same values)."""
    k = params.noise_scale
    xs = np.asarray(x, dtype=float).tolist()
    se, sy = k * params.attitude_sigma_rad, k * params.yaw_sigma_rad
    n = _n3(rng)
    euler = np.array([xs[3] + se * n[0], xs[4] + se * n[1],
                      wrap_angle((xs[5] + sy * n[2]) + params.yaw_bias_rad)])
    sg = k * params.gyro_sigma_rad_s
    b0, b1, b2 = np.asarray(bias, dtype=float).tolist()
    off = params.gyro_bias_offset_rad_s
    n = _n3(rng)
    omega = np.array([((xs[9] + b0) + off) + sg * n[0], ((xs[10] + b1) + off) + sg * n[1],
                      ((xs[11] + b2) + off) + sg * n[2]])
    sa = k * params.accel_sigma_mps2
    f0, f1, f2 = specific_force(x, nu_dot_lin, g).tolist()
    n = _n3(rng)
    accel = np.array([f0 + sa * n[0], f1 + sa * n[1], f2 + sa * n[2]])
    bias_var = (k * params.gyro_bias_sigma0_rad_s) ** 2 + (k * params.gyro_bias_walk_rad_s_sqrt_s) ** 2 * max(t, 0.0)
    return (euler, omega, accel, np.diag([se * se, se * se, sy * sy]), _I3 * (sg * sg + bias_var),
            _I3 * sa * sa)


def depth_measure(x, params: SensorParams, rng):
    """(depth_m, variance_m2) of the pressure sensor."""
    s = params.noise_scale * params.depth_sigma_m
    return float(x[2] + s * _n(rng, 1)[0]), s * s


def dvl_valid(x, params: SensorParams) -> bool:
    """Bottom lock: altitude within range and transducers in the water."""
    z = float(x[2])
    alt = params.dvl_bottom_depth_m - z
    return params.dvl_min_altitude_m <= alt <= params.dvl_max_altitude_m and z >= params.dvl_min_depth_m


def dvl_measure(x, params: SensorParams, rng):
    """(velocity over ground FRD (3,), cov (3, 3), valid) of the DVL: (1 + scale) nu[:3] + sigma n
    (per element on floats, the same operations)."""
    s = params.noise_scale * params.dvl_sigma_mps
    f = 1.0 + params.dvl_scale_factor
    u, v, w = np.asarray(x, dtype=float)[6:9].tolist()
    n = _n3(rng)
    return np.array([f * u + s * n[0], f * v + s * n[1], f * w + s * n[2]]), _I3 * s * s, dvl_valid(x, params)


def antenna_above_water(x, params: SensorParams) -> bool:
    """GPS antenna out of the water (CB depth < gps_antenna_max_depth_m)."""
    return float(x[2]) < params.gps_antenna_max_depth_m


@dataclass(frozen=True)
class GpsState:
    """Surfacing bookkeeping: time the antenna last came out of the water (None = under water)."""

    surfaced_at_s: float | None = None


def gps_step(state: GpsState, x, t: float, params: SensorParams) -> tuple[GpsState, bool]:
    """(new state, fix available at t): antenna up for at least fix_delay_s, nav_mode gps."""
    if not antenna_above_water(x, params):
        return GpsState(None), False
    since = state.surfaced_at_s if state.surfaced_at_s is not None else float(t)
    ok = params.nav_mode == "gps" and (t - since) >= params.gps_fix_delay_s - 1e-9
    return GpsState(since), ok


def gps_measure(x, params: SensorParams, rng):
    """(NED position (3,), cov (3, 3)) of a GPS fix."""
    k = params.noise_scale
    sig = k * np.array([params.gps_sigma_m, params.gps_sigma_m, params.gps_vertical_sigma_m])
    pos = np.asarray(x, dtype=float)[0:3] + sig * _n(rng, 3)
    return pos, np.diag(sig ** 2)


def sensor_params_from(v: dict) -> SensorParams:
    """SensorParams from the lauv_sensors node's parameter values (degrees -> radians; a
    ParameterError names the parameter); ``noise`` false sets ``noise_scale`` to 0."""
    sp = schema.build(SensorParams, v)
    return sp if v.get("noise", True) else replace(sp, noise_scale=0.0)


@dataclass
class SensorSample:
    """What the suite produces for one truth sample (NED/FRD, SI); None = not due / no fix.

    ``gps``: (position (3,), cov (3, 3)); ``dvl``: (velocity (3,), cov (3, 3), valid);
    ``depth``: (depth m, variance m^2); ``imu``: (euler, omega, accel, euler_cov, omega_cov,
    accel_cov) as :func:`imu_measure`.
    """

    t_ns: int
    gps: tuple | None
    dvl: tuple | None
    depth: tuple
    imu: tuple


class SensorSuite:
    """The sensor suite of the lauv_sensors node, one call per truth sample (the node's only logic).

    ``step(t_ns, x)`` with the TRUE state x = [eta, nu] stamped t_ns (integer ns, strictly
    increasing: the caller rejects others): the gyro bias random walk over the stamp difference
    (none at the first sample), the specific force from the finite difference of the body velocity
    between consecutive samples (zero at the first), then in this order, drawing the noise from one
    seeded generator: GPS (fix available and a new 1/gps_rate_hz period: the GPS timer advances
    only when a fix is published), DVL (a new 1/dvl_rate_hz period), depth and IMU every sample.
    """

    def __init__(self, params: SensorParams, rng: np.random.Generator | None):
        self.sp = params
        self.rng = rng
        self.bias = gyro_bias_initial(params, rng)
        self.gps_state = GpsState()
        self.last_gps = -1
        self.last_dvl = -1
        self.prev = None          # (t_ns, nu) of the previous sample
        self.t0_ns = None

    def step(self, t_ns: int, x) -> SensorSample:
        sp, rng = self.sp, self.rng
        x = np.asarray(x, dtype=float)
        nu = x[6:12]
        t = t_ns * 1e-9
        if self.prev is None:
            nu_dot_lin = np.zeros(3)
        else:
            dt = (t_ns - self.prev[0]) * 1e-9
            nu_dot_lin = (nu[:3] - self.prev[1][:3]) / dt
            self.bias = gyro_bias_step(self.bias, dt, sp, rng)
        if self.t0_ns is None:
            self.t0_ns = t_ns
        self.prev = (t_ns, nu)
        gps = dvl_out = None
        self.gps_state, fix = gps_step(self.gps_state, x, t, sp)
        due_gps, idx = due(self.last_gps, t_ns, sp.gps_rate_hz)
        if fix and due_gps:
            self.last_gps = idx
            gps = gps_measure(x, sp, rng)
        due_dvl, idx = due(self.last_dvl, t_ns, sp.dvl_rate_hz)
        if due_dvl:
            self.last_dvl = idx
            dvl_out = dvl_measure(x, sp, rng)
        depth = depth_measure(x, sp, rng)
        imu = imu_measure(x, nu_dot_lin, self.bias, (t_ns - self.t0_ns) * 1e-9, sp, rng)
        return SensorSample(int(t_ns), gps, dvl_out, depth, imu)
