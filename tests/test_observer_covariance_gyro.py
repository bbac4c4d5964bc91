"""Issue 5: propagated attitude/rate covariance (honest, grows while the IMU is silent) and the
``use_gyro`` option, against the lauv_dynamics plant and sensors in-process (seeded)."""
import math
from dataclasses import replace

import numpy as np
import pytest

from lauv_dynamics.core import sensors
from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core import closed_loop as cl
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = pytest.mark.unit

P = VehicleParams.default()
CFG = ObserverParams()
SUBSTEPS = 2


def _x0(depth=2.0, u=1.2):
    x = np.zeros(12)
    x[2], x[6] = depth, u
    return x


@pytest.fixture(scope="module")
def straight_run():
    """40 s straight at 1.2 m/s, nominal plant, default noise; IMU silent from 25 to 27 s."""
    x0 = _x0()
    E = Estimator(P, CFG)

    def hook(k, t, samples):
        if 25.0 < t <= 27.0:
            samples = dict(samples)
            samples.pop("imu", None)
        return samples

    rng = np.random.default_rng(7)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    return cl.simulate(P, cl.Schedule(), 40.0, {"smo": (E, E.initial(eta=x0[:6], u=1.2))}, suite, rng,
                       x0=x0, substeps=SUBSTEPS, hooks=hook, record_cov=True)


def _floor_removed(var, floor):
    return var - floor ** 2


def test_covariance_matches_empirical_error_variance(straight_run):
    """Reported heading, yaw-rate and pitch variances within a factor 3 of the empirical ones
    (measured ratios 0.83, 1.7, 1.2). The yaw-rate one was 5.9 with a constant sway process
    noise sized for the perturbed plant; the model-error noise F^2 T vanishes on a straight run."""
    run = straight_run
    m = (run.t >= 5.0) & (run.t <= 25.0)
    e = run.est["smo"][m] - run.truth[m]
    var = run.extra["var"]["smo"][m]
    rows = [("heading", e[:, 5], var[:, 0] - CFG.heading_sigma_rad ** 2),
            ("yaw rate", e[:, 11], var[:, 1] - CFG.rate_sigma_rad_s ** 2),
            ("pitch", e[:, 4], var[:, 2] - CFG.pitch_sigma_rad ** 2)]
    print()
    for name, err, rep in rows:
        emp = float(np.mean(err ** 2))
        ratio = float(np.mean(rep)) / emp
        print(f"  {name:8s}: reported sigma {math.degrees(math.sqrt(np.mean(rep))):.4f}, "
              f"empirical RMS {math.degrees(math.sqrt(emp)):.4f} (deg or deg/s), variance ratio {ratio:.2f}")
        assert 1.0 / 3.0 <= ratio <= 3.0, name


def test_covariance_grows_while_imu_silent_and_shrinks_after(straight_run):
    """Straight, nominal plant: heading and pitch variances grow > 2x over the 2 s silence. The
    yaw-rate one grows only a little (measured 1.25x in variance), as the actual error does: the
    model is exact there, so the model-error noise F^2 T is ~0 and only the propagated
    disturbance uncertainty feeds r (the growth in a turn: test below)."""
    run = straight_run
    var = run.extra["var"]["smo"]

    def at(t):
        return var[int(np.argmin(np.abs(run.t - t)))]

    before, silent_end, after = at(24.9), at(26.98), at(32.0)
    print(f"\n  heading sigma {math.degrees(math.sqrt(before[0])):.3f} -> "
          f"{math.degrees(math.sqrt(silent_end[0])):.3f} (2 s silent) -> {math.degrees(math.sqrt(after[0])):.3f} deg; "
          f"yaw-rate sigma {math.degrees(math.sqrt(before[1])):.3f} -> {math.degrees(math.sqrt(silent_end[1])):.3f}"
          f" -> {math.degrees(math.sqrt(after[1])):.3f} deg/s")
    for i, grow in ((0, 2.0), (1, 1.1), (2, 2.0)):
        assert silent_end[i] > grow * before[i]
        assert after[i] < (0.5 if i != 1 else 0.95) * silent_end[i]
        assert after[i] == pytest.approx(before[i], rel=0.5)
    assert np.all(np.isfinite(var))


