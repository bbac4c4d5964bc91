"""The transport floor of `lauv bench` (lauv_bringup.transport): the floor's arithmetic, the
readers per topic from the nodes' matched counts, and one real measurement between processes."""
from __future__ import annotations

import pytest

from lauv_bringup.graph import readers_per_topic
from lauv_bringup.transport import floor_per_period, measure, write_cost

COSTS = {"reliable_1_reader": {"write_us": 100.0, "read_us": 110.0},
         "reliable_4_readers": {"write_us": 130.0, "read_us": 115.0},
         "best_effort_1_reader": {"write_us": 40.0, "read_us": 100.0},
         "best_effort_4_readers": {"write_us": 70.0, "read_us": 105.0}}


@pytest.mark.unit
def test_write_cost_interpolates_between_one_and_four_readers():
    assert write_cost(COSTS, True, 1) == 100.0
    assert write_cost(COSTS, True, 4) == 130.0
    assert write_cost(COSTS, True, 6) == pytest.approx(150.0)
    assert write_cost(COSTS, False, 2) == pytest.approx(50.0)


@pytest.mark.unit
def test_floor_sums_writes_and_reads_per_stream():
    streams = [(1.0, 4, True), (1.0, 8, False), (0.1, 2, True), (0.0, 3, True), (1.0, 0, True)]
    want = (130.0 + 4 * 110.0) + ((40.0 + 7 * 10.0) + 8 * 100.0) + 0.1 * (110.0 + 2 * 110.0)
    assert floor_per_period(COSTS, streams) == pytest.approx(want)


@pytest.mark.unit
def test_readers_per_topic_sums_over_writers():
    reports = {"a": {"pub": {"/t": 2, "/u": 1}, "sub": {"/v": 1}},
               "b": {"pub": {"/t": 3}, "sub": {}}, "c": {"sub": {"/t": 2}}}
    assert readers_per_topic(reports) == {"/t": 5, "/u": 1}


@pytest.mark.ros
def test_measure_between_processes(ros_domain):
    got = measure(ros_domain, n=150, readers=2, reliable=True, interval_s=0.002)
    assert "error" not in got, got
    assert got["sent"] == 150 and got["received_min"] == 150     # reliable: every message
    assert got["read_us"] > 0 and got["write_us"] > 0
