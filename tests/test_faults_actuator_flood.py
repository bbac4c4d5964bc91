"""faults: a NaN/inf flood on the three actuator topics into a running graph (simulator in real
time, sensors, observer; no controllers, the test is the only commander).

The test first commands a steady turn (rudder 0.1 rad, 1000 rpm), then floods FLOOD_HZ
non-finite commands per topic (rudder NaN, elevator +inf, propeller NaN and -inf in turn) for
FLOOD_S of wall time. Asserted, with numbers:
- no non-finite number in any message of truth/odometry, sensors/imu, sensors/depth, sensors/dvl
  or nav/odometry, and the nav stream does not stop;
- the plant keeps integrating with the previous command: truth stamps on the 20 ms grid, strictly
  increasing through the flood, and the turn goes on (yaw rate and surge speed at the end of the
  flood at least 70 % / 90 % of their values before it; NaN taken as 0 would decay both);
- the simulator counts every flood message it took, per topic under ``not finite`` (its exit
  summary), between half and all of what was sent, none saturated; the observer counts them as
  rejected commands;
- the logs are throttled per (topic, reason): one line per topic at the first message, then at
  most one per 2 s; every node exits 0 on SIGINT afterwards.
"""
from __future__ import annotations

import array
import math
import re
import time

import numpy as np
import pytest

from conftest import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.faults]

NS = ["--ros-args", "-r", "__ns:=/lauv"]
FLOOD_HZ = 500.0     # per topic: ten times the control rate
FLOOD_S = 3.0        # wall
RUDDER, RPM = 0.1, 1000.0


def _floats(msg):
    """Every float of a ROS message, recursively (arrays and nested messages)."""
    for name in msg.get_fields_and_field_types():
        v = getattr(msg, name)
        if hasattr(v, "get_fields_and_field_types"):
            yield from _floats(v)
        elif isinstance(v, float):
            yield v
        elif isinstance(v, (list, tuple, array.array, np.ndarray)):
            for x in v:
                if isinstance(x, (float, np.floating)):
                    yield float(x)
                elif hasattr(x, "get_fields_and_field_types"):
                    yield from _floats(x)


