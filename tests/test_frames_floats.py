"""core.frames float round trips (the twin's fast path) against the array functions, BIT for bit:
the same IEEE operations, so every output equals to the last bit, signed zeros included
(compared as bytes). Seeded random attitudes over the whole range (every branch of Shepperd's
method), exact zeros of both signs, and the signed-permutation identities on every sign pattern."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from lauv_msgs_py.core import frames, gnc
from lauv_msgs_py.core.errors import ConversionError

pytestmark = pytest.mark.unit


def _bits(a) -> bytes:
    return np.asarray(a, dtype=float).tobytes()


def _angles(n: int = 4000):
    rng = np.random.default_rng(20261217)
    special = [0.0, -0.0, math.pi, -math.pi, math.pi / 2, -math.pi / 2, 1e-300, -1e-300, 3.0, -3.0]
    out = [tuple(e) for e in itertools.product(special, repeat=3)]
    out += [tuple(e) for e in rng.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi], size=(n, 3))]
    # small angles (the plant at rest, the estimate near level)
    out += [tuple(e) for e in rng.normal(0.0, 1e-3, size=(n // 4, 3))]
    return out


def test_rotation_entries_is_euler_to_rotation():
    for e in _angles(500):
        assert _bits(gnc.euler_to_rotation(*e)) == _bits(gnc.rotation_entries(*e)), e


def test_quaternion_and_euler_round_trip_bit_identical():
    branches = set()
    for e in _angles():
        q_ref = frames.ned_euler_to_enu_quat(np.array(e))
        q = frames.ned_euler_to_enu_quat_floats(*e)
        assert _bits(q) == _bits(q_ref), e
        branches.add(int(np.argmax(np.abs(q_ref))))
        ref = frames.enu_quat_to_ned_euler(q_ref)
        assert _bits(frames.enu_quat_to_ned_euler_floats(*q)) == _bits(ref), e
        assert _bits(frames.euler_round_trip_floats(*e)) == _bits(ref), e
    assert branches == {0, 1, 2, 3}       # every branch of Shepperd's method was taken


def test_signed_permutations_add_plus_zero():
    """v @ T.T with T a signed permutation is s_i v_pi(i) + 0.0 (numpy's accumulator starts at +0)."""
    vals = [0.0, -0.0, 1.5, -2.0, 1e-310, -7.0e300]
    for v in itertools.product(vals, repeat=3):
        v = np.array(v)
        assert _bits(frames.flu_to_frd(frames.frd_to_flu(v))) == _bits(frames.body_round_trip_floats(v.tolist()))
        assert _bits(frames.enu_to_ned(frames.ned_to_enu(v))) == _bits(v + 0.0)
        assert _bits(frames.ned_to_enu(v)) == _bits([v[1] + 0.0, v[0] + 0.0, -v[2] + 0.0])
        assert _bits(frames.frd_to_flu(v)) == _bits([v[0] + 0.0, -v[1] + 0.0, -v[2] + 0.0])


def test_eta_nu_round_trip_bit_identical():
    rng = np.random.default_rng(7)
    zeros = [0.0, -0.0]
    for k, e in enumerate(_angles(1000)):
        lin = rng.normal(0.0, 3.0, size=9)
        lin[rng.random(9) < 0.3] = zeros[k % 2]          # exact zeros of both signs
        x = [*lin[:3], *e, *lin[3:]]
        eta, nu = frames.enu_to_eta_nu(*frames.eta_nu_to_enu(x[:6], x[6:]))
        assert _bits(frames.eta_nu_round_trip_floats(x)) == _bits(np.concatenate([eta, nu])), x


def test_pose_covariance_round_trip_bit_identical():
    rng = np.random.default_rng(11)
    for k in range(300):
        c = rng.normal(size=(6, 6))
        c[rng.random((6, 6)) < 0.5] = 0.0
        c[rng.random((6, 6)) < 0.2] = -0.0
        ref = frames.pose_covariance_enu_to_ned(frames.pose_covariance_ned_to_enu(c))
        assert _bits(frames.pose_covariance_round_trip(c)) == _bits(ref)


def test_float_paths_reject_non_finite_input():
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ConversionError):
            frames.euler_round_trip_floats(0.0, bad, 0.0)
        with pytest.raises(ConversionError):
            frames.body_round_trip_floats([0.0, 0.0, bad])
        with pytest.raises(ConversionError):
            frames.eta_nu_round_trip_floats([0.0] * 11 + [bad])
        c = np.eye(6)
        c[2, 3] = bad
        with pytest.raises(ConversionError):
            frames.pose_covariance_round_trip(c)
    with pytest.raises(ConversionError):
        frames.pose_covariance_round_trip(np.eye(5))
