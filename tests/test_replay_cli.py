"""`lauv replay` / `lauv_replay` bad input: one-line error, exit code 2, never a traceback; the
node's parameter defaults equal config/lauv_replay.yaml; pure topic filter/remap rules."""
from __future__ import annotations

import pytest

from lauv_bringup import replay as RP

pytestmark = pytest.mark.ros



@pytest.fixture
def recording(tmp_path):
    from lauv_bringup.synthetic import write_synthetic_run

    path = tmp_path / "run.mcap"
    write_synthetic_run(path)
    return path


def test_bad_inputs_exit_2_one_line(recording, tmp_path, capsys):
    text = tmp_path / "x.mcap"
    text.write_text("hello\n")
    cut = tmp_path / "cut.mcap"
    raw = recording.read_bytes()
    cut.write_bytes(raw[: len(raw) // 3])
    cases = {
        "not mcap": [str(text)],
        "truncated": [str(cut)],
        "missing": [str(tmp_path / "none.mcap")],
        "unknown topic filter": [str(recording), "--topics", "sensors/sonar"],
        "rate 0": [str(recording), "--rate", "0"],
        "start past end": [str(recording), "--start", "1e6"],
        "bad remap": [str(recording), "--remap", "truth/odometry"],
        "bad option": [str(recording), "--fast"],
    }
    for name, argv in cases.items():
        assert RP.cli_main(argv) == 2, name
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("lauv replay: error:"), (name, err)
        assert "Traceback" not in err[0]
    assert RP.cli_main([str(recording), "--topics", "sensors/sonar"]) == 2
    assert "sensors/sonar" in capsys.readouterr().err


def test_filters_and_remaps():
    rec = ["/clock", "/lauv/sensors/imu", "/lauv/sensors/gps", "/lauv/truth/odometry",
           "/lauv/actuators/rudder"]
    assert RP.select_topics(rec, ["sensors/*"]) == ["/lauv/sensors/gps", "/lauv/sensors/imu"]
    assert RP.select_topics(rec, ["/lauv/actuators/*", "truth/odometry"]) == [
        "/lauv/actuators/rudder", "/lauv/truth/odometry"]
    assert RP.select_topics(rec, []) == sorted(rec)
    with pytest.raises(RP.ReplayError, match="matches no recorded topic"):
        RP.select_topics(rec, ["sensors/dvl"])
    remaps = RP.parse_remaps(["sensors/imu:=sensors/imu_old", "/clock:=/clock_rec"])
    assert RP.remapped("/lauv/sensors/imu", remaps) == "/lauv/sensors/imu_old"
    assert RP.remapped("/clock", remaps) == "/clock_rec"
    assert RP.remapped("/lauv/sensors/gps", remaps) == "/lauv/sensors/gps"


def test_qos_from_recorded_profiles():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    from lauv_msgs_py.core.msgdef import spec_profile

    q = RP.qos_from_profiles([spec_profile(True, True, 1)])
    assert q.reliability == ReliabilityPolicy.RELIABLE and q.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert q.depth == 1
    q = RP.qos_from_profiles([spec_profile(True, False, 50), spec_profile(False, False, 5)])
    assert q.reliability == ReliabilityPolicy.BEST_EFFORT and q.depth == 50
    unknown = dict(spec_profile(True, False, 0), history=3)
    assert RP.qos_from_profiles([unknown]).depth == 100


def test_node_declares_the_config_dump(rclpy_context, recording):
    from rclpy.parameter import Parameter

    from conftest import assert_declared_equal_dump

    node = RP.ReplayNode(context=rclpy_context,
                         parameter_overrides=[Parameter("input", value=str(recording)),
                                              Parameter("wait_for_subscribers_s", value=600.0)])
    try:
        assert_declared_equal_dump(node, "lauv_replay", skip=("input", "wait_for_subscribers_s"))
        res = node.set_parameters([Parameter("rate", value=3.0)])[0]
        assert not res.successful   # read-only
    finally:
        node.stop()
        node.destroy_node()


def test_node_without_input_exits_2(processes):
    p = processes.start("lauv_replay")
    assert p.wait(30) == 2
    assert "input" in processes.log(0)
