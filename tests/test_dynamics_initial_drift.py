"""A vehicle started in a current starts drifting with the water (no kick at t = 0)."""
import math

import numpy as np
import pytest

from lauv_dynamics.core.model import Environment
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.plant import PlantState, drifting_velocity, step
from lauv_msgs_py.core.gnc import euler_to_rotation

pytestmark = pytest.mark.unit


def test_known_answer_heading_east_in_a_north_current():
    eta = np.array([0.0, 0.0, 2.0, 0.0, 0.0, math.pi / 2])
    nu = drifting_velocity(eta, 0.0, [0.5, 0.0, 0.0])
    # facing east, starboard (body +y) points south: a northward current is body v = -0.5
    np.testing.assert_allclose(nu, [0.0, -0.5, 0.0, 0.0, 0.0, 0.0], atol=1e-12)
    nu = drifting_velocity(eta, 1.2, [0.0, 0.5, 0.0])
    np.testing.assert_allclose(nu[:3], [1.7, 0.0, 0.0], atol=1e-12)


def test_ground_velocity_equals_current_from_the_start():
    p = VehicleParams.default()
    vc = np.array([0.3, -0.4, 0.0])
    eta = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.7])
    x = np.concatenate([eta, drifting_velocity(eta, 0.0, vc)])
    s = PlantState(x=x, actuators=np.zeros(3))
    env = Environment(current_ned=vc)
    worst = 0.0
    for _ in range(200):   # 2 s at 100 Hz, thrust and fins off
        s = step(s, np.zeros(3), 0.01, p, env)
        ground = euler_to_rotation(*s.x[3:6]) @ s.x[6:9]
        worst = max(worst, float(np.linalg.norm(ground[:2] - vc[:2])))
    assert worst < 5e-3, worst   # only the 1 N reserve buoyancy moves it relative to the water
