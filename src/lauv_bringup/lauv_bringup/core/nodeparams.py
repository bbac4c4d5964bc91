"""Every node's parameter table (pure; format :mod:`lauv_msgs_py.core.schema`): the recorder's and
the replay's parameters (typed frozen dataclasses, :func:`lauv_msgs_py.core.schema.param` fields),
the tables of the recorder, replay and live-view nodes built from them, and :func:`table` / :func:`effective` for any node
(what ``lauv config dump`` prints and the launch layers start from).

``config/<node>.yaml`` holds OVERRIDES only; a node's effective parameters are its table's
defaults with that file laid on them (:func:`effective`;
:func:`lauv_bringup.core.bringup.node_config` reads the file).
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Mapping

from lauv_msgs_py.core import diagnostics as D
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import schema
from lauv_msgs_py.core.schema import param

from . import liveview as LV

@dataclass(frozen=True)
class RecorderParams:
    """The lauv_recorder node's parameters (all read-only; ``lauv_bringup.recorder.RecorderConfig``
    is what the node builds from them)."""

    output: str = param("run.mcap", "MCAP file written", read_only=True)
    extra_topics: str = param("", "more topics to record: names or globs separated by spaces or commas",
                              read_only=True)
    record_all: bool = param(False, "also record every topic under the node namespace", read_only=True)
    compression: str = param("zstd", "chunk compression: zstd, lz4 or none", read_only=True)
    chunk_size: int = param(32768, "uncompressed bytes per chunk", (1024, 64 * 2**20), read_only=True)
    max_chunk_age_s: float = param(0.1, "s (wall): a chunk is closed and flushed after this, bounding SIGKILL loss",
                                   (0.01, 60.0), read_only=True)
    queue_depth: int = param(1000, "subscription history depth, messages", (1, 100000), read_only=True)
    discovery_period_s: float = param(0.5, "s, graph poll period for extra topics", (0.05, 60.0), read_only=True)
    lockstep: bool = param(False, "lockstep run: sensors/* subscribed reliable like every topic; false: best "
                           "effort, so a best-effort (sensor-data QoS) driver is recorded too", read_only=True)
    metadata_file: str = param("", "JSON/YAML file {record: {key: value}} stored as MCAP metadata at start",
                               read_only=True)
    metadata_json: str = param("", "JSON string {record: {key: value}} stored as MCAP metadata at start",
                               read_only=True)


@dataclass(frozen=True)
class ReplayParams:
    """The lauv_replay node's parameters (all read-only; ``lauv_bringup.replay.ReplayConfig`` is
    what the node builds from them)."""

    input: str = param("", "MCAP file to replay", read_only=True)
    rate: float = param(1.0, "playback speed factor", (0.001, 1000.0), read_only=True)
    loop: bool = param(False, "start again at the end", read_only=True)
    start_offset_s: float = param(0.0, "s of the recording skipped", read_only=True)
    clock: bool = param(False, "publish /clock from the recording's log times", read_only=True)
    topics: str = param("", "only these topics: names or globs, space/comma separated", read_only=True)
    remap: str = param("", "from:=to pairs, space/comma separated", read_only=True)
    wait_for_subscribers_s: float = param(0.0, "s (wall) to wait for a subscriber on every replayed topic before "
                                          "starting", read_only=True)
    consumers: str = param("", "node names (name or /ns/name, space/comma separated) that wait_for_subscribers_s "
                           "waits for, instead of any subscriber", read_only=True)
    partial: bool = param(False, "accept a truncated recording", read_only=True)


RECORDER_PARAMS = schema.table_of(RecorderParams)
REPLAY_PARAMS = schema.table_of(ReplayParams)
#: live-view node parameters (lauv_bringup.core.liveview.BridgeConfig)
FOXGLOVE_PARAMS = schema.table_of(LV.BridgeConfig)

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
