"""ros tier: lauv_simulator and lauv_sensors declare what `lauv config dump` prints; bad parameters
exit 2; over topics, in lockstep, a positive rudder turns the vehicle to port and NaN commands
never reach the state; GPS fixes appear only while surfaced (after the fix delay)."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from conftest import assert_declared_equal_dump, wait_until

pytestmark = pytest.mark.ros
NS = ["--ros-args", "-r", "__ns:=/lauv"]


@pytest.mark.parametrize("module,cls,name", [
    ("lauv_dynamics.nodes.simulator", "SimulatorNode", "lauv_simulator"),
    ("lauv_dynamics.nodes.sensors", "SensorsNode", "lauv_sensors"),
])
def test_declared_parameters_equal_config_dump(rclpy_context, module, cls, name):
    import importlib

    node = getattr(importlib.import_module(module), cls)(context=rclpy_context)
    try:
        assert_declared_equal_dump(node, name)
    finally:
        node.destroy_node()


@pytest.mark.parametrize("exe,args,key", [
    ("lauv_simulator", ["-p", "physics_rate_hz:=75.0"], "physics_rate_hz"),
    ("lauv_simulator", ["-p", "control_rate_hz:=50"], "control_rate_hz"),
    ("lauv_simulator", ["-p", "disturbance_kind:=wind"], "disturbance_kind"),
    ("lauv_simulator", ["-p", "vehicle_file:=/nonexistent/lauv.yaml"], "lauv.yaml"),
    ("lauv_sensors", ["-p", "nav_mode:=dr"], "nav_mode"),
    ("lauv_sensors", ["-p", "gps_sigma_m:=-1.0"], "gps_sigma_m"),
])
def test_bad_parameter_exits_2(processes, exe, args, key):
    p = processes.start(exe, *NS, *args)
    assert p.wait(timeout=30) == 2
    log = processes.log(len(processes.procs) - 1)
    assert key in log and "bad parameter" in log


class _Driver:
    """Test-side controller: one rudder/elevator/propeller command per truth message."""

    def __init__(self, ctx, rudder, rpm, nan_every=0, after=None):
        import rclpy
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Float64

        from lauv_msgs_py.converters import eta_nu_from_odometry, stamp_to_ns
        from rosgraph_msgs.msg import Clock

        from lauv_msgs_py.qos import ACTUATOR_QOS, CLOCK_QOS, STREAM_QOS

        self.node = rclpy.create_node("test_driver", namespace="/lauv", context=ctx)
        self.Float64 = Float64
        self.decode, self.to_ns = eta_nu_from_odometry, stamp_to_ns
        self.pubs = [self.node.create_publisher(Float64, t, ACTUATOR_QOS)
                     for t in ("actuators/rudder", "actuators/elevator", "actuators/propeller")]
        self.node.create_subscription(Odometry, "truth/odometry", self._on_truth, STREAM_QOS)
        # the lockstep simulator waits for matched truth AND /clock readers before truth 0
        # (without this one it waited out lockstep_startup_timeout_s, 30 s, in every test)
        self.node.create_subscription(Clock, "/clock", lambda _msg: None, CLOCK_QOS)
        self.rudder, self.rpm, self.nan_every, self.after = rudder, rpm, nan_every, after
        self.truth = []
        self.nan_sent = 0
        from rclpy.executors import SingleThreadedExecutor

        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)

    def _on_truth(self, msg):
        eta, nu, _, _ = self.decode(msg)
        self.truth.append((self.to_ns(msg.header.stamp), eta, nu))
        k = len(self.truth)
        rud = self.rudder
        if self.nan_every and k % self.nan_every == 0:
            rud = float("nan")
            self.nan_sent += 1
        for pub, val in zip(self.pubs, (rud, 0.0, self.rpm)):
            pub.publish(self.Float64(data=val))
        if self.after is not None:
            self.after(k - 1)

    def spin(self):
        self.ex.spin_once(timeout_sec=0.05)


def test_lockstep_rudder_turns_port_and_nan_dropped(rclpy_context, processes):
    drv = _Driver(rclpy_context, rudder=math.radians(15), rpm=1067.0, nan_every=7)
    sim = processes.start("lauv_simulator", *NS, "-p", "lockstep:=true", "-p", "start_at_surface:=false",
                          "-p", "initial_depth_m:=5.0", "-p", "initial_surge_mps:=1.2",
                          "-p", "lockstep_timeout_s:=5.0")
    try:
        assert wait_until(lambda: len(drv.truth) >= 751, timeout=120, spin=drv.spin), \
            f"only {len(drv.truth)} truth messages\n{processes.log(0)}"
    finally:
        drv.ex.shutdown()
    stamps = np.array([t for t, _, _ in drv.truth])
    assert np.all(np.diff(stamps) == 20_000_000)        # one truth per 20 ms period, in order
    X = np.array([np.r_[e, n] for _, e, n in drv.truth])
    assert np.all(np.isfinite(X))
    psi = np.unwrap(X[:, 5])
    r = X[-50:, 11].mean()
    print(f"node: after {stamps[-1] / 1e9:.1f} s heading change {math.degrees(psi[-1] - psi[0]):.1f} deg, "
          f"yaw rate {math.degrees(r):.2f} deg/s; NaN rudder commands sent {drv.nan_sent}")
    assert psi[-1] - psi[0] < -math.radians(90)        # + rudder: heading decreases (to port)
    assert r < -math.radians(5)
    sim.send_signal(2)
    assert sim.wait(timeout=15) == 0
    log = processes.log(0)
    dropped = int(log.split(" dropped bad commands")[0].split()[-1])
    timeouts = int(log.split(" lockstep timeouts")[0].split()[-1])
    assert dropped >= drv.nan_sent - 1 and dropped > 50
    assert timeouts == 0


def test_gps_only_while_surfaced(rclpy_context, processes):
    from sensor_msgs.msg import NavSatFix

    from lauv_msgs_py.converters import ned_from_navsatfix, stamp_to_ns
    from lauv_msgs_py.qos import STREAM_QOS

    # lockstep: the test's driver (thrust off) paces the simulator, so no truth message is lost
    drv = _Driver(rclpy_context, rudder=0.0, rpm=0.0)
    gps, gps_dr = [], []
    drv.node.create_subscription(NavSatFix, "sensors/gps", lambda m: gps.append(m), STREAM_QOS)
    drv.node.create_subscription(NavSatFix, "dr/gps", lambda m: gps_dr.append(m), STREAM_QOS)
    processes.start("lauv_sensors", *NS, "-p", "gps_fix_delay_s:=1.0")
    processes.start("lauv_sensors", *NS, "-r", "__node:=lauv_sensors_dr", "-p", "nav_mode:=dead_reckoning",
                    "-r", "sensors/gps:=dr/gps", "-r", "sensors/imu:=dr/imu", "-r", "sensors/dvl:=dr/dvl",
                    "-r", "sensors/depth:=dr/depth")
    assert wait_until(lambda: drv.node.count_publishers("sensors/gps") >= 1
                      and drv.node.count_publishers("dr/gps") >= 1, timeout=20, spin=drv.spin)
    # rises from 0.6 m at ~0.04 m/s: antenna (CB < 0.2 m) out after ~12 s
    processes.start("lauv_simulator", *NS, "-p", "lockstep:=true", "-p", "start_at_surface:=false",
                    "-p", "initial_depth_m:=0.6")
    try:
        assert wait_until(lambda: len(drv.truth) > 1100, timeout=120, spin=drv.spin)   # 22 s simulated
        for _ in range(20):
            drv.spin()
    finally:
        drv.ex.shutdown()
    depth = {t: eta[2] for t, eta, _ in drv.truth}
    t_ns = np.array(sorted(depth))
    assert np.all(np.diff(t_ns) == 20_000_000)
    z = np.array([depth[t] for t in t_ns])
    surfaced = t_ns[np.argmax(z < 0.2)]
    gps_t = np.array([stamp_to_ns(m.header.stamp) for m in gps])
    print(f"node: surfaced (CB < 0.2 m) at {surfaced / 1e9:.2f} s; {len(gps)} GPS fixes from "
          f"{gps_t.min() / 1e9 if len(gps) else float('nan'):.2f} s; dead-reckoning fixes {len(gps_dr)}")
    assert len(gps) >= 5
    assert gps_t.min() >= surfaced + 1.0e9 - 1
    for m, t in zip(gps, gps_t):
        assert depth[t] < 0.2
        ned = ned_from_navsatfix(m)
        assert np.all(np.isfinite(ned)) and m.position_covariance[0] == pytest.approx(1.5 ** 2)
    assert len(gps_dr) == 0


def test_non_finite_state_exits_3_with_last_good_state(processes):
    p = processes.start("lauv_simulator", *NS, "-p", "speed_factor:=0.0", "-p", "disturbance_kind:=constant",
                        "-p", "disturbance_amplitude:=[1.0e300, 0.0, 0.0, 0.0, 0.0, 0.0]")
    assert p.wait(timeout=30) == 3
    log = processes.log(0)
    assert "last good x = [" in log and "nan" not in log.split("last good x")[1].split("]")[0]


def test_lockstep_gate_waits_for_ack(rclpy_context, processes):
    from std_msgs.msg import UInt64

    from lauv_msgs_py.core import lockstep

    acked = []

    def send_ack(k):
        if k != 30:                      # withhold one ack: the simulator must time out once
            ack.publish(UInt64(data=k))
            acked.append(k)

    drv = _Driver(rclpy_context, rudder=0.0, rpm=900.0, after=send_ack)
    ack = drv.node.create_publisher(UInt64, lockstep.ACK_TOPIC, 10)
    sim = processes.start("lauv_simulator", *NS, "-p", "lockstep:=true", "-p", "lockstep_gate:=true",
                          "-p", "lockstep_timeout_s:=1.0")
    assert wait_until(lambda: drv.node.count_subscribers(lockstep.ACK_TOPIC) >= 1, timeout=20, spin=drv.spin)
    t0 = time.monotonic()
    try:
        assert wait_until(lambda: len(drv.truth) >= 60, timeout=60, spin=drv.spin)
    finally:
        drv.ex.shutdown()
    wall = time.monotonic() - t0
    stamps = [t for t, _, _ in drv.truth]
    assert stamps[:60] == [k * 20_000_000 for k in range(60)]
    sim.send_signal(2)
    assert sim.wait(timeout=15) == 0, processes.log(0)[-3000:]
    assert "starting anyway" not in processes.log(0)      # the matched start, not its time-out
    timeouts = int(processes.log(0).split(" lockstep timeouts")[0].split()[-1])
    print(f"node: lockstep gate: 60 periods in {wall:.2f} s wall, {timeouts} timeout(s)")
    assert timeouts == 1 and wall >= 1.0


def test_command_guard_and_runtime_parameters(rclpy_context):
    from rclpy.parameter import Parameter
    from std_msgs.msg import Float64

    from lauv_dynamics.nodes.simulator import SimulatorNode

    node = SimulatorNode(context=rclpy_context)
    try:
        node._on_command(0, Float64(data=0.1))
        node._on_command(0, Float64(data=float("nan")))
        node._on_command(1, Float64(data=float("-inf")))
        node._on_command(2, Float64(data=5000.0))
        node._on_command(1, Float64(data=-2.0))
        assert node.command[0] == 0.1                          # NaN dropped: old command kept
        assert node.command[2] == node.p.rpm_max              # saturated
        assert node.command[1] == -node.p.fin_max_rad
        assert node.counts["dropped_commands"] == 2 and node.counts["saturated_commands"] == 2
        assert not node.set_parameters([Parameter("speed_factor", value=-1.0)])[0].successful
        assert not node.set_parameters([Parameter("seed", value=3)])[0].successful       # read-only
        assert node.set_parameters([Parameter("current_speed_mps", value=0.3)])[0].successful
        assert node.current_params.speed_mps == 0.3
        assert node.set_parameters([Parameter("speed_factor", value=0.0)])[0].successful
        assert node.cfg["speed_factor"] == 0.0
    finally:
        node.destroy_node()