def test_nan_inf_actuator_flood(rclpy_context, processes):
    import rclpy
    from geometry_msgs.msg import TwistWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import FluidPressure, Imu
    from std_msgs.msg import Float64

    from lauv_msgs_py.converters import eta_nu_from_odometry, stamp_to_ns
    from lauv_msgs_py.core import topics as T
    from lauv_msgs_py.qos import ACTUATOR_QOS, STREAM_QOS

    processes.start("lauv_simulator", *NS, "-p", "speed_factor:=1.0", "-p", "start_at_surface:=false",
                    "-p", "initial_depth_m:=5.0", "-p", "initial_surge_mps:=1.2")
    processes.start("lauv_sensors", *NS, "-p", "use_sim_time:=true", "-p", "nav_mode:=dead_reckoning")
    processes.start("lauv_observer", *NS, "-p", "use_sim_time:=true", "-p", "nav_mode:=dead_reckoning")

    node = rclpy.create_node("flood", namespace="/lauv", context=rclpy_context)
    pubs = [node.create_publisher(Float64, t, ACTUATOR_QOS) for t in T.ACTUATOR_TOPICS]
    got: dict[str, list] = {}
    bad: dict[str, int] = {}
    truth = []   # (wall, stamp ns, eta, nu)

    def sub(topic, cls):
        got[topic], bad[topic] = [], 0

        def cb(msg):
            got[topic].append(time.monotonic())
            bad[topic] += sum(1 for x in _floats(msg) if not math.isfinite(x))
            if topic == T.TRUTH_ODOMETRY:
                eta, nu, _, _ = eta_nu_from_odometry(msg)
                truth.append((time.monotonic(), stamp_to_ns(msg.header.stamp), eta, nu))
        return node.create_subscription(cls, topic, cb, STREAM_QOS)

    subs = [sub(T.TRUTH_ODOMETRY, Odometry), sub(T.SENSOR_IMU, Imu), sub(T.SENSOR_DEPTH, FluidPressure),
            sub(T.SENSOR_DVL, TwistWithCovarianceStamped), sub(T.NAV_ODOMETRY, Odometry)]
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)

    def spin():
        ex.spin_once(timeout_sec=0.01)

    try:
        # the simulator and the observer both take the commands
        assert wait_until(lambda: all(p.get_subscription_count() >= 2 for p in pubs)
                          and all(s.get_publisher_count() >= 1 for s in subs), timeout=60, spin=spin), \
            "graph not matched"
        assert wait_until(lambda: len(got[T.NAV_ODOMETRY]) > 0, timeout=60, spin=spin), "no estimate"
        for _ in range(5):
            for p, v in zip(pubs, (RUDDER, 0.0, RPM)):
                p.publish(Float64(data=v))
            spin()
        # a steady turn first: 6 s of simulated time with the good command
        t_start = truth[-1][1]
        assert wait_until(lambda: truth[-1][1] - t_start >= 6e9, timeout=90, spin=spin)
        flood_t0 = time.monotonic()
        sent = [0, 0, 0]
        k = 0
        while time.monotonic() - flood_t0 < FLOOD_S:
            due = flood_t0 + k / FLOOD_HZ
            while time.monotonic() < due:
                ex.spin_once(timeout_sec=max(0.0, due - time.monotonic()))
            for i, v in enumerate((math.nan, math.inf, math.nan if k % 2 else -math.inf)):
                pubs[i].publish(Float64(data=v))
                sent[i] += 1
            k += 1
        flood_t1 = time.monotonic()
        n_nav_flood = sum(1 for w in got[T.NAV_ODOMETRY] if flood_t0 <= w <= flood_t1)
        wait_until(lambda: False, timeout=1.0, spin=spin)   # what was in flight arrives
    finally:
        ex.shutdown()
        node.destroy_node()
        processes.stop_all(timeout=20)
    codes = [p.returncode for _, p in processes.procs]
    sim_log, obs_log = processes.log(0), processes.log(2)

    # no non-finite number on any topic; every stream kept flowing
    print(f"\nflood: sent {sent} in {flood_t1 - flood_t0:.2f} s; received "
          f"{ {t.split('/')[-1]: len(v) for t, v in got.items()} }; non-finite numbers {bad}")
    assert all(n == 0 for n in bad.values()), bad
    assert all(len(v) > 0 for v in got.values()), {t: len(v) for t, v in got.items()}
    assert n_nav_flood > 0, "no estimate during the flood"
    # the plant kept integrating through the flood, with the previous command
    stamps = np.array([s for _, s, _, _ in truth])
    assert np.all(np.diff(stamps) > 0) and np.all(stamps % 20_000_000 == 0)
    wall = np.array([w for w, _, _, _ in truth])
    during = stamps[(wall >= flood_t0) & (wall <= flood_t1)]
    assert during.size > 0 and during[-1] > during[0]
    nu = np.array([n for _, _, _, n in truth])

    def mean_in(lo_ns, hi_ns, j):
        sel = (stamps >= lo_ns) & (stamps <= hi_ns)
        assert sel.sum() >= 10
        return float(nu[sel, j].mean())

    before_r = mean_in(during[0] - 1e9, during[0], 5)
    end_r = mean_in(during[-1] - 1e9, during[-1], 5)
    before_u = mean_in(during[0] - 1e9, during[0], 0)
    end_u = mean_in(during[-1] - 1e9, during[-1], 0)
    print(f"flood: {(during[-1] - during[0]) / 1e9:.2f} s simulated during it; yaw rate "
          f"{math.degrees(before_r):.2f} -> {math.degrees(end_r):.2f} deg/s, surge {before_u:.3f} -> {end_u:.3f} m/s")
    assert abs(before_r) > math.radians(1.0)
    assert end_r / before_r >= 0.7 and end_u / before_u >= 0.9    # a zeroed command would decay both
    # counted per topic and reason (simulator exit summary), none saturated
    assert codes == [0, 0, 0], (codes, sim_log[-2000:])
    summary = sim_log[sim_log.rindex("simulated "):].splitlines()[0]
    counts = {t: int(n) for t, n in re.findall(r"(actuators/\w+): (\d+) not finite", summary)}
    dropped = int(re.search(r"(\d+) dropped bad commands", summary).group(1))
    assert set(counts) == set(T.ACTUATOR_TOPICS), summary
    assert "saturated" not in summary.split("reason:")[1] and " 0 saturated commands" in summary
    assert dropped == sum(counts.values())
    for i, t in enumerate(T.ACTUATOR_TOPICS):
        assert 0.5 * sent[i] <= counts[t] <= sent[i], (t, counts[t], sent[i])
    obs_rejected = int(re.search(r"'command': (\d+)", obs_log[obs_log.rindex("observer: "):]).group(1))
    assert 0.5 * sum(sent) <= obs_rejected <= sum(sent), (obs_rejected, sent)
    # one line per (topic, reason) at once, then at most one per 2 s
    flood_wall = flood_t1 - flood_t0 + 1.0
    for t in T.ACTUATOR_TOPICS:
        lines = [ln for ln in sim_log.splitlines() if "dropping non-finite command" in ln and f" on {t};" in ln]
        assert 1 <= len(lines) <= 2 + flood_wall / 2.0, (t, len(lines))
        assert "(1 not finite on" in lines[0]
    obs_lines = [ln for ln in obs_log.splitlines() if "command measurement rejected" in ln]
    assert 1 <= len(obs_lines) <= 2 + flood_wall / 5.0, obs_lines
    print(f"flood: simulator counted {counts} (total {dropped}), observer {obs_rejected}; "
          f"simulator log lines {[sum(1 for ln in sim_log.splitlines() if 'dropping non-finite' in ln and t in ln) for t in T.ACTUATOR_TOPICS]}")
