"""Consistency of the observer's reported covariance (NEES) and the navigation prior at surfacing.

Twin runs (``lauv_bringup.twinrun.run_twin``, seeded) of the shipped scenarios, and the core
pieces on hand-computable inputs:

- the roll error covariance is the fixed-gain observer's: it converges to the discrete Lyapunov
  solution P = Phi P Phi^T + Q dt + dt^2 L L^T r of its error dynamics;
- the innovation bias term is ~0 for white innovations and b^2 for a biased one;
- NEES (3 dof, 95 % two-sided chi-square band) of attitude and position on condition 4 and at the
  surface: mean and fraction in band within the sampling tolerance of correlated samples;
- surfacing: the first GPS fixes (five, 1 Hz) after the dead-reckoning leg do not raise the position
  error above 1.5x its value before them; afterwards it stays at the GPS-limited level (within the
  filter's horizontal 2-sigma).

Sampling tolerance of a fraction in band: the samples are correlated over the observers' slowest
error time constant tau = 1 / min |pole| = 1.25 s, so a run of T seconds holds about
N = T / (2 tau) independent samples and the fraction's standard deviation is
sqrt(0.95 * 0.05 / N); the bounds below are 0.95 -+ 2 of those (one run).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla

from lauv_bringup.core.scenario import load_scenario
from lauv_bringup.twinrun import run_twin
from lauv_control.core import metrics as M
from lauv_dynamics.core.params import vehicle_from_parameter
from lauv_observer.core import smo
from lauv_observer.core.estimator import Estimator, InnovationBias
from lauv_observer.core.params import ObserverParams
from lauv_observer.core.records import replace

pytestmark = pytest.mark.unit

TAU_S = 1.25
CFG_GPS_SIGMA_M = ObserverParams().navigation.gps_sigma_m


def _band(duration_s: float) -> tuple[float, float]:
    n = duration_s / (2.0 * TAU_S)
    sd = math.sqrt(0.95 * 0.05 / n)
    return 0.95 - 2.0 * sd, min(1.0, 0.95 + 2.0 * sd)


def _errors(series, skip_s: float = 5.0):
    """(attitude errors (N, 3) rad, attitude cov (N, 3, 3), position errors (N, 3) m, cov) after skip_s."""
    t, nav, P = series.t_nav, series.nav, series.nav_pose_cov
    tt, tr = series.t_truth, series.truth

    def truth(c, ang):
        v = np.unwrap(tr[:, c]) if ang else tr[:, c]
        return np.interp(t, tt, v)

    m = t >= skip_s
    ea = np.column_stack([(nav[:, c] - truth(c, True) + np.pi) % (2 * np.pi) - np.pi for c in (3, 4, 5)])
    ep = np.column_stack([nav[:, c] - truth(c, False) for c in range(3)])
    return ea[m], P[m][:, 3:6, 3:6], ep[m], P[m][:, 0:3, 0:3]


def test_roll_covariance_converges_to_the_lyapunov_solution_of_the_roll_observer():
    p = vehicle_from_parameter("")
    cfg = ObserverParams()
    est = Estimator(p, cfg)
    s = est.initial()
    dt = 0.02
    for k in range(1, 1500):       # 30 s at rest, level: the roll model is linear here
        s = est.imu(s, k * dt, (0.0, 0.0, 0.0))
    F = np.eye(3) + dt * np.asarray(est._roll_A)
    M_ = np.eye(3) - dt * np.outer(est._roll_L, (1.0, 0.0, 0.0))
    q = np.asarray(smo.PROCESS_NOISE["roll"]) ** 2 * dt
    # correction after prediction each sample: P+ = M (F P F^T + Q) M^T + dt^2 r L L^T
    Phi = M_ @ F
    W = M_ @ np.diag(q) @ M_.T + dt * dt * cfg.pitch_noise_rad ** 2 * np.outer(est._roll_L, est._roll_L)
    P_ss = sla.solve_discrete_lyapunov(Phi, W)
    np.testing.assert_allclose(s.rolling.P, P_ss, rtol=1e-6, atol=1e-14)
    # the filtered roll is known better than one AHRS sample: the reported variance is below r
    assert P_ss[0, 0] < 0.5 * cfg.pitch_noise_rad ** 2
    pose = est.output(s)[2]
    assert pose[3, 3] == pytest.approx(cfg.pitch_sigma_rad ** 2 + P_ss[0, 0], rel=1e-9)


def test_innovation_bias_is_zero_for_white_innovations_and_the_squared_bias_otherwise():
    est = Estimator(vehicle_from_parameter(""), ObserverParams())
    s = est.initial()
    rng = np.random.default_rng(3)
    S = (1e-4, 1e-4, 4e-4)
    bias = (0.0, 0.01, 0.0)
    dt = 0.02
    bv_hist = []
    for _ in range(5000):
        innov = [b + math.sqrt(v) * rng.standard_normal() for b, v in zip(bias, S)]
        filt, bv = est._innovation_bias(s, innov, S, dt)
        s = replace(s, innovation=InnovationBias(filt, bv))
        bv_hist.append(bv)
    bv = np.array(bv_hist[500:])
    # white: the excess over the noise level is a small fraction of the innovation variance
    assert bv[:, 0].mean() < 0.05 * S[0] and bv[:, 2].mean() < 0.05 * S[2]
    # biased by 0.01: the term is that bias squared (1e-4) within the low pass's noise
    assert bv[:, 1].mean() == pytest.approx(bias[1] ** 2, rel=0.2)


def test_nees_condition_4_within_the_sampling_band():
    """heading_all (uncertainty, current, noise, disturbance), 60 s, seed 1."""
    dur = 60.0
    sc = load_scenario("heading_all").with_changes(seed=1, duration_s=dur)
    series = run_twin(sc, None, write=False)["series"]
    ea, Pa, ep, Pp = _errors(series)
    lo, hi = _band(dur)
    att, pos = M.nees_fraction(ea, Pa), M.nees_fraction(ep, Pp)
    roll = float(np.mean(ea[:, 0] ** 2 / Pa[:, 0, 0]))
    print(f"\nheading_all 60 s: attitude NEES fraction {att['fraction_in_bounds']:.3f} mean "
          f"{att['mean_nees']:.2f}; position fraction {pos['fraction_in_bounds']:.3f} mean "
          f"{pos['mean_nees']:.2f}; roll NEES mean {roll:.2f}; band [{lo:.3f}, {hi:.3f}]")
    assert lo <= att["fraction_in_bounds"] <= hi
    assert lo <= pos["fraction_in_bounds"] <= hi
    # the mean of a consistent 3-dof NEES is 3; over-stated covariances give far less
    assert 1.5 <= att["mean_nees"] <= 4.5
    assert 1.0 <= pos["mean_nees"] <= 4.5
    assert 0.5 <= roll <= 2.0


def test_surfacing_first_fixes_and_gps_limited_level():
    """surfacing_gps (160 s, seed 1): the first fixes after the 80 s dead-reckoning leg, and after."""
    sc = load_scenario("surfacing_gps").with_changes(seed=1)
    series = run_twin(sc, None, write=False)["series"]
    t, nav, P = series.t_nav, series.nav, series.nav_pose_cov
    tt, tr = series.t_truth, series.truth
    e = np.hypot(nav[:, 0] - np.interp(t, tt, tr[:, 0]), nav[:, 1] - np.interp(t, tt, tr[:, 1]))
    sig = np.sqrt(P[:, 0, 0] + P[:, 1, 1])
    # the first accepted fix after the leg: the first decrease of the position variance
    k = np.flatnonzero((t > 60.0) & (np.r_[0.0, np.diff(P[:, 0, 0])] < 0.0))
    assert k.size
    k0 = int(k[0])
    t_fix, e_pre = float(t[k0]), float(e[k0 - 1])
    after = e[(t >= t_fix) & (t <= t_fix + 5.0)]      # the first five fixes (1 Hz)
    late = e[t >= t_fix + 20.0]
    print(f"\nsurfacing: first fix {t_fix:.2f} s; error before {e_pre:.3f} m (sigma {sig[k0 - 1]:.3f} m), "
          f"max over the first 5 fixes {after.max():.3f} m ({after.max() / e_pre:.2f}x); "
          f"from +20 s mean {late.mean():.3f} m, final {e[-1]:.3f} m (sigma {sig[-1]:.3f} m)")
    assert 100.0 <= t_fix <= 130.0
    assert after.max() <= 1.5 * e_pre
    # GPS-limited: the error stays within the filter's horizontal 2-sigma, which the fixes bound
    assert np.all(late <= 2.0 * sig[t >= t_fix + 20.0])
    # converged: the sigma of the last 20 s is steady (the fixes balance the dead-reckoning noise)
    last = sig[t >= t[-1] - 20.0]
    assert last.max() - last.min() <= 0.1 * last.mean()
    assert sig[-1] <= 0.1 * math.hypot(1.0, 1.0) * CFG_GPS_SIGMA_M
    ea, Pa, ep, Pp = _errors(series)
    att = M.nees_fraction(ea, Pa)
    lo, hi = _band(160.0)
    print(f"surfacing attitude NEES fraction {att['fraction_in_bounds']:.3f} mean {att['mean_nees']:.2f}")
    assert lo <= att["fraction_in_bounds"] <= hi
