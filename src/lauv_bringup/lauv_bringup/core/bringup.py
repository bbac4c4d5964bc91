"""The node list of the LAUV graph: ONE function for the launch file, ``lauv up`` and ``lauv run``
(pure, no rclpy, no launch package).

:func:`graph_nodes` returns, for each node of the graph, its package, executable, node name and
the complete parameter mapping it must get, built in layers (later wins):

1. the node's defaults (:mod:`lauv_bringup.core.nodeparams`) with its shipped file
   ``config/<node>.yaml`` laid on them (:func:`node_config`; the files hold overrides only and
   are keyed by the bare node name, which ROS 2 would not apply under a namespace, so they are
   read here and handed on as values);
2. the graph settings of :class:`GraphOptions`: ``use_sim_time``, ``law`` (heading and pitch
   controllers), ``nav_mode`` (sensors and observer), ``speed_factor`` (simulator),
   ``lockstep``, the recorder's ``output``;
3. ``layers``: further per-node mappings (``lauv run`` passes the scenario's conditions and
   overrides);
4. the user's overrides file (:func:`read_overrides`: a ROS 2 parameter file whose keys may be
   the bare node name, ``/<ns>/<node>``, ``/**/<node>`` or ``/**``).

:func:`ros_args` turns a spec into the ``--ros-args`` of its process (``lauv up``, ``lauv run``),
and ``NodeSpec.prefix`` is what goes before its executable (``chrt -f N`` with ``rt_priority``);
``share/lauv_bringup/launch/lauv.launch.py`` turns the same specs into ``launch_ros`` Node
actions. Launch arguments and their defaults are :data:`LAUNCH_ARGUMENTS`, parsed and validated
by :func:`options_from_strings` (one-line :class:`BringupError` naming the argument).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from lauv_control.core.laws import law_names
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics
from lauv_msgs_py.core.errors import ParameterError

#: node name (= executable) -> package, in start order
NODE_PACKAGES = {
    L.SIMULATOR: "lauv_dynamics",
    L.SENSORS: "lauv_dynamics",
    L.OBSERVER: "lauv_observer",
    L.HEADING_CONTROLLER: "lauv_control",
    L.PITCH_CONTROLLER: "lauv_control",
    L.SPEED_CONTROLLER: "lauv_control",
    L.RECORDER: "lauv_bringup",
}
NODES = L.NODES
assert tuple(NODE_PACKAGES) == NODES
#: nodes that stand in for the vehicle; left out with ``simulator:=false`` (real drivers)
SIMULATION_NODES = (L.SIMULATOR, L.SENSORS)
CONTROLLERS = (L.HEADING_CONTROLLER, L.PITCH_CONTROLLER, L.SPEED_CONTROLLER)
#: nodes of the sensor-to-actuator chain: the ones ``rt_priority`` puts under SCHED_FIFO (the
#: recorder stays on normal scheduling, in the gaps)
RT_NODES = (L.SIMULATOR, L.SENSORS, L.OBSERVER) + CONTROLLERS
NAV_MODES = ("gps", "dead_reckoning")
#: the optional live-view node (``foxglove:=true``): not one of NODES, the launch file's default list
FOXGLOVE = "lauv_foxglove"
DEFAULT_FOXGLOVE_PORT = 8765   # = lauv_bringup.core.liveview.DEFAULT_PORT (a test checks)
DEFAULT_NAMESPACE = topics.DEFAULT_NAMESPACE.strip("/")

#: launch argument -> (default as text, description); ``lauv up`` has the same options
LAUNCH_ARGUMENTS = {
    "namespace": (DEFAULT_NAMESPACE, "ROS namespace of every node and topic"),
    "law": ("smc", f"heading and pitch control law: {' | '.join(law_names())}"),
    "nav_mode": ("gps", "navigation: gps (fixes at the surface) | dead_reckoning"),
    "simulator": ("true", "start the simulator and the sensor models (false: real drivers publish sensors/*)"),
    "use_sim_time": ("auto", "nodes on the simulator's /clock: true | false | auto (= simulator)"),
    "speed_factor": ("1.0", "simulator pacing: 1 = real time, 0 = as fast as possible"),
    "record": ("false", "also start the MCAP recorder"),
    "output": ("run.mcap", "the recorder's output file (with record:=true)"),
    "params_file": ("", "a ROS 2 parameter file of overrides (keys: node name, /ns/node, /**/node or /**)"),
    "rt_priority": ("0", "SCHED_FIFO priority 1-99 of the simulator, sensors, observer and controllers "
                    "(`chrt -f`; needs CAP_SYS_NICE or an rtprio limit); 0 = normal scheduling"),
    "foxglove": ("false", "also start lauv_foxglove: the topics over the Foxglove WebSocket protocol "
                 "on 127.0.0.1 (docs/liveview.md)"),
    "foxglove_port": (str(DEFAULT_FOXGLOVE_PORT), "lauv_foxglove's TCP port on 127.0.0.1 (with foxglove:=true)"),
}


class BringupError(ParameterError):
    """A bad launch argument or overrides file; ``str()`` is one line naming it."""


@dataclass(frozen=True)
class GraphOptions:
    """What graph to start (validated in ``__post_init__``)."""

    namespace: str = DEFAULT_NAMESPACE   # ROS namespace, without slashes
    law: str = "smc"                     # heading and pitch law
    nav_mode: str = "gps"                # observer and sensors navigation mode
    simulator: bool = True               # start lauv_simulator and lauv_sensors
    use_sim_time: bool = True            # every node on /clock (the simulator's simulated time)
    speed_factor: float = 1.0            # simulator pacing, - (1 = real time)
    lockstep: bool = False               # lockstep protocol (``lauv run``); False: real time
    record: bool = False                 # start lauv_recorder
    output: str = "run.mcap"             # recorder output path
    rt_priority: int = 0                 # SCHED_FIFO priority of RT_NODES (0 = normal scheduling)
    foxglove: bool = False               # also start lauv_foxglove (live view)
    foxglove_port: int = DEFAULT_FOXGLOVE_PORT  # its port on 127.0.0.1 (0 = any free port)
    overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)  # node -> params, applied last

    def __post_init__(self):
        ns = self.namespace.strip("/")
        if not ns or not all(part and (part[0].isalpha() or part[0] == "_")
                             and all(c.isalnum() or c == "_" for c in part) for part in ns.split("/")):
            raise BringupError("namespace", self.namespace, "must be a ROS name such as 'lauv'")
        object.__setattr__(self, "namespace", ns)
        if self.law not in law_names():
            raise BringupError("law", self.law, f"must be one of {', '.join(law_names())}")
        if self.nav_mode not in NAV_MODES:
            raise BringupError("nav_mode", self.nav_mode, f"must be one of {', '.join(NAV_MODES)}")
        if not (isinstance(self.speed_factor, (int, float)) and math.isfinite(self.speed_factor)
                and self.speed_factor >= 0.0):
            raise BringupError("speed_factor", self.speed_factor, "must be a finite number >= 0")
        if isinstance(self.rt_priority, bool) or not isinstance(self.rt_priority, int) \
                or not 0 <= self.rt_priority <= 99:
            raise BringupError("rt_priority", self.rt_priority, "must be an integer 0-99 (0 = normal scheduling)")
        if isinstance(self.foxglove_port, bool) or not isinstance(self.foxglove_port, int) \
                or not 0 <= self.foxglove_port <= 65535:
            raise BringupError("foxglove_port", self.foxglove_port, "must be an integer 0-65535 (0 = any free port)")
        if self.record and not str(self.output):
            raise BringupError("output", self.output, "must name a file when record is true")
        unknown = set(self.overrides) - set(NODES)
        if unknown:
            raise BringupError("params_file", sorted(unknown)[0], f"is not a node of the graph ({', '.join(NODES)})")


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph: how to start it and its complete parameters."""

    name: str          # node name (also the executable's name)
    package: str       # ROS package that ships the executable
    executable: str    # console script / ``ros2 run`` executable
    parameters: dict   # name -> value, every layer applied
    prefix: tuple = () # command words before the executable (``chrt -f N``), or none


