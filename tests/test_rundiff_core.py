"""unit tier: the per-topic max/RMS difference of two recordings (lauv_bringup.core.rundiff),
the comparison ``lauv rerun`` is to report."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_bringup.core.rundiff import format_diff, format_field_diffs, topic_diff

pytestmark = pytest.mark.unit


def test_identical_topics_are_bit_identical_with_zero_difference():
    rng = np.random.default_rng(3)
    a = {k * 20_000_000: rng.normal(size=4) for k in range(50)}
    d = topic_diff(a, {k: v.copy() for k, v in a.items()}, fields=["x", "y", "z", "psi"])
    assert d["paired"] == 50 and d["only_first"] == d["only_second"] == 0
    assert d["bit_identical"] is True and d["max_abs"] == 0.0 and d["rms"] == 0.0
    assert set(d["fields"]) == {"x", "y", "z", "psi"}


def test_max_and_rms_over_paired_messages_and_fields():
    a = {1: [0.0, 1.0], 2: [2.0, 3.0], 3: [9.0, 9.0]}
    b = {1: [0.0, 1.0], 2: [2.5, 1.0], 4: [0.0, 0.0]}
    d = topic_diff(a, b, fields=["u", "v"])
    assert (d["paired"], d["only_first"], d["only_second"]) == (2, 1, 1)
    assert d["bit_identical"] is False
    assert d["max_abs"] == 2.0
    assert d["rms"] == pytest.approx(math.sqrt((0.25 + 4.0) / 4))
    assert d["fields"]["u"] == pytest.approx({"max_abs": 0.5, "rms": math.sqrt(0.25 / 2),
                                              "differing": 1, "first_differing_ns": 2})
    assert d["fields"]["v"] == pytest.approx({"max_abs": 2.0, "rms": math.sqrt(4.0 / 2),
                                              "differing": 1, "first_differing_ns": 2})
    assert d["differing"] == 1 and d["first_differing_ns"] == 2
    # one ulp is a difference of bits, however small
    e = topic_diff({1: [1.0]}, {1: [np.nextafter(1.0, 2.0)]})
    assert e["bit_identical"] is False and 0.0 < e["max_abs"] < 1e-15


def test_differing_counts_and_first_stamp_per_topic_and_field():
    a = {k: [float(k), 1.0] for k in (10, 20, 30, 40)}
    b = {10: [10.0, 1.0], 20: [20.0, 1.5], 30: [30.5, 1.0], 40: [40.0, 1.0]}
    d = topic_diff(a, b, fields=["s", "t"])
    assert d["differing"] == 2 and d["first_differing_ns"] == 20
    assert (d["fields"]["s"]["differing"], d["fields"]["s"]["first_differing_ns"]) == (1, 30)
    assert (d["fields"]["t"]["differing"], d["fields"]["t"]["first_differing_ns"]) == (1, 20)
    same = topic_diff(a, dict(a))
    assert same["differing"] == 0 and same["first_differing_ns"] is None
    # an angle difference far below pi is not rounded away by the wrap
    w = topic_diff({1: [3.0]}, {1: [3.0 + 4e-16]}, wrap=[0])
    assert w["max_abs"] > 0.0 and w["fields"]["0"]["differing"] == 1
    assert "field" in format_field_diffs({"nav": d}) and format_field_diffs({"nav": same}) == ""


def test_angles_wrap_and_nan_pairs_count_as_equal():
    d = topic_diff({1: [math.pi - 0.01, 0.0]}, {1: [-math.pi + 0.01, 0.0]}, wrap=[0])
    assert d["max_abs"] == pytest.approx(0.02)
    n = topic_diff({1: [math.nan, 1.0]}, {1: [math.nan, 1.0]})
    assert n["max_abs"] == 0.0 and n["bit_identical"] is True
    assert topic_diff({}, {1: [0.0]})["max_abs"] is None
    with pytest.raises(ValueError, match="field counts"):
        topic_diff({1: [0.0]}, {1: [0.0, 1.0]})


def test_format_has_one_row_per_topic():
    text = format_diff({"nav/odometry": topic_diff({1: [0.0]}, {1: [1e-3]}), "actuators/rudder": topic_diff({}, {})})
    lines = text.splitlines()
    assert len(lines) == 3 and "1.000e-03" in lines[1] and lines[1].rstrip().endswith("no")
    assert lines[2].rstrip().endswith("-")
