"""DDS discovery kept on this machine unless the user chose otherwise (pure, no rclpy).

ROS 2 Jazzy reads ``ROS_AUTOMATIC_DISCOVERY_RANGE`` when a context is initialised: SUBNET (its
default) multicasts discovery on every interface, LOCALHOST keeps discovery on loopback. Every
LAUV entry point calls :func:`ensure_local_discovery` before its first ``rclpy.init``, and every
child process gets :func:`local_discovery_env`. An EMPTY value counts as unset (rmw treats it so).

With Fast DDS (``RMW_IMPLEMENTATION`` unset or ``rmw_fastrtps*``) and no profiles file of the
user's (``FASTRTPS_DEFAULT_PROFILES_FILE``, read by Fast DDS 2.x; ``FASTDDS_DEFAULT_PROFILES_FILE``,
Fast DDS 3.x), both profile variables point to a profile of ``config/dds/``:

- range unset: ``fastdds_loopback.xml`` (UDPv4 on 127.0.0.1 only, unicast discovery to
  127.0.0.1, no shared memory) and the range becomes SYSTEM_DEFAULT, which leaves the transports
  to that profile. LOCALHOST alone still binds the participant's sockets on 0.0.0.0
  (rmw_fastrtps_cpp adds a UDPv4 transport without an interface whitelist), so with the
  profile every socket is bound to loopback.
- range LOCALHOST: ``fastdds_localhost.xml`` (the rmw's LOCALHOST transports and discovery, and
  the participant's user data announced on UDPv4 127.0.0.1 only).

Both keep user data off Fast DDS's shared-memory transport, through which a participant could
stop receiving from every writer for a few hundred milliseconds (docs/realtime.md, "Start-up
stall").
Otherwise (another rmw, a profile of the user's, no config directory) the range becomes (or
stays) LOCALHOST. Multi-machine use is an explicit ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import MutableMapping

VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
LOCAL = "LOCALHOST"
#: the range set with the loopback profile (rmw_fastrtps then applies the profile unchanged)
PROFILE_RANGE = "SYSTEM_DEFAULT"
#: Fast DDS 2.x and 3.x names of the profiles-file variable
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
PROFILE_NAME = "fastdds_loopback.xml"
#: the profile with the range LOCALHOST (user data over UDP loopback)
LOCALHOST_PROFILE_NAME = "fastdds_localhost.xml"


def _blank(env: MutableMapping[str, str], key: str) -> bool:
    return not str(env.get(key, "")).strip()


def profile_path(name: str = PROFILE_NAME) -> Path | None:
    """``config/dds/<name>`` (default ``fastdds_loopback.xml``) of
    :func:`lauv_msgs_py.core.paths.config_dir`, or None."""
    from .paths import config_dir

    try:
        path = config_dir() / "dds" / name
    except FileNotFoundError:
        return None
    return path if path.is_file() else None


def ensure_local_discovery(env: MutableMapping[str, str] | None = None) -> str:
    """Keep DDS on this machine in ``env`` (default ``os.environ``): a blank range becomes the
    loopback profile with SYSTEM_DEFAULT (Fast DDS, no profiles file of the user's), else
    LOCALHOST; a range LOCALHOST gets the localhost profile (same conditions); any other range
    the user chose is kept as it is (module doc). Returns the range in force."""
    env = os.environ if env is None else env
    rmw = str(env.get("RMW_IMPLEMENTATION", "")).strip()
    ours = (not rmw or rmw.startswith("rmw_fastrtps")) and all(_blank(env, k) for k in PROFILE_VARIABLES)
    if not _blank(env, VARIABLE):
        profile = profile_path(LOCALHOST_PROFILE_NAME) if ours and env[VARIABLE].strip() == LOCAL else None
        if profile is not None:
            env.update({key: str(profile) for key in PROFILE_VARIABLES})
        return env[VARIABLE]
    profile = profile_path() if ours else None
    if profile is None:
        env[VARIABLE] = LOCAL
    else:
        env.update({key: str(profile) for key in PROFILE_VARIABLES})
        env[VARIABLE] = PROFILE_RANGE
    return env[VARIABLE]


def local_discovery_env(env: MutableMapping[str, str] | None = None) -> dict:
    """A copy of ``env`` (default ``os.environ``) with :func:`ensure_local_discovery` applied."""
    out = dict(os.environ if env is None else env)
    ensure_local_discovery(out)
    return out