def _bool(name: str, text: str) -> bool:
    t = str(text).strip().lower()
    if t in ("true", "1", "yes", "on"):
        return True
    if t in ("false", "0", "no", "off"):
        return False
    raise BringupError(name, text, "must be true or false")


def options_from_strings(values: Mapping[str, str]) -> GraphOptions:
    """GraphOptions from launch-argument text (as ``LaunchConfiguration`` gives it); missing
    arguments take :data:`LAUNCH_ARGUMENTS` defaults. Raises BringupError naming the argument."""
    unknown = set(values) - set(LAUNCH_ARGUMENTS)
    if unknown:
        k = sorted(unknown)[0]
        raise BringupError(k, values[k], f"is not a launch argument ({', '.join(LAUNCH_ARGUMENTS)})")
    v = {k: str(values.get(k, d)) for k, (d, _) in LAUNCH_ARGUMENTS.items()}
    simulator = _bool("simulator", v["simulator"])
    ust = v["use_sim_time"].strip().lower()
    use_sim_time = simulator if ust == "auto" else _bool("use_sim_time", ust)
    try:
        speed = float(v["speed_factor"])
    except ValueError:
        raise BringupError("speed_factor", v["speed_factor"], "must be a number") from None
    try:
        rt = int(v["rt_priority"])
    except ValueError:
        raise BringupError("rt_priority", v["rt_priority"], "must be an integer 0-99") from None
    try:
        fport = int(v["foxglove_port"])
    except ValueError:
        raise BringupError("foxglove_port", v["foxglove_port"], "must be an integer 0-65535") from None
    overrides = read_overrides(Path(v["params_file"]), v["namespace"]) if v["params_file"] else {}
    return GraphOptions(namespace=v["namespace"], law=v["law"], nav_mode=v["nav_mode"],
                        simulator=simulator, use_sim_time=use_sim_time, speed_factor=speed,
                        record=_bool("record", v["record"]), output=v["output"], rt_priority=rt,
                        overrides=overrides, foxglove=_bool("foxglove", v["foxglove"]), foxglove_port=fport)


