"""Every node's parameter table (pure; format :mod:`lauv_msgs_py.core.schema`): the tables of
the recorder, replay and live-view nodes, and :func:`table` / :func:`effective` for any node
(what ``lauv config dump`` prints and the launch layers start from).

``config/<node>.yaml`` holds OVERRIDES only; a node's effective parameters are its table's
defaults with that file laid on them (:func:`effective`;
:func:`lauv_bringup.core.bringup.node_config` reads the file).
"""
from __future__ import annotations

import importlib
from typing import Any, Mapping

from lauv_msgs_py.core import diagnostics as D
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import schema

from . import liveview as LV

RECORDER_DEFAULTS = {
    "output": "run.mcap",
    "extra_topics": "",
    "record_all": False,
    "compression": "zstd",
    "chunk_size": 32768,
    "max_chunk_age_s": 0.1,
    "queue_depth": 1000,
    "discovery_period_s": 0.5,
    "metadata_file": "",
    "metadata_json": "",
    "lockstep": False,
}

#: name -> (default, description, (lo, hi) or None, read_only): lauv_msgs_py.parameters
_RECORDER_DESCRIPTIONS = {
    "output": ("MCAP file written", None),
    "extra_topics": ("more topics to record: names or globs separated by spaces or commas", None),
    "record_all": ("also record every topic under the node namespace", None),
    "compression": ("chunk compression: zstd, lz4 or none", None),
    "chunk_size": ("uncompressed bytes per chunk", (1024, 64 * 2**20)),
    "max_chunk_age_s": ("s (wall): a chunk is closed and flushed after this, bounding SIGKILL loss", (0.01, 60.0)),
    "queue_depth": ("subscription history depth, messages", (1, 100000)),
    "discovery_period_s": ("s, graph poll period for extra topics", (0.05, 60.0)),
    "lockstep": ("lockstep run: sensors/* subscribed reliable like every topic; false: best effort, so a "
                 "best-effort (sensor-data QoS) driver is recorded too", None),
    "metadata_file": ("JSON/YAML file {record: {key: value}} stored as MCAP metadata at start", None),
    "metadata_json": ("JSON string {record: {key: value}} stored as MCAP metadata at start", None),
}
RECORDER_PARAMS = {k: (RECORDER_DEFAULTS[k], desc, rng, True) for k, (desc, rng) in _RECORDER_DESCRIPTIONS.items()}

REPLAY_DEFAULTS = {
    "input": "",
    "rate": 1.0,
    "loop": False,
    "start_offset_s": 0.0,
    "clock": False,
    "topics": "",
    "remap": "",
    "wait_for_subscribers_s": 0.0,
    "consumers": "",
    "partial": False,
}
#: name -> (default, description, (lo, hi) or None, read_only): lauv_msgs_py.parameters
_REPLAY_DESCRIPTIONS = {
    "input": ("MCAP file to replay", None),
    "rate": ("playback speed factor", (0.001, 1000.0)),
    "loop": ("start again at the end", None),
    "start_offset_s": ("s of the recording skipped", None),
    "clock": ("publish /clock from the recording's log times", None),
    "topics": ("only these topics: names or globs, space/comma separated", None),
    "remap": ("from:=to pairs, space/comma separated", None),
    "wait_for_subscribers_s": ("s (wall) to wait for a subscriber on every replayed topic before starting", None),
    "consumers": ("node names (name or /ns/name, space/comma separated) that wait_for_subscribers_s "
                  "waits for, instead of any subscriber", None),
    "partial": ("accept a truncated recording", None),
}
REPLAY_PARAMS = {k: (REPLAY_DEFAULTS[k], desc, rng, True) for k, (desc, rng) in _REPLAY_DESCRIPTIONS.items()}

_FOXGLOVE_DESCRIPTIONS = {"port": "TCP port on 127.0.0.1 (0 = any free port, logged)",
        "max_rate_hz": "largest rate per stream, messages per wall-clock s (0 = every message)",
        "track_spacing_s": "message time between two poses of a track, s",
        "track_max_poses": "poses kept per track (the oldest are dropped)",
        "track_rate_hz": "track messages per wall-clock s",
        "truth_frame": "child frame of odom for the simulator's true pose",
        "nav_frame": "child frame of odom for the observer's estimate",
        "diagnostics_topic": "diagnostic_msgs/DiagnosticArray topic passed through ('' = none)"}

#: live-view node parameters (lauv_bringup.core.liveview.BridgeConfig)
FOXGLOVE_PARAMS = {k: (v, _FOXGLOVE_DESCRIPTIONS[k], None, True) for k, v in LV.DEFAULTS.items()}

FOXGLOVE = "lauv_foxglove"
REPLAY = "lauv_replay"
#: node -> where its table is (module, attribute; pure modules), without ``diagnostics.*``
_SOURCES = {
    L.SIMULATOR: ("lauv_dynamics.core.nodeparams", "SIMULATOR_PARAMS"),
    L.SENSORS: ("lauv_dynamics.core.nodeparams", "SENSORS_PARAMS"),
    L.OBSERVER: ("lauv_observer.core.nodeparams", "PARAMS"),
    L.HEADING_CONTROLLER: ("lauv_control.core.nodeparams", "TABLES"),
    L.PITCH_CONTROLLER: ("lauv_control.core.nodeparams", "TABLES"),
    L.SPEED_CONTROLLER: ("lauv_control.core.nodeparams", "TABLES"),
    L.RECORDER: (__name__, "RECORDER_PARAMS"),
    REPLAY: (__name__, "REPLAY_PARAMS"),
    FOXGLOVE: (__name__, "FOXGLOVE_PARAMS"),
}
#: every node with a parameter table (``lauv config dump`` prints them in this order)
NODES = tuple(_SOURCES)


def table(node: str) -> dict:
    """The complete parameter table of ``node`` (with its ``diagnostics.*`` entries); KeyError
    for a node without one."""
    mod, attr = _SOURCES[node]
    t = getattr(importlib.import_module(mod), attr)
    t = t[node] if attr == "TABLES" else t
    return {**t, **(D.param_table(node) if node in D.NODE_FIELDS else {})}


def effective(node: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The effective ``ros__parameters`` of ``node`` (nested as in a params file): its defaults
    with ``overrides`` (the ``ros__parameters`` of ``config/<node>.yaml``, flat or nested) laid
    on them."""
    return schema.merge(schema.nest(schema.defaults(table(node))), overrides or {})


def dump(node: str, overrides: Mapping[str, Any] | None = None) -> str:
    """``lauv config dump NODE``: the node's effective params file, every parameter with its
    description, range and read-only flag."""
    return schema.dump_text(node, table(node), overrides)
