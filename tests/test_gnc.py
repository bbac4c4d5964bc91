"""core.gnc primitives (wrap and R_b^n are checked against scipy in test_frames.py): skew is the
cross product, sat/clip/clamp known answers on floats and arrays, and the state layout agrees
with the reduced models and the 6-DOF model."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_dynamics.core import reduced
from lauv_msgs_py.core import gnc

pytestmark = pytest.mark.unit


def test_skew_is_the_cross_product_and_antisymmetric():
    rng = np.random.default_rng(3)
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        S = gnc.skew(a)
        np.testing.assert_allclose(S @ b, np.cross(a, b), atol=1e-14)
        np.testing.assert_array_equal(S, -S.T)


@pytest.mark.parametrize("x,expected", [(0.3, 0.3), (-0.3, -0.3), (1.0, 1.0), (2.5, 1.0), (-7.0, -1.0)])
def test_sat_float_known(x, expected):
    out = gnc.sat(x)
    assert out == expected and isinstance(out, float)


def test_sat_array_equals_np_clip():
    x = np.array([-3.0, -1.0, -0.2, 0.0, 0.7, 1.0, 4.0])
    np.testing.assert_array_equal(gnc.sat(x), np.clip(x, -1.0, 1.0))
    assert gnc.sat(np.float64(2.0)) == 1.0


def test_clip_and_clamp_known():
    assert gnc.clip(0.5, 0.2) == 0.2 and gnc.clip(-0.5, 0.2) == -0.2 and gnc.clip(0.1, 0.2) == 0.1
    assert gnc.clamp(5.0, 0.0, 3.0) == 3.0 and gnc.clamp(-1.0, 0.0, 3.0) == 0.0 and gnc.clamp(1.5, 0.0, 3.0) == 1.5
    x = 0.123456789
    assert gnc.clip(x, 1.0) is x and gnc.clamp(x, 0.0, 1.0) is x   # inside: the value itself, no arithmetic


def test_state_layout():
    assert (gnc.X_N, gnc.X_D, gnc.X_PSI, gnc.X_U, gnc.X_R) == (0, 2, 5, 6, 11)
    x = np.arange(12.0)
    assert list(x[gnc.ETA]) == list(range(6)) and list(x[gnc.NU]) == list(range(6, 12))
    assert list(x[gnc.ETA][gnc.ATT]) == [x[gnc.X_PHI], x[gnc.X_THETA], x[gnc.X_PSI]]
    assert list(x[gnc.NU][gnc.LIN]) == [x[gnc.X_U], x[gnc.X_V], x[gnc.X_W]]
    assert list(x[gnc.NU][gnc.ATT]) == [x[gnc.X_P], x[gnc.X_Q], x[gnc.X_R]]
    names = {"v": gnc.STEER_V, "r": gnc.STEER_R, "psi": gnc.STEER_PSI}
    assert [names[n] for n in reduced.STEERING_STATES] == [0, 1, 2]
    names = {"w": gnc.DIVE_W, "q": gnc.DIVE_Q, "theta": gnc.DIVE_THETA, "z": gnc.DIVE_Z}
    assert [names[n] for n in reduced.DIVING_STATES] == [0, 1, 2, 3]


def test_rotation_heading_east_maps_surge_to_east():
    R = gnc.euler_to_rotation(0.0, 0.0, math.pi / 2)
    np.testing.assert_allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