def test_rate_covariance_grows_while_imu_silent_in_a_turn():
    """Scenario 2 (seed 1): IMU silent 5.5-7.5 s, in the 0 -> 90 deg turn. The yaw-rate variance
    grows > 1.5x (measured with the default steering adaptation 0.430 -> 0.566 deg/s sigma, 1.73x
    variance: the adapted terms' remaining uncertainty is below the a-priori bound, so less
    model-error noise is added while coasting; without adaptation 0.435 -> 0.610, 1.96x), the
    heading sigma covers the heading error, and both come back after the silence."""
    from lauv_dynamics.core.uncertainty import perturb

    plant = perturb(P, 0.2, np.random.default_rng(1))
    x0 = _x0()
    E = Estimator(P, CFG)

    def hook(k, t, samples):
        if 5.5 < t <= 7.5:
            samples = dict(samples)
            samples.pop("imu", None)
        return samples

    rng = np.random.default_rng(101)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(plant, cl.heading_schedule(), 14.0, {"smo": (E, E.initial(eta=x0[:6], u=1.2))}, suite,
                      rng, x0=x0, substeps=SUBSTEPS, hooks=hook, record_cov=True)
    var = run.extra["var"]["smo"]
    e = run.est["smo"] - run.truth
    i0, i1, i2 = (int(np.argmin(np.abs(run.t - t))) for t in (5.4, 7.48, 13.0))
    print(f"\n  turn: yaw-rate sigma {math.degrees(math.sqrt(var[i0, 1])):.3f} -> "
          f"{math.degrees(math.sqrt(var[i1, 1])):.3f} -> {math.degrees(math.sqrt(var[i2, 1])):.3f} deg/s; "
          f"heading error {math.degrees(e[i1, 5]):.3f} deg, sigma {math.degrees(math.sqrt(var[i1, 0])):.3f}")
    assert var[i1, 1] > 1.5 * var[i0, 1]
    assert abs(e[i1, 5]) < 3.0 * math.sqrt(var[i1, 0])
    assert var[i2, 1] < 0.6 * var[i1, 1] and var[i2, 0] < 0.25 * var[i1, 0]
    assert np.all(np.isfinite(var))


def test_use_gyro_gives_much_lower_rate_error():
    """Scenario 2 (seed 1) heading schedule: rates from the gyro vs estimated by the SMO."""
    from lauv_dynamics.core.uncertainty import perturb

    plant = perturb(P, 0.2, np.random.default_rng(1))
    x0 = _x0()
    ests = {}
    for name, cfg in (("estimated", CFG), ("gyro", replace(CFG, use_gyro=True))):
        E = Estimator(P, cfg)
        ests[name] = (E, E.initial(eta=x0[:6], u=1.2))
    rng = np.random.default_rng(101)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(plant, cl.heading_schedule(), 40.0, ests, suite, rng, x0=x0, substeps=SUBSTEPS,
                      record_cov=True)
    r = {k: cl.rms_errors(run, k) for k in ests}
    rep_gyro = math.degrees(math.sqrt(float(np.mean(run.extra["var"]["gyro"][250:, 1]))))
    print(f"\n  yaw-rate RMS: estimated {r['estimated']['yaw_rate_rms_deg_s']:.3f} deg/s, "
          f"gyro {r['gyro']['yaw_rate_rms_deg_s']:.3f} deg/s (reported sigma {rep_gyro:.3f}); "
          f"pitch-rate RMS {r['estimated']['pitch_rate_rms_deg_s']:.3f} vs {r['gyro']['pitch_rate_rms_deg_s']:.3f}")
    assert r["gyro"]["yaw_rate_rms_deg_s"] <= 0.1
    assert r["gyro"]["yaw_rate_rms_deg_s"] <= r["estimated"]["yaw_rate_rms_deg_s"] / 3.0
    assert r["gyro"]["pitch_rate_rms_deg_s"] <= 0.1
    assert r["gyro"]["yaw_rms_deg"] <= 0.5
