"""Unit tests of lauv_control.core.stale: thresholds validation, the stale-policy state machine
(NORMAL -> HOLD -> NEUTRAL -> recovery, events counted once per outage) and the stamp gate
(repeated/older, future, late, clock mismatch, clock jump), all with explicit numbers."""
from __future__ import annotations

import math

import pytest

from lauv_control.core.stale import (CLOCK_AGREE_S, FUTURE, LATE, NO_CLOCK, REPEATED, Mode,
                                     StaleMonitor, StalePolicy, FreshnessGate, check_stale_rpm)
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.unit

S = 1_000_000_000          # ns per s
T0 = 1_000 * S             # an arbitrary node time (ns)


def test_policy_defaults_and_validation():
    p = StalePolicy()
    assert (p.hold_s, p.timeout_s, p.future_tol_s) == (0.5, 2.0, 1.0)
    for kw, key in [({"hold_s": 2.0}, "stale_hold_s"), ({"hold_s": 3.0}, "stale_hold_s"),
                    ({"hold_s": 0.0}, "stale_hold_s"), ({"hold_s": math.nan}, "stale_hold_s"),
                    ({"timeout_s": -1.0}, "stale_timeout_s"), ({"timeout_s": math.inf}, "stale_timeout_s"),
                    ({"future_tol_s": 0.0}, "stamp_future_tol_s"), ({"hold_s": True}, "stale_hold_s")]:
        with pytest.raises(ParameterError) as e:
            StalePolicy(**kw)
        assert e.value.key == key, kw
    with pytest.raises(ParameterError, match="stale_timeout_s = 2"):
        StalePolicy(hold_s=2.5)
    assert StalePolicy(hold_s=0.1, timeout_s=0.2).timeout_s == 0.2


def test_stale_rpm_validated():
    assert check_stale_rpm(0.0, 1700.0) == 0.0
    assert check_stale_rpm(300, 1700.0) == 300.0
    for bad in (-1.0, 1700.5, math.nan, True, "0"):
        with pytest.raises(ParameterError) as e:
            check_stale_rpm(bad, 1700.0)
        assert e.value.key == "stale_rpm"


def test_monitor_hold_neutral_recovery_with_numbers():
    m = StaleMonitor(StalePolicy(hold_s=0.5, timeout_s=2.0))
    assert m.mode is Mode.NEUTRAL
    assert m.step(None) is Mode.NEUTRAL and m.events == 0          # start-up: no estimate, no event
    assert m.step(0.01) is Mode.NORMAL and not m.recovered          # first estimate: not a recovery
    expected = [(0.5, Mode.NORMAL), (0.5001, Mode.HOLD), (1.0, Mode.HOLD), (2.0, Mode.HOLD),
                (2.0001, Mode.NEUTRAL), (5.0, Mode.NEUTRAL), (1.5, Mode.NEUTRAL)]   # nothing to hold
    for age, mode in expected:
        assert m.step(age) is mode, age
    assert (m.events, m.holds) == (1, 1)
    assert m.step(0.0) is Mode.NORMAL and m.recovered and m.previous is Mode.NEUTRAL
    assert m.step(0.02) is Mode.NORMAL and not m.recovered
    # a short dropout: hold, then back without an event
    assert m.step(0.7) is Mode.HOLD and m.step(0.01) is Mode.NORMAL and m.recovered
    assert (m.events, m.holds) == (1, 2)
    # straight from NORMAL past the timeout (e.g. a long executor stall): one event, no hold
    assert m.step(3.0) is Mode.NEUTRAL and m.previous is Mode.NORMAL
    assert m.step(4.0) is Mode.NEUTRAL
    assert (m.events, m.holds) == (2, 2)
    assert m.step(None) is Mode.NEUTRAL and m.events == 2           # still the same outage


def test_gate_fresh_repeated_older_and_age():
    g = FreshnessGate(StalePolicy(hold_s=0.5, timeout_s=2.0))
    assert g.age(T0) is None
    assert g.offer(T0 - 3_000_000, T0) is None and g.clock is True  # 3 ms old: fresh
    assert g.age(T0 + 100_000_000) == pytest.approx(0.103)          # by the stamp
    assert g.offer(T0 - 3_000_000, T0 + 20_000_000) == REPEATED     # frozen stamp
    assert g.offer(T0 - 4_000_000, T0 + 40_000_000) == REPEATED     # older
    assert g.rejected == {REPEATED: 2, FUTURE: 0, LATE: 0, NO_CLOCK: 0}
    assert g.age(T0 + 1_000_000_000) == pytest.approx(1.003)        # rejected ones do not refresh it
    assert g.offer(T0 + 17_000_000, T0 + 1_000_000_000) == LATE     # advanced, 0.983 s old
    assert g.last_stamp_ns == T0 + 17_000_000 and g.rejected[LATE] == 1
    assert g.age(T0 + 1_000_000_000) == pytest.approx(1.003)        # late ones neither
    assert g.offer(T0 + 17_000_000, T0 + 1_010_000_000) == REPEATED  # the late stamp is the newest
    assert g.offer(T0 + 990_000_000, T0 + 1_010_000_000) is None
    assert g.age(T0 + 1_010_000_000) == pytest.approx(0.02)


