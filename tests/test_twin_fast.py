"""The twin's float paths (wire round trips in ``frames.*_round_trip_floats``, the plant period in
``SimulatorCore.step_period``) against the reference path (``Twin(..., reference=True)``: the
array functions of ``frames`` and ``plant.step`` per substep), BIT for bit: every series (as bytes,
signed zeros included), every controller-internals row, setpoint and count, and the whole report.
Also the simulator core alone with a varying current and a random disturbance (draws included),
and its error on a non-finite substep."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_bringup.core.scenario import load_scenario
from lauv_bringup.core.twin import Twin, flat
from lauv_bringup.twinrun import run_data, twin_params
from lauv_dynamics.core.plant import NonFiniteStateError
from lauv_dynamics.core.simulator import SimulatorCore
from lauv_dynamics.core.params import VehicleParams

from bitsame import same as _same
from lauv_msgs_py.core import lockstep as L

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("name, seconds", [("heading_all", 8.0), ("ci_dead_reckoning", 6.0)])
def test_twin_fast_path_is_bit_identical_to_the_reference(name, seconds):
    from lauv_bringup.report import compute_report

    sc = load_scenario(name).with_changes(duration_s=seconds)
    params = twin_params(sc)
    ref = Twin(params, sc, reference=True).run()
    fast = Twin(params, sc).run()
    assert ref.truth.shape == (int(round(seconds * 50)) + 1, 12)
    for key in vars(ref):
        _same(getattr(ref, key), getattr(fast, key), key)
    rep_ref = compute_report(run_data(ref, sc, params))
    rep_fast = compute_report(run_data(fast, sc, params))
    rep_ref.pop("software_version", None), rep_fast.pop("software_version", None)
    _same(rep_ref, rep_fast, "report")
    # the runs did something: the heading moved and the estimate followed it
    assert np.ptp(fast.truth[:, 5]) > 0.3 and np.abs(fast.nav[:, 5] - fast.truth[:, 5]).max() < 0.2


def _sim_values(**changes):
    sc = load_scenario("heading_all")
    v = flat(twin_params(sc)[L.SIMULATOR])
    v.update(changes)
    return v


def test_simulator_period_float_path_equals_plant_step():
    v = _sim_values(current_tau_s=5.0, current_speed_sigma_mps=0.1, current_direction_sigma_deg=10.0,
                    disturbance_kind="random", disturbance_amplitude=[2.0, 1.0, 1.0, 0.2, 0.5, 0.3],
                    disturbance_tau_s=3.0, seed=5)
    p = VehicleParams.default()
    a, b = SimulatorCore(v, p), SimulatorCore(v, p)
    rng = np.random.default_rng(3)
    for k in range(300):
        cmd = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.0, 1500.0)])
        sa, sb = a.step_period_reference(k, cmd), b.step_period(k, cmd)
        assert sa.x.tobytes() == sb.x.tobytes() and sa.actuators.tobytes() == sb.actuators.tobytes(), k
        assert not sb.x.flags.writeable and not sb.actuators.flags.writeable
    assert a.tau_d.tobytes() == b.tau_d.tobytes() and a.current_state == b.current_state
    assert a.rng.standard_normal() == b.rng.standard_normal()      # the same number of draws
    assert np.abs(b.tau_d).max() > 0.0 and a.state.x[6] > 0.1


def test_simulator_period_non_finite_keeps_the_state():
    p = VehicleParams.default()
    for step_name in ("step_period", "step_period_reference"):
        sim = SimulatorCore(_sim_values(), p)
        before = sim.state
        with pytest.raises(NonFiniteStateError):
            getattr(sim, step_name)(0, np.array([math.nan, 0.0, 1000.0]))
        assert sim.state is before


def test_specific_force_floats_equal_the_array_expression():
    from lauv_dynamics.core.sensors import specific_force

    rng = np.random.default_rng(17)
    for _ in range(2000):
        x = rng.normal(size=12) * rng.choice([0.0, 1e-3, 1.0, 30.0], size=12)
        nd = rng.normal(size=3)
        phi, theta = x[3], x[4]
        g_body = 9.81 * np.array([-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi)])
        ref = (nd + np.cross(x[9:12], x[6:9])) - g_body
        assert specific_force(x, nd).tobytes() == ref.tobytes()


def test_pressure_scalar_path_equals_the_array_path():
    from lauv_msgs_py.core import pressure
    from lauv_msgs_py.core.errors import ConversionError

    sea = pressure.PressureParams(rho=1025.0, p_atm=101000.0)
    rng = np.random.default_rng(19)
    for d in [0.0, -0.0, -0.05, *rng.uniform(-1.0, 300.0, size=500)]:
        for prm in (pressure.DEFAULT_PRESSURE, sea):
            p_arr = pressure.pressure_from_depth(np.array([d]), prm)[0]
            p = pressure.pressure_from_depth(d, prm)
            assert type(p) is float and p.hex() == float(p_arr).hex()
            assert pressure.pressure_from_depth(np.float64(d), prm).hex() == p.hex()
            z = pressure.depth_from_pressure(p, prm)
            assert type(z) is float and z.hex() == float(pressure.depth_from_pressure(np.array([p]), prm)[0]).hex()
    for bad in (math.nan, math.inf):
        with pytest.raises(ConversionError, match="non-finite"):
            pressure.pressure_from_depth(bad)
        with pytest.raises(ConversionError, match="non-finite"):
            pressure.depth_from_pressure(bad)
    with pytest.raises(ConversionError, match="must be > 0"):
        pressure.depth_from_pressure(0.0)


def test_plant_step_held_equals_step_per_substep_and_closed_loop_unchanged(monkeypatch):
    from lauv_control.core import closedloop as CL
    from lauv_dynamics.core import plant
    from lauv_dynamics.core.model import Environment

    p = VehicleParams.default()
    rng = np.random.default_rng(23)
    s_ref = s = CL.initial_state(p, depth_m=3.0)
    for k in range(200):
        cmd = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.0, 1500.0)])
        envs = [None if rng.random() < 0.3 else Environment(current_ned=rng.normal(0.0, 0.3, 3),
                                                            tau_disturbance=rng.normal(0.0, 1.0, 6))
                for _ in range(3)]
        for e in envs:
            s_ref = plant.step(s_ref, cmd, 0.005, p, e)
        s = plant.step_held(s, cmd, 0.005, p, envs)
        assert s.x.tobytes() == s_ref.x.tobytes() and s.actuators.tobytes() == s_ref.actuators.tobytes(), k

    def env(t):
        return Environment(current_ned=[0.2 * math.sin(0.1 * t), 0.3, 0.0],
                           tau_disturbance=[0.0, 0.0, 0.0, 0.0, 0.0, 0.5 * math.sin(0.2 * t)])

    kw = dict(heading=((0.0, 0.0), (1.0, math.radians(60.0))), depth=((0.0, 4.0),),
              state=CL.initial_state(p, depth_m=3.0))
    fast = CL.run(6.0, p, p, "smc", env=env, **kw)

    def held_reference(state, command, dt, p_, envs, terms=plant.ALL_TERMS):
        for e in envs:
            state = plant.step(state, command, dt, p_, e, terms)
        return state

    monkeypatch.setattr(plant, "step_held", held_reference)
    ref = CL.run(6.0, p, p, "smc", env=env, **kw)
    assert fast.x.tobytes() == ref.x.tobytes() and fast.cmd.tobytes() == ref.cmd.tobytes()
    assert np.ptp(fast.x[:, 5]) > 0.5


def _ref_imu_measure(x, nu_dot_lin, bias, t, params, rng, g=9.81):
    """The array code imu_measure replaced (reference)."""
    from lauv_dynamics.core import sensors as S
    from lauv_msgs_py.core.gnc import wrap_angle

    k = params.noise_scale
    x = np.asarray(x, dtype=float)
    sig_e = k * np.array([params.attitude_sigma_rad, params.attitude_sigma_rad, params.yaw_sigma_rad])
    euler = x[3:6] + sig_e * S._n(rng, 3)
    euler[2] = wrap_angle(euler[2] + params.yaw_bias_rad)
    sg = k * params.gyro_sigma_rad_s
    omega = x[9:12] + np.asarray(bias, dtype=float) + params.gyro_bias_offset_rad_s + sg * S._n(rng, 3)
    sa = k * params.accel_sigma_mps2
    phi, theta = x[3], x[4]
    f = (np.asarray(nu_dot_lin, dtype=float) + np.cross(x[9:12], x[6:9])) - g * np.array(
        [-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi)])
    accel = f + sa * S._n(rng, 3)
    bias_var = (k * params.gyro_bias_sigma0_rad_s) ** 2 + (k * params.gyro_bias_walk_rad_s_sqrt_s) ** 2 * max(t, 0.0)
    return (euler, omega, accel, np.diag(sig_e ** 2), np.eye(3) * (sg * sg + bias_var), np.eye(3) * sa * sa)


def _ref_dvl_measure(x, params, rng):
    from lauv_dynamics.core import sensors as S

    s = params.noise_scale * params.dvl_sigma_mps
    v = (1.0 + params.dvl_scale_factor) * np.asarray(x, dtype=float)[6:9] + s * S._n(rng, 3)
    return v, np.eye(3) * s * s, S.dvl_valid(x, params)


@pytest.mark.parametrize("kw", [{}, {"noise_scale": 0.0}, {"yaw_bias_rad": 0.05, "gyro_bias_offset_rad_s": 0.01,
                                                          "dvl_scale_factor": 0.02, "noise_scale": 2.0}])
def test_imu_and_dvl_floats_equal_the_array_code(kw):
    from lauv_dynamics.core import sensors as S

    sp = S.SensorParams(**kw)
    pos = np.random.default_rng(29)
    for seed in range(300):
        x = pos.normal(size=12) * pos.choice([0.0, 0.1, 1.0, 3.0], size=12)
        x[5] = pos.uniform(-math.pi, math.pi)
        nd, b, t = pos.normal(size=3), pos.normal(0.0, 0.01, 3), float(pos.uniform(0.0, 100.0))
        for rng_a, rng_b in ((np.random.default_rng(seed), np.random.default_rng(seed)), (None, None)):
            got, ref = S.imu_measure(x, nd, b, t, sp, rng_a), _ref_imu_measure(x, nd, b, t, sp, rng_b)
            for a_, r_ in zip(got, ref):
                assert a_.dtype == r_.dtype and a_.shape == r_.shape and a_.tobytes() == r_.tobytes(), seed
            got, ref = S.dvl_measure(x, sp, rng_a), _ref_dvl_measure(x, sp, rng_b)
            assert got[0].tobytes() == ref[0].tobytes() and got[1].tobytes() == ref[1].tobytes()
            assert got[2] == ref[2]
            if rng_a is not None:
                assert rng_a.standard_normal() == rng_b.standard_normal()    # the same draws


def test_gyro_bias_step_floats_equal_the_array_code():
    from lauv_dynamics.core import sensors as S

    sp = S.SensorParams(noise_scale=3.0)
    pos = np.random.default_rng(31)
    for seed in range(500):
        b, dt = pos.normal(0.0, 0.01, 3), float(pos.choice([0.0, 0.02, pos.uniform(0.0, 5.0)]))
        ra, rb = np.random.default_rng(seed), np.random.default_rng(seed)
        s = sp.noise_scale * sp.gyro_bias_walk_rad_s_sqrt_s * math.sqrt(dt)
        ref = b + s * rb.standard_normal((3,))
        assert S.gyro_bias_step(b, dt, sp, ra).tobytes() == ref.tobytes()
        assert ra.standard_normal() == rb.standard_normal()
