"""End to end: `lauv rerun` of a recorded lockstep `lauv run` (ci_heading_depth, 8 s) into a live
observer (docs/recording.md "lauv rerun").

- on an unchanged tree every nav/odometry message of the rerun has the original's CDR bytes
  (hence every decoded field equal), exit 0; with the controllers too, every command and
  controller state message as well;
- a changed observer gain (steering_switching_scale 0) gives a non-empty diff on nav/odometry,
  the first estimate still identical, exit 4;
- bad input (an unknown -p key, a file that is not MCAP) is one line, exit 2, no process started.
Each rerun leaves no process behind. One recording serves the module.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from conftest import _next_domain, tagged_processes
from lauv_msgs_py.bag import BagReader

pytestmark = pytest.mark.e2e

LAUV = str(Path(sys.executable).parent / "lauv")
NAV = "/lauv/nav/odometry"


def _lauv(*args, timeout=300):
    tag = uuid.uuid4().hex
    env = dict(os.environ, LAUV_TEST_TAG=tag, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    t0 = time.monotonic()
    p = subprocess.run([LAUV, *args], capture_output=True, text=True, env=env, timeout=timeout)
    wall = time.monotonic() - t0
    assert tagged_processes(tag) == [], "processes left behind"
    print(f"\nlauv {args[0]}: {wall:.1f} s wall, exit {p.returncode}")
    return p


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    p = _lauv("run", "ci_heading_depth", "--duration", "8", "--json", "--out", str(out),
              "--domain-id", str(_next_domain()))
    assert p.returncode == 0, p.stderr[-2000:]
    return out / "run.mcap"


def _rerun(recording, out: Path, *extra):
    return _lauv("rerun", str(recording), "--nodes", "observer", "--out", str(out),
                 "--domain-id", str(_next_domain()), *extra)


def test_unchanged_tree_reruns_bit_identical(recording, tmp_path):
    p = _rerun(recording, tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr[-2000:]
    assert "IDENTICAL" in p.stdout
    original = [m.data for m in BagReader(recording).iter_messages([NAV])]
    again = [m.data for m in BagReader(tmp_path / "rerun.mcap").iter_messages([NAV])]
    assert len(original) == 401 and again == original          # every message's bytes
    rep = json.loads((tmp_path / "rerun.json").read_text())
    d = rep["topics"]["nav/odometry"]
    assert rep["exit_code"] == 0 and rep["identical"] is True and rep["periods"] == 401
    assert (d["paired"], d["only_first"], d["only_second"], d["differing"]) == (401, 0, 0, 0)
    assert d["bit_identical"] is True and d["bytes_identical"] == 401 and d["max_abs"] == 0.0


def test_observer_and_controllers_rerun_bit_identical(recording, tmp_path):
    """--nodes observer,controllers: the controllers answer the rerun's estimates, the observer
    takes their commands; every output message has the original's bytes."""
    p = _lauv("rerun", str(recording), "--nodes", "observer,controllers", "--out", str(tmp_path),
              "--domain-id", str(_next_domain()))
    assert p.returncode == 0, p.stdout + p.stderr[-2000:]
    rep = json.loads((tmp_path / "rerun.json").read_text())
    assert set(rep["topics"]) == {"nav/odometry", "actuators/rudder", "actuators/elevator", "actuators/propeller",
                                  "control/heading/state", "control/pitch/state", "control/speed/state"}
    for t, d in rep["topics"].items():
        assert (d["paired"], d["bytes_identical"], d["differing"], d["bit_identical"]) == (401, 401, 0, True), t
    orig, again = BagReader(recording), BagReader(tmp_path / "rerun.mcap")
    for t in ("/lauv/actuators/rudder", "/lauv/control/pitch/state"):
        assert [m.data for m in again.iter_messages([t])] == [m.data for m in orig.iter_messages([t])]


def test_changed_gain_gives_a_diff_and_exit_4(recording, tmp_path):
    p = _rerun(recording, tmp_path, "-p", "observer:steering_switching_scale:=0.0")
    assert p.returncode == 4, p.stdout + p.stderr[-2000:]
    assert "DIFFERENT" in p.stdout and "nav/odometry psi" in p.stdout
    rep = json.loads((tmp_path / "rerun.json").read_text())
    assert set(rep["topics"]) == {"nav/odometry"} and rep["exit_code"] == 4
    d = rep["topics"]["nav/odometry"]
    assert d["paired"] == 401 and d["bit_identical"] is False
    assert d["differing"] > 100 and d["bytes_identical"] < 401
    assert d["first_differing_ns"] > 0          # the first estimate does not depend on the gain
    # the switching term acts on the steering states: heading and yaw rate move, by a little
    for f in ("psi", "r", "v"):
        assert 0.0 < d["fields"][f]["max_abs"] < 0.1, (f, d["fields"][f])
    run_params = json.loads(BagReader(tmp_path / "rerun.mcap").metadata["lauv_parameters"]["lauv_observer"])
    assert run_params["steering_switching_scale"] == 0.0


def test_bad_input_is_one_line_exit_2(recording, tmp_path):
    p = _rerun(recording, tmp_path / "a", "-p", "observer:steering_switching_scal:=0.0")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "no such parameter" in p.stderr
    notmcap = tmp_path / "x.mcap"
    notmcap.write_text("hello")
    p = _lauv("rerun", str(notmcap), "--out", str(tmp_path / "b"))
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "not an MCAP file" in p.stderr
    p = _rerun(recording, tmp_path / "c", "-p", "heading_controller:smc.k:=1.0")   # not rerun: no effect
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "is not rerun" in p.stderr
    assert not (tmp_path / "a" / "lauv_observer.log").exists()


def test_another_publisher_on_an_input_fails_the_rerun(recording, tmp_path, rclpy_context, ros_domain):
    """A live graph on the rerun's domain would mix its messages with the recording's: refused."""
    import rclpy
    from sensor_msgs.msg import Imu

    from conftest import wait_until
    from lauv_msgs_py.qos import qos_for_topic

    node = rclpy.create_node("intruder", namespace="/lauv", context=rclpy_context)
    try:
        node.create_publisher(Imu, "sensors/imu", qos_for_topic("sensors/imu"))
        assert wait_until(lambda: node.count_publishers("/lauv/sensors/imu") == 1, 15.0)
        p = _lauv("rerun", str(recording), "--out", str(tmp_path), "--domain-id", str(ros_domain))
    finally:
        node.destroy_node()
    assert p.returncode == 1, p.stdout + p.stderr[-2000:]
    assert "another node publishes on /lauv/sensors/imu" in p.stderr and not (tmp_path / "rerun.json").exists()