def test_gate_future_stamp_rejected_and_does_not_poison_the_stream():
    g = FreshnessGate(StalePolicy(future_tol_s=0.1))        # tighter than the default 1 s
    assert g.offer(T0, T0) is None
    assert g.offer(T0 + 3600 * S, T0 + 20_000_000) == FUTURE          # +1 h
    assert g.offer(T0 + 150_000_000, T0 + 20_000_000) == FUTURE       # 0.13 s ahead
    assert g.offer(T0 + 100_000_000, T0 + 20_000_000) is None         # 0.08 s ahead: within tolerance
    assert g.rejected[FUTURE] == 2 and g.last_stamp_ns == T0 + 100_000_000
    assert g.age(T0 + 20_000_000) == pytest.approx(-0.08)             # NORMAL for the monitor
    assert g.offer(T0 + 140_000_000, T0 + 40_000_000) is None


def test_gate_before_the_node_clock_started():
    g = FreshnessGate(StalePolicy())
    assert g.offer(20_000_000, 0) == NO_CLOCK                         # use_sim_time, no /clock yet
    assert g.rejected[NO_CLOCK] == 1 and g.last_stamp_ns is None and g.age(0) is None
    assert g.offer(40_000_000, 40_000_000) is None


def test_gate_node_clock_lagging_behind_the_stream():
    """A node clock frozen (no /clock processed) while estimates keep coming 20 ms apart: they
    advance from the newest accepted stamp and are used; a jump beyond the tolerance is not."""
    g = FreshnessGate(StalePolicy(hold_s=0.5, future_tol_s=0.1))
    assert g.offer(T0, T0) is None
    for k in range(1, 51):                                            # 1 s of stamps, clock frozen
        assert g.offer(T0 + k * 20_000_000, T0) is None, k
    assert g.age(T0) == pytest.approx(-1.0)                           # NORMAL for the monitor
    assert g.offer(T0 + 1_300_000_000, T0) == FUTURE                  # 0.3 s beyond the newest
    assert g.offer(T0 + 3600 * S, T0) == FUTURE
    assert g.rejected[FUTURE] == 2 and g.last_stamp_ns == T0 + 1_000_000_000
    assert g.age(T0 + 1_600_000_000) == pytest.approx(0.6)            # the clock catches up


def test_gate_clock_mismatch_falls_back_to_arrival_time():
    g = FreshnessGate(StalePolicy(hold_s=0.5))
    wall = 1_700_000_000 * S
    assert g.offer(5 * S, wall) is None                               # sim stamps, wall clock
    assert g.clock is False and g.by_arrival == 1
    assert g.offset_s == pytest.approx(1_699_999_995.0)
    assert g.age(wall + 300_000_000) == pytest.approx(0.3)            # by arrival
    assert g.offer(5 * S + 20_000_000, wall + 300_000_000) is None    # not LATE: arrival age 0
    assert g.offer(5 * S + 20_000_000, wall + 320_000_000) == REPEATED  # stamps still compared
    assert g.by_arrival == 2 and g.age(wall + 900_000_000) == pytest.approx(0.6)
    # the clocks come to agree (e.g. the node was given /clock): judged by the stamp from then on
    assert g.offer(wall + 880_000_000, wall + 900_000_000) is None and g.clock is True
    assert g.age(wall + 1_000_000_000) == pytest.approx(0.12)
    # once they agreed, a stamp 1.5 s behind is a late estimate, not a mismatch
    assert g.offer(wall + 890_000_000, wall + 2_390_000_000) == LATE and g.clock is True
    assert g.by_arrival == 2 and CLOCK_AGREE_S == 1.0


def test_gate_forgets_the_stream_when_the_clock_jumps_back():
    g = FreshnessGate(StalePolicy())
    assert g.offer(100 * S, 100 * S) is None
    assert g.age(50 * S) is None                                      # clock jumped back: unknown
    assert g.offer(2 * S, 2 * S) is None                              # a restarted simulation
    assert g.clock_resets == 1 and g.rejected[REPEATED] == 0
    assert g.age(2 * S + 10_000_000) == pytest.approx(0.01)


def test_gate_and_monitor_frozen_estimate_goes_stale():
    """A stream still arriving at 50 Hz with a frozen stamp: hold after 0.5 s, neutral after 2 s."""
    p = StalePolicy(hold_s=0.5, timeout_s=2.0)
    g, m = FreshnessGate(p), StaleMonitor(p)
    modes = []
    for k in range(200):                                              # 4 s at 50 Hz
        now = T0 + k * 20_000_000
        stamp = now - 5_000_000 if k < 50 else T0 + 49 * 20_000_000 - 5_000_000
        g.offer(stamp, now)
        modes.append(m.step(g.age(now)))
    assert g.rejected[REPEATED] == 150
    assert modes[:50] == [Mode.NORMAL] * 50
    # age of the frozen stamp at tick k: (k - 49) * 0.02 + 0.005
    first_hold = modes.index(Mode.HOLD)
    first_neutral = modes.index(Mode.NEUTRAL)
    assert first_hold == 74 and first_neutral == 149                 # 0.505 s and 2.005 s
    assert set(modes[first_hold:first_neutral]) == {Mode.HOLD}
    assert set(modes[first_neutral:]) == {Mode.NEUTRAL}
    assert (m.events, m.holds) == (1, 1)
