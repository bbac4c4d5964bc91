"""Counts of rejected inputs per topic and per reason, and when to log them (pure, no rclpy).

Every rejection is counted under (topic, reason). It is logged at once when its (topic, reason)
is new, even inside the throttle window of another one; after that at most once per
``throttle_s`` per (topic, reason), with the count so far. So two different bad inputs within
a second are both logged, and a flood of one kind gives one line per ``throttle_s``. A topic
with more than ``max_reasons`` distinct reasons (reasons built from free text) logs the further
new ones throttled like repeats, so free text cannot flood the log.
"""
from __future__ import annotations

import time
from typing import Callable


class Rejections:
    """Counter and log gate; ``add(topic, reason)`` -> (count of that pair, log it now?)."""

    def __init__(self, throttle_s: float = 2.0, clock: Callable[[], float] = time.monotonic,
                 max_reasons: int = 16):
        self.throttle_s = float(throttle_s)
        self.clock = clock
        self.max_reasons = int(max_reasons)
        self.counts: dict[tuple[str, str], int] = {}
        self._last_log: dict[tuple[str, str], float] = {}
        self._topic_last_log: dict[str, float] = {}

    def add(self, topic: str, reason: str) -> tuple[int, bool]:
        key = (topic, reason)
        n = self.counts.get(key, 0) + 1
        self.counts[key] = n
        now = self.clock()
        if n == 1 and sum(1 for t, _ in self.counts if t == topic) <= self.max_reasons:
            log = True
        else:
            last = self._last_log.get(key) if n > 1 else self._topic_last_log.get(topic)
            log = last is None or now - last >= self.throttle_s
        if log:
            self._last_log[key] = now
            self._topic_last_log[topic] = now
        return n, log

    def total(self, topic: str | None = None) -> int:
        """Rejections of ``topic`` (all topics if None)."""
        return sum(n for (t, _), n in self.counts.items() if topic is None or t == topic)

    def by_topic(self) -> dict[str, dict[str, int]]:
        """{topic: {reason: count}}, sorted."""
        out: dict[str, dict[str, int]] = {}
        for (t, r), n in sorted(self.counts.items()):
            out.setdefault(t, {})[r] = n
        return out

    def summary(self) -> str:
        """``setpoint/depth: 2 out of range, 1 not finite; ...`` or ``none``."""
        parts = [f"{t}: " + ", ".join(f"{n} {r}" for r, n in d.items()) for t, d in self.by_topic().items()]
        return "; ".join(parts) if parts else "none"
