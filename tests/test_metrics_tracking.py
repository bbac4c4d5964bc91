"""The tracking and disturbance metrics, internals layout, scenario schema additions and sensor error terms, on
synthetic series with hand-computed answers (docs/metrics.md)."""
from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from lauv_control.core import internals as I
from lauv_control.core import metrics as M
from lauv_msgs_py.core.errors import LauvValueError

pytestmark = pytest.mark.unit

DT = 0.02


# ------------------------------------------------------------------ settling time
def _ramp_into_band(t_end: float, t_enter: float):
    """Step 0 -> 1 at t = 0; y = 0 (outside the 2 % band) until t_enter, then exactly 1."""
    t = np.arange(0.0, t_end + DT / 2, DT)
    r = np.ones_like(t)
    r[0] = 0.0
    y = np.where(t >= t_enter - 1e-12, 1.0, 0.0)
    return t, r, y


def test_settling_needs_to_stay_in_band_with_data_after():
    # entered the band 0.04 s before the data ends: NOT settled (was counted settled before)
    t, r, y = _ramp_into_band(20.0, 19.96)
    assert M.settling_time_s(t, r, y) == math.inf
    # entered 1.5 s before the end (< 2 s dwell): not settled; 3 s before: settled at 17 s - dt
    t, r, y = _ramp_into_band(20.0, 18.5)
    assert M.settling_time_s(t, r, y) == math.inf
    t, r, y = _ramp_into_band(20.0, 17.0)
    assert M.settling_time_s(t, r, y) == pytest.approx(17.0 - DT, abs=1e-9)   # step at t[1]
    assert M.settling_time_s(t, r, y, min_dwell_s=0.0) == pytest.approx(17.0 - DT, abs=1e-9)
    # still outside at the end: never settled
    t, r, y = _ramp_into_band(20.0, 25.0)
    assert M.settling_time_s(t, r, y) == math.inf


def test_settling_left_band_and_came_back():
    t = np.arange(0.0, 30.0, DT)
    r = np.where(t > 0, 1.0, 0.0)
    y = np.where(t >= 5.0, 1.0, 0.0)
    y[(t >= 10.0) & (t < 12.0)] = 0.9          # leaves the 2 % band for 2 s
    assert M.settling_time_s(t, r, y) == pytest.approx(12.0 - DT, abs=1e-9)


# ------------------------------------------------------------------ steady state after the first step
def test_steady_state_stats_skip_the_first_hold():
    t = np.arange(0.0, 40.0, DT)
    r = np.where(t < 10.0, 0.0, np.where(t < 25.0, 1.0, 2.0))
    y = r.copy()
    y[t < 10.0] -= 0.5          # start-up hold: 0.5 off
    y[(t >= 10.0) & (t < 25.0)] -= 0.1
    y[t >= 25.0] -= 0.3
    assert M.steady_state_error(t, r, y) == pytest.approx(0.5)
    assert M.steady_state_errors(t, r, y, from_first_step=True) == pytest.approx([0.1, 0.3])
    st = M.steady_state_stats(t, r, y)
    assert st["worst"] == pytest.approx(0.3) and st["mean"] == pytest.approx(0.2)
    assert M.steady_state_stats(t, np.zeros_like(t), y) is None


