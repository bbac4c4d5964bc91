"""Issue 5 "must show": dead reckoning, surfacing, GPS outlier, IMU dropout, NaN inputs.

Plant, sensor models (default noise) and estimator in-process; PD on the TRUE state steers.
"""
import math

import numpy as np
import pytest

from lauv_dynamics.core import sensors
from lauv_dynamics.core.model import floating_depth
from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core import closed_loop as cl
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = pytest.mark.unit

P = VehicleParams.default()
CFG = ObserverParams()
SUBSTEPS = 2
D2R = math.radians


def _x0(depth, heading=0.0, u=1.2):
    x = np.zeros(12)
    x[2], x[5], x[6] = depth, heading, u
    return x


class Recorder:
    """Estimator wrapper that keeps the reported covariance and counters at every output."""

    def __init__(self, est):
        self.est = est
        self.sig_pos, self.var_yaw, self.t = [], [], []
        self.last = None

    def __getattr__(self, name):
        return getattr(self.est, name)

    def output(self, s):
        eta, nu, pose, twist = self.est.output(s)
        self.sig_pos.append(math.sqrt(0.5 * (pose[0, 0] + pose[1, 1])))
        self.var_yaw.append(pose[5, 5])
        self.t.append(s.t)
        self.last = s
        return eta, nu, pose, twist


def _pos_err(run, name="est"):
    e = run.est[name][:, :2] - run.truth[:, :2]
    return np.hypot(e[:, 0], e[:, 1])


def test_dead_reckoning_300_s_then_surfacing():
    """300 s at 10 m on a box track with DVL noise: drift <= 2 % of the distance travelled;
    then surface: the error falls below 5 m within 10 s of the first GPS fix."""
    t_surface = 300.0
    sched = cl.Schedule(heading=((0.0, 0.0), (60.0, D2R(90)), (120.0, D2R(180)), (180.0, D2R(-90)),
                                 (240.0, 0.0)),
                        depth=((0.0, 10.0), (t_surface, -0.2)), surface_speed=0.3)
    x0 = _x0(10.0)
    rec = Recorder(Estimator(P, CFG))
    s0 = rec.est.initial(eta=x0[:6], u=1.2)
    rng = np.random.default_rng(11)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    fixes = []

    def hooks(k, t, samples):
        if "gps" in samples:
            fixes.append(t)
        return samples

    run = cl.simulate(P, sched, t_surface + 70.0, {"est": (rec, s0)}, suite, rng, x0=x0,
                      substeps=SUBSTEPS, hooks=hooks)
    err = _pos_err(run)
    sub = run.t <= t_surface
    v_ground = np.hypot(np.diff(run.truth[:, 0]), np.diff(run.truth[:, 1]))
    distance = float(np.sum(v_ground[sub[1:]]))
    drift = float(err[sub][-1])
    sig = np.array(rec.sig_pos)
    print(f"\ndead reckoning: {distance:.1f} m travelled in {t_surface:.0f} s, final error {drift:.2f} m "
          f"= {100 * drift / distance:.2f} % (max {err[sub].max():.2f} m); reported sigma "
          f"{sig[sub][-1]:.2f} m")
    assert drift <= 0.02 * distance
    # covariance grows honestly while submerged (monotone, and the error is inside 3 sigma)
    assert np.all(np.diff(sig[sub][50:]) >= -1e-9)
    assert np.all(err[sub] <= 3.0 * sig[sub] + 0.5)
    assert fixes, "the vehicle never surfaced for a GPS fix"
    t_fix = fixes[0]
    after = run.t >= t_fix + 10.0
    print(f"surfacing: first fix at t = {t_fix:.1f} s (error then {err[run.t >= t_fix][0]:.2f} m), "
          f"max error 10-{run.t[-1] - t_fix:.0f} s after it {err[after].max():.2f} m, "
          f"sigma {sig[run.t < t_fix][-1]:.2f} -> {sig[-1]:.2f} m")
    assert after.any() and err[after].max() < 5.0
    assert sig[-1] < sig[run.t < t_fix][-1]
    assert rec.last.nav.fixes_rejected == 0


def _surface_run(duration, hooks=None, seed=5, cfg=CFG, sched=None):
    """At the surface at 0.3 m/s (faster, the plant pitches up to ~46 deg at the surface)."""
    x0 = _x0(floating_depth(P), u=0.3)
    rec = Recorder(Estimator(P, cfg))
    s0 = rec.est.initial(eta=x0[:6], u=0.3)
    rng = np.random.default_rng(seed)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(P, sched or cl.Schedule(pitch=((0.0, 0.0),)), duration, {"est": (rec, s0)},
                      suite, rng, x0=x0, substeps=SUBSTEPS, hooks=hooks, speed_mps=0.3)
    return run, rec


