"""unit tier: ``lauv rerun``'s pure part (lauv_bringup.core.rerun): node names, -p overrides on
the recorded parameters, the observer's period plan from recorded messages, the exit code."""
from __future__ import annotations

import struct

import pytest

from lauv_bringup.core import rerun as R
from lauv_bringup.core.rundiff import topic_diff
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics as T

pytestmark = pytest.mark.unit

P = 20_000_000   # ns, one period at 50 Hz


def _clock(ns: int) -> bytes:
    return b"\x00\x01\x00\x00" + struct.pack("<iI", ns // 1_000_000_000, ns % 1_000_000_000)


def test_nodes_and_overrides_parse():
    assert R.parse_nodes("observer") == [L.OBSERVER]
    assert R.parse_nodes("observer, controllers") == [L.OBSERVER, L.HEADING_CONTROLLER, L.PITCH_CONTROLLER,
                                                      L.SPEED_CONTROLLER]
    for bad, why in (("", "empty"), ("planner", "unknown"), ("controllers", "needs observer")):
        with pytest.raises(R.RerunInputError, match=why):
            R.parse_nodes(bad)
    assert R.parse_override("observer:steering_switching_scale:=0.0") == (L.OBSERVER, "steering_switching_scale", 0.0)
    assert R.parse_override("lauv_observer:steering_poles:=[-1, -2.5]") == (L.OBSERVER, "steering_poles", [-1, -2.5])
    for bad in ("observer:x", "observer=1", ":x:=1", "observer::=1"):
        with pytest.raises(R.RerunInputError, match="NODE:KEY:=VALUE"):
            R.parse_override(bad)


def test_overrides_change_a_copy_and_keep_types():
    run = {L.OBSERVER: {"gain": 1.0, "poles": [-1.0, -2.0], "use_gyro": False, "diagnostics": {"period_s": 1.0}},
           L.HEADING_CONTROLLER: {"smc": {"k": 0.5}}}
    assert R.apply_overrides(run, [("heading_controller", "smc.k", 1)])[L.HEADING_CONTROLLER]["smc"]["k"] == 1.0
    new = R.apply_overrides(run, [(L.OBSERVER, "gain", 0), (L.OBSERVER, "poles", [-3, -4.5]),
                                  (L.OBSERVER, "diagnostics.period_s", 2.0)])
    assert new[L.OBSERVER]["gain"] == 0.0 and isinstance(new[L.OBSERVER]["gain"], float)
    assert new[L.OBSERVER]["poles"] == [-3.0, -4.5] and all(isinstance(x, float) for x in new[L.OBSERVER]["poles"])
    assert new[L.OBSERVER]["diagnostics"]["period_s"] == 2.0
    assert run[L.OBSERVER]["gain"] == 1.0 and run[L.OBSERVER]["diagnostics"]["period_s"] == 1.0   # untouched
    for ov, why in (((L.OBSERVER, "gian", 0.0), "no such parameter"),
                    ((L.OBSERVER, "diagnostics", 1.0), "no such parameter"),
                    ((L.OBSERVER, "diagnostics.nope", 1.0), "no such parameter"),
                    (("lauv_planner", "gain", 1.0), "no recorded parameters"),
                    ((L.OBSERVER, "use_gyro", 1), "is a bool"),
                    ((L.OBSERVER, "gain", "abc"), "is a float")):
        with pytest.raises(R.RerunInputError, match=why):
            R.apply_overrides(run, [ov])


def _recording(n: int, dvl_every: int = 5):
    """Messages (topic, stamp, bytes) as a lockstep recording orders them (commands of period k
    logged around /clock k+1, i.e. not in their period's place)."""
    msgs = []
    for k in range(n):
        t = k * P
        msgs.append((T.CLOCK, t, _clock(t)))
        if k % dvl_every == 0:
            msgs.append((T.SENSOR_DVL, t, b"dvl%d" % k))
        msgs.append((T.SENSOR_IMU, t, b"imu%d" % k))      # IMU before depth: the plan reorders
        msgs.append((T.SENSOR_DEPTH, t, b"depth%d" % k))
        if k == 2:
            msgs.append((T.SENSOR_GPS, t, b"gps%d" % k))
        if k > 0:
            msgs += [(a, t, b"%s%d" % (a.encode(), k - 1)) for a in T.ACTUATOR_TOPICS]
    msgs += [(a, n * P, b"%s%d" % (a.encode(), n - 1)) for a in T.ACTUATOR_TOPICS]
    return msgs


def test_observer_periods_follow_the_lockstep_order():
    msgs = _recording(6)
    # setpoints as the runner publishes them: period 0's at 0, period n's at t_{n-1}
    msgs.insert(0, (T.SETPOINT_HEADING, 0, b"h0"))
    msgs.append((T.SETPOINT_DEPTH, 2 * P, b"d3"))
    per = R.observer_periods(msgs)
    assert [p.setpoints for p in per] == [[(T.SETPOINT_HEADING, b"h0")], [], [], [(T.SETPOINT_DEPTH, b"d3")], [], []]
    assert [p.stamp_ns for p in per] == [k * P for k in range(6)]
    assert all(R.clock_ns(p.clock) == p.stamp_ns for p in per)
    assert [t for t, _ in per[0].sensors] == [T.SENSOR_DVL, T.SENSOR_DEPTH, T.SENSOR_IMU]
    assert [d for _, d in per[2].sensors] == [b"gps2", b"depth2", b"imu2"]
    assert [d for _, d in per[1].sensors] == [b"depth1", b"imu1"]
    for k, p in enumerate(per):    # the k-th command on each actuator topic answers nav k
        assert p.commands == [(a, b"%s%d" % (a.encode(), k)) for a in T.ACTUATOR_TOPICS]


def test_observer_periods_reject_what_is_not_a_lockstep_recording():
    with pytest.raises(R.RerunInputError, match="no sensors/imu"):
        R.observer_periods([(T.CLOCK, 0, _clock(0))])
    with pytest.raises(R.RerunInputError, match="not at a period"):
        R.observer_periods(_recording(3) + [(T.SETPOINT_SPEED, P // 2, b"s")])
    with pytest.raises(R.RerunInputError, match="one stamp"):
        R.observer_periods([(T.SENSOR_IMU, 0, b"a"), (T.SENSOR_IMU, 0, b"b")])
    with pytest.raises(R.RerunInputError, match="has no sensors/imu of that stamp"):
        R.observer_periods([(T.SENSOR_IMU, 0, b"a"), (T.SENSOR_DEPTH, 7, b"d")])
    short = [m for m in _recording(6) if not (m[0] == T.ACTUATOR_RUDDER and m[1] >= 4 * P)]
    with pytest.raises(R.RerunInputError, match="actuators/rudder: 3 commands for 6 periods"):
        R.observer_periods(short)
    # the last period's answer may be missing (the run stopped after nav N)
    assert len(R.observer_periods(_recording(6)[:-3])[-1].commands) == 0


def test_exit_code_is_4_unless_every_message_is_paired_and_bit_identical():
    a = {0: [1.0], P: [2.0]}
    assert R.exit_code({"nav": topic_diff(a, dict(a))}) == R.EXIT_SAME == 0
    assert R.exit_code({"nav": topic_diff(a, {0: [1.0], P: [2.0 + 1e-15]})}) == R.EXIT_DIFFERENT == 4
    assert R.exit_code({"nav": topic_diff(a, {0: [1.0]})}) == 4     # a missing answer
    assert R.exit_code({}) == 4
