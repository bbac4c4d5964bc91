"""Ocean current (constant / Gauss-Markov) and additive disturbances tau_d(t): statistics,
seeding, and their effect on the plant."""
import math

import numpy as np
import pytest

from lauv_dynamics.core import current as cur
from lauv_dynamics.core import uncertainty as unc
from lauv_dynamics.core.model import Environment
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.plant import PlantState, simulate
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.unit
P = VehicleParams.default()


def test_current_direction_is_flowing_toward():
    np.testing.assert_allclose(cur.current_ned(0.5, math.pi / 2), [0.0, 0.5, 0.0], atol=1e-15)  # toward east
    np.testing.assert_allclose(cur.current_ned(0.5, 0.0), [0.5, 0.0, 0.0])
    c = cur.CurrentParams(speed_mps=0.5, direction_rad=1.0)
    s = cur.initial_current(c)
    assert cur.current_step(s, 0.01, c, np.random.default_rng(0)) == s        # constant


def test_gauss_markov_current_statistics_and_seed():
    c = cur.CurrentParams(speed_mps=0.5, direction_rad=1.0, tau_s=2.0, speed_sigma_mps=0.05,
                          direction_sigma_rad=0.1)
    rng = np.random.default_rng(1)
    s = cur.initial_current(c)
    sp, di = [], []
    for _ in range(20000):
        s = cur.current_step(s, 0.1, c, rng)
        sp.append(s.speed_mps)
        di.append(s.direction_rad)
    sp, di = np.array(sp), np.array(di)
    assert sp.mean() == pytest.approx(0.5, abs=0.01) and sp.std() == pytest.approx(0.05, rel=0.1)
    assert di.std() == pytest.approx(0.1, rel=0.1)
    lag = int(2.0 / 0.1)                                     # autocorrelation exp(-1) at tau
    x = sp - sp.mean()
    assert np.dot(x[:-lag], x[lag:]) / np.dot(x, x) == pytest.approx(math.exp(-1), abs=0.08)
    a = cur.current_step(cur.initial_current(c), 0.1, c, np.random.default_rng(9))
    b = cur.current_step(cur.initial_current(c), 0.1, c, np.random.default_rng(9))
    assert a == b
    with pytest.raises(ParameterError, match="speed_mps"):
        cur.CurrentParams(speed_mps=-1.0)


def test_disturbance_kinds():
    amp = (1.0, 0.0, 0.0, 0.0, 0.2, 0.3)
    c = unc.DisturbanceParams(kind="constant", amplitude=amp)
    np.testing.assert_array_equal(unc.disturbance_step(np.zeros(6), 3.0, 0.01, c), amp)
    s = unc.DisturbanceParams(kind="sinusoidal", amplitude=amp, period_s=20.0)
    np.testing.assert_allclose(unc.disturbance_step(np.zeros(6), 5.0, 0.01, s), amp, atol=1e-12)
    r = unc.DisturbanceParams(kind="random", amplitude=amp, tau_s=1.0)
    rng = np.random.default_rng(2)
    tau = unc.initial_disturbance(r, rng)
    hist = []
    for k in range(20000):
        tau = unc.disturbance_step(tau, k * 0.05, 0.05, r, rng)
        hist.append(tau)
    np.testing.assert_allclose(np.std(hist, axis=0), amp, rtol=0.1)
    with pytest.raises(ParameterError, match="kind"):
        unc.DisturbanceParams(kind="wind")
    with pytest.raises(ParameterError, match="amplitude"):
        unc.DisturbanceParams(kind="constant", amplitude=(1.0, 2.0))


def test_constant_surge_disturbance_acts_like_thrust():
    # 4.8 N along body x balances the drag at 1.0 m/s, as 900 rpm does
    env = Environment(tau_disturbance=[4.8, 0, 0, 0, 0, 0])
    x = np.zeros(12)
    x[2] = 5.0
    _, X, _ = simulate(PlantState(x=x), [0, 0, 0], 40.0, 0.01, P.replace(B=P.W), env, record_every=100)
    assert X[-1, 6] == pytest.approx(1.0, rel=1e-3)
