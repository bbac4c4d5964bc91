"""The estimator's float fast paths against its previous cycle (``observer_main_reference``:
the methods and smo functions the fast paths replaced, restored verbatim), BIT for bit.

A seeded closed-loop run of a +-20 % plant (heading and depth steps, so the adaptation is
excited), fed to both estimators event by event: commands, IMU (with a gap, a NaN attitude,
an over-range rate and a repeated stamp), depth (with out-of-range values), DVL (with a NaN
sample), GPS (accepted fixes, and jumped fixes that are rejected and then reset the position),
with the steering adaptation on and off and with the gyro used. After every event every field
of both states (arrays as bytes, floats by their hex, counters) and every output are equal.
"""
from __future__ import annotations

import math
from dataclasses import replace as dc_replace

import numpy as np
import pytest

from lauv_control.core import closedloop as CL
from lauv_dynamics.core.params import VehicleParams
from lauv_msgs_py.core.gnc import STEER_PSI, X_PSI
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

from bitsame import same as _same
from estimator_flat import flat, nested
from observer_main_reference import MainEstimator

pytestmark = pytest.mark.unit


@pytest.fixture(scope="module")
def truth():
    p = VehicleParams.default()
    plant = p.replace(N_r=p.N_r * 0.8, N_uudr=p.N_uudr * 1.2, Y_v=p.Y_v * 1.2)
    return CL.run(8.0, plant, p, "smc", heading=((0.0, 0.0), (1.0, math.radians(60.0)), (4.5, math.radians(-30.0))),
                  depth=((0.0, 5.0), (3.0, 3.0)), state=CL.initial_state(p, depth_m=5.0))


def _configs():
    base = ObserverParams()
    assert base.steering.adapt          # the default is the adaptive observer
    off = dc_replace(base, steering=dc_replace(base.steering, adapt=False))
    return {"adapt": base, "no_adapt": off, "adapt_gyro": dc_replace(base, use_gyro=True, surge_gain=0.5),
            "no_adapt_gyro": dc_replace(off, use_gyro=True)}


@pytest.mark.parametrize("name", list(_configs()))
def test_fast_cycle_is_bit_identical_to_the_previous_cycle(truth, name):
    p = VehicleParams.default()
    cfg = _configs()[name]
    fast, ref = Estimator(p, cfg), MainEstimator(p, cfg)
    rng = np.random.default_rng(15)
    sf = fast.initial(eta=truth.x[0, :6], u=1.0)
    sr = flat(ref.initial(eta=truth.x[0, :6], u=1.0))     # the reference works on the flat names
    counts = {"adapt_updates": 0}
    for k in range(1, len(truth.t)):
        t, x = float(truth.t[k]), truth.x[k]
        eul = x[3:6] + rng.normal(0.0, [0.002, 0.002, 0.009])
        rates = x[9:12] + rng.normal(0.0, 0.002, 3)
        z = x[2] + rng.normal(0.0, 0.02)
        v = x[6:9] + rng.normal(0.0, 0.01, 3)
        fix = x[:2] + rng.normal(0.0, 1.0, 2)
        events = [("command", (t - 0.02, *truth.cmd[k - 1].tolist()))]
        if k % 10 == 3:
            events.append(("gps", (t - 0.005, fix + (80.0 if 250 <= k < 300 else 0.0))))
        if k % 10 == 0:
            events.append(("dvl", (t - 0.002, v if k != 150 else np.array([np.nan, 0.0, 0.0]))))
        events.append(("depth", (t, z if k % 97 else (600.0 if k % 2 else -7.0))))
        if k == 120:
            events.append(("imu", (t, np.array([np.nan, 0.0, 0.0]), rates)))
        elif k == 121:
            events.append(("imu", (t, eul, np.array([0.0, 0.0, 50.0]))))
        elif not 200 <= k < 230:        # an IMU gap: coasting on the model
            events.append(("imu", (t, eul, rates)))
            if k == 310:
                events.append(("imu", (t, eul, rates)))      # the same stamp again
        for ev, args in events:
            sf = getattr(fast, ev)(sf, *args)
            sr = getattr(ref, ev)(sr, *args)
            _same(sf, nested(sr), f"{name} k={k} {ev}")
        _same(fast.output(sf), ref.output(sr), f"{name} k={k} output")
        if sf.steering.adapt is not None and np.any(sf.steering.adapt != 0.0):
            counts["adapt_updates"] += 1
    # the run exercised what it claims: rejections of every kind, GPS resets, the adaptation
    d = sf.health.dropped
    assert d["imu"] == (2 if cfg.use_gyro else 1) and d["imu_stamp"] == 1 and d["depth"] == 4 and d["dvl"] == 1
    assert sf.nav.fixes_rejected >= 2 and sf.nav.position_resets >= 1 and sf.nav.fixes_accepted > 20
    assert sf.health.coast_events == 1
    if cfg.steering.adapt:
        assert counts["adapt_updates"] > 100 and np.max(np.abs(sf.steering.adapt)) > 1e-3
    else:
        assert sf.steering.adapt is None
    assert abs(float(sf.steering.x[STEER_PSI]) - float(truth.x[-1, X_PSI])) < 0.05


