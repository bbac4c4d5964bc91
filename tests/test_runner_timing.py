"""The runner's wall-clock figures on synthetic observations with known answers:
control-period jitter, sensor-to-actuator latency, lockstep period breakdown, stamp parsing."""
import struct

import numpy as np
import pytest

from lauv_bringup.core.rtstats import Timing, header_stamp, latency_stats, lockstep_breakdown

pytestmark = pytest.mark.unit


def _synthetic(n=500, dt=0.02, offset=100.0, lat_imu=0.001, lat_nav=0.004, lat_rud=0.007, seed=0):
    rng = np.random.default_rng(seed)
    tm = Timing()
    for k in range(n):
        t = k * dt
        w = offset + t
        tm.truth.append((w + 0.0002 + 0.0001 * rng.random(), t))
        tm.imu.append((w + lat_imu, t))
        tm.nav.append(w + lat_nav)
        tm.actuators[0].append(w + lat_rud + (0.002 if k % 100 == 0 else 0.0))
        tm.actuators[1].append(w + lat_rud + 0.0005)
        tm.actuators[2].append(w + lat_rud + 0.001)
        # source timestamps: truth published at w, imu 1 ms, nav 4 ms, rudder 7 ms after it
        # (every 50th rudder 2 ms later); k = 7 mod 50 has no estimate (dropped)
        tm.src["truth"].append((w, t))
        tm.src["imu"].append((w + lat_imu, t))
        if k % 50 != 7:
            tm.src["nav"].append((w + lat_nav, t))
        tm.src["rudder"].append(w + lat_rud + (0.002 if k % 50 == 0 else 0.0))
    return tm


def test_latency_and_jitter_known_answer():
    s = latency_stats(_synthetic(), 0.02)
    # from the truth's publication to the rudder command's: 7 ms, 9 ms on every 50th period (2 %)
    assert s["sensor_to_actuator_latency_ms_p50"] == pytest.approx(7.0, abs=1e-6)
    assert s["sensor_to_actuator_latency_ms_max"] == pytest.approx(9.0, abs=1e-6)
    assert s["sensor_to_actuator_latency_ms_p99"] == pytest.approx(9.0, abs=0.1)
    assert s["hop_truth_to_imu_ms_p50"] == pytest.approx(1.0, abs=1e-6)
    assert s["hop_imu_to_nav_ms_p50"] == pytest.approx(3.0, abs=1e-6)
    assert s["hop_nav_to_rudder_ms_p50"] == pytest.approx(3.0, abs=1e-6)
    # nav published every 20 ms but one in 50 missing: largest published gap 40 ms
    assert s["nav_largest_gap_ms_published"] == pytest.approx(40.0, abs=1e-6)
    # the 10 periods without an estimate are left out, not matched to a later one
    assert s["samples"] == 490
    # every 100th rudder is 2 ms late: |interval - 20 ms| is 2 ms on 2 % of intervals
    assert s["rudder_arrival_jitter_ms_p99"] == pytest.approx(2.0, abs=1e-6)


def test_latency_needs_source_timestamps():
    tm = _synthetic()
    tm.src["rudder"].clear()
    s = latency_stats(tm, 0.02)
    assert s["sensor_to_actuator_latency_ms_p99"] is None and s["samples"] == 0


def test_lockstep_breakdown_known_answer():
    b = lockstep_breakdown(_synthetic())
    assert b["period_wall_ms_p50"] == pytest.approx(20.0, abs=0.2)
    # the last of the three commands arrives 8 ms after the truth (truth itself ~0.25 ms late)
    assert b["truth_to_commands_ms_p50"] == pytest.approx(7.75, abs=0.1)
    assert b["commands_to_next_truth_ms_p50"] == pytest.approx(12.25, abs=0.1)


def test_header_stamp_from_cdr():
    raw = b"\x00\x01\x00\x00" + struct.pack("<iI", 12, 340_000_000) + b"\x00" * 8
    assert header_stamp(raw) == pytest.approx(12.34)
