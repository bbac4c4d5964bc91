"""Local NED position <-> geodetic latitude/longitude/altitude around an origin (WGS-84).

Flat-earth (local tangent plane) model, linearised at the origin with the WGS-84 radii of
curvature (Fossen 2021, sec. 2.4, flat-Earth coordinates; cf. MSS llh2flat):

    lat = lat0 + n / (R_M + h0),   lon = lon0 + e / ((R_N + h0) cos lat0),   h = h0 - d

with ``R_M = a (1 - e^2) / (1 - e^2 sin^2 lat0)^1.5`` (meridian) and
``R_N = a / sqrt(1 - e^2 sin^2 lat0)`` (prime vertical). ``d`` is depth below the origin's
altitude, so a vehicle at constant depth follows the curved sea surface (what its pressure sensor
sees), not the tangent plane.

Accuracy, measured against the exact tangent-plane NED via ECEF (tests/test_geodesy_pressure.py;
worst over all bearings at horizontal range s): the horizontal error comes from meridian
convergence, about ``s^2 tan|lat0| / (sqrt(3) R)``. At lat0 = 41.185 deg (the default origin):
0.8 mm at 100 m, 7.9 cm at 1 km, 7.9 m at 10 km (range error a third of that; bearing error
75 urad at 1 km); at 60 deg twice that; at the equator 6 um at 1 km. The vertical difference
between ``h = h0 - d`` and the tangent plane is the curvature drop ``s^2 / 2R`` (7.9 cm at
1 km), by design. ``geodetic_to_ned(ned_to_geodetic(p))`` round-trips to 1e-9 m, so a simulator
and an observer using the same origin agree exactly.
Exact helpers (``geodetic_to_ecef``, ``ecef_to_geodetic``, ``geodetic_to_ned_exact``) are here
for reference and tests. Angles at this boundary are degrees (as in sensor_msgs/NavSatFix).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConversionError, ParameterError
from .schema import param, table_of

WGS84_A = 6378137.0                 # semi-major axis, m
WGS84_F = 1.0 / 298.257223563       # flattening
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared


def radii_of_curvature(lat_rad: float) -> tuple[float, float]:
    """(meridian R_M, prime-vertical R_N) of WGS-84 at geodetic latitude ``lat_rad``, m."""
    s2 = math.sin(lat_rad) ** 2
    den = 1.0 - WGS84_E2 * s2
    return WGS84_A * (1.0 - WGS84_E2) / den ** 1.5, WGS84_A / math.sqrt(den)


def _number(key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(key, value, "must be a number")
    if not math.isfinite(value):
        raise ParameterError(key, value, "must be finite")
    return float(value)


@dataclass(frozen=True)
class GeoOrigin:
    """Geodetic origin of the local NED frame (where NED [0, 0, 0] is)."""

    lat_deg: float = 41.185    # latitude, deg north, in (-90, 90) (default: Porto, Leixoes)
    lon_deg: float = -8.706    # longitude, deg east, in [-180, 180]
    alt_m: float = 0.0         # altitude above the WGS-84 ellipsoid, m

    def __post_init__(self):
        lat = _number("lat_deg", self.lat_deg)
        lon = _number("lon_deg", self.lon_deg)
        alt = _number("alt_m", self.alt_m)
        if not -90.0 < lat < 90.0:
            raise ParameterError("lat_deg", self.lat_deg,
                                 "must be in (-90, 90) deg (the flat-earth map is singular at the poles)")
        if not -180.0 <= lon <= 180.0:
            raise ParameterError("lon_deg", self.lon_deg, "must be in [-180, 180] deg")
        if not -1.0e4 <= alt <= 1.0e5:
            raise ParameterError("alt_m", self.alt_m, "must be in [-10000, 100000] m")
        object.__setattr__(self, "lat_deg", lat)
        object.__setattr__(self, "lon_deg", lon)
        object.__setattr__(self, "alt_m", alt)

    def scale(self) -> tuple[float, float]:
        """(m per rad of latitude, m per rad of longitude) at the origin."""
        rm, rn = radii_of_curvature(math.radians(self.lat_deg))
        return rm + self.alt_m, (rn + self.alt_m) * math.cos(math.radians(self.lat_deg))


DEFAULT_ORIGIN = GeoOrigin()

@dataclass(frozen=True)
class OriginParams:
    """The NED origin as node parameters, ONE declaration for the sensors node (GPS fixes from
    the true position) and the observer (fixes to NED): both must use the same origin, read-only."""

    origin_lat_deg: float = param(DEFAULT_ORIGIN.lat_deg, "latitude of the NED origin, deg north (the sensors "
                                  "node and the observer share it)", (-89.0, 89.0), read_only=True)
    origin_lon_deg: float = param(DEFAULT_ORIGIN.lon_deg, "longitude of the NED origin, deg east (the sensors "
                                  "node and the observer share it)", (-180.0, 180.0), read_only=True)


#: the table of :class:`OriginParams` (:mod:`lauv_msgs_py.core.schema`)
ORIGIN_PARAMS = table_of(OriginParams)


def _last3(a, name) -> np.ndarray:
    arr = np.array(a, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ConversionError(f"{name}: expected shape (..., 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConversionError(f"{name}: non-finite value in {arr!r}")
    return arr


def _check_lla(lla: np.ndarray, name: str) -> None:
    lat, lon = lla[..., 0], lla[..., 1]
    if np.any(np.abs(lat) > 90.0):
        raise ConversionError(f"{name}: latitude outside [-90, 90] deg: {lat!r}")
    if np.any(np.abs(lon) > 180.0):
        raise ConversionError(f"{name}: longitude outside [-180, 180] deg: {lon!r}")


def _wrap_deg(x):
    return (x + 180.0) % 360.0 - 180.0


def ned_to_geodetic(ned, origin: GeoOrigin = DEFAULT_ORIGIN) -> np.ndarray:
    """Local NED position(s), m, shape (..., 3) -> new array [lat_deg, lon_deg, alt_m] (..., 3)."""
    p = _last3(ned, "ned")
    sn, se = origin.scale()
    out = np.empty_like(p)
    out[..., 0] = origin.lat_deg + np.degrees(p[..., 0] / sn)
    out[..., 1] = _wrap_deg(origin.lon_deg + np.degrees(p[..., 1] / se))
    out[..., 2] = origin.alt_m - p[..., 2]
    if np.any(np.abs(out[..., 0]) > 90.0):
        raise ConversionError(f"ned: north offset {p[..., 0]!r} m leaves latitude [-90, 90] deg")
    return out


def geodetic_to_ned(lla, origin: GeoOrigin = DEFAULT_ORIGIN) -> np.ndarray:
    """[lat_deg, lon_deg, alt_m], shape (..., 3) -> new local NED position array, m (..., 3)."""
    g = _last3(lla, "lla")
    _check_lla(g, "lla")
    sn, se = origin.scale()
    out = np.empty_like(g)
    out[..., 0] = np.radians(g[..., 0] - origin.lat_deg) * sn
    out[..., 1] = np.radians(_wrap_deg(g[..., 1] - origin.lon_deg)) * se
    out[..., 2] = origin.alt_m - g[..., 2]
    return out


# --- exact reference (ECEF) -------------------------------------------------------------------

def geodetic_to_ecef(lla) -> np.ndarray:
    """[lat_deg, lon_deg, alt_m] (..., 3) -> ECEF [X, Y, Z], m (exact, Fossen 2021 sec. 2.4)."""
    g = _last3(lla, "lla")
    _check_lla(g, "lla")
    lat, lon, h = np.radians(g[..., 0]), np.radians(g[..., 1]), g[..., 2]
    rn = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    return np.stack([(rn + h) * np.cos(lat) * np.cos(lon),
                     (rn + h) * np.cos(lat) * np.sin(lon),
                     (rn * (1.0 - WGS84_E2) + h) * np.sin(lat)], axis=-1)


def ecef_to_geodetic(xyz) -> np.ndarray:
    """ECEF [X, Y, Z], m (..., 3) -> [lat_deg, lon_deg, alt_m] (fixed-point iteration, < 1e-9 m)."""
    p = _last3(xyz, "ecef")
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    r = np.hypot(x, y)
    lat = np.arctan2(z, r * (1.0 - WGS84_E2))
    for _ in range(10):
        rn = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
        lat = np.arctan2(z + WGS84_E2 * rn * np.sin(lat), r)
    rn = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    c, s = np.cos(lat), np.sin(lat)
    h = r * c + z * s - rn * (1.0 - WGS84_E2 * s * s)
    return np.stack([np.degrees(lat), np.degrees(np.arctan2(y, x)), h], axis=-1)


def ecef_to_ned_rotation(lat_deg: float, lon_deg: float) -> np.ndarray:
    """``R_e^n``: ECEF vector -> NED at (lat, lon) (transpose of R_n^e, Fossen 2021 sec. 2.4)."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-sl * co, -sl * so, cl], [-so, co, 0.0], [-cl * co, -cl * so, -sl]])


def geodetic_to_ned_exact(lla, origin: GeoOrigin = DEFAULT_ORIGIN) -> np.ndarray:
    """Exact tangent-plane NED (m) of geodetic point(s) relative to ``origin`` via ECEF."""
    o = geodetic_to_ecef([origin.lat_deg, origin.lon_deg, origin.alt_m])
    R = ecef_to_ned_rotation(origin.lat_deg, origin.lon_deg)
    return (geodetic_to_ecef(lla) - o) @ R.T


def ned_exact_to_geodetic(ned, origin: GeoOrigin = DEFAULT_ORIGIN) -> np.ndarray:
    """Exact inverse of :func:`geodetic_to_ned_exact`: tangent-plane NED, m -> [lat, lon, alt]."""
    p = _last3(ned, "ned")
    o = geodetic_to_ecef([origin.lat_deg, origin.lon_deg, origin.alt_m])
    R = ecef_to_ned_rotation(origin.lat_deg, origin.lon_deg)
    return ecef_to_geodetic(o + p @ R)
