"""Stamp gate: is a message's header stamp on the same time base as the stream it belongs to?

Pure (no rclpy). Times are seconds of one epoch: the message stamp ``t`` and the receiving node's
clock ``now`` (ROS time: /clock under ``use_sim_time``, else wall time; ``None`` when unknown,
e.g. no /clock received yet). A gate keeps the last accepted stamp ``last`` of one stream and,
per message, returns a ``Verdict``:

1. ``t`` not finite -> ``REJECT_NON_FINITE``.
2. ``t - now > future_tolerance_s`` -> ``REJECT_FUTURE`` (a stamp ahead of the node's clock:
   +1 h, or a wall-time stamp among sim-time stamps when the node runs on sim time).
3. ``d = t - last``: ``-out_of_order_tolerance_s <= d <= max_jump_s`` -> ``ACCEPT``.
   ``d`` below that range (older) or above it (a forward jump; catches +1 h when the node runs on
   wall time and the sensors on sim time, where rule 2 cannot see it) -> the stamp is a
   *candidate* of a new time base: ``REJECT_OUT_OF_ORDER`` / ``REJECT_JUMP``, unless it is the
   ``confirm_count``-th consecutive candidate, each consistent with the previous one by the same
   range (``-out_of_order_tolerance_s <= t_k - t_{k-1} <= max_jump_s``): then ``RESET``, the
   stamp is accepted as the first of the new base (simulator restarted, clock jumped). Any
   accepted stamp clears the candidates, so one stray stamp never moves the base.

Independently of the verdict, ``offset`` is true when ``|t - now| > clock_offset_warn_s``
(the stamps and the node's clock are on different time bases: for a warn-once).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from .errors import ParameterError
from .schema import param

__all__ = ["StampGateParams", "StampGate", "Verdict", "Check"]


class Verdict(str, Enum):
    """Outcome of ``StampGate.check`` (``value`` is the counter / log name)."""

    ACCEPT = "accept"
    RESET = "reset"                          # accepted as the first stamp of a new time base
    REJECT_NON_FINITE = "non_finite"
    REJECT_FUTURE = "future"
    REJECT_OUT_OF_ORDER = "out_of_order"
    REJECT_JUMP = "jump"

    @property
    def accepted(self) -> bool:
        return self in (Verdict.ACCEPT, Verdict.RESET)


#: the rejection verdicts (counter keys are their ``value``)
REJECTIONS = (Verdict.REJECT_NON_FINITE, Verdict.REJECT_FUTURE, Verdict.REJECT_OUT_OF_ORDER,
              Verdict.REJECT_JUMP)


def _positive(key: str, value, allow_zero: bool = True, allow_inf: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(key, value, "must be a number")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ParameterError(key, value, "must be " + ("> 0" if not allow_zero else ">= 0")
                             + (" (inf allowed)" if allow_inf else " and finite"))
    return v


@dataclass(frozen=True)
class StampGateParams:
    """Tolerances of a stamp gate, s (``confirm_count``: messages)."""

    future_tolerance_s: float = param(1.0, "stamps further ahead of this node's clock are rejected, s",
                                      (0.0, 1e6), read_only=True, name="stamp_future_tolerance_s")
    out_of_order_tolerance_s: float = param(0.0, "stamps older than the topic's last accepted one by more are "
                                            "rejected, s", (0.0, 1e3), read_only=True,
                                            name="stamp_out_of_order_tolerance_s")
    max_jump_s: float = param(10.0, "IMU stamps further ahead of the last accepted one are held until "
                              "stamp_confirm_count confirm the jump, s (inf: never)", (1e-3, 1e9), read_only=True,
                              name="stamp_max_jump_s")
    clock_offset_warn_s: float = param(1.0, "stamps further from this node's clock are counted and warned once, s",
                                       (1e-3, 1e9), read_only=True, name="stamp_clock_offset_warn_s")
    confirm_count: int = param(5, "consecutive self-consistent out-of-range stamps that confirm a new time base "
                               "(reset)", (1, 1000), read_only=True, name="stamp_confirm_count")

    def __post_init__(self):
        object.__setattr__(self, "future_tolerance_s", _positive("future_tolerance_s", self.future_tolerance_s))
        object.__setattr__(self, "out_of_order_tolerance_s",
                           _positive("out_of_order_tolerance_s", self.out_of_order_tolerance_s))
        object.__setattr__(self, "max_jump_s", _positive("max_jump_s", self.max_jump_s, False, True))
        if self.max_jump_s <= self.out_of_order_tolerance_s:
            raise ParameterError("max_jump_s", self.max_jump_s, "must exceed out_of_order_tolerance_s")
        object.__setattr__(self, "clock_offset_warn_s",
                           _positive("clock_offset_warn_s", self.clock_offset_warn_s, False))
        n = self.confirm_count
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ParameterError("confirm_count", n, "must be an integer >= 1")


@dataclass(frozen=True)
class Check:
    """Result of one ``StampGate.check``."""

    verdict: Verdict
    offset: bool                 # |t - now| > clock_offset_warn_s (False when now is None)

    @property
    def accepted(self) -> bool:
        return self.verdict.accepted


class StampGate:
    """The gate of one stream (see the module docstring); ``last`` is the last accepted stamp, s."""

    def __init__(self, params: StampGateParams | None = None):
        self.params = params or StampGateParams()
        self.last: float | None = None
        self._cand: float | None = None      # last candidate stamp of a new base, s
        self._n = 0                          # consecutive consistent candidates so far

    def clear(self) -> None:
        """Forget the time base: the next finite, non-future stamp is accepted."""
        self.last, self._cand, self._n = None, None, 0

    def _in_step(self, d: float) -> bool:
        return -self.params.out_of_order_tolerance_s <= d <= self.params.max_jump_s

    def check(self, t: float, now: float | None = None) -> Check:
        """Verdict for stamp ``t`` (s) at node clock ``now`` (s or None); updates the gate."""
        p = self.params
        try:
            t = float(t)
        except (TypeError, ValueError):
            return Check(Verdict.REJECT_NON_FINITE, False)
        if not math.isfinite(t):
            return Check(Verdict.REJECT_NON_FINITE, False)
        known = now is not None and math.isfinite(now)
        offset = known and abs(t - now) > p.clock_offset_warn_s
        if known and t - now > p.future_tolerance_s:
            return Check(Verdict.REJECT_FUTURE, offset)
        if self.last is None or self._in_step(t - self.last):
            self.last, self._cand, self._n = t, None, 0
            return Check(Verdict.ACCEPT, offset)
        if self._cand is not None and self._in_step(t - self._cand):
            self._n += 1
        else:
            self._n = 1
        self._cand = t
        if self._n >= p.confirm_count:
            self.last, self._cand, self._n = t, None, 0
            return Check(Verdict.RESET, offset)
        return Check(Verdict.REJECT_OUT_OF_ORDER if t < self.last else Verdict.REJECT_JUMP, offset)
