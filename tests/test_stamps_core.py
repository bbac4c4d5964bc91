"""lauv_msgs_py.core.stamps: the stamp gate, one rule per test, with numbers."""
import math

import pytest

from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.stamps import StampGate, StampGateParams, Verdict

pytestmark = pytest.mark.unit

P = StampGateParams(future_tolerance_s=0.5, out_of_order_tolerance_s=0.01, max_jump_s=10.0,
                    clock_offset_warn_s=1.0, confirm_count=3)


def _stream(gate, t0, n, dt=0.02, now_lead=0.0):
    """n stamps t0, t0 + dt, ... with the node clock now_lead ahead; the verdicts."""
    out = []
    for k in range(n):
        t = t0 + k * dt
        out.append(gate.check(t, t + now_lead).verdict)
    return out


def test_defaults():
    p = StampGateParams()
    assert (p.future_tolerance_s, p.out_of_order_tolerance_s, p.max_jump_s, p.clock_offset_warn_s,
            p.confirm_count) == (1.0, 0.0, 10.0, 1.0, 5)


@pytest.mark.parametrize("kw,key", [
    ({"future_tolerance_s": -0.1}, "future_tolerance_s"),
    ({"out_of_order_tolerance_s": math.nan}, "out_of_order_tolerance_s"),
    ({"max_jump_s": 0.0}, "max_jump_s"),
    ({"max_jump_s": 0.005, "out_of_order_tolerance_s": 0.01}, "max_jump_s"),
    ({"clock_offset_warn_s": 0.0}, "clock_offset_warn_s"),
    ({"confirm_count": 0}, "confirm_count"),
    ({"confirm_count": 2.0}, "confirm_count"),
    ({"future_tolerance_s": True}, "future_tolerance_s"),
])
def test_bad_parameters_name_the_key(kw, key):
    with pytest.raises(ParameterError) as e:
        StampGateParams(**kw)
    assert e.value.key == key


def test_monotonic_stream_accepted_and_last_tracks_it():
    g = StampGate(P)
    assert _stream(g, 100.0, 50) == [Verdict.ACCEPT] * 50
    assert g.last == pytest.approx(100.98)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "x", None])
def test_non_finite_rejected_and_state_kept(bad):
    g = StampGate(P)
    g.check(5.0, 5.0)
    c = g.check(bad, 5.0)
    assert c.verdict is Verdict.REJECT_NON_FINITE and not c.accepted and not c.offset
    assert g.last == 5.0
    assert g.check(5.02, 5.02).verdict is Verdict.ACCEPT


def test_future_beyond_tolerance_rejected():
    g = StampGate(P)
    assert g.check(10.0, 10.0).verdict is Verdict.ACCEPT
    assert g.check(10.49, 10.0).verdict is Verdict.ACCEPT           # 0.49 s ahead: inside
    c = g.check(10.0 + 3600.0, 10.0)                                 # +1 h
    assert c.verdict is Verdict.REJECT_FUTURE and c.offset
    assert g.check(10.53, 10.02).verdict is Verdict.REJECT_FUTURE   # 0.51 s ahead
    assert g.last == 10.49


def test_wall_stamp_among_sim_stamps_on_sim_clock_is_future():
    g = StampGate(P)
    _stream(g, 20.0, 10)
    c = g.check(1.8e9, 20.2)                                         # wall time, node on /clock
    assert c.verdict is Verdict.REJECT_FUTURE
    assert g.check(20.2, 20.2).verdict is Verdict.ACCEPT


def test_future_stamps_never_confirm_a_new_base():
    g = StampGate(P)
    g.check(1.0, 1.0)
    for k in range(20):                                              # a whole wall-stamped stream
        assert g.check(1.8e9 + 0.02 * k, 1.0 + 0.02 * k).verdict is Verdict.REJECT_FUTURE
    assert g.last == 1.0


def test_unknown_clock_skips_future_and_offset():
    g = StampGate(P)
    c = g.check(3600.0, None)
    assert c.verdict is Verdict.ACCEPT and not c.offset


def test_out_of_order_beyond_tolerance_rejected_inside_accepted():
    g = StampGate(P)
    g.check(50.0, 50.0)
    assert g.check(49.995, 50.0).verdict is Verdict.ACCEPT           # 5 ms older: within 10 ms
    c = g.check(49.9, 50.0)                                           # 95 ms older than 49.995
    assert c.verdict is Verdict.REJECT_OUT_OF_ORDER and not c.offset
    assert g.last == 49.995
    assert g.check(50.02, 50.02).verdict is Verdict.ACCEPT


