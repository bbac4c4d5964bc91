"""ros tier: lauv_simulator + lauv_sensors + lauv_observer as processes; nav/odometry tracks
truth/odometry on a short submerged turning run (default noise): the accuracy bounds in
lockstep (deterministic, independent of machine load), loose figures free-running in real time.

The test process plays the controllers: it publishes constant actuator commands (1.2 m/s rpm,
-5 deg rudder = a slow starboard turn, 0 elevator) and records both odometry streams.
"""
import math
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros

NS = "/lauv"
RUN_S = 25.0       # simulated seconds recorded
SETTLE_S = 5.0     # first seconds skipped (observer initialisation from the first samples)


def test_nav_tracks_truth_free_running(processes, rclpy_context):
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64

    from lauv_dynamics.core import thruster
    from lauv_dynamics.core.params import VehicleParams
    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.core.gnc import wrap_angle
    from lauv_msgs_py.qos import qos_profile

    ros = ["--ros-args", "-r", f"__ns:={NS}"]
    processes.start("lauv_simulator", *ros, "-p", "start_at_surface:=false", "-p", "initial_depth_m:=5.0",
                    "-p", "initial_surge_mps:=1.2", "-p", "speed_factor:=1.0")
    processes.start("lauv_sensors", *ros, "-p", "use_sim_time:=true", "-p", "seed:=3")
    processes.start("lauv_observer", *ros, "-p", "use_sim_time:=true")

    node = rclpy.create_node("observer_ros_test", namespace=NS, context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    truth, nav = {}, {}

    def on_truth(m):
        truth[round(conv.stamp_to_sec(m.header.stamp), 3)] = conv.eta_nu_from_odometry(m)[:2]

    def on_nav(m):
        nav[round(conv.stamp_to_sec(m.header.stamp), 3)] = conv.eta_nu_from_odometry(m)

    qs = qos_profile(topics.QOS_STREAM)
    node.create_subscription(Odometry, topics.TRUTH_ODOMETRY, on_truth, qs)
    node.create_subscription(Odometry, topics.NAV_ODOMETRY, on_nav, qs)
    qa = qos_profile(topics.QOS_ACTUATOR)
    pubs = {n: node.create_publisher(Float64, n, qa) for n in topics.ACTUATOR_TOPICS}
    cmd = {topics.ACTUATOR_RUDDER: math.radians(-5.0), topics.ACTUATOR_ELEVATOR: 0.0,
           topics.ACTUATOR_PROPELLER: float(thruster.steady_rpm(1.2, VehicleParams.default()))}

    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline and not (
            all(p.get_subscription_count() >= 2 for p in pubs.values())   # simulator + observer
            and node.count_publishers(topics.NAV_ODOMETRY) >= 1
            and node.count_publishers(topics.TRUTH_ODOMETRY) >= 1):
        ex.spin_once(timeout_sec=0.05)
    assert all(p.get_subscription_count() >= 2 for p in pubs.values()), "graph not discovered"

    t_last_cmd = 0.0
    deadline = time.monotonic() + RUN_S * 3 + 30.0
    while time.monotonic() < deadline:
        if time.monotonic() - t_last_cmd > 0.02:
            for n, p in pubs.items():
                p.publish(Float64(data=cmd[n]))
            t_last_cmd = time.monotonic()
        ex.spin_once(timeout_sec=0.01)
        if nav and truth and min(max(nav), max(truth)) - max(min(truth), min(nav)) > RUN_S + SETTLE_S:
            break
    ex.shutdown()
    node.destroy_node()

    # settling counted from the first estimate (the real-time observer designs its gains before it
    # subscribes, so it may start seconds after the simulator)
    t0 = max(min(truth), min(nav)) + SETTLE_S
    common = sorted(t for t in nav if t in truth and t >= t0)
    rate_hz = len([t for t in nav if t >= t0]) / (max(nav) - t0)
    # one nav per IMU the observer receives (best effort): on a loaded machine it falls behind
    # while it computes the gain designs of a new speed (and then loses IMU messages), so only a
    # floor is asserted
    assert rate_hz > 10.0, f"nav/odometry at {rate_hz:.1f} Hz of ROS time"
    assert len(common) > 0.15 * RUN_S * 50, f"only {len(common)} matched samples"
    E = np.array([np.concatenate(nav[t][:2]) for t in common])
    X = np.array([np.concatenate(truth[t]) for t in common])
    yaw = np.degrees(np.sqrt(np.mean(wrap_angle(E[:, 5] - X[:, 5]) ** 2)))
    rate = np.degrees(np.sqrt(np.mean((E[:, 11] - X[:, 11]) ** 2)))
    pitch = np.degrees(np.sqrt(np.mean((E[:, 4] - X[:, 4]) ** 2)))
    # the observer starts at the NED origin when its first IMU arrives; the simulator may have
    # run for a moment before (no fix submerged), so the position is judged by its drift
    dp = E[:, :2] - X[:, :2]
    offset = float(np.hypot(*dp[0]))
    pos = float(np.sqrt(np.mean(np.sum((dp - dp[0]) ** 2, axis=1))))
    depth = float(np.sqrt(np.mean((E[:, 2] - X[:, 2]) ** 2)))
    turn = np.degrees(np.abs(X[:, 11]).max())
    print(f"\nros tier: {len(common)} samples over {common[-1] - common[0]:.1f} s (turn rate up to "
          f"{turn:.1f} deg/s): yaw RMS {yaw:.3f} deg, yaw-rate RMS {rate:.3f} deg/s, pitch RMS "
          f"{pitch:.3f} deg, depth RMS {depth:.3f} m, position drift RMS {pos:.2f} m (start offset "
          f"{offset:.2f} m), nav at {rate_hz:.1f} Hz of ROS time")
    # free-running real time: figures depend on the machine load (IMU messages lost while the
    # observer is behind); the bounds are asserted in the lockstep test below, which
    # does not depend on load
    # (measured: idle machine yaw 0.11 deg, yaw rate 0.11-0.14 deg/s, pitch 0.05 deg RMS; load
    # average 9 on 2 cores yaw 0.21 deg, yaw rate 0.25 deg/s, pitch 0.31 deg; at load 11-14 the
    # observer process falls > 1 s behind (max_gap_s) and the yaw error reached 3 deg)
    assert yaw <= 5.0
    assert pitch <= 5.0
    assert depth <= 0.3
    assert pos <= 2.0


def test_lockstep_chain_one_nav_per_imu(processes, rclpy_context):
    """Lockstep graph (simulator waits for the commands of each period): the test answers every
    nav/odometry with the three commands, as the controllers do; exactly one nav per imu, stamped
    with the imu stamp, and the chain keeps going (no lockstep stall)."""
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64

    from lauv_dynamics.core import thruster
    from lauv_dynamics.core.params import VehicleParams
    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    ros = ["--ros-args", "-r", f"__ns:={NS}"]
    processes.start("lauv_simulator", *ros, "-p", "lockstep:=true", "-p", "start_at_surface:=false",
                    "-p", "initial_depth_m:=5.0", "-p", "initial_surge_mps:=1.2")
    processes.start("lauv_sensors", *ros, "-p", "use_sim_time:=true", "-p", "lockstep:=true")
    processes.start("lauv_observer", *ros, "-p", "use_sim_time:=true", "-p", "lockstep:=true")

    node = rclpy.create_node("observer_lockstep_test", namespace=NS, context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    qa = qos_profile(topics.QOS_ACTUATOR)
    qs = qos_profile(topics.QOS_STREAM)
    pubs = [node.create_publisher(Float64, n, qa) for n in topics.ACTUATOR_TOPICS]
    cmd = [math.radians(-5.0), 0.0, float(thruster.steady_rpm(1.2, VehicleParams.default()))]
    imu_stamps, nav_stamps = [], []
    truth, nav = {}, {}
    target_ns = int((RUN_S + SETTLE_S) * 1e9)

    def on_nav(m):
        nav_stamps.append(conv.stamp_to_ns(m.header.stamp))
        nav[nav_stamps[-1]] = conv.eta_nu_from_odometry(m)[:2]
        if nav_stamps[-1] < target_ns:        # at the target the chain stops (no commands)
            for p, c in zip(pubs, cmd):
                p.publish(Float64(data=c))

    def on_truth(m):
        truth[conv.stamp_to_ns(m.header.stamp)] = conv.eta_nu_from_odometry(m)[:2]

    node.create_subscription(Odometry, topics.TRUTH_ODOMETRY, on_truth, qs)

    node.create_subscription(Odometry, topics.NAV_ODOMETRY, on_nav, qs)
    node.create_subscription(Imu, topics.SENSOR_IMU, lambda m: imu_stamps.append(conv.stamp_to_ns(m.header.stamp)), qs)
    last_progress, seen = time.monotonic(), 0
    while time.monotonic() - last_progress < 20.0 and not (nav_stamps and nav_stamps[-1] >= target_ns):
        ex.spin_once(timeout_sec=0.05)
        if len(nav_stamps) > seen:          # a stall is 20 s of wall time without a new nav
            seen, last_progress = len(nav_stamps), time.monotonic()
    # the nav of the last IMU can reach this node before that IMU does (two writers): wait for it
    deadline = time.monotonic() + 10.0
    while nav_stamps and nav_stamps[-1] not in imu_stamps and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    ex.shutdown()
    node.destroy_node()
    assert nav_stamps and nav_stamps[-1] >= target_ns, f"lockstep chain stalled at {nav_stamps[-1:] or None}"
    common = [t for t in imu_stamps if nav_stamps[0] <= t <= nav_stamps[-1]]
    print(f"\nlockstep: {len(nav_stamps)} nav for {len(common)} imu in the same span; "
          f"sim time reached {nav_stamps[-1] / 1e9:.2f} s")
    assert len(set(nav_stamps)) == len(nav_stamps)          # one nav per stamp
    assert sorted(nav_stamps) == sorted(common)             # every imu stamp got exactly one nav
    from lauv_msgs_py.core.gnc import wrap_angle

    ts = sorted(t for t in nav if t in truth and t >= SETTLE_S * 1e9)
    E = np.array([np.concatenate(nav[t]) for t in ts])
    X = np.array([np.concatenate(truth[t]) for t in ts])
    yaw = np.degrees(np.sqrt(np.mean(wrap_angle(E[:, 5] - X[:, 5]) ** 2)))
    rate = np.degrees(np.sqrt(np.mean((E[:, 11] - X[:, 11]) ** 2)))
    pitch = np.degrees(np.sqrt(np.mean((E[:, 4] - X[:, 4]) ** 2)))
    depth = float(np.sqrt(np.mean((E[:, 2] - X[:, 2]) ** 2)))
    dp = E[:, :2] - X[:, :2]
    pos = float(np.sqrt(np.mean(np.sum((dp - dp[0]) ** 2, axis=1))))
    print(f"lockstep figures over {len(ts)} samples: yaw RMS {yaw:.3f} deg, yaw-rate RMS {rate:.3f} "
          f"deg/s, pitch RMS {pitch:.3f} deg, depth RMS {depth:.3f} m, position drift RMS {pos:.2f} m "
          f"(start offset {float(np.hypot(*dp[0])):.2f} m)")
    assert len(ts) >= 0.9 * RUN_S * 50
    assert yaw <= 0.5
    assert rate <= 0.3
    assert pitch <= 0.5
    assert depth <= 0.2
    assert pos <= 1.0
