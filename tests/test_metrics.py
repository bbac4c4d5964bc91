"""lauv_control.core.metrics against hand-computed answers (docs/design.md report metrics)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_control.core import metrics as M
from lauv_msgs_py.core.errors import LauvValueError

pytestmark = pytest.mark.unit

DT = 1e-3
TAU = 2.0


def first_order(t_end=30.0, t_step=1.0, size=1.0):
    t = np.arange(0.0, t_end, DT)
    r = np.where(t >= t_step, size, 0.0)
    y = np.where(t >= t_step, size * (1.0 - np.exp(-(t - t_step) / TAU)), 0.0)
    return t, r, y


def test_first_order_step():
    t, r, y = first_order()
    assert M.settling_time_s(t, r, y) == pytest.approx(TAU * math.log(50.0), abs=2 * DT)
    assert M.overshoot_pct(t, r, y) == 0.0
    assert M.overshoot(t, r, y) == 0.0
    assert M.max_abs_error(t, r, y) == pytest.approx(1.0)
    # int_0^T e^{-2s/tau} ds = tau/2 (1 - e^{-2T/tau}) over a 30 s record
    T = 30.0 - 1.0
    expect = math.sqrt(TAU / 2 * (1 - math.exp(-2 * T / TAU)) / 30.0)
    assert M.rms_error(t, r, y) == pytest.approx(expect, rel=1e-3)
    # steady: mean of e^{-s/tau} over the last 5 s of the hold
    a, b = T - 5.0, T
    sse = TAU * (math.exp(-a / TAU) - math.exp(-b / TAU)) / 5.0
    assert M.steady_state_error(t, r, y) == pytest.approx(sse, rel=1e-2)


def test_negative_step_and_units_scale():
    t, r, y = first_order(size=-4.0)
    assert M.settling_time_s(t, r, y) == pytest.approx(TAU * math.log(50.0), abs=2 * DT)
    assert M.overshoot(t, r, y) == 0.0


def test_second_order_overshoot():
    zeta, wn = 0.5, 1.0
    t = np.arange(0.0, 40.0, DT)
    wd = wn * math.sqrt(1 - zeta ** 2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    y[0] = 0.0
    r = np.ones_like(t)
    r[0] = 0.0
    expect = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))   # 16.3 %
    assert M.overshoot_pct(t, r, y) == pytest.approx(expect, rel=1e-3)
    assert M.overshoot(t, r, 3.0 * y) is not None
    ts = M.settling_time_s(t, r, y)
    assert 6.0 < ts < 9.0          # ~ 4/(zeta wn) = 8 s envelope estimate


def test_worst_step_and_never_settles():
    t = np.arange(0.0, 20.0, 0.01)
    r = np.where(t < 5, 0.0, np.where(t < 12, 1.0, 3.0))
    y = r.copy()
    y[(t >= 5) & (t < 6)] = 0.5          # settles 1 s after the first step
    y[t >= 12] = 2.5                     # second step never settles
    ts = M.settling_times(t, r, y)
    assert ts[0] == pytest.approx(1.0, abs=0.011) and ts[1] == math.inf
    assert M.settling_time_s(t, r, y) == math.inf
    assert M.steady_state_error(t, r, y) == pytest.approx(0.5)
    assert M.settling_time_s(t, np.zeros_like(t), y) is None
    assert M.overshoot_pct(t, np.zeros_like(t), y) is None


def test_angle_aware_crossing():
    """170 -> -170 deg is a +20 deg step; overshoot 2 deg past -170 -> 10 %."""
    t = np.arange(0.0, 10.0, 0.01)
    r = np.where(t < 1, np.radians(170.0), np.radians(-170.0))
    prog = np.clip((t - 1.0) / 4.0, 0.0, 1.0)
    y_deg = 170.0 + 22.0 * np.sin(prog * np.pi / 2) ** 2   # to 192 deg (= -168), wrapped
    y_deg = np.where(t > 6, 190.0, y_deg)
    y = np.radians(((y_deg + 180) % 360) - 180)
    assert len(M.find_steps(r, angle=True)) == 1
    assert M.find_steps(r, angle=True)[0][1] == pytest.approx(np.radians(20.0))
    assert M.overshoot_pct(t, r, y, angle=True) == pytest.approx(10.0, rel=1e-3)
    assert M.max_abs_error(t, r, y, angle=True) == pytest.approx(np.radians(20.0))
    assert M.steady_state_error(t, r, y, angle=True, window_s=3.0) < 1e-9
    # without angle awareness the same data look like a 340 deg step
    assert M.max_abs_error(t, r, y) > np.radians(300.0)


def test_total_variation_and_saturation():
    t = np.arange(0.0, 10.0 + 1e-9, 1e-3)
    A, f = 0.2, 0.5
    cmd = A * np.sin(2 * np.pi * f * t)
    assert M.total_variation_rate(t, cmd) == pytest.approx(4 * A * f, rel=1e-4)
    lim = np.radians(25.0)
    sat = np.clip(2 * lim * np.sin(2 * np.pi * f * t), -lim, lim)
    # |2 sin| >= 1 for two thirds of the period
    assert M.saturation_pct(sat, lim) == pytest.approx(200.0 / 3.0, abs=0.2)
    assert M.saturation_pct(np.zeros(5), lim) == 0.0
    d = M.actuator_metrics(t, cmd, lim)
    assert set(d) == {"tv_rad_s", "saturation_pct"}


def test_tracking_metrics_keys_and_validation():
    t, r, y = first_order()
    d = M.tracking_metrics(t, r, y)
    assert set(d) == {"rms_error", "max_abs_error", "overshoot", "overshoot_pct",
                      "settling_time_s", "steady_state_error"}
    with pytest.raises(LauvValueError):
        M.rms_error(t, r, y[:-1])
    y2 = y.copy()
    y2[3] = np.nan
    with pytest.raises(LauvValueError):
        M.rms_error(t, r, y2)
    with pytest.raises(LauvValueError):
        M.saturation_pct([0.1], 0.0)