# ------------------------------------------------------------------ disturbance response
def test_disturbance_peak_and_recovery_closed_form():
    """e = e0 before t_on; after, e0 + A x e^(1-x), x = (t - t_on)/tau: peak A at tau,
    recovery where x e^(1-x) = tol/A on the far side of the peak."""
    from scipy.optimize import brentq

    A, tau, t_on, e0, tol = 2.0, 1.5, 10.0, 0.05, 0.1
    t = np.arange(0.0, 60.0, 1e-3)
    x = np.clip((t - t_on) / tau, 0.0, None)
    e = e0 + np.where(t >= t_on, A * x * np.exp(1.0 - x), 0.0)
    res = M.disturbance_response(t, e, t_on, tol)
    assert res["baseline"] == pytest.approx(e0)
    assert res["peak"] == pytest.approx(A, rel=1e-6)
    assert res["peak_time_s"] == pytest.approx(tau, abs=2e-3)
    x_rec = brentq(lambda z: z * math.exp(1.0 - z) - tol / A, 1.0, 50.0)
    assert res["recovery_time_s"] == pytest.approx(x_rec * tau, abs=2e-3)
    # never recovers within the record: inf; nothing after t_on: None
    res = M.disturbance_response(t, e, t_on, tol, min_dwell_s=100.0)
    assert res["recovery_time_s"] == math.inf
    assert M.disturbance_response(t, e, 1e3, tol) is None
    with pytest.raises(LauvValueError):
        M.disturbance_response(t, e, t_on, 0.0)


def test_disturbance_angle_wraps():
    t = np.arange(0.0, 20.0, DT)
    e = np.where(t >= 5.0, 2 * math.pi + 0.01, 0.0)   # a whole turn plus 0.01 rad
    res = M.disturbance_response(t, e, 5.0, 0.02, angle=True)
    assert res["peak"] == pytest.approx(0.01, abs=1e-9) and res["recovery_time_s"] == 0.0


