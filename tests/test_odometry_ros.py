"""ros tier: nav_msgs/Odometry built from (eta, nu, covariances) in one process, sent over DDS and
decoded in another process, gives back the arrays (to 1e-9); and the setpoint QoS (reliable,
transient-local) hands the last setpoint to a subscriber process started after it was sent."""
from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from lauv_msgs_py.core import gnc

pytestmark = pytest.mark.ros

NS_ARGS = ["--ros-args", "-r", "__ns:=/lauv"]

PUBLISHER = r'''
import json, sys, time
import numpy as np
import rclpy
from nav_msgs.msg import Odometry
from lauv_msgs_py.converters import ns_to_stamp, odometry_from_eta_nu
from lauv_msgs_py.qos import STREAM_QOS

cases = json.load(open(sys.argv[1]))
rclpy.init(args=sys.argv)
node = rclpy.create_node("odometry_roundtrip_pub")
pub = node.create_publisher(Odometry, "nav/odometry", STREAM_QOS)
msgs = [odometry_from_eta_nu(c["eta"], c["nu"], ns_to_stamp(i + 1), np.array(c["pose_cov"]),
                             np.array(c["twist_cov"])) for i, c in enumerate(cases)]
seen, deadline = False, time.monotonic() + 60.0
while time.monotonic() < deadline:
    if pub.get_subscription_count() > 0:
        seen = True
        for m in msgs:
            pub.publish(m)
    elif seen:
        break  # the decoder has everything and left
    rclpy.spin_once(node, timeout_sec=0.2)
print("publisher done, matched:", seen, flush=True)
node.destroy_node()
rclpy.shutdown()
sys.exit(0 if seen else 1)
'''

DECODER = r'''
import json, sys, time
import rclpy
from nav_msgs.msg import Odometry
from lauv_msgs_py.converters import eta_nu_from_odometry, stamp_to_ns
from lauv_msgs_py.qos import STREAM_QOS

n_cases, out_path = int(sys.argv[1]), sys.argv[2]
rclpy.init(args=sys.argv)
node = rclpy.create_node("odometry_roundtrip_decoder")
got = {}

def on_odometry(msg):
    eta, nu, pose_cov, twist_cov = eta_nu_from_odometry(msg)
    got[str(stamp_to_ns(msg.header.stamp) - 1)] = {
        "eta": eta.tolist(), "nu": nu.tolist(), "pose_cov": pose_cov.tolist(),
        "twist_cov": twist_cov.tolist(), "frame_id": msg.header.frame_id,
        "child_frame_id": msg.child_frame_id}

node.create_subscription(Odometry, "nav/odometry", on_odometry, STREAM_QOS)
deadline = time.monotonic() + 60.0
while len(got) < n_cases and time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.1)
json.dump(got, open(out_path, "w"))
print("decoder got", len(got), "of", n_cases, flush=True)
node.destroy_node()
rclpy.shutdown()
sys.exit(0 if len(got) == n_cases else 1)
'''

SETPOINT_PUB = r'''
import sys, time
import rclpy
from std_msgs.msg import Float64
from lauv_msgs_py.core.topics import SETPOINT_HEADING
from lauv_msgs_py.qos import SETPOINT_QOS

rclpy.init(args=sys.argv)
node = rclpy.create_node("late_setpoint_pub")
pub = node.create_publisher(Float64, SETPOINT_HEADING, SETPOINT_QOS)
pub.publish(Float64(data=float(sys.argv[1])))
print("PUBLISHED", flush=True)
seen, deadline = False, time.monotonic() + 60.0
while time.monotonic() < deadline:
    n = pub.get_subscription_count()
    seen = seen or n > 0
    if seen and n == 0:
        break
    rclpy.spin_once(node, timeout_sec=0.1)
node.destroy_node()
rclpy.shutdown()
'''