def test_gps_outlier_of_50_m_rejected():
    injected = []

    def hooks(k, t, samples):
        if "gps" in samples and 30.0 <= t and not injected:
            samples = dict(samples)
            samples["gps"] = samples["gps"] + np.array([50.0, 0.0])
            injected.append(t)
        return samples

    run, rec = _surface_run(50.0, hooks)
    err = _pos_err(run)
    after_first = run.t >= 10.0
    print(f"\ngps outlier at t = {injected[0]:.1f} s: rejected {rec.last.nav.fixes_rejected}, accepted "
          f"{rec.last.nav.fixes_accepted}; max position error after 10 s {err[after_first].max():.2f} m")
    assert injected
    assert rec.last.nav.fixes_rejected == 1
    assert err[after_first].max() < 5.0


def test_imu_dropout_2_s_survived_with_growing_covariance():
    t0, t1 = 12.0, 14.0   # during the first 90 deg turn of the heading schedule (step at 5 s)

    def hooks(k, t, samples):
        if t0 <= t < t1:
            samples = {k2: v for k2, v in samples.items() if k2 != "imu"}
        return samples

    x0 = _x0(2.0)
    rec = Recorder(Estimator(P, CFG))
    s0 = rec.est.initial(eta=x0[:6], u=1.2)
    rng = np.random.default_rng(21)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(P, cl.heading_schedule(), 25.0, {"est": (rec, s0)}, suite, rng, x0=x0,
                      substeps=SUBSTEPS, hooks=hooks)
    est = run.est["est"]
    assert np.all(np.isfinite(est))
    yaw_err = np.degrees(np.abs((est[:, 5] - run.truth[:, 5] + np.pi) % (2 * np.pi) - np.pi))
    rate_err = np.degrees(np.abs(est[:, 11] - run.truth[:, 11]))
    during = (run.t >= t0) & (run.t < t1)
    recovered = run.t >= t1 + 3.0
    var = np.array(rec.var_yaw)
    tt = np.array(rec.t)
    v_before = var[tt < t0][-1]
    v_end = var[(tt >= t0) & (tt < t1)][-1]
    print(f"\nimu dropout {t0}-{t1} s in a turn: max yaw error during {yaw_err[during].max():.3f} deg, "
          f"max yaw-rate error {rate_err[during].max():.3f} deg/s; 3 s after: yaw "
          f"{yaw_err[recovered].max():.3f} deg, rate {rate_err[recovered].max():.3f} deg/s; "
          f"heading sigma {math.degrees(math.sqrt(v_before)):.3f} -> {math.degrees(math.sqrt(v_end)):.3f} deg")
    assert yaw_err[during].max() < 2.0
    assert yaw_err[recovered].max() < 1.0 and rate_err[recovered].max() < 1.0
    assert v_end > 1.5 * v_before
    assert var[-1] < v_end
    assert rec.last.health.coast_events == 1


def test_nan_and_out_of_range_inputs_never_produce_nan():
    """Every sensor (and the commands) gets NaN / inf / out-of-range values; all dropped, counted."""
    bad = {"imu": 0, "depth": 0, "dvl": 0, "gps": 0}
    rng_bad = np.random.default_rng(4)
    values = (np.nan, np.inf, -np.inf)

    def hooks(k, t, samples):
        samples = dict(samples)
        if k % 7 == 3:
            v = values[k % 3]
            samples["imu"] = (np.array([0.0, v, 0.0]), np.array([v, 0.0, 0.0]))
            bad["imu"] += 1
        if k % 11 == 5:
            samples["depth"] = values[k % 3] if k % 2 else -1e4
            bad["depth"] += 1
        if "dvl" in samples and k % 3 == 0:
            samples["dvl"] = np.array([np.nan, 0.0, 0.0]) if k % 2 else np.array([1e3, 0.0, 0.0])
            bad["dvl"] += 1
        if "gps" in samples and rng_bad.random() < 0.5:
            samples["gps"] = np.array([np.nan, 1.0])
            bad["gps"] += 1
        return samples

    run, rec = _surface_run(30.0, hooks, sched=cl.heading_schedule(step_s=10.0))
    assert np.all(np.isfinite(run.est["est"]))
    d = rec.last.health.dropped
    print(f"\nbad samples injected {bad}, dropped {d}")
    for k, n in bad.items():
        assert d[k] == n, k
    # commands: NaN never reaches the model
    E = rec.est
    s = rec.last
    for v in (np.nan, np.inf):
        s = E.command(s, s.t + 0.02, rudder=v, elevator=0.0, rpm=1000.0)
        s = E.imu(s, s.t + 0.02, np.array([0.0, 0.0, 0.1]))
    eta, nu, pose, twist = E.output(s)
    assert s.health.dropped["command"] == 2
    assert all(np.all(np.isfinite(a)) for a in (eta, nu, pose, twist))


