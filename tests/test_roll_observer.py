"""The observer's roll channel [phi, p, d] (lauv_observer.core.estimator): a roll held by a moment
the model does not have (a turn's sway/yaw coupling, the fins) is estimated as measured. Without
the disturbance state d, a Luenberger roll observer whose poles' product is below the
metacentric stiffness z_g W / (Ixx - K_pdot) settles at (1 - stiffness / product) times the true
roll, the wrong sign here (docs/metrics.md, the NEES section)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = [pytest.mark.unit]


def _track(phi_of_t, seconds=10.0, noise_deg=0.0, seed=0):
    est = Estimator(VehicleParams.default(), ObserverParams())
    s = est.initial(eta=np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0]), u=1.0)
    rng = np.random.default_rng(seed)
    out = []
    for k in range(int(seconds / 0.02)):
        t = 0.02 * (k + 1)
        phi = phi_of_t(t)
        s = est.imu(s, t, np.array([phi + math.radians(noise_deg) * rng.standard_normal(), 0.0, 0.0]))
        out.append((t, phi, est.output(s)[0][3]))
    return np.array(out)


def test_a_held_roll_is_estimated_as_measured():
    r = _track(lambda t: math.radians(2.0))
    assert abs(math.degrees(r[-1, 2]) - 2.0) < 1e-3            # steady state: the measured roll
    assert np.all(np.sign(r[50:, 2]) > 0)                       # never the opposite sign after 1 s


def test_roll_in_a_turn_like_profile_stays_within_a_fraction_of_a_degree():
    # roll builds up to 1.1 deg in 2 s, held, then back: the shape of a 90 deg heading step
    def phi(t):
        return math.radians(1.1) * min(1.0, t / 2.0) * (1.0 if t < 6.0 else max(0.0, 1.0 - (t - 6.0) / 2.0))

    r = _track(phi, noise_deg=0.1, seed=3)
    err = np.degrees(r[:, 2] - r[:, 1])
    assert np.sqrt(np.mean(err ** 2)) < 0.1                     # below the AHRS noise (0.1 deg)
    assert np.max(np.abs(err[25:])) < 0.4


def test_roll_poles_are_negative_and_distinct():
    from lauv_msgs_py.core.errors import ParameterError

    assert ObserverParams(roll_pole_2=-3.0).roll_poles == (-6.0, -3.0, -8.0)
    with pytest.raises(ParameterError, match="roll_pole_2"):
        ObserverParams(roll_pole_2=0.5)
    with pytest.raises(ParameterError, match="roll_pole_3"):
        ObserverParams(roll_pole_3=-6.0)
