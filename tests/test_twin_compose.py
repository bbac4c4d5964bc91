"""The one closed loop (``lauv_msgs_py.core.lockstep.run_periods``) and its compositions: the order of the
stages, the twin's ``feedback`` and ``observer`` options, the observer harness
(``lauv_observer.core.closed_loop.simulate``) as a composition (event order seen by an observer),
and the observer decision's observers on the twin (``decision.twin_runs``)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from bitsame import same as _same
from lauv_bringup.core.scenario import load_scenario
from lauv_bringup.core.twin import Twin
from lauv_msgs_py.core.lockstep import Stages, run_periods
from lauv_bringup.twinrun import twin_params
from lauv_control.core import internals
from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core import closed_loop as cl
from lauv_observer.core import decision as D
from lauv_observer.core.estimator import Estimator

pytestmark = pytest.mark.unit


def _recording_stages(log):
    return Stages(truth=lambda k: log.append(("truth", k)) or f"x{k}",
                  sense=lambda k, x: log.append(("sense", k, x)),
                  estimate=lambda k: log.append(("estimate", k)) or f"nav{k}",
                  control=lambda k, fb: log.append(("control", k, fb)) or f"u{k}",
                  step=lambda k, u: log.append(("step", k, u)),
                  setpoints=lambda k: log.append(("setpoints", k)))


@pytest.mark.parametrize("feedback, last", [("estimate", "command"), ("truth", "command"), ("truth", "estimate")])
def test_lockstep_runs_the_stages_in_the_graph_order(feedback, last):
    log = []
    run_periods(2, _recording_stages(log), feedback=feedback, last=last)
    fb = (lambda k: f"x{k}") if feedback == "truth" else (lambda k: f"nav{k}")
    want = []
    for k in range(3):
        want += [("setpoints", k), ("truth", k), ("sense", k, f"x{k}"), ("estimate", k)]
        if k == 2 and last == "estimate":
            break
        want.append(("control", k, fb(k)))
        if k < 2:
            want.append(("step", k, f"u{k}"))
    assert log == want


def test_unknown_feedback_is_refused():
    with pytest.raises(ValueError, match="feedback 'nav'"):
        run_periods(1, _recording_stages([]), feedback="nav")
    sc = load_scenario("ci_dead_reckoning").with_changes(duration_s=1.0)
    with pytest.raises(ValueError, match="feedback 'nav'"):
        Twin(twin_params(sc), sc, feedback="nav")


def test_twin_feedback_truth_puts_the_controllers_on_the_decoded_truth():
    sc = load_scenario("ci_dead_reckoning").with_changes(duration_s=6.0)
    params = twin_params(sc)
    graph = Twin(params, sc).run()
    _same(graph, Twin(params, sc, observer=Estimator).run(), "default observer factory")
    truth = Twin(params, sc, feedback="truth").run()
    y = internals.FIELDS["heading"].index("y")
    stamp = internals.FIELDS["heading"].index("stamp_s")
    h_graph = np.asarray(graph.internals["heading"])
    h_truth = np.asarray(truth.internals["heading"])
    # the heading law measures nav k in the graph, truth k (stamped t_k) with feedback="truth"
    assert np.array_equal(h_graph[:, y], graph.nav[:, 5])
    assert np.array_equal(h_truth[:, y], truth.truth[:, 5])
    assert np.array_equal(h_truth[:, stamp], truth.t_truth)
    assert np.abs(truth.nav[:, 5] - truth.truth[:, 5]).max() > 1e-4   # the estimate is not the truth
    assert not np.array_equal(truth.actuators, graph.actuators)
    # the observer still runs on the same sensors and receives the commands: it follows the truth
    assert np.abs(truth.nav[:, 5] - truth.truth[:, 5]).max() < 0.05


class _Recorder:
    """An Estimator-like observer that logs its events (name, t) and outputs zeros."""

    def __init__(self):
        self.log = []

    def initial(self, **kw):
        return 0

    def command(self, s, t, *a):
        self.log.append(("command", t))
        return s

    def _ev(name):
        def ev(self, s, t, *a):
            self.log.append((name, t))
            return s
        return ev

    gps, dvl, depth, imu, predict = _ev("gps"), _ev("dvl"), _ev("depth"), _ev("imu"), _ev("predict")

    def output(self, s):
        return np.zeros(6), np.zeros(6), np.eye(6), np.eye(6)


def test_observer_harness_is_the_lockstep_composition():
    """Commands k at t_k before the plant step; samples of truth k at t_k (k >= 1); the run ends
    after the estimate of truth n (no command at t_n); row k - 1 holds truth k."""
    p = VehicleParams.default()
    x0 = np.zeros(12)
    x0[2], x0[6] = 2.0, 1.2
    rec = _Recorder()
    dt, n = 0.02, 4

    def sense(t, x, rng):
        return {"depth": float(x[2]), "imu": (x[3:6].copy(), x[9:12].copy())} if t < 0.07 else {"depth": 0.0}

    run = cl.simulate(p, cl.heading_schedule(), n * dt, {"r": (rec, rec.initial())}, sense,
                      np.random.default_rng(0), x0=x0, dt=dt, substeps=2)
    want = []
    for k in range(n + 1):
        if k:
            want += [("depth", k * dt), ("imu" if k * dt < 0.07 else "predict", k * dt)]
        if k < n:
            want.append(("command", k * dt))
    assert rec.log == want
    assert np.array_equal(run.t, np.arange(1, n + 1) * dt)
    assert run.truth.shape == (n, 12) and run.truth[0, 0] > x0[0] and not np.array_equal(run.truth[0], run.truth[1])


def test_decision_observers_on_the_twin_see_one_trajectory():
    runs = D.twin_runs(0, observers=("smo", "luenberger", "lpf_derivative"), duration_s=20.0)
    assert all(np.array_equal(r.truth, runs["smo"].truth) for r in runs.values())
    rms = {k: cl.rms_errors(r, k) for k, r in runs.items()}
    # the derivative baseline wraps smo: the same yaw and pitch, its own yaw rate
    assert rms["lpf_derivative"]["yaw_rms_deg"] == rms["smo"]["yaw_rms_deg"]
    assert rms["lpf_derivative"]["pitch_rms_deg"] == rms["smo"]["pitch_rms_deg"]
    assert rms["smo"]["yaw_rate_rms_deg_s"] < rms["luenberger"]["yaw_rate_rms_deg_s"]
    assert rms["lpf_derivative"]["yaw_rate_rms_deg_s"] > 3.0 * rms["smo"]["yaw_rate_rms_deg_s"]
    assert all(math.isfinite(v) and v < D.BOUNDS["yaw_rms_deg"] for v in (r["yaw_rms_deg"] for r in rms.values()))
    with pytest.raises(ValueError, match="unknown observer 'kalman'"):
        D.twin_observer("kalman")
