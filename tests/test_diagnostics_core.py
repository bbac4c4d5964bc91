"""unit: the /diagnostics core (lauv_msgs_py.core.diagnostics): level rules at their edges,
windows over cumulative counters, parameter validation, the run summary."""
from __future__ import annotations

import math

import pytest

from lauv_msgs_py.core import diagnostics as D
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.rejections import Rejections

pytestmark = pytest.mark.unit

P = D.DiagnosticsParams()


@pytest.mark.parametrize("n, level", [
    # 50 expected in 1 s; one message of slack, then |n - 50| - 1 <= 5 OK, <= 25 WARN
    (50, D.OK), (49, D.OK), (51, D.OK), (44, D.OK), (56, D.OK),
    (43, D.WARN), (57, D.WARN), (24, D.WARN), (76, D.WARN),
    (23, D.ERROR), (77, D.ERROR), (0, D.ERROR), (math.nan, D.ERROR),
])
def test_rate_level_edges(n, level):
    assert D.rate_level(n, 1.0, 50.0, P) == level


def test_rate_level_slack_of_one_message_and_none_is_error():
    assert D.rate_level(4, 1.0, 5.0, P) == D.OK      # a 5 Hz stream: 4 or 6 by the window edges
    assert D.rate_level(6, 1.0, 5.0, P) == D.OK
    assert D.rate_level(3, 1.0, 5.0, P) == D.WARN    # (5 - 3 - 1) / 5 = 0.2
    assert D.rate_level(1, 1.0, 5.0, P) == D.ERROR   # 0.6
    assert D.rate_level(0, 1.0, 1.0, P) == D.ERROR   # nothing at all
    assert D.rate_level(100, 2.0, 50.0, P) == D.OK
    assert D.rate_level(0, 1.0, 0.0, P) == D.OK      # nothing expected


@pytest.mark.parametrize("value, level", [(3.0, D.OK), (3.0001, D.WARN), (10.0, D.WARN),
                                          (10.0001, D.ERROR), (math.nan, D.ERROR)])
def test_ratio_level_edges(value, level):
    assert D.ratio_level(value, 3.0, 10.0) == level


@pytest.mark.parametrize("q, level", [(0.0, D.OK), (0.5, D.OK), (0.51, D.WARN), (1.0, D.WARN)])
def test_fraction_level_edges(q, level):
    assert D.fraction_level(q, 0.5) == level


@pytest.mark.parametrize("d, level", [(0.0, D.OK), (5.0, D.OK), (5.02, D.ERROR)])
def test_duration_level_edges(d, level):
    assert D.duration_level(d, 5.0) == level


def test_window_rates_events_and_baseline():
    m = D.Monitor(P)
    w = m.window(1.0)
    assert w.rate("imu", 50, 50.0) is None            # first status: no window
    w.events("timeouts", 0, D.ERROR)
    s = w.status("lauv_x: test")
    assert s.level == D.OK and s.message == "OK" and s.node == "lauv_x"
    assert dict(s.values) == {"timeouts": "0"}

    w = m.window(2.0)
    assert w.rate("imu", 100, 50.0) == pytest.approx(50.0)
    w.events("timeouts", 0, D.ERROR)
    s = w.status("lauv_x: test")
    assert s.level == D.OK and dict(s.values)["imu rate (Hz)"] == "50"

    w = m.window(3.0)
    assert w.rate("imu", 130, 50.0) == pytest.approx(30.0)   # d = 0.4: WARN
    w.events("timeouts", 2, D.ERROR)
    s = w.status("lauv_x: test")
    assert s.level == D.ERROR
    assert s.message.startswith("ERROR: 2 new timeouts") and "WARN: imu at 30 Hz" in s.message

    w = m.window(4.0)                                   # nothing new: back to OK, totals kept
    w.rate("imu", 180, 50.0)
    w.events("timeouts", 2, D.ERROR)
    s = w.status("lauv_x: test")
    assert s.level == D.OK and dict(s.values)["timeouts"] == "2"