# ------------------------------------------------------------------ NEES
def test_nees_exact_values_and_bounds():
    err = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [3.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    cov = np.array([np.eye(3), np.diag([1.0, 4.0, 1.0]), np.eye(3), np.zeros((3, 3))])
    eps = M.nees(err, cov)
    assert eps[:3] == pytest.approx([1.0, 1.0, 9.0]) and math.isnan(eps[3])
    res = M.nees_fraction(err, cov)
    # 3 dof two-sided 95 %: [0.2158, 9.3484]; all three valid samples inside
    assert res["lower"] == pytest.approx(0.215795, rel=1e-5)
    assert res["upper"] == pytest.approx(9.348404, rel=1e-6)
    assert res["fraction_in_bounds"] == 1.0 and res["n"] == 3 and res["n_excluded"] == 1
    assert M.nees_fraction(err[3:], cov[3:]) is None


def test_nees_consistent_and_overconfident_filters():
    from scipy.stats import chi2

    rng = np.random.default_rng(17)
    n = 40000
    P = np.array([[4.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 0.5]])
    e = rng.multivariate_normal(np.zeros(3), P, size=n)
    cov = np.broadcast_to(P, (n, 3, 3))
    res = M.nees_fraction(e, cov)
    assert res["fraction_in_bounds"] == pytest.approx(0.95, abs=0.005)
    assert res["mean_nees"] == pytest.approx(3.0, abs=0.05)
    # covariance 4x too small (over-confident): eps = 4 chi2_3
    res = M.nees_fraction(e, cov / 4.0)
    want = chi2.cdf(res["upper"] / 4.0, 3) - chi2.cdf(res["lower"] / 4.0, 3)
    assert res["fraction_in_bounds"] == pytest.approx(want, abs=0.006)
    assert res["fraction_in_bounds"] < 0.6


# ------------------------------------------------------------------ internals layout
def test_internals_layout_round_trip_and_laws():
    from lauv_control.core.controller import AttitudeController, AxisGains
    from lauv_dynamics.core.params import VehicleParams

    p = VehicleParams.default()
    x = np.zeros(12)
    x[5], x[6], x[11] = 0.1, 1.2, 0.01
    for law in ("smc", "mss", "dsc", "pid"):
        ctrl = AttitudeController("heading", AxisGains(), p, law)
        cmd = ctrl.update(x, 0.5, 0.02)
        vals = I.attitude_values(ctrl, 12.34, 0.5, x, cmd, I.HEADING_MODES["tracking"])
        data = I.pack("heading", vals)
        assert len(data) == len(I.FIELDS["heading"])
        back = I.unpack(I.label("heading"), data)
        assert back["stamp_s"] == 12.34 and back["setpoint"] == 0.5 and back["command"] == cmd
        assert back["x_d"] == ctrl.ref.value and back["x_d_rate"] == ctrl.ref.rate
        assert back["y"] == 0.1 and back["y_rate"] == 0.01
        assert back["law"] == ("smc", "mss", "dsc", "pid").index(law)
        if law == "smc":
            assert back["s"] == ctrl.law.s and math.isnan(back["s1"]) and back["d_hat"] == ctrl.law.d_hat
        elif law in ("mss", "dsc"):
            assert back["s1"] == ctrl.law.S1 and back["s2"] == ctrl.law.S2 and math.isnan(back["s"])
        else:
            assert math.isnan(back["s"]) and math.isnan(back["d_hat"])
    with pytest.raises(LauvValueError):
        I.unpack("a,b", [1.0])
    assert I.label("pitch").endswith("depth_setpoint,theta_i")


# ------------------------------------------------------------------ report from internals
def _run_data(with_internals=True, step_disturbance=True):
    """A heading run: setpoint 0 -> 1 rad at 5 s; x_d a ramp to 1 rad over 5-15 s; the true
    heading lags x_d by exactly 0.01 rad while x_d moves, and from t = 40 s a disturbance
    pushes it off by 0.05 exp(-(t-40)/2) rad."""
    from lauv_bringup.report import RunData, Series

    t = np.arange(0.0, 60.0 + 1e-9, DT)
    xd = np.clip((t - 5.0) / 10.0, 0.0, 1.0)
    moving = (t > 5.0) & (t < 15.0)
    psi = xd - np.where(moving, 0.01, 0.0) - np.where(t >= 40.0, 0.05 * np.exp(-(t - 40.0) / 2.0), 0.0)
    eta = np.zeros((t.size, 6))
    eta[:, 5] = psi
    d = RunData()
    d.truth_eta = Series(t, eta)
    d.truth_nu = Series(t, np.zeros((t.size, 6)))
    d.setpoints = {"heading": Series(np.array([0.0, 5.0]), np.array([0.0, 1.0])),
                   "depth": Series(np.zeros(0), np.zeros(0)), "pitch": Series(np.zeros(0), np.zeros(0)),
                   "speed": Series(np.zeros(0), np.zeros(0))}
    d.actuators = {}
    if with_internals:
        d.internals = {"heading": {"stamp_s": t, "x_d": xd, "mode": np.ones_like(t)}}
    if step_disturbance:
        d.simulator = {"disturbance_kind": "step", "disturbance_start_s": 40.0}
    return d, t, xd, psi


def test_report_tracking_and_disturbance_from_internals():
    from lauv_bringup import report as R

    d, t, xd, psi = _run_data()
    h = R.compute_report(d)["heading"]
    e = xd - psi
    assert h["tracking_rms_error_deg"] == pytest.approx(math.degrees(math.sqrt(np.mean(e ** 2))), rel=1e-9)
    assert h["tracking_max_abs_error_deg"] == pytest.approx(math.degrees(0.05), rel=1e-9)
    # disturbance: baseline 0 over 35-40 s; peak 0.05 rad at 40 s; back within 0.25 deg when
    # 0.05 exp(-x/2) <= 0.25 deg, x = 2 ln(0.05 / 0.25 deg), on the 0.02 s grid
    assert h["disturbance_peak_deg"] == pytest.approx(math.degrees(0.05), rel=1e-9)
    assert h["disturbance_peak_time_s"] == pytest.approx(0.0, abs=1e-9)
    x_rec = 2.0 * math.log(0.05 / math.radians(0.25))
    assert h["disturbance_recovery_time_s"] == pytest.approx(x_rec, abs=DT)
    # steady state after the first step: one hold (5-60 s), its last 5 s
    want = np.mean(np.abs(e[t >= 55.0 - 1e-9]))
    assert h["steady_state_error_after_first_step_worst_deg"] == pytest.approx(math.degrees(want), rel=1e-6)
    assert h["steady_state_error_after_first_step_mean_deg"] == pytest.approx(math.degrees(want), rel=1e-6)


def test_report_without_internals_or_disturbance_gives_nulls():
    from lauv_bringup import report as R

    d, *_ = _run_data(with_internals=False, step_disturbance=False)
    h = R.compute_report(d)["heading"]
    for k in ("tracking_rms_error_deg", "tracking_max_abs_error_deg", "disturbance_peak_deg",
              "disturbance_recovery_time_s"):
        assert h[k] is None, k
    assert h["rms_error_deg"] > 0


def test_report_depth_inner_pitch_tracking():
    """Depth block: the pitch law's tracking of its x_d in depth mode only (mode 1), against the
    true pitch; direct-pitch samples (mode 2) are left out."""
    from lauv_bringup import report as R
    from lauv_bringup.report import RunData, Series
    from lauv_control.core.internals import PITCH_MODES

    t = np.arange(0.0, 40.0 + 1e-9, DT)
    theta = 0.1 * np.sin(0.3 * t)
    xd = theta + np.where(t < 20.0, 0.002, 0.004)     # x_d leads the true pitch by 2 then 4 mrad
    mode = np.where(t < 30.0, PITCH_MODES["depth"], PITCH_MODES["pitch"])
    xd = np.where(mode == PITCH_MODES["pitch"], theta + 0.5, xd)    # excluded: direct pitch
    eta = np.zeros((t.size, 6))
    eta[:, 2] = 2.0
    eta[:, 4] = theta
    d = RunData()
    d.truth_eta = Series(t, eta)
    d.truth_nu = Series(t, np.zeros((t.size, 6)))
    d.setpoints = {"heading": Series(np.zeros(0), np.zeros(0)), "pitch": Series(np.zeros(0), np.zeros(0)),
                   "depth": Series(np.array([0.0]), np.array([2.0])), "speed": Series(np.zeros(0), np.zeros(0))}
    d.actuators = {}
    d.internals = {"pitch": {"stamp_s": t, "x_d": xd, "mode": mode.astype(float),
                             "depth_setpoint": np.where(mode == PITCH_MODES["depth"], 2.0, np.nan)}}
    dep = R.compute_report(d)["depth"]
    sel = mode == PITCH_MODES["depth"]
    e = (xd - theta)[sel]
    assert dep["pitch_tracking_rms_error_deg"] == pytest.approx(math.degrees(math.sqrt(np.mean(e ** 2))), rel=1e-9)
    assert dep["pitch_tracking_max_abs_error_deg"] == pytest.approx(math.degrees(0.004), rel=1e-6)
    assert dep["tracking_rms_error_m"] == pytest.approx(0.0, abs=1e-12)
    d.internals = {}
    dep = R.compute_report(d)["depth"]
    assert dep["pitch_tracking_rms_error_deg"] is None and dep["pitch_tracking_max_abs_error_deg"] is None


def test_report_observer_nees():
    from lauv_bringup import report as R

    d, t, *_ = _run_data(with_internals=False, step_disturbance=False)
    rng = np.random.default_rng(3)
    sig = np.array([0.5, 0.5, 0.2, 0.01, 0.01, 0.02])
    nav = d.truth_eta.v + rng.standard_normal(d.truth_eta.v.shape) * sig
    d.nav_eta = R.Series(t, nav)
    d.nav_nu = R.Series(t, np.zeros((t.size, 6)))
    d.nav_pose_cov = np.broadcast_to(np.diag(sig ** 2), (t.size, 6, 6)).copy()
    obs = R.compute_report(d)["observer"]
    assert obs["nees_position_fraction_in_95"] == pytest.approx(0.95, abs=0.015)
    assert obs["nees_attitude_fraction_in_95"] == pytest.approx(0.95, abs=0.015)
    assert obs["nees_position_mean"] == pytest.approx(3.0, abs=0.15)


# ------------------------------------------------------------------ sine reference schedule
def _scenario(tmp_path, text):
    from lauv_bringup.core import scenario as S

    p = tmp_path / "s.yaml"
    p.write_text(textwrap.dedent(text))
    return S.load_scenario(p)


def test_sine_schedule(tmp_path):
    from lauv_bringup.core import scenario as S
    from lauv_msgs_py.core import topics

    sc = _scenario(tmp_path, """
        description: sine
        duration_s: 20.0
        control_rate_hz: 10.0
        schedule:
          - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0}
          - {t_s: 2.0, heading_sine: {offset: 10.0, amplitude: 30.0, period_s: 8.0, end_s: 12.0}}
          - {t_s: 12.0, heading_deg: 45.0}
    """)
    hdg = [e for e in sc.schedule if e.topic == topics.SETPOINT_HEADING]
    assert len(hdg) == 1 + 100 + 1                  # 10 Hz over [2, 12) s
    by_t = {round(e.t_s, 6): math.degrees(e.value) for e in hdg}
    assert by_t[2.0] == pytest.approx(10.0)
    assert by_t[4.0] == pytest.approx(40.0)         # a quarter period: offset + amplitude
    assert by_t[8.0] == pytest.approx(-20.0)        # three quarters
    assert by_t[11.9] == pytest.approx(10.0 + 30.0 * math.sin(2 * math.pi * 9.9 / 8.0))
    assert by_t[12.0] == pytest.approx(45.0)
    assert [e.t_s for e in sc.schedule] == sorted(e.t_s for e in sc.schedule)
    got = np.asarray(S.sine_values(0.0, 0.0, 1.0, 4.0, 1.0, 2.0))
    assert got == pytest.approx(np.array([[0.0, 0.0], [0.5, math.sin(math.pi / 4)]]))


@pytest.mark.parametrize("entry, key", [
    ("{t_s: 2.0, heading_sine: {amplitude: 30.0}}", "schedule[1].heading_sine.period_s"),
    ("{t_s: 2.0, heading_sine: {amplitude: 30.0, period_s: 0.0}}", "schedule[1].heading_sine.period_s"),
    ("{t_s: 2.0, heading_sine: {amplitude: 30.0, period_s: 5.0, end_s: 1.0}}", "schedule[1].heading_sine.end_s"),
    ("{t_s: 2.0, pitch_sine: {amplitude: 40.0, period_s: 5.0}}", "schedule[1].pitch_sine"),
    ("{t_s: 2.0, heading_sine: {amplitude: 1.0, period_s: 5.0, phase: 1}}", "schedule[1].heading_sine.phase"),
])
def test_sine_schedule_errors(tmp_path, entry, key):
    from lauv_bringup.core import scenario as S

    with pytest.raises(S.ScenarioError) as exc:
        _scenario(tmp_path, f"""
            description: bad
            duration_s: 20.0
            schedule:
              - {{t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0}}
              - {entry}
        """)
    assert exc.value.key == key


def test_sine_clashing_setpoint_rejected(tmp_path):
    from lauv_bringup.core import scenario as S

    with pytest.raises(S.ScenarioError, match="inside its sine reference"):
        _scenario(tmp_path, """
            description: clash
            duration_s: 20.0
            schedule:
              - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0}
              - {t_s: 2.0, heading_sine: {amplitude: 5.0, period_s: 5.0, end_s: 10.0}}
              - {t_s: 5.0, heading_deg: 90.0}
        """)


def test_new_conditions_reach_the_nodes():
    from lauv_bringup.core import scenario as S

    sc = {s.name: s for s in S.list_scenarios()}
    step = S.condition_parameters(sc["heading_moment_step"])["lauv_simulator"]
    assert step["disturbance_kind"] == "step" and step["disturbance_start_s"] == 50.0
    assert step["disturbance_amplitude"] == [0.0, 0.0, 0.0, 0.0, 0.0, 1.6]
    pc = S.condition_parameters(sc["pitch_moment_constant"])["lauv_simulator"]
    assert pc["disturbance_kind"] == "constant" and pc["disturbance_amplitude"][4:] == [1.6, 0.0]
    # the existing *_all scenarios keep their sinusoidal yaw AND pitch moment
    al = S.condition_parameters(sc["heading_all"])["lauv_simulator"]
    assert al["disturbance_kind"] == "sinusoidal" and al["disturbance_amplitude"][4:] == [0.3, 0.3]
    sens = S.condition_parameters(sc["heading_submerged_dr_realistic"])["lauv_sensors"]
    assert (sens["yaw_bias_deg"], sens["gyro_bias_offset_deg_s"], sens["dvl_scale_factor"]) == (0.75, 0.02, 0.005)
    assert sc["heading_submerged_dr_realistic"].nav == "dead_reckoning"
    assert sc["heading_surface_gps_realistic"].nav == "gps"
    assert sc["heading_surface_gps_realistic"].initial.depth_m == 0.0
    assert S.condition_parameters(sc["heading_all"])["lauv_sensors"]["yaw_bias_deg"] == 0.0
    assert len([e for e in sc["heading_sine_nominal"].schedule]) > 4000
    with pytest.raises(S.ParameterError):
        S.Conditions(disturbance_kind="ramp")


# ------------------------------------------------------------------ plant step disturbance, sensor errors
def test_step_disturbance_core():
    from lauv_dynamics.core import uncertainty as U

    p = U.DisturbanceParams(kind="step", amplitude=(0, 0, 0, 0, 0, 1.6), start_s=50.0)
    assert np.all(U.initial_disturbance(p) == 0.0)
    assert np.all(U.disturbance_step(np.zeros(6), 49.98, 0.02, p) == 0.0)
    assert U.disturbance_step(np.zeros(6), 50.0, 0.02, p)[5] == 1.6
    with pytest.raises(U.ParameterError):
        U.DisturbanceParams(kind="step", start_s=-1.0)


def test_sensor_error_terms():
    from lauv_dynamics.core import sensors as S

    x = np.zeros(12)
    x[5], x[6], x[7], x[11] = 3.13, 1.2, -0.1, 0.05
    exact = S.SensorParams(noise_scale=0.0)
    e0, w0, *_ = S.imu_measure(x, np.zeros(3), np.zeros(3), 1.0, exact, None)
    v0, *_ = S.dvl_measure(x, exact, None)
    assert e0[2] == pytest.approx(3.13) and w0[2] == pytest.approx(0.05) and v0[0] == pytest.approx(1.2)
    biased = S.SensorParams(noise_scale=0.0, yaw_bias_rad=math.radians(0.75),
                            gyro_bias_offset_rad_s=math.radians(0.02), dvl_scale_factor=0.005)
    e1, w1, *_, cov_e, cov_w, _ = S.imu_measure(x, np.zeros(3), np.zeros(3), 1.0, biased, None)
    v1, cov_v, _ = S.dvl_measure(x, biased, None)
    # the heading wraps through +/-pi; the covariances stay the noise's (zero here)
    assert e1[2] == pytest.approx(3.13 + math.radians(0.75) - 2 * math.pi)
    assert w1 == pytest.approx(x[9:12] + math.radians(0.02))
    assert v1 == pytest.approx(1.005 * x[6:9])
    assert np.all(cov_e == 0) and np.all(cov_w == 0) and np.all(cov_v == 0)
    S.SensorParams(yaw_bias_rad=-0.01)             # signed terms accepted
    with pytest.raises(S.ParameterError):
        S.SensorParams(dvl_scale_factor=0.6)
    with pytest.raises(S.ParameterError):
        S.SensorParams(yaw_sigma_rad=-0.01)