def _params_block(path: Path, data: Any, node: str, namespace: str) -> dict:
    """The ``ros__parameters`` of ``data`` that apply to ``/<namespace>/<node>``, merged in file
    order (``/**`` first if it comes first)."""
    out: dict = {}
    if not isinstance(data, dict):
        raise BringupError(str(path), type(data).__name__, "must be a mapping of node names")
    fqn = f"/{namespace.strip('/')}/{node}"
    for key, block in data.items():
        k = "/" + str(key).strip("/")
        if k not in ("/**", "/*", f"/{node}", f"/**/{node}", fqn):
            continue
        if not isinstance(block, dict) or not isinstance(block.get("ros__parameters"), dict):
            raise BringupError(f"{path}:{key}", block, "must hold a 'ros__parameters' mapping")
        out.update(block["ros__parameters"])
    return out


def read_params_file(path: Path, node: str, namespace: str = DEFAULT_NAMESPACE) -> dict:
    """The parameters a ROS 2 parameter file gives ``node`` (empty if the file does not exist)."""
    path = Path(path)
    if not path.is_file():
        return {}
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise BringupError(str(path), "", f"is malformed YAML: {str(exc).splitlines()[0]}") from None
    return _params_block(path, data, node, namespace)


def node_config(config: Path, node: str, namespace: str = DEFAULT_NAMESPACE) -> dict:
    """The effective parameters of ``node`` (nested): its defaults
    (:func:`lauv_bringup.core.nodeparams.effective`) with ``config/<node>.yaml`` laid on them."""
    from . import nodeparams

    return nodeparams.effective(node, read_params_file(Path(config) / f"{node}.yaml", node, namespace))