def test_window_rejections_per_topic_and_reason():
    r = Rejections(clock=lambda: 0.0)
    m = D.Monitor(P)
    m.window(0.0).status("n: x")
    r.add("setpoint/depth", "out of range")
    r.add("setpoint/depth", "out of range")
    r.add("nav/odometry", "no_clock")
    w = m.window(1.0)
    w.rejections(r.counts, ok_reasons=("no_clock",))
    s = w.status("n: x")
    v = dict(s.values)
    assert v["rejected setpoint/depth: out of range"] == "2" and v["rejected (all)"] == "3"
    assert s.level == D.WARN and "2 new rejected setpoint/depth: out of range" in s.message
    assert "no_clock" not in s.message
    w = m.window(2.0)
    w.rejections(r.counts)
    assert w.status("n: x").level == D.OK


def test_window_fraction_and_ratio():
    m = D.Monitor(P)
    w = m.window(0.0)
    assert w.fraction("sat", 0, 0, 0.5) is None
    w.status("n: c")
    w = m.window(1.0)
    assert w.fraction("sat", 30, 50, 0.5) == pytest.approx(0.6)
    w.ratio("innov", 1.2, 3.0, 10.0)
    w.ratio("none", None, 3.0, 10.0)
    s = w.status("n: c")
    assert s.level == D.WARN and dict(s.values)["innov"] == "1.2" and "none" not in dict(s.values)
    w = m.window(2.0)
    assert w.fraction("sat", 80, 100, 0.5) == pytest.approx(1.0)
    w.duration("run", 1.0, 5.0)
    s = w.status("n: c")
    assert s.level == D.WARN and dict(s.values)["run"] == "1"
    w = m.window(3.0)
    assert w.fraction("sat", 80, 100, 0.5) is None       # no command in the window
    w.duration("run", 6.0, 5.0)
    assert w.status("n: c").level == D.ERROR


def test_running_rms():
    r = D.RunningRms()
    assert r.take() is None
    for x in (3.0, -4.0, math.nan):
        r.add(x)
    assert r.take() == pytest.approx(math.sqrt(12.5))
    assert r.take() is None


def test_params_validation_names_the_key():
    assert D.params_from({}) == P
    assert D.params_from({"diagnostics.period_s": 2}).period_s == 2.0
    for key, value, text in [
        ("diagnostics.period_s", 0.0, r"in \[0.01"), ("diagnostics.period_s", "fast", "finite number"),
        ("diagnostics.rate_warn_fraction", 0.6, "below diagnostics.rate_error_fraction"),
        ("diagnostics.innovation_error_ratio", math.inf, "finite"),
        ("diagnostics.saturation_warn_fraction", 1.5, r"in \[0, 1\]"),
        ("diagnostics.saturation_error_s", -1.0, r"in \[0, 1e\+06\]"),
        ("diagnostics.bogus", 1.0, "not a diagnostics parameter"),
    ]:
        with pytest.raises(ParameterError, match=text) as e:
            D.params_from({key: value})
        assert e.value.key == key


def test_param_defaults_per_node():
    sim = D.param_defaults("lauv_simulator")
    assert sim == {"diagnostics.period_s": 1.0, "diagnostics.rate_warn_fraction": 0.1,
                   "diagnostics.rate_error_fraction": 0.5}
    obs = D.param_defaults("lauv_observer")
    assert obs["diagnostics.innovation_warn_ratio"] == 3.0 and obs["diagnostics.expected_rate_hz"] == 50.0
    assert "diagnostics.saturation_warn_fraction" in D.param_defaults("lauv_speed_controller")


def test_summarise_worst_level_per_node():
    recs = [(1.0, "lauv_a: x", D.OK, "OK"), (2.0, "lauv_a: x", D.WARN, "WARN: w1"),
            (3.0, "lauv_a: x", D.WARN, "WARN: w2"), (4.0, "lauv_a: x", D.OK, "OK"),
            (1.0, "lauv_b: y", D.OK, "OK")]
    s = D.summarise(recs)
    assert list(s) == ["lauv_a", "lauv_b"]
    a = s["lauv_a"].as_dict()
    assert a["level"] == "WARN" and a["t_s"] == 2.0 and a["message"] == "WARN: w1"
    assert a["statuses"] == 4 and a["levels"] == {"OK": 2, "WARN": 2}
    assert s["lauv_b"].as_dict()["level"] == "OK"
    assert D.summarise([]) == {}
    assert D.level_of("ERROR") == D.ERROR and D.worst([]) == D.OK
