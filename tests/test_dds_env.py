"""DDS discovery stays on this machine: an unset OR EMPTY ROS_AUTOMATIC_DISCOVERY_RANGE becomes
LOCALHOST in every entry point and child environment; a value the user chose is kept."""
import pytest

from lauv_msgs_py.core.dds import ensure_local_discovery, local_discovery_env

pytestmark = [pytest.mark.unit, pytest.mark.faults]


@pytest.mark.parametrize("given, expected", [(None, "LOCALHOST"), ("", "LOCALHOST"), ("  ", "LOCALHOST"),
                                             ("SUBNET", "SUBNET"), ("OFF", "OFF"), ("LOCALHOST", "LOCALHOST")])
def test_empty_counts_as_unset(given, expected):
    env = {} if given is None else {"ROS_AUTOMATIC_DISCOVERY_RANGE": given}
    assert ensure_local_discovery(env) == expected
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == expected


def test_child_env_of_lauv_run_is_local_when_the_variable_is_empty(monkeypatch):
    from lauv_bringup.run import child_env

    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
    monkeypatch.setenv("RMW_IMPLEMENTATION", "")
    env = child_env(7)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["RMW_IMPLEMENTATION"] == "rmw_fastrtps_cpp" and env["ROS_DOMAIN_ID"] == "7"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
    assert local_discovery_env()["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