SETPOINT_SUB = r'''
import sys, time
import rclpy
from std_msgs.msg import Float64
from lauv_msgs_py.core.topics import SETPOINT_HEADING
from lauv_msgs_py.qos import SETPOINT_QOS

rclpy.init(args=sys.argv)
node = rclpy.create_node("late_setpoint_sub")
got = []
node.create_subscription(Float64, SETPOINT_HEADING, lambda m: got.append(m.data), SETPOINT_QOS)
deadline = time.monotonic() + 30.0
while not got and time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.1)
print(repr(got[0]) if got else "NONE", flush=True)
node.destroy_node()
rclpy.shutdown()
sys.exit(0 if got else 1)
'''


def make_cases(n: int = 12) -> list[dict]:
    rng = np.random.default_rng(1213)
    cases = []
    for i in range(n):
        eta = np.concatenate([rng.uniform(-2000, 2000, 2), rng.uniform(0, 100, 1), rng.uniform(-np.pi, np.pi, 1),
                              rng.uniform(-1.5, 1.5, 1), rng.uniform(-np.pi, np.pi, 1)])
        nu = np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-1, 1, 3)])
        A, B = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
        cases.append({"eta": eta.tolist(), "nu": nu.tolist(), "pose_cov": (A @ A.T).tolist(),
                      "twist_cov": (B @ B.T).tolist()})
    # known corner cases: at rest heading north at the surface; heading exactly south (psi = pi)
    cases[0].update(eta=[0.0] * 6, nu=[0.0] * 6)
    cases[1].update(eta=[5.0, -3.0, 5.0, 0.0, 0.0, np.pi], nu=[1.2, 0.0, 0.0, 0.0, 0.0, 0.0])
    return cases


def _script(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _finish(proc, timeout):
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return out


def test_odometry_roundtrip_between_processes(ros_env, tmp_path):
    cases = make_cases()
    cases_file = tmp_path / "cases.json"
    cases_file.write_text(json.dumps(cases))
    out_file = tmp_path / "decoded.json"
    t0 = time.monotonic()
    pub = subprocess.Popen([sys.executable, _script(tmp_path, "pub.py", PUBLISHER), str(cases_file), *NS_ARGS],
                           env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    dec = subprocess.Popen([sys.executable, _script(tmp_path, "dec.py", DECODER), str(len(cases)), str(out_file),
                            *NS_ARGS], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    dec_out = _finish(dec, 90)
    pub_out = _finish(pub, 30)
    assert dec.returncode == 0, dec_out + pub_out
    assert pub.returncode == 0, pub_out
    got = json.loads(out_file.read_text())
    assert sorted(int(k) for k in got) == list(range(len(cases)))
    worst = 0.0
    for i, case in enumerate(cases):
        d = got[str(i)]
        assert d["frame_id"] == "odom" and d["child_frame_id"] == "base_link"
        eta, eta2 = np.array(case["eta"]), np.array(d["eta"])
        err = np.concatenate([eta2[:3] - eta[:3], gnc.wrap_angle(eta2[3:] - eta[3:]),
                              np.array(d["nu"]) - case["nu"],
                              (np.array(d["pose_cov"]) - case["pose_cov"]).ravel(),
                              (np.array(d["twist_cov"]) - case["twist_cov"]).ravel()])
        worst = max(worst, float(np.abs(err).max()))
    assert worst < 1e-9, worst
    print(f"odometry round trip over DDS: {len(cases)} messages, worst error {worst:.3g}, "
          f"{time.monotonic() - t0:.2f} s")


def test_setpoint_qos_reaches_a_late_subscriber(ros_env, tmp_path):
    pub = subprocess.Popen([sys.executable, _script(tmp_path, "sp_pub.py", SETPOINT_PUB), "1.25", *NS_ARGS],
                           env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert pub.stdout.readline().strip() == "PUBLISHED"   # sent before the subscriber exists
        sub = subprocess.run([sys.executable, _script(tmp_path, "sp_sub.py", SETPOINT_SUB), *NS_ARGS],
                             env=ros_env, capture_output=True, text=True, timeout=60)
        assert sub.returncode == 0, sub.stdout + sub.stderr
        assert float(sub.stdout.strip().splitlines()[-1]) == 1.25
    finally:
        _finish(pub, 30)
