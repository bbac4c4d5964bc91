"""lauv_observer node in real time (no lockstep): best-effort sensor subscriptions, one
nav/odometry per accepted IMU stamped with it, stamp gates (future / jump / out-of-order /
reset on a confirmed new time base), clock offset warned once.

In-process: the observer and a peer node (the test) share one executor. Each sensor message is
published and the executor spun until the observer has handled it (accepted or rejected, read
from its counters), so the tests do not depend on the machine's speed; the last test paces a
stream at 50 Hz of wall time instead.
"""
import math
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros

class Rig:
    """Observer (real time) + peer publishing sensors (best effort) and /clock; records nav."""

    def __init__(self, ctx, use_sim_time: bool, overrides=()):
        import rclpy
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import FluidPressure, Imu

        from lauv_msgs_py.core import topics
        from lauv_msgs_py.qos import qos_profile, sensor_qos
        from lauv_observer.nodes.observer import ObserverNode

        params = [Parameter("use_sim_time", value=use_sim_time), *overrides]
        self.node = ObserverNode(context=ctx, parameter_overrides=params)
        self.peer = rclpy.create_node("rt_peer", context=ctx)
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.ex.add_node(self.peer)
        self.nav = []
        best_effort = sensor_qos(False)
        assert best_effort.reliability.name == "BEST_EFFORT"
        self.sub = self.peer.create_subscription(Odometry, topics.NAV_ODOMETRY, self.nav.append,
                                                 qos_profile(topics.QOS_STREAM))
        self.pub_imu = self.peer.create_publisher(Imu, topics.SENSOR_IMU, best_effort)
        self.pub_depth = self.peer.create_publisher(FluidPressure, topics.SENSOR_DEPTH, best_effort)
        self.pub_clock = self.peer.create_publisher(Clock, "/clock", qos_profile(topics.QOS_CLOCK))
        self.use_sim_time = use_sim_time
        assert self.spin_until(lambda: self.pub_imu.get_subscription_count() >= 1
                               and self.pub_depth.get_subscription_count() >= 1
                               and self.sub.get_publisher_count() >= 1
                               and (not use_sim_time or self.pub_clock.get_subscription_count() >= 1),
                               15.0), "graph not discovered"

    def spin_until(self, pred, timeout: float = 5.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if pred():
                return True
            self.ex.spin_once(timeout_sec=0.01)
        return bool(pred())

    def handled(self, name: str) -> int:
        """Messages of sensor `name` the observer has handled (applied or rejected)."""
        n = self.node
        done = n.counts["imu"] if name == "imu" else 0
        return done + sum(n.stamp_rejected[name].values())

    def clock(self, t: float) -> None:
        from rosgraph_msgs.msg import Clock

        from lauv_msgs_py import converters as conv

        if not self.use_sim_time:
            return
        self.pub_clock.publish(Clock(clock=conv.sec_to_stamp(t)))
        ns = int(round(t * 1e9))
        assert self.spin_until(lambda: self.node.get_clock().now().nanoseconds == ns), f"/clock {t} not seen"

    def step(self, t_clock: float, t_imu: float, psi: float, depth: float | None = 3.0) -> None:
        """One period: /clock t_clock, depth (stamped t_clock), IMU stamped t_imu; waits until handled."""
        from lauv_msgs_py import converters as conv

        self.clock(t_clock)
        if depth is not None:
            self.pub_depth.publish(conv.fluid_pressure_from_depth(depth, conv.sec_to_stamp(t_clock)))
        before = self.handled("imu")
        self.pub_imu.publish(conv.imu_from_euler_rates([0.0, 0.0, psi], [0.0, 0.0, 0.0],
                                                       conv.sec_to_stamp(t_imu)))
        assert self.spin_until(lambda: self.handled("imu") > before), f"imu {t_imu} not handled"
        # the nav of this IMU (if any) goes through the same executor
        self.spin_until(lambda: len(self.nav) >= self.node.counts["nav"], 2.0)

    def stamps(self, msgs=None):
        from lauv_msgs_py import converters as conv

        return np.array([conv.stamp_to_sec(m.header.stamp) for m in (self.nav if msgs is None else msgs)])

    def close(self) -> None:
        self.ex.shutdown()
        self.peer.destroy_node()
        self.node.destroy_node()


@pytest.fixture
def rig_factory(rclpy_context):
    rigs = []

    def make(use_sim_time: bool, overrides=()):
        rigs.append(Rig(rclpy_context, use_sim_time, overrides))
        return rigs[-1]
    yield make
    for r in rigs:
        r.close()


def _heading(msg) -> float:
    from lauv_msgs_py import converters as conv

    return float(conv.eta_nu_from_odometry(msg)[0][5])


def test_best_effort_imu_publisher_gets_nav(rig_factory):
    """(a) A driver publishing sensor-data QoS (best effort) connects: nav/odometry for each IMU,
    stamped with it; the observer's sensor subscriptions are best effort."""
    from rclpy.qos import ReliabilityPolicy

    from lauv_msgs_py.core import topics

    rig = rig_factory(use_sim_time=False)
    info = rig.peer.get_subscriptions_info_by_topic("/" + topics.SENSOR_IMU)
    assert [i.qos_profile.reliability for i in info] == [ReliabilityPolicy.BEST_EFFORT]
    for k in range(1, 21):
        rig.step(10.0 + 0.02 * k, 10.0 + 0.02 * k, 0.5)
    assert len(rig.nav) == 20
    np.testing.assert_allclose(rig.stamps(), 10.0 + 0.02 * np.arange(1, 21), atol=1e-9)
    assert _heading(rig.nav[-1]) == pytest.approx(0.5, abs=0.02)


@pytest.mark.faults
@pytest.mark.parametrize("use_sim_time", [True, False])
def test_future_and_wall_stamps_rejected_estimate_keeps_going(rig_factory, use_sim_time):
    """(b) 50 Hz IMU + depth on a driven clock; one IMU stamped +1 h and one stamped in wall time
    among sim-time stamps: both rejected and counted (node on /clock: future; node on wall time:
    forward jump, and the offset warned once); afterwards one nav per IMU, stamps advancing, the
    heading estimate follows a heading ramp (frozen before this gate: every IMU after +1 h had
    dt <= 0 and was skipped)."""
    rig = rig_factory(use_sim_time)
    rate = 0.1                                     # rad/s, measured heading ramp
    t0, n = 100.0, 150
    for k in range(n):
        t = t0 + 0.02 * k
        rig.step(t, t, 0.2 + rate * (t - t0))
    nav_before = len(rig.nav)
    assert nav_before == n
    t = t0 + 0.02 * n
    rig.step(t, t + 3600.0, 0.2 + rate * (t - t0))           # +1 h
    rig.step(t, time.time(), 0.2 + rate * (t - t0))          # wall-time stamp
    assert len(rig.nav) == nav_before                           # no nav for either
    rej = rig.node.stamp_rejected["imu"]
    if use_sim_time:
        assert rej["future"] == 2 and rej["jump"] == 0
    else:
        assert rej["jump"] == 2 and rej["future"] == 0
        assert rig.node.offset_warned and rig.node.counts["clock_offset"] >= n
    assert sum(rej.values()) == 2
    m = 150
    for k in range(n, n + m):
        t = t0 + 0.02 * k
        rig.step(t, t, 0.2 + rate * (t - t0))
    after = rig.nav[nav_before:]
    assert len(after) == m                                       # one nav per subsequent IMU
    st = rig.stamps(after)
    np.testing.assert_allclose(st, t0 + 0.02 * np.arange(n, n + m), atol=1e-9)
    assert np.all(np.diff(st) > 0.0)
    psi_meas = 0.2 + rate * (st[-1] - t0)
    assert _heading(after[-1]) - _heading(rig.nav[nav_before - 1]) > math.radians(15.0)
    assert abs(_heading(after[-1]) - psi_meas) < math.radians(1.0)
    assert rig.node.state.health.dropped["imu_stamp"] == 0
    assert rig.node.counts["stamp_resets"] == 0
    s = rig.node.summary()
    assert "stamps rejected {'imu': {" in s and "time base resets 0" in s


@pytest.mark.faults
def test_depth_off_base_rejected(rig_factory):
    """A depth sample stamped in wall time among sim-time stamps (node on wall time: not in the
    future of its clock) is off the IMU time base: rejected and counted, the depth estimate is
    untouched and the covariance stays bounded."""
    from lauv_msgs_py import converters as conv

    rig = rig_factory(use_sim_time=False)
    for k in range(50):
        rig.step(5.0 + 0.02 * k, 5.0 + 0.02 * k, 0.0, depth=3.0)
    before = rig.node.stamp_rejected["depth"]["off_base"]
    rig.pub_depth.publish(conv.fluid_pressure_from_depth(40.0, conv.sec_to_stamp(time.time())))
    assert rig.spin_until(lambda: rig.node.stamp_rejected["depth"]["off_base"] == before + 1)
    for k in range(50, 60):
        rig.step(5.0 + 0.02 * k, 5.0 + 0.02 * k, 0.0, depth=3.0)
    eta, _, pose, _ = conv.eta_nu_from_odometry(rig.nav[-1])
    assert eta[2] == pytest.approx(3.0, abs=0.2)
    assert pose[3, 3] < 1e-3 and pose[2, 2] < 0.1
    assert rig.node.state.t == pytest.approx(5.0 + 0.02 * 59)
    assert rig.node.counts["stamp_resets"] == 0                      # the depth gate kept its base
    assert sum(rig.node.stamp_rejected["depth"].values()) == 1


@pytest.mark.faults
@pytest.mark.parametrize("use_sim_time", [True, False])
def test_consistent_jump_back_resets_and_resumes(rig_factory, use_sim_time, capfd):
    """(c) Simulator restart: stamps (and, on sim time, /clock) jump from ~104 s back to 0 and go on
    consistently: the estimator is reset (warning, counted) and resumes on the new base: one
    nav per IMU with the new stamps, heading from the new measurements."""
    from lauv_msgs_py import converters as conv

    rig = rig_factory(use_sim_time)
    for k in range(200):
        t = 100.0 + 0.02 * k
        rig.step(t, t, 0.5)
    assert len(rig.nav) == 200
    n_new = 60
    for k in range(1, n_new + 1):
        t = 0.02 * k
        rig.step(t, t, -1.0)
    confirm = rig.node.gates["imu"].params.confirm_count
    assert rig.node.counts["stamp_resets"] >= 1
    new = rig.nav[200:]
    st = rig.stamps(new)
    # on sim time the node's clock jumps back with /clock: reset at once; on wall time the gate
    # needs `confirm` consecutive consistent stamps (the first confirm - 1 rejected)
    expect_lost = 0 if use_sim_time else confirm - 1
    assert len(new) == n_new - expect_lost
    np.testing.assert_allclose(st, 0.02 * np.arange(1 + expect_lost, n_new + 1), atol=1e-9)
    assert _heading(new[-1]) == pytest.approx(-1.0, abs=0.02)
    assert rig.node.state.t == pytest.approx(0.02 * n_new)
    _, _, pose, _ = conv.eta_nu_from_odometry(new[-1])
    assert pose[5, 5] < 1e-2                  # no covariance integrated across the two bases
    err = capfd.readouterr().err
    assert "time base reset" in err, err[-2000:]


def test_one_nav_per_imu_real_time_50hz(rig_factory):
    """(d) 300 IMU + depth messages paced at 50 Hz of wall time, stamped on a sim time base while
    the node runs on wall time (the configuration that published 27 Hz with a 1.8e5 rad^2 roll
    variance): >= 95 % of the IMU messages give a nav, each stamped with its IMU; the clock
    offset is warned once and counted; the covariance stays at its floor.

    The observer's gain designs are computed at its first IMU (cached per speed), which takes
    seconds on a loaded machine: that first IMU is waited for. The stream is held back only
    while 40 messages are outstanding (the subscription keeps 50), so a machine slower than
    50 Hz stretches the stream instead of overflowing the best-effort queue."""
    from lauv_msgs_py import converters as conv

    rig = rig_factory(use_sim_time=False)
    rig.step(19.98, 19.98, 1.0, depth=2.0)                    # warm-up (designs), waited for
    n, dt = 300, 0.02
    start = time.monotonic()
    sent, held = [], 0
    for k in range(n):
        while time.monotonic() < start + k * dt:
            rig.ex.spin_once(timeout_sec=0.002)
        while k - (rig.handled("imu") - 1) > 40:
            held += 1
            rig.ex.spin_once(timeout_sec=0.002)
        t = 20.0 + dt * k
        rig.pub_depth.publish(conv.fluid_pressure_from_depth(2.0, conv.sec_to_stamp(t)))
        rig.pub_imu.publish(conv.imu_from_euler_rates([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], conv.sec_to_stamp(t)))
        sent.append(t)
    wall = time.monotonic() - start
    rig.spin_until(lambda: len(rig.nav) >= n + 1, 5.0)
    got = rig.stamps()[1:]
    ratio = len(got) / n
    print(f"\nreal time: {len(got)} nav for {n} imu ({ratio:.3f}), stream {n / wall:.1f} Hz of wall time")
    assert ratio >= 0.95
    assert set(np.round(got, 6)) <= set(np.round(sent, 6)) and len(set(np.round(got, 6))) == len(got)
    assert np.all(np.diff(got) > 0.0)
    assert rig.node.counts["nav"] == len(got) + 1
    assert rig.node.offset_warned and rig.node.counts["clock_offset"] >= len(got)
    _, _, pose, twist = conv.eta_nu_from_odometry(rig.nav[-1])
    assert pose[3, 3] < 1e-3 and pose[5, 5] < 1e-3 and twist[5, 5] < 1e-2


def test_stale_clock_does_not_reject_current_stamps(rig_factory):
    """On sim time the node's clock is the last /clock the executor took, which lags while a
    backlog is drained: with /clock stopped at 100 s, IMU stamps running 2 s past it (paced at
    50 Hz of wall time) are accepted, since the gate's reference adds the steady time since the
    clock last changed; a +1 h stamp is still rejected."""
    rig = rig_factory(use_sim_time=True)
    rig.step(100.0, 100.0, 0.0)
    start = time.monotonic()
    for k in range(1, 101):
        while time.monotonic() < start + 0.02 * k:
            rig.ex.spin_once(timeout_sec=0.002)
        rig.step(100.0, 100.0 + 0.02 * k, 0.0)            # /clock stays at 100 s
    rig.step(100.0, 100.0 + 3600.0, 0.0)
    assert rig.node.get_clock().now().nanoseconds == 100 * 10**9
    assert rig.stamps()[-1] == pytest.approx(102.0)
    assert len(rig.nav) == 101
    assert rig.node.stamp_rejected["imu"]["future"] == 1
