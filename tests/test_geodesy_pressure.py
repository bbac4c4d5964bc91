"""core.geodesy (flat-earth on WGS-84, accuracy against exact ECEF) and core.pressure."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lauv_msgs_py.core import geodesy, pressure
from lauv_msgs_py.core.errors import ConversionError, ParameterError
from lauv_msgs_py.core.geodesy import GeoOrigin
from lauv_msgs_py.core.pressure import PressureParams

pytestmark = pytest.mark.unit

BEARINGS = np.linspace(0.0, 2.0 * np.pi, 361)


def flat_earth_errors(origin: GeoOrigin, dist: float):
    """Worst (horizontal, range, vertical) error of the flat-earth map at ``dist`` m, any bearing,
    against the exact tangent-plane NED of the same geodetic point (via ECEF)."""
    ned = np.stack([dist * np.cos(BEARINGS), dist * np.sin(BEARINGS), np.zeros_like(BEARINGS)], -1)
    exact = geodesy.geodetic_to_ned_exact(geodesy.ned_to_geodetic(ned, origin), origin)
    horiz = np.hypot(*(exact[:, :2] - ned[:, :2]).T).max()
    rng = np.abs(np.hypot(exact[:, 0], exact[:, 1]) - dist).max()
    vert = np.abs(exact[:, 2] - ned[:, 2]).max()
    return horiz, rng, vert


# --- geodesy ---------------------------------------------------------------------------------

def test_wgs84_radii_known_values():
    rm, rn = geodesy.radii_of_curvature(0.0)
    assert rn == pytest.approx(6378137.0, abs=1e-6)
    assert rm == pytest.approx(6335439.327, abs=1e-3)
    rm, rn = geodesy.radii_of_curvature(math.pi / 2)
    assert rm == pytest.approx(rn, rel=1e-12)          # at the pole both equal a^2 / b
    assert rn == pytest.approx(6399593.626, abs=1e-3)


def test_one_degree_known_lengths():
    # 1 deg of longitude at the equator: 111319.49 m; of latitude at 45 deg: 111132.95 m
    o = GeoOrigin(0.0, 0.0, 0.0)
    np.testing.assert_allclose(geodesy.geodetic_to_ned([0.0, 1.0, 0.0], o), [0.0, 111319.49, 0.0], atol=0.01)
    o45 = GeoOrigin(44.5, 0.0, 0.0)
    n = geodesy.geodetic_to_ned([45.5, 0.0, 0.0], o45)[0]
    assert n == pytest.approx(111132.95, abs=25.0)     # linearised at 44.5: within 25 m per degree


def test_known_answer_north_east_down():
    o = GeoOrigin(41.185, -8.706, 10.0)
    rm, rn = geodesy.radii_of_curvature(math.radians(41.185))
    lla = geodesy.ned_to_geodetic([1000.0, 500.0, 5.0], o)
    assert lla[0] == pytest.approx(41.185 + math.degrees(1000.0 / (rm + 10.0)), abs=1e-12)
    assert lla[1] == pytest.approx(-8.706 + math.degrees(500.0 / ((rn + 10.0) * math.cos(math.radians(41.185)))),
                                   abs=1e-12)
    assert lla[2] == pytest.approx(5.0)                 # depth 5 m below an origin at 10 m
    np.testing.assert_allclose(geodesy.ned_to_geodetic(np.zeros(3), o), [41.185, -8.706, 10.0])


def test_roundtrip_seeded_and_vectorised():
    rng = np.random.default_rng(7)
    for lat0 in (-60.0, 0.0, 41.185, 89.0):
        o = GeoOrigin(lat0, rng.uniform(-180, 180), rng.uniform(-50, 50))
        ned = rng.uniform(-5000, 5000, size=(200, 3))
        back = geodesy.geodetic_to_ned(geodesy.ned_to_geodetic(ned, o), o)
        np.testing.assert_allclose(back, ned, atol=1e-9)


def test_antimeridian_is_crossed_continuously():
    o = GeoOrigin(10.0, 179.99, 0.0)
    lla = geodesy.ned_to_geodetic([0.0, 3000.0, 0.0], o)
    assert -180.0 <= lla[1] < -179.9
    np.testing.assert_allclose(geodesy.geodetic_to_ned(lla, o), [0.0, 3000.0, 0.0], atol=1e-9)


def test_exact_ecef_reference_is_exact():
    rng = np.random.default_rng(3)
    lla = np.stack([rng.uniform(-89.9, 89.9, 100), rng.uniform(-180, 180, 100), rng.uniform(-1e3, 1e4, 100)], -1)
    back = geodesy.ecef_to_geodetic(geodesy.geodetic_to_ecef(lla))
    np.testing.assert_allclose(back[:, :2], lla[:, :2], atol=1e-11)
    np.testing.assert_allclose(back[:, 2], lla[:, 2], atol=1e-6)
    o = GeoOrigin(41.185, -8.706, 0.0)
    ned = rng.uniform(-2000, 2000, (50, 3))
    np.testing.assert_allclose(geodesy.geodetic_to_ned_exact(geodesy.ned_exact_to_geodetic(ned, o), o), ned, atol=1e-6)


# Measured figures (documented in core/geodesy.py and docs/frames.md): (lat0, s, max horizontal,
# max range, vertical = s^2 / 2R)
ACCURACY = [
    (41.185, 100.0, 0.8e-3, 0.27e-3),
    (41.185, 1000.0, 0.080, 0.027),
    (41.185, 10000.0, 8.0, 2.7),
    (0.0, 1000.0, 1e-5, 1e-5),
    (60.0, 1000.0, 0.16, 0.053),
]


@pytest.mark.parametrize("lat0, dist, max_horiz, max_range", ACCURACY)
def test_flat_earth_accuracy_against_exact(lat0, dist, max_horiz, max_range):
    o = GeoOrigin(lat0, -8.706, 0.0)
    horiz, rng, vert = flat_earth_errors(o, dist)
    assert horiz < max_horiz
    assert rng < max_range
    # meridian convergence: the error vector is (s^2 tan(lat0) / 2R) sin(b) (sin b, 2 cos b), its
    # worst over bearings b is s^2 tan(lat0) / (sqrt(3) R) (equator: third order only)
    r = math.sqrt(math.prod(geodesy.radii_of_curvature(math.radians(lat0))))
    if lat0 != 0.0:
        assert horiz == pytest.approx(dist ** 2 * math.tan(math.radians(lat0)) / (math.sqrt(3) * r), rel=0.02)
    # h = h0 - d follows the ellipsoid: its distance from the tangent plane is the curvature drop
    assert vert == pytest.approx(dist ** 2 / (2 * r), rel=0.02)


def test_flat_earth_error_grows_quadratically():
    o = GeoOrigin()
    h100, _, _ = flat_earth_errors(o, 100.0)
    h1000, _, _ = flat_earth_errors(o, 1000.0)
    assert h1000 / h100 == pytest.approx(100.0, rel=0.01)


@pytest.mark.parametrize("kwargs, key", [
    (dict(lat_deg=90.0), "lat_deg"), (dict(lat_deg=-90.0), "lat_deg"), (dict(lat_deg=91.0), "lat_deg"),
    (dict(lat_deg=float("nan")), "lat_deg"), (dict(lon_deg=180.5), "lon_deg"),
    (dict(lon_deg=float("inf")), "lon_deg"), (dict(alt_m="0"), "alt_m"), (dict(lat_deg=True), "lat_deg"),
])
def test_geo_origin_validation(kwargs, key):
    with pytest.raises(ParameterError, match=key) as err:
        GeoOrigin(**kwargs)
    assert err.value.key == key
    assert isinstance(err.value, ValueError)


def test_geo_origin_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        GeoOrigin().lat_deg = 0.0


@pytest.mark.parametrize("lla, match", [
    ([90.5, 0.0, 0.0], "latitude outside"), ([-91.0, 0.0, 0.0], "latitude outside"),
    ([0.0, 180.5, 0.0], "longitude outside"), ([np.nan, 0.0, 0.0], "non-finite"),
    ([0.0, 0.0, np.inf], "non-finite"), ([0.0, 0.0], "shape"), (1.0, "shape"),
])
def test_geodetic_bad_input(lla, match):
    with pytest.raises(ConversionError, match=match):
        geodesy.geodetic_to_ned(lla, GeoOrigin())


def test_ned_bad_input():
    with pytest.raises(ConversionError, match="leaves latitude"):
        geodesy.ned_to_geodetic([6.0e6, 0.0, 0.0], GeoOrigin(41.0, 0.0, 0.0))
    with pytest.raises(ConversionError, match="non-finite"):
        geodesy.ned_to_geodetic([0.0, np.nan, 0.0])
    with pytest.raises(ConversionError, match="shape"):
        geodesy.ned_to_geodetic(np.zeros((2, 4)))


def test_geodesy_does_not_mutate_inputs():
    ned = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    ned0 = ned.copy()
    lla = geodesy.ned_to_geodetic(ned)
    lla0 = lla.copy()
    geodesy.geodetic_to_ned(lla)
    np.testing.assert_array_equal(ned, ned0)
    np.testing.assert_array_equal(lla, lla0)


# --- pressure ----------------------------------------------------------------------------------

def test_pressure_known_answers_default_fresh_water():
    p = PressureParams()
    assert (p.rho, p.g, p.p_atm) == (1000.0, 9.81, 101325.0)
    assert pressure.pressure_from_depth(0.0) == pytest.approx(101325.0)
    assert pressure.pressure_from_depth(10.0) == pytest.approx(101325.0 + 98100.0)
    assert pressure.depth_from_pressure(101325.0 + 9810.0 * 5.0) == pytest.approx(5.0)
    assert pressure.depth_from_pressure(101325.0 - 981.0) == pytest.approx(-0.1)   # above the surface


def test_pressure_sea_water_params():
    sea = PressureParams(rho=1025.0, g=9.80665, p_atm=101325.0)
    assert pressure.pressure_from_depth(100.0, sea) == pytest.approx(101325.0 + 1025.0 * 9.80665 * 100.0)
    # a decoder with the wrong density mis-reads 100 m of sea water as 102.5 m
    assert pressure.depth_from_pressure(pressure.pressure_from_depth(100.0, sea),
                                        PressureParams(rho=1000.0, g=9.80665)) == pytest.approx(102.5)


def test_pressure_roundtrip_vectorised_and_variance():
    rng = np.random.default_rng(11)
    d = rng.uniform(-1.0, 100.0, 500)
    d0 = d.copy()
    np.testing.assert_allclose(pressure.depth_from_pressure(pressure.pressure_from_depth(d)), d, atol=1e-9)
    np.testing.assert_array_equal(d, d0)
    v = pressure.pressure_variance_from_depth_variance(0.01)
    assert v == pytest.approx(0.01 * 9810.0 ** 2)
    assert pressure.depth_variance_from_pressure_variance(v) == pytest.approx(0.01)


@pytest.mark.parametrize("kwargs, key", [
    (dict(rho=-1.0), "rho"), (dict(rho=float("nan")), "rho"), (dict(g=0.0), "g"),
    (dict(p_atm=-5.0), "p_atm"), (dict(p_atm=float("inf")), "p_atm"), (dict(rho="1000"), "rho"),
])
def test_pressure_params_validation(kwargs, key):
    with pytest.raises(ParameterError, match=key) as err:
        PressureParams(**kwargs)
    assert err.value.key == key
    with pytest.raises(dataclasses.FrozenInstanceError):
        PressureParams().rho = 1.0


@pytest.mark.parametrize("f, arg, match", [
    (pressure.pressure_from_depth, np.nan, "non-finite"), (pressure.pressure_from_depth, np.inf, "non-finite"),
    (pressure.depth_from_pressure, np.nan, "non-finite"), (pressure.depth_from_pressure, 0.0, "must be > 0"),
    (pressure.depth_from_pressure, [1e5, -1.0], "must be > 0"),
    (pressure.pressure_variance_from_depth_variance, -1.0, ">= 0"),
])
def test_pressure_bad_input(f, arg, match):
    with pytest.raises(ConversionError, match=match):
        f(arg)