def test_zero_tolerance_rejects_any_older_stamp_but_not_a_repeat():
    g = StampGate(StampGateParams(out_of_order_tolerance_s=0.0))
    g.check(7.0, 7.0)
    assert g.check(7.0, 7.0).verdict is Verdict.ACCEPT               # same stamp: d = 0
    assert g.check(6.999999, 7.0).verdict is Verdict.REJECT_OUT_OF_ORDER


def test_consistent_jump_back_is_confirmed_as_reset():
    """Simulator restarted: 60 s -> 0 s; the 3rd consecutive consistent stamp resets."""
    g = StampGate(P)
    _stream(g, 40.0, 1000)                                           # up to 59.98 s
    v = _stream(g, 0.02, 5)                                           # node clock restarted with it
    assert v == [Verdict.REJECT_OUT_OF_ORDER, Verdict.REJECT_OUT_OF_ORDER, Verdict.RESET,
                 Verdict.ACCEPT, Verdict.ACCEPT]
    assert g.last == pytest.approx(0.1)


def test_inconsistent_old_stamps_never_reset():
    """Old stamps scattered (each more than the tolerance older than the previous candidate)
    are not a new time base: every one is rejected, the base stays."""
    g = StampGate(P)
    g.check(100.0, 100.0)
    for t in (90.0, 80.0, 70.0, 60.0, 50.0, 40.0):
        assert g.check(t, 100.0).verdict is Verdict.REJECT_OUT_OF_ORDER
    assert g.last == 100.0


def test_accepted_stamp_breaks_the_candidate_chain():
    g = StampGate(P)
    g.check(100.0, 100.0)
    assert g.check(1.0, 100.0).verdict is Verdict.REJECT_OUT_OF_ORDER
    assert g.check(1.02, 100.0).verdict is Verdict.REJECT_OUT_OF_ORDER
    assert g.check(100.02, 100.02).verdict is Verdict.ACCEPT        # the chain is broken
    assert g.check(1.04, 100.04).verdict is Verdict.REJECT_OUT_OF_ORDER   # counts from 1 again
    assert g.check(1.06, 100.06).verdict is Verdict.REJECT_OUT_OF_ORDER
    assert g.check(1.08, 100.08).verdict is Verdict.RESET


def test_lone_forward_jump_held_and_dropped():
    """Node on wall time, sensors on sim time: +1 h is not in the node clock's future; the
    forward-jump rule holds it, the next normal stamp clears it."""
    g = StampGate(P)
    wall = 1.8e9
    _stream(g, 10.0, 10, now_lead=wall)
    c = g.check(10.2 + 3600.0, wall)
    assert c.verdict is Verdict.REJECT_JUMP and c.offset
    assert g.check(10.2, wall + 0.2).verdict is Verdict.ACCEPT
    assert g.last == pytest.approx(10.2)
    c = g.check(1.8e9 + 0.3, wall)                                    # a wall stamp among sim stamps
    assert c.verdict is Verdict.REJECT_JUMP
    assert g.check(10.22, wall + 0.22).verdict is Verdict.ACCEPT


def test_confirmed_forward_jump_resets():
    g = StampGate(P)
    g.check(10.0, None)
    v = [g.check(10.0 + 60.0 + 0.02 * k, None).verdict for k in range(4)]
    assert v == [Verdict.REJECT_JUMP, Verdict.REJECT_JUMP, Verdict.RESET, Verdict.ACCEPT]


def test_jump_just_below_threshold_accepted():
    g = StampGate(P)
    g.check(10.0, None)
    assert g.check(19.99, None).verdict is Verdict.ACCEPT            # 9.99 s < 10 s
    assert g.check(30.0, None).verdict is Verdict.REJECT_JUMP        # 10.01 s


def test_infinite_max_jump_never_holds_forward_steps():
    g = StampGate(StampGateParams(max_jump_s=math.inf))
    g.check(0.0, None)
    assert g.check(1e6, None).verdict is Verdict.ACCEPT


def test_offset_flag_at_one_second():
    g = StampGate(P)
    assert not g.check(10.0, 10.99).offset                           # 0.99 s
    assert g.check(10.02, 11.03).offset                              # 1.01 s behind
    assert g.check(10.04, 1.8e9).offset and g.last == 10.04          # accepted, flagged


def test_confirm_count_one_resets_at_once():
    g = StampGate(StampGateParams(confirm_count=1))
    g.check(100.0, None)
    assert g.check(0.0, None).verdict is Verdict.RESET and g.last == 0.0


def test_clear_forgets_the_base():
    g = StampGate(P)
    g.check(100.0, 100.0)
    g.check(1.0, 1.0)
    g.clear()
    assert g.last is None
    assert g.check(1.02, 1.02).verdict is Verdict.ACCEPT
