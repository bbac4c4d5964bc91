"""LAUV vehicle parameters: a frozen, validated dataclass and its YAML loader.

Data: ../shared/lauv/PARAMETERS.md (sources D = LSTS/dune vsim-models.ini, R = dreal
auv.drh, U = uuvsimulator lauv_gazebo, G = gym-auv), recorded with sources in
``config/lauv.yaml``. SI units, Fossen/SNAME sign convention (tau = +coefficient * nu),
body frame FRD with its origin at the centre of buoyancy (CB), so r_B = 0 and
r_G = [x_g, y_g, z_g]. The diagonal inertias are about the origin (CB): that is what makes
M_RB + M_A = diag(19, 34, 34, 0.04, 2.1, 2.1) as in D and R.

YAML (``vehicle:`` mapping) uses the field names below, except angles at the edge:
``fin_max_deg`` and ``fin_rate_max_deg_s`` become ``fin_max_rad`` / ``fin_rate_max_rad_s``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.gnc import skew

# fields whose sign physics fixes: added-mass derivatives and diagonal damping are <= 0
_NON_POSITIVE = (
    "X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot",
    "X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r",
    "X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr",
)
_POSITIVE = (
    "m", "W", "B", "rho", "g", "length", "diameter", "Ixx", "Iyy", "Izz",
    "fin_max_rad", "fin_rate_max_rad_s", "fin_time_constant_s",
    "rpm_max", "prop_time_constant_s", "T_nn", "thrust_max_n",
)
# YAML key -> (field, factor): angles are degrees in YAML, radians inside
_YAML_DEG = {"fin_max_deg": ("fin_max_rad", math.pi / 180.0),
             "fin_rate_max_deg_s": ("fin_rate_max_rad_s", math.pi / 180.0)}


@dataclass(frozen=True)
class VehicleParams:
    """Rigid-body, hydrodynamic, actuator and thruster data of one vehicle (SI, FRD at CB)."""

    m: float = 18.0                 # kg, mass [R, U, G, D(2013)]
    W: float = 176.58               # N, weight m*g [R, G]
    B: float = 177.58               # N, buoyancy of the fully submerged hull [R, G]
    rho: float = 1000.0             # kg/m^3, water density [D, R, G]
    g: float = 9.81                 # m/s^2, gravity
    length: float = 1.08            # m, hull length [U, G]
    diameter: float = 0.15          # m, hull diameter [U, G]
    x_g: float = 0.0                # m, CG relative to CB, forward [R, U, G]
    y_g: float = 0.0                # m, CG relative to CB, starboard
    z_g: float = 0.01               # m, CG relative to CB, down [R, U, G]
    Ixx: float = 0.035              # kg m^2, roll inertia about CB [inferred from D/R, U]
    Iyy: float = 0.8                # kg m^2, pitch inertia about CB
    Izz: float = 0.8                # kg m^2, yaw inertia about CB
    X_udot: float = -1.0            # kg, added mass [D, U]
    Y_vdot: float = -16.0           # kg
    Z_wdot: float = -16.0           # kg
    K_pdot: float = -0.005          # kg m^2, added inertia [U]
    M_qdot: float = -1.3            # kg m^2
    N_rdot: float = -1.3            # kg m^2
    X_u: float = -2.4               # kg/s, linear damping [D, R, U, G]
    Y_v: float = -23.0              # kg/s
    Z_w: float = -23.0              # kg/s
    K_p: float = -0.3               # kg m^2/s
    M_q: float = -9.7               # kg m^2/s
    N_r: float = -9.7               # kg m^2/s
    Y_r: float = 11.5               # kg m/s, linear cross terms [R, U, G]
    Z_q: float = -11.5              # kg m/s
    M_w: float = 3.1                # kg m/s
    N_v: float = -3.1               # kg m/s
    X_uu: float = -2.4              # kg/m, quadratic damping (times |u|) [D, R, U, G]
    Y_vv: float = -80.0             # kg/m
    Z_ww: float = -80.0             # kg/m
    K_pp: float = -0.0006           # kg m^2
    M_qq: float = -9.1              # kg m^2
    N_rr: float = -9.1              # kg m^2
    Y_rr: float = 0.3               # kg m, quadratic cross terms [R, U, G]
    Z_qq: float = -0.3              # kg m
    M_ww: float = 1.5               # kg
    N_vv: float = -1.5              # kg
    Y_uv: float = -20.6             # kg/m, body+fin lift (times u) [D, R]
    Y_ur: float = 3.84              # kg
    Z_uw: float = -20.6             # kg/m
    Z_uq: float = -3.84             # kg
    M_uw: float = -6.0              # kg, lift moments (times u) [D, R]
    M_uq: float = -1.53             # kg m
    N_uv: float = 6.0               # kg
    N_ur: float = -1.53             # kg m
    Y_uudr: float = 9.6             # N/(rad (m/s)^2), rudder force (times u|u|) [R]
    Z_uuds: float = -9.6            # N/(rad (m/s)^2), elevator force [R]
    N_uudr: float = -3.84           # N m/(rad (m/s)^2), rudder moment (lever 0.4 m) [R]
    M_uuds: float = -3.84           # N m/(rad (m/s)^2), elevator moment [R]
    fin_max_rad: float = math.radians(25.0)          # rad, deflection limit [D]
    fin_rate_max_rad_s: float = math.radians(300.0)  # rad/s, rate limit [D allocator]
    fin_time_constant_s: float = 0.1                 # s, servo lag [Fossen remus100]
    rpm_max: float = 1700.0                          # rpm, propeller limit [D]
    prop_time_constant_s: float = 1.0                # s, rpm lag [Fossen remus100]
    x_prop: float = -0.555                           # m, propeller x rel. CB [D]
    T_nn: float = 0.1248                             # N/(rev/s)^2, eq. 2.49 (fit, lauv.yaml)
    T_nVa: float = -1.644068                          # N/((rev/s)(m/s)), eq. 2.49 (fit)
    wake_fraction: float = 0.056                     # -, Va = (1-w) u [Fossen remus100]
    thrust_max_n: float = 12.0                       # N, thrust limit [D HEAD]

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParameterError(f.name, v, "must be a real number")
            if not math.isfinite(v):
                raise ParameterError(f.name, v, "must be finite")
            object.__setattr__(self, f.name, float(v))
        for k in _POSITIVE:
            if getattr(self, k) <= 0.0:
                raise ParameterError(k, getattr(self, k), "must be > 0")
        for k in _NON_POSITIVE:
            if getattr(self, k) > 0.0:
                raise ParameterError(k, getattr(self, k),
                                     "must be <= 0 (Fossen/SNAME sign: added mass and damping)")
        if abs(self.W - self.m * self.g) > 0.01 * self.W:
            raise ParameterError("W", self.W, f"differs from m*g = {self.m * self.g:.3f} by > 1 %")
        if self.fin_max_rad >= math.pi / 2:
            raise ParameterError("fin_max_rad", self.fin_max_rad, "must be < pi/2")
        if not 0.0 <= self.wake_fraction < 1.0:
            raise ParameterError("wake_fraction", self.wake_fraction, "must be in [0, 1)")
        if self.T_nVa > 0.0:
            raise ParameterError("T_nVa", self.T_nVa, "must be <= 0 (thrust falls with advance speed)")
        M = mass_matrix(self)
        eig = np.linalg.eigvalsh(M)
        if eig[0] <= 0.0:
            # name the culprit: the CG offset (the only off-diagonal terms) with the largest size
            r = {"x_g": self.x_g, "y_g": self.y_g, "z_g": self.z_g}
            key = max(r, key=lambda k: abs(r[k]))
            raise ParameterError(key, r[key], f"M = M_RB + M_A is not positive definite (min eigenvalue "
                                 f"{eig[0]:.3g}): the CG offset is too large for the inertias")

    @classmethod
    def default(cls) -> "VehicleParams":
        """The LAUV defaults (equal to ``config/lauv.yaml``; a test checks)."""
        return cls()

    def replace(self, **changes) -> "VehicleParams":
        """A new validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """Field name -> value (SI, radians)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


FIELD_NAMES = tuple(f.name for f in fields(VehicleParams))


def rigid_body_mass(p: VehicleParams) -> np.ndarray:
    """M_RB about the origin CB with r_G = [x_g, y_g, z_g] (design eq. 2.27; Fossen 2021 eq. 3.44)."""
    r_g = np.array([p.x_g, p.y_g, p.z_g])
    M = np.zeros((6, 6))
    M[:3, :3] = p.m * np.eye(3)
    M[:3, 3:] = -p.m * skew(r_g)
    M[3:, :3] = p.m * skew(r_g)
    M[3:, 3:] = np.diag([p.Ixx, p.Iyy, p.Izz])
    return M


def added_mass(p: VehicleParams) -> np.ndarray:
    """Diagonal M_A = -diag(X_udot, ..., N_rdot) (design eq. 2.31)."""
    return -np.diag([p.X_udot, p.Y_vdot, p.Z_wdot, p.K_pdot, p.M_qdot, p.N_rdot])


def mass_matrix(p: VehicleParams) -> np.ndarray:
    """M = M_RB + M_A, (6, 6), symmetric positive definite (design eqs. 2.27, 2.31)."""
    return rigid_body_mass(p) + added_mass(p)


def _yaml_mapping(path: Path) -> dict:
    import yaml

    try:
        with open(path, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
    except OSError as exc:
        raise ParameterError("vehicle_file", str(path), f"cannot read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        what = getattr(exc, "problem", None) or type(exc).__name__
        raise ParameterError("vehicle_file", str(path), f"not YAML ({what}{where})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("vehicle"), dict):
        raise ParameterError("vehicle", None, f"{path}: expected a top-level 'vehicle:' mapping")
    return doc["vehicle"]


def params_from_mapping(data: dict) -> VehicleParams:
    """VehicleParams from a YAML-style mapping (every field required, ``_deg`` angles)."""
    values = {}
    for key, val in data.items():
        if key == "name":
            continue
        if key in _YAML_DEG:
            field, k = _YAML_DEG[key]
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                raise ParameterError(key, val, "must be a real number")
            values[field] = float(val) * k
        elif key in FIELD_NAMES and key not in ("fin_max_rad", "fin_rate_max_rad_s"):
            values[key] = val
        else:
            raise ParameterError(key, val, "unknown vehicle key")
    yaml_names = {_YAML_DEG[k][0]: k for k in _YAML_DEG}
    for name in FIELD_NAMES:
        if name not in values:
            key = yaml_names.get(name, name)
            raise ParameterError(key, None, "missing from the vehicle file")
    return VehicleParams(**values)


def load_vehicle(path) -> VehicleParams:
    """Load and validate a vehicle YAML (``vehicle:`` mapping, see config/lauv.yaml)."""
    return params_from_mapping(_yaml_mapping(Path(path)))


def default_vehicle_path() -> Path:
    """``<config>/lauv.yaml`` (config dir found by lauv_msgs_py.core.paths.config_dir)."""
    from lauv_msgs_py.core.paths import config_dir

    return config_dir() / "lauv.yaml"


def vehicle_from_parameter(value: str) -> VehicleParams:
    """The vehicle of a node's ``vehicle_file`` parameter, the one rule every node follows: the
    file named; with ``''`` the project's ``config/lauv.yaml`` (:func:`default_vehicle_path`), so
    that editing that file changes the simulation and the models of the observer and the
    controllers; the built-in :meth:`VehicleParams.default` (equal to the shipped file) only
    where no config directory exists. A bad file raises ParameterError naming the key."""
    if value:
        return load_vehicle(value)
    try:
        path = default_vehicle_path()
    except FileNotFoundError:
        return VehicleParams.default()
    return load_vehicle(path) if path.is_file() else VehicleParams.default()
