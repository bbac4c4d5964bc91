"""DDS discovery stays on this machine: an unset OR EMPTY ROS_AUTOMATIC_DISCOVERY_RANGE becomes
the loopback Fast DDS profile (with SYSTEM_DEFAULT) or LOCALHOST in every entry point and child
environment; a value the user chose is kept, LOCALHOST with the localhost profile (user data
over UDP loopback, not shared memory)."""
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
    if expected in ("SYSTEM_DEFAULT", "LOCALHOST"):   # a profile of ours, for Fast DDS 2.x and 3.x
        paths = {env[k] for k in PROFILE_VARIABLES}
        name = "fastdds_loopback.xml" if expected == "SYSTEM_DEFAULT" else "fastdds_localhost.xml"
        assert len(paths) == 1 and Path(paths.pop()).name == name
    else:
        assert not any(k in env for k in PROFILE_VARIABLES)


@pytest.mark.parametrize("extra", [{"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"},
                                   {"FASTRTPS_DEFAULT_PROFILES_FILE": "/my/profile.xml"},
                                   {"FASTDDS_DEFAULT_PROFILES_FILE": "/my/profile.xml"}])
@pytest.mark.parametrize("given", [None, "LOCALHOST"])
def test_another_rmw_or_a_users_profile_gives_localhost(extra, given):
    env = dict(extra) if given is None else {**extra, "ROS_AUTOMATIC_DISCOVERY_RANGE": given}
    assert ensure_local_discovery(env) == "LOCALHOST"
    assert {k: env[k] for k in PROFILE_VARIABLES if k in env} == {k: v for k, v in extra.items()
                                                                   if k in PROFILE_VARIABLES}


@pytest.mark.parametrize("given", [None, "LOCALHOST"])
def test_no_profile_file_gives_localhost(monkeypatch, tmp_path, given):
    monkeypatch.setenv("LAUV_CONFIG_DIR", str(tmp_path))
    env = {} if given is None else {"ROS_AUTOMATIC_DISCOVERY_RANGE": given}
    assert ensure_local_discovery(env) == "LOCALHOST" and not any(k in env for k in PROFILE_VARIABLES)


def test_profiles_keep_user_data_off_shared_memory():
    """Both profiles announce user data on UDPv4 127.0.0.1 and the loopback one has no SHM
    transport (docs/realtime.md, "Start-up stall")."""
    import xml.etree.ElementTree as ET

    from lauv_msgs_py.core.dds import LOCALHOST_PROFILE_NAME, profile_path

    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    loop = ET.parse(profile_path()).getroot()
    assert [t.text for t in loop.iterfind(".//f:transport_descriptor/f:type", ns)] == ["UDPv4"]
    local = ET.parse(profile_path(LOCALHOST_PROFILE_NAME)).getroot()
    addr = [a.text for a in local.iterfind(".//f:defaultUnicastLocatorList/f:locator/f:udpv4/f:address", ns)]
    assert addr == ["127.0.0.1"]
    assert local.find(".//f:participant", ns).get("is_default_profile") == "true"


def test_child_env_of_lauv_run_is_local_when_the_variable_is_empty(monkeypatch):
    from lauv_bringup.processes import child_env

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