def read_overrides(path: Path, namespace: str = DEFAULT_NAMESPACE) -> dict[str, dict]:
    """node -> parameters of the user's overrides file (BringupError if unreadable)."""
    path = Path(path)
    if not path.is_file():
        raise BringupError("params_file", str(path), "does not exist")
    out = {n: read_params_file(path, n, namespace) for n in NODES}
    return {n: p for n, p in out.items() if p}


def graph_nodes(opts: GraphOptions, config: Path, layers: Mapping[str, Mapping[str, Any]] | None = None
                ) -> list[NodeSpec]:
    """The graph's nodes for ``opts``, each with its complete parameters (module doc: the layers)."""
    config = Path(config)
    specs = []
    for node, pkg in NODE_PACKAGES.items():
        if node in SIMULATION_NODES and not opts.simulator:
            continue
        if node == L.RECORDER and not opts.record:
            continue
        p = node_config(config, node, opts.namespace)
        p["use_sim_time"] = bool(opts.use_sim_time)
        p["lockstep"] = bool(opts.lockstep)
        if node in (L.HEADING_CONTROLLER, L.PITCH_CONTROLLER):
            p["law"] = opts.law
        if node in (L.SENSORS, L.OBSERVER):
            p["nav_mode"] = opts.nav_mode
        if node == L.SIMULATOR:
            p["speed_factor"] = float(opts.speed_factor)
        if node == L.RECORDER:
            p["output"] = str(opts.output)
        p.update((layers or {}).get(node, {}))
        p.update(opts.overrides.get(node, {}))
        prefix = ("chrt", "-f", str(opts.rt_priority)) if opts.rt_priority and node in RT_NODES else ()
        specs.append(NodeSpec(name=node, package=pkg, executable=node, parameters=p, prefix=prefix))
    if opts.foxglove:
        specs.append(foxglove_node(opts, config))
    return specs


def foxglove_node(opts: GraphOptions, config: Path) -> NodeSpec:
    """The live-view node: its config file and the port; no ``use_sim_time`` or ``lockstep``
    (it times everything by the messages' stamps, so it needs no /clock subscription)."""
    p = node_config(config, FOXGLOVE, opts.namespace)
    p["port"] = int(opts.foxglove_port)
    return NodeSpec(name=FOXGLOVE, package="lauv_bringup", executable=FOXGLOVE, parameters=p)


def rt_priority_problem(priority: int) -> str | None:
    """None if this process may start programs under SCHED_FIFO ``priority`` (``chrt -f``
    succeeds), else the one-line reason (no ``chrt``; not permitted: root or CAP_SYS_NICE, or an
    rtprio limit, ``ulimit -r``, of at least ``priority``)."""
    import subprocess

    if not priority:
        return None
    try:
        r = subprocess.run(["chrt", "-f", str(int(priority)), "true"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"chrt (util-linux) cannot run: {exc}"
    if r.returncode != 0:
        why = (r.stderr.strip().splitlines() or ["failed"])[-1]
        return (f"SCHED_FIFO priority {priority} is not permitted here ({why}); it needs root, "
                "CAP_SYS_NICE or an rtprio limit (ulimit -r)")
    return None


def params_file_text(spec: NodeSpec, namespace: str) -> str:
    """A ROS 2 parameter file with ``spec.parameters``, keyed by the node's fully qualified name
    (so it applies under the namespace)."""
    return yaml.safe_dump({f"/{namespace.strip('/')}/{spec.name}": {"ros__parameters": spec.parameters}},
                          sort_keys=True)


def ros_args(spec: NodeSpec, namespace: str, params_file: str) -> list[str]:
    """The ``--ros-args`` of the node's process: namespace, node name, its parameter file."""
    return ["--ros-args", "-r", f"__ns:=/{namespace.strip('/')}", "-r", f"__node:={spec.name}",
            "--params-file", str(params_file)]