@pytest.mark.parametrize("scenario", ["current", "uncertainty"])
def test_dead_reckoning_without_dvl_uses_model_and_current_estimate(scenario):
    """60 s with DVL (current learnt as ground minus model water velocity), then the DVL is lost
    for 200 s: dead reckoning on the model + rpm + the last current estimate."""
    t_lost = 60.0
    sched = cl.Schedule(heading=((0.0, 0.0), (90.0, D2R(90)), (150.0, D2R(-90)), (210.0, 0.0)),
                        depth=((0.0, 10.0),))
    x0 = _x0(10.0)
    env = None
    if scenario == "current":
        from lauv_dynamics.core.model import Environment
        env = Environment(current_ned=np.array([0.0, 0.5, 0.0]))
        x0[7] = 0.5
    plant = P
    if scenario == "uncertainty":
        from lauv_dynamics.core.uncertainty import perturb
        plant = perturb(P, 0.2, np.random.default_rng(1))
    rec = Recorder(Estimator(P, CFG))
    s0 = rec.est.initial(eta=x0[:6], u=1.2)
    rng = np.random.default_rng(13)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)

    def hooks(k, t, samples):
        if t >= t_lost and "dvl" in samples:
            samples = {k2: v for k2, v in samples.items() if k2 != "dvl"}
        return samples

    run = cl.simulate(plant, sched, t_lost + 200.0, {"est": (rec, s0)}, suite, rng, env=env, x0=x0,
                      substeps=SUBSTEPS, hooks=hooks)
    err = _pos_err(run)
    lost = run.t >= t_lost
    i0 = np.nonzero(lost)[0][0]
    d = np.hypot(np.diff(run.truth[i0:, 0]), np.diff(run.truth[i0:, 1])).sum()
    growth = float(err[-1] - err[i0])
    c_est = rec.last.nav.current
    sig = np.array(rec.sig_pos)
    print(f"\ndead reckoning without DVL ({scenario}): current estimate {c_est.round(3)} m/s at loss; "
          f"error {err[i0]:.2f} -> {err[-1]:.2f} m over {d:.0f} m ({100 * growth / d:.2f} %), "
          f"sigma {sig[i0]:.2f} -> {sig[-1]:.2f} m")
    assert growth <= 0.02 * d
    assert sig[-1] > sig[i0] + 1.0           # model dead reckoning is less certain, and says so
    assert np.all(err[lost] <= 3.0 * sig[lost] + 0.5)


def test_initial_covariance_matches_the_initialisation_at_surfacing():
    """Issue 17: the state starts at the launch point (NED origin) and the prior says so
    (initial_position_sigma_m, config/lauv_observer.yaml). A dive with DVL, then surfacing:
    the position sigma before the first fix is of the order of the true error (not the 10 m of
    an unknown start), so the first GPS fixes get a small gain and move the estimate by a
    fraction of the GPS noise. The same samples through a 10 m prior: the first fix gets a gain
    ~1 and the error jumps to that fix's GPS error."""
    from dataclasses import replace
    wide = replace(CFG, navigation=replace(CFG.navigation, initial_position_sigma_m=10.0))
    assert CFG.navigation.initial_position_sigma_m <= 0.2
    x0 = _x0(5.0)
    recs = {"est": Recorder(Estimator(P, CFG)), "wide": Recorder(Estimator(P, wide))}
    ests = {k: (r, r.est.initial(eta=x0[:6], u=1.2)) for k, r in recs.items()}
    sched = cl.Schedule(heading=((0.0, 0.0), (20.0, D2R(90)), (40.0, D2R(180))),
                        depth=((0.0, 5.0), (60.0, -0.2)), surface_speed=0.3)
    rng = np.random.default_rng(1)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    fixes = []

    def hooks(k, t, samples):
        if "gps" in samples:
            fixes.append(t)
        return samples

    run = cl.simulate(P, sched, 120.0, ests, suite, rng, x0=x0, substeps=SUBSTEPS, hooks=hooks)
    assert len(fixes) >= 10
    k_fix = [int(np.searchsorted(run.t, f)) for f in fixes[:10]]
    out = {}
    for name, rec in recs.items():
        err = _pos_err(run, name)
        sig = np.array(rec.sig_pos)
        pre, sig_pre = float(err[k_fix[0] - 1]), float(sig[k_fix[0] - 1])
        gain = sig_pre ** 2 / (sig_pre ** 2 + CFG.navigation.gps_sigma_m ** 2)
        after = [float(err[k]) for k in k_fix]
        out[name] = (pre, sig_pre, gain, after)
        print(f"\n{name}: error before the first fix {pre:.3f} m (sigma {sig_pre:.3f} m, first gain "
              f"{gain:.3f}); after fixes 1-10: {' '.join(f'{a:.2f}' for a in after)} m "
              f"(max {max(after) / pre:.2f} x)")
    pre, sig_pre, gain, after = out["est"]
    assert sig_pre <= 0.5 and err_ok(pre, sig_pre)
    assert gain <= 0.1
    # the first fixes move it by a fraction of the GPS noise (0.2 sigma_gps)
    assert max(after[:5]) <= pre + 0.2 * CFG.navigation.gps_sigma_m
    w_pre, _, w_gain, w_after = out["wide"]
    assert w_gain >= 0.95 and max(w_after[:5]) >= 2.0 * max(after[:5])   # what the 10 m prior did


def err_ok(err: float, sigma: float) -> bool:
    """The error is inside 3 sigma (the covariance is not over-confident)."""
    return err <= 3.0 * sigma
