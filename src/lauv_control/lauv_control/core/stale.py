"""Freshness of the estimate and the stale-estimate policy of the controller nodes (no rclpy).

Times are seconds on the controller node's clock (ROS time: /clock under ``use_sim_time``);
stamps are the estimate's ``header.stamp`` as integer nanoseconds.

Freshness (:class:`FreshnessGate`, one per nav/odometry stream). An estimate is FRESH, and used for
control, when

1. its stamp ADVANCES: a repeated or older stamp (a frozen estimator still publishing, a
   duplicate) is rejected and counted, so a stream that keeps arriving with a frozen stamp ages
   like a stream that stopped;
2. it is not from the future: a stamp more than ``future_tol_s`` ahead of the node clock, or
   of the newest accepted stamp where that is later, is rejected and counted. (A node's
   simulated clock is only as new as the last /clock message it has processed, which under
   load can lag the estimate stream by seconds while the estimates keep arriving in order;
   stamps advancing from an accepted one are therefore not held against that lag. A first
   stamp must be within ``future_tol_s`` of the node clock.)
3. it is not LATE: while the node clock and the stamps agree, ``d <= hold_s`` (a late estimate
   is counted and not used, though its stamp becomes the newest).

The age of the newest fresh estimate, the input of the stale policy, is

    a = now - stamp        while the node clock and the stamps agree,
    a = now - arrival      while they disagree (clock mismatch).

They agree once an accepted stamp is within ``CLOCK_AGREE_S`` of the node clock, and disagree
while none ever was (``d >= CLOCK_AGREE_S`` before any agreement: typically a node on the wall
clock reading simulated stamps; fix: ``-p use_sim_time:=true``). After agreement a large ``d``
is a late estimate, not a mismatch, so it goes stale by its stamp. If the node clock jumps
backwards (a restarted simulation) the gate forgets the stream and starts over.

Stale policy (:class:`StaleMonitor`, thresholds :class:`StalePolicy`), on the age a of the
newest fresh estimate:

- NORMAL, ``a <= hold_s``: one command computed per fresh estimate.
- HOLD, ``hold_s < a <= timeout_s``: the last command is held (re-sent at the control rate)
  and the controller state kept: a short dropout or a late message does not stop the vehicle.
- NEUTRAL, ``a > timeout_s`` (or no estimate yet): fins 0 rad and propeller at the safe rpm
  (default 0). The LAUV is positively buoyant: with the propeller stopped and the fins neutral
  it slows down and floats up to the surface, where it can be located and recovered, instead of
  driving on without knowing where it is. Entering NEUTRAL from NORMAL/HOLD is one stale
  EVENT: the node logs one warning, counts it and resets the controller state (reference
  filter, integrators, disturbance estimate), so control restarts from the measured state.
- Recovery: the next fresh estimate returns to NORMAL (the node logs it and the outage's
  length). From NEUTRAL only NORMAL is reachable (there is no command to hold).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from lauv_msgs_py.core.errors import ParameterError

#: |now - stamp| (s) within which the node clock and the estimate stamps are taken to agree
CLOCK_AGREE_S = 1.0

#: rejection reasons of FreshnessGate (keys of ``FreshnessGate.rejected``)
REPEATED = "repeated_or_older_stamp"
FUTURE = "future_stamp"
LATE = "late"
NO_CLOCK = "no_clock"


class Mode(enum.Enum):
    NORMAL = "normal"
    HOLD = "hold"
    NEUTRAL = "neutral"


def _check(key: str, value, lo: float = 0.0) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not value > lo:
        raise ParameterError(key, value, f"must be finite and > {lo:g} s")


@dataclass(frozen=True)
class StalePolicy:
    """Thresholds of the stale policy, s (node parameters ``stale_hold_s``, ``stale_timeout_s``,
    ``stamp_future_tol_s``); ``0 < hold_s < timeout_s``, ``future_tol_s > 0``."""

    hold_s: float = 0.5
    timeout_s: float = 2.0
    future_tol_s: float = 1.0

    def __post_init__(self):
        _check("stale_hold_s", self.hold_s)
        _check("stale_timeout_s", self.timeout_s)
        _check("stamp_future_tol_s", self.future_tol_s)
        if not self.hold_s < self.timeout_s:
            raise ParameterError("stale_hold_s", self.hold_s,
                                 f"must be < stale_timeout_s = {self.timeout_s:g} s")


def check_stale_rpm(rpm, rpm_max: float) -> float:
    """The propeller command of NEUTRAL (rpm), validated to [0, rpm_max]."""
    if isinstance(rpm, bool) or not isinstance(rpm, (int, float)) or not math.isfinite(rpm) \
            or not 0.0 <= rpm <= rpm_max:
        raise ParameterError("stale_rpm", rpm, f"must be finite and in [0, {rpm_max:g}] rpm")
    return float(rpm)


class FreshnessGate:
    """Judges each estimate by its stamp (module doc) and keeps the age of the newest fresh one.

    ``offer(stamp_ns, now_ns)`` returns None for a FRESH estimate (use it for control) or the
    reason it is not used: NO_CLOCK (node time 0: simulated time and no /clock yet), FUTURE,
    REPEATED (all three discarded), LATE (its stamp advanced, so it becomes the newest, but it
    was already older than ``hold_s`` on arrival). ``age(now_ns)``
    is the age of the newest fresh estimate, the input of :class:`StaleMonitor`: late
    estimates do not refresh it, so a stream that keeps arriving late still goes stale.
    State: ``clock`` (None = unknown, True = agree, False = mismatch: ages by arrival time).
    Counters: ``rejected[reason]``, ``by_arrival`` (accepted while the clocks disagree),
    ``clock_resets`` (the node clock jumped backwards).
    """

    def __init__(self, policy: StalePolicy):
        self.policy = policy
        self.rejected = {REPEATED: 0, FUTURE: 0, LATE: 0, NO_CLOCK: 0}
        self.by_arrival = 0
        self.clock_resets = 0
        self.forget()

    def forget(self) -> None:
        self.last_stamp_ns = None      # newest accepted (fresh or late) stamp
        self.last_arrival_ns = None    # node time of its arrival
        self.fresh_ref_ns = None       # stamp (clocks agree) or arrival (mismatch) of the newest fresh one
        self.clock = None
        self.offset_s = 0.0            # now - stamp of the newest accepted estimate, s

    def offer(self, stamp_ns: int, now_ns: int) -> str | None:
        if now_ns <= 0:                # ROS time 0: use_sim_time and no /clock received yet
            self.rejected[NO_CLOCK] += 1
            return NO_CLOCK
        if self.last_arrival_ns is not None and now_ns < self.last_arrival_ns:
            self.forget()
            self.clock_resets += 1
        d = (now_ns - stamp_ns) * 1e-9
        ref_ns = now_ns if self.last_stamp_ns is None else max(now_ns, self.last_stamp_ns)
        if (stamp_ns - ref_ns) * 1e-9 > self.policy.future_tol_s:
            self.rejected[FUTURE] += 1
            return FUTURE
        if self.last_stamp_ns is not None and stamp_ns <= self.last_stamp_ns:
            self.rejected[REPEATED] += 1
            return REPEATED
        if self.clock is not True and d >= CLOCK_AGREE_S:
            self.clock = False
            self.by_arrival += 1
        else:
            self.clock = True
        self.last_stamp_ns, self.last_arrival_ns, self.offset_s = stamp_ns, now_ns, d
        if self.clock and d > self.policy.hold_s:
            self.rejected[LATE] += 1
            return LATE
        self.fresh_ref_ns = stamp_ns if self.clock else now_ns
        return None

    def age(self, now_ns: int) -> float | None:
        """Age (s) of the newest fresh estimate at ``now_ns``; None before any (or if the node
        clock is now before the newest arrival: it jumped back, ``offer`` will forget)."""
        if self.fresh_ref_ns is None or now_ns < self.last_arrival_ns:
            return None
        return (now_ns - self.fresh_ref_ns) * 1e-9


class StaleMonitor:
    """The stale policy as a state machine: ``step(age_s) -> Mode`` (see the module doc).

    Counters: ``events`` (entries into NEUTRAL from NORMAL/HOLD), ``holds`` (entries into HOLD).
    After each step ``previous`` is the mode before it and ``recovered`` tells whether this step
    returned to NORMAL after a HOLD or a stale event (not at the first estimate).
    """

    def __init__(self, policy: StalePolicy):
        self.policy = policy
        self.mode = Mode.NEUTRAL
        self.previous = Mode.NEUTRAL
        self.started = False        # NORMAL reached at least once
        self.recovered = False
        self.events = 0
        self.holds = 0

    def step(self, age_s: float | None) -> Mode:
        p = self.policy
        prev = self.mode
        if age_s is None or age_s > p.timeout_s:
            new = Mode.NEUTRAL
        elif age_s <= p.hold_s:
            new = Mode.NORMAL
        else:
            new = Mode.NEUTRAL if prev is Mode.NEUTRAL else Mode.HOLD
        if new is Mode.NEUTRAL and prev is not Mode.NEUTRAL:
            self.events += 1
        if new is Mode.HOLD and prev is not Mode.HOLD:
            self.holds += 1
        self.recovered = new is Mode.NORMAL and prev is not Mode.NORMAL and self.started
        if new is Mode.NORMAL:
            self.started = True
        self.previous, self.mode = prev, new
        return new