def test_rk4_steps_on_floats_equal_the_array_rk4_of_the_models():
    """``smo.steering_rk4_floats`` / ``diving_rk4_floats`` against ``rk4_step`` of ``steering_f`` /
    ``diving_f`` on arrays (the adaptive model included), byte for byte, on seeded states with and
    without the disturbance states, signed zeros and exact zeros of the inputs included."""
    from lauv_dynamics.core.integrator import rk4_step
    from lauv_observer.core import smo

    p = VehicleParams.default()
    rng = np.random.default_rng(7)
    for k in range(400):
        u = float(rng.choice([0.0, 0.6, 1.2, 1.93, -0.2]))
        rud, ele = (float(x) for x in rng.uniform(-0.4, 0.4, 2))
        phi, theta = (float(x) for x in rng.normal(0.0, [0.1, 0.4]))
        xs = rng.normal(0.0, [0.2, 0.1, 2.0, 0.01])
        xd = rng.normal(0.0, [0.2, 0.1, 0.3, 10.0, 0.01])
        if k % 7 == 0:
            xs[0], xs[1], xd[4] = -0.0, 0.0, -0.0
        th = rng.uniform(-0.2, 0.2, 2) if k % 3 else np.zeros(2)
        sphi, cphi, cth = math.sin(phi), math.cos(phi), max(math.cos(theta), 0.1)
        for n in (3, 4):
            x = xs[:n]
            ref = rk4_step(smo.steering_f, x, 0.02, rud, u, float(xd[1]), phi, theta, p)
            new = smo.steering_rk4_floats(x.tolist(), 0.02, rud, u, float(xd[1]), sphi, cphi, cth, p)
            _same(np.array(new), ref, f"steering n={n} k={k}")
            ref = rk4_step(smo.steering_f, x, 0.02, rud, u, float(xd[1]), phi, theta, p, th)
            new = smo.steering_rk4_floats(x.tolist(), 0.02, rud, u, float(xd[1]), sphi, cphi, cth, p, th)
            _same(np.array(new), ref, f"adaptive steering n={n} k={k}")
        for n in (4, 5):
            x = xd[:n]
            ref = rk4_step(smo.diving_f, x, 0.02, ele, u, float(xs[0]), float(xs[1]), phi, p)
            new = smo.diving_rk4_floats(x.tolist(), 0.02, ele, u, float(xs[0]), float(xs[1]), sphi, cphi, p)
            _same(np.array(new), ref, f"diving n={n} k={k}")
        reg = smo.steering_regressor(xs, rud, u, p)
        _same(smo.steering_regressor_array(float(xs[1]), rud, u, p, 4), reg, f"regressor k={k}")
