"""Loss from DDS publication sequence numbers when several publishers share a topic.

Each publisher (DDS writer) numbers its samples 1, 2, 3, ... and delivers them in that order,
but the message info rclpy hands a subscriber carries the number without the publisher's
identity. :class:`SequenceStreams` therefore infers the publishers from continuity: a number
``s`` continues the stream whose last number is ``s - 1``; otherwise it opens a new stream
while there are fewer streams than publishers on the graph (a publisher seen for the first
time: numbers published before it matched are not loss), or else continues, with a gap of
``s - last - 1`` messages, the stream whose last number is the largest below ``s`` (with
several streams in a gap at once the split between them may be wrong, the total is not).
Streams beyond the publisher count, the least recently continued first, are forgotten (a
publisher that left). With one publisher this is the plain gap count.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class _Stream:
    last: int
    used: int  # observation index of the last continuation (recency)


@dataclass
class SequenceStreams:
    """Per-topic tracker; :meth:`observe` returns the messages missing before ``seq``."""

    streams: list = field(default_factory=list)
    gaps: int = 0          # messages missing, all streams
    opened: int = 0        # streams opened (publishers seen)
    _n: int = 0

    def observe(self, seq: int, publishers) -> tuple[int, bool]:
        """Account for publication sequence number ``seq``; ``publishers()`` (called only when
        ``seq`` continues no stream) is the number of publishers now on the topic. Returns
        (messages missing before ``seq``, whether ``seq`` opened a new stream)."""
        self._n += 1
        for st in self.streams:
            if st.last == seq - 1:
                st.last, st.used = seq, self._n
                return 0, False
        n_pub = max(int(publishers()), 1)
        if len(self.streams) > n_pub:   # publishers left: forget the stalest streams
            self.streams.sort(key=lambda st: st.used)
            del self.streams[:len(self.streams) - n_pub]
        below = [st for st in self.streams if st.last < seq]
        if len(self.streams) < n_pub or not below:
            self.streams.append(_Stream(seq, self._n))
            self.opened += 1
            return 0, True
        st = max(below, key=lambda s: s.last)
        gap = seq - st.last - 1
        st.last, st.used = seq, self._n
        self.gaps += gap
        return gap, False
