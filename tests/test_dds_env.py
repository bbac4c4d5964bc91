"""DDS discovery stays on this machine: an unset OR EMPTY ROS_AUTOMATIC_DISCOVERY_RANGE becomes
the loopback Fast DDS profile (with SYSTEM_DEFAULT) or LOCALHOST in every entry point and child
environment; a value the user chose is kept."""
from pathlib import Path

import pytest

from lauv_msgs_py.core.dds import PROFILE_VARIABLES, ensure_local_discovery, local_discovery_env

pytestmark = [pytest.mark.unit, pytest.mark.faults]


@pytest.mark.parametrize("given, expected", [(None, "SYSTEM_DEFAULT"), ("", "SYSTEM_DEFAULT"),
                                             ("  ", "SYSTEM_DEFAULT"), ("SUBNET", "SUBNET"), ("OFF", "OFF"),
                                             ("LOCALHOST", "LOCALHOST")])
def test_empty_counts_as_unset(given, expected):
    env = {} if given is None else {"ROS_AUTOMATIC_DISCOVERY_RANGE": given}
    assert ensure_local_discovery(env) == expected
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == expected
    if expected == "SYSTEM_DEFAULT":          # the loopback profile, for Fast DDS 2.x and 3.x
        paths = {env[k] for k in PROFILE_VARIABLES}
        assert len(paths) == 1 and Path(paths.pop()).name == "fastdds_loopback.xml"
    else:
        assert not any(k in env for k in PROFILE_VARIABLES)


@pytest.mark.parametrize("extra", [{"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"},
                                   {"FASTRTPS_DEFAULT_PROFILES_FILE": "/my/profile.xml"},
                                   {"FASTDDS_DEFAULT_PROFILES_FILE": "/my/profile.xml"}])
def test_another_rmw_or_a_users_profile_gives_localhost(extra):
    env = dict(extra)
    assert ensure_local_discovery(env) == "LOCALHOST"
    assert {k: env[k] for k in PROFILE_VARIABLES if k in env} == {k: v for k, v in extra.items()
                                                                   if k in PROFILE_VARIABLES}


def test_no_profile_file_gives_localhost(monkeypatch, tmp_path):
    monkeypatch.setenv("LAUV_CONFIG_DIR", str(tmp_path))
    env = {}
    assert ensure_local_discovery(env) == "LOCALHOST" and not any(k in env for k in PROFILE_VARIABLES)


def test_child_env_of_lauv_run_is_local_when_the_variable_is_empty(monkeypatch):
    from lauv_bringup.run import child_env

    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
    monkeypatch.setenv("RMW_IMPLEMENTATION", "")
    for k in PROFILE_VARIABLES:
        monkeypatch.delenv(k, raising=False)
    env = child_env(7)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    assert Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).name == "fastdds_loopback.xml"
    assert env["RMW_IMPLEMENTATION"] == "rmw_fastrtps_cpp" and env["ROS_DOMAIN_ID"] == "7"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
    assert local_discovery_env()["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
