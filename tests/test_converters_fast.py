"""The float path of the Odometry decode (frames.enu_to_eta_nu_floats, used by
converters.eta_nu_from_odometry_cdr) gives the same bits as the array path (frames.enu_to_eta_nu),
signed zeros included, and the same errors."""
from __future__ import annotations

import struct

import numpy as np
import pytest

from lauv_msgs_py import converters as conv
from lauv_msgs_py.core import frames
from lauv_msgs_py.core.errors import ConversionError

pytestmark = pytest.mark.unit


def _cases(n: int = 3000):
    rng = np.random.default_rng(20261217)
    specials = [0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e300, 1.0, -1.0]
    for i in range(n):
        p = rng.normal(0, 100, 3)
        q = rng.normal(0, 1, 4)
        lin = rng.normal(0, 2, 3)
        ang = rng.normal(0, 1, 3)
        if i % 3 == 0:          # signed zeros and extremes in every slot pattern
            for arr in (p, lin, ang):
                arr[rng.integers(0, 3)] = specials[rng.integers(0, len(specials))]
        if i % 7 == 0:          # a quaternion on an axis (the Euler branches at 0 and pi)
            q = np.zeros(4)
            q[rng.integers(0, 4)] = rng.choice([1.0, -1.0])
        yield p, q, lin, ang


def test_float_path_is_bit_identical_to_the_array_path():
    n = 0
    for p, q, lin, ang in _cases():
        ref = frames.enu_to_eta_nu(p, q, lin, ang)
        got = frames.enu_to_eta_nu_floats(p.tolist(), q.tolist(), lin.tolist(), ang.tolist())
        for a, b in zip(ref, got):
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), (p, q, lin, ang)
        n += 1
    assert n == 3000


def test_odometry_cdr_decode_equals_the_array_path():
    rng = np.random.default_rng(7)
    for _ in range(300):
        eta = np.concatenate([rng.normal(0, 50, 3), rng.uniform(-1.4, 1.4, 2), rng.uniform(-3.1, 3.1, 1)])
        nu = rng.normal(0, 1, 6)
        raw = conv.odometry_cdr_from_eta_nu(eta, nu, 1.25)
        e, v, pc, tc, stamp = conv.eta_nu_from_odometry_cdr(raw)
        off = len(raw) - 8 * 85
        vals = np.array(struct.unpack_from("<85d", raw, off))
        re, rv = frames.enu_to_eta_nu(vals[0:3], vals[[6, 3, 4, 5]], vals[43:46], vals[46:49])
        assert e.tobytes() == re.tobytes() and v.tobytes() == rv.tobytes()
        assert stamp == 1_250_000_000 and pc.shape == (6, 6) and tc.shape == (6, 6)


@pytest.mark.faults
@pytest.mark.parametrize("index, bad, field", [(0, float("nan"), "odometry position"),
                                               (4, float("inf"), "odometry orientation"),
                                               (44, float("-inf"), "odometry linear velocity"),
                                               (47, float("nan"), "odometry angular velocity")])
def test_bad_values_name_the_field(index, bad, field):
    raw = bytearray(conv.odometry_cdr_from_eta_nu(np.zeros(6), np.zeros(6), 0))
    off = len(raw) - 8 * 85
    struct.pack_into("<d", raw, off + 8 * index, bad)
    with pytest.raises(ConversionError, match=field):
        conv.eta_nu_from_odometry_cdr(bytes(raw))


@pytest.mark.faults
def test_zero_quaternion_is_refused():
    raw = bytearray(conv.odometry_cdr_from_eta_nu(np.zeros(6), np.zeros(6), 0))
    off = len(raw) - 8 * 85
    for i in (3, 4, 5, 6):
        struct.pack_into("<d", raw, off + 8 * i, 0.0)
    with pytest.raises(ConversionError, match="zero norm"):
        conv.eta_nu_from_odometry_cdr(bytes(raw))
