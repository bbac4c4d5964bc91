"""Lockstep order of the observer's sensor messages (one home: the node's guard and the twin).

Queue entries are tuples ``(stamp_s, order, arrival, ...)`` with order GPS < DVL < DEPTH < IMU.
A batch is applied when IMU k is in: every queued entry sorted by (stamp, order, arrival), except
GPS and DVL entries stamped at or after the newest IMU's stamp, which wait for the next batch
(published just before IMU k by other writers, they may arrive before or after it; applied always
one period later, the estimate does not depend on that race). So period k applies: the commands of
period k-1 (on arrival, at the estimate's time t_{k-1}), GPS and DVL of t_{k-1}, depth k, IMU k.
"""
from __future__ import annotations

#: lockstep queue order of the sensor messages of one stamp (applied in this order)
GPS, DVL, DEPTH, IMU = 0, 1, 2, 3


def lockstep_batch(queue: list) -> tuple[list, list]:
    """(entries to apply now, sorted; entries kept for the next batch)."""
    t_imu = max((e[0] for e in queue if e[1] == IMU), default=None)

    def later(e) -> bool:
        return t_imu is not None and e[1] in (GPS, DVL) and e[0] >= t_imu

    now = sorted((e for e in queue if not later(e)), key=lambda e: e[:3])
    return now, [e for e in queue if later(e)]
