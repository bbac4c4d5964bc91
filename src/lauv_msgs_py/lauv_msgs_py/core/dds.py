"""DDS discovery kept on this machine unless the user chose otherwise (pure, no rclpy).

ROS 2 Jazzy reads ``ROS_AUTOMATIC_DISCOVERY_RANGE`` when a context is initialised: SUBNET (its
default) multicasts discovery on every interface, LOCALHOST keeps it on loopback. Every LAUV
entry point calls :func:`ensure_local_discovery` before its first ``rclpy.init``, and every child
process gets :func:`local_discovery_env`. An EMPTY value counts as unset (rmw treats it so), so
it becomes LOCALHOST too; multi-machine use is an explicit ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``.
"""
from __future__ import annotations

import os
from typing import MutableMapping

VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
LOCAL = "LOCALHOST"


def ensure_local_discovery(env: MutableMapping[str, str] | None = None) -> str:
    """Set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` in ``env`` (default ``os.environ``)
    unless it holds a non-blank value; return the value in force."""
    env = os.environ if env is None else env
    if not str(env.get(VARIABLE, "")).strip():
        env[VARIABLE] = LOCAL
    return env[VARIABLE]


def local_discovery_env(env: MutableMapping[str, str] | None = None) -> dict:
    """A copy of ``env`` (default ``os.environ``) with :func:`ensure_local_discovery` applied."""
    out = dict(os.environ if env is None else env)
    ensure_local_discovery(out)
    return out
