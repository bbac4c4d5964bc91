"""``lauv run``: the whole node graph on a scenario, each node its own OS process.

Sequence: validate everything (scenario, law, nav, output directory) before any process
starts; write one parameter file per node (``DIR/params/<node>.yaml``, keyed by the node's
fully qualified name so it applies under ``__ns:=/lauv``); start every node but the simulator;
wait until the graph is connected (every expected publisher/subscriber pair seen, the runner's
own endpoints matched); publish the t = 0 setpoints; start the simulator; drive the schedule
(lockstep: after the three actuator commands of period k, publish the setpoints due at
t_{k+1}, then ``lockstep/ack`` = k + ``ACK_WINDOW`` (``lauv_msgs_py.core.lockstep``), or less before a setpoint event, see
:meth:`_Driver.maybe_ack`); stop every process
(SIGINT, timeout, SIGTERM, SIGKILL; the recorder last); report from ``DIR/run.mcap``.

Any node exiting during the run makes it fail at once (:class:`NodeDied`, one line naming the
node, its exit code and its log's tail); every child is stopped on every path out, and each
child is started with a parent-death signal (``setpriv --pdeathsig KILL`` where available) so
even a killed runner leaves nothing behind.

Timing measured by the runner with raw (undecoded) subscriptions: truth/odometry, sensors/imu,
nav/odometry and the actuator topics, each message's arrival on the wall clock
(``time.perf_counter``) and, when paced, its DDS source timestamp (the writer's system clock at
``publish``, from the message info). The sensor-to-actuator latency of period k is measured on
the source timestamps, so the runner's own wake-up delay is not part of it:
``src(first rudder command published after the estimate stamped t_k) - src(truth k)``: from the
simulator publishing the true state of t_k, through the sensors' IMU sample of t_k and the
observer's estimate of t_k (stamped with it), to the heading controller publishing the rudder
command computed from that estimate. The same three hops are reported separately.
"""
from __future__ import annotations

import math
import signal
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import yaml

from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics
from lauv_bringup.core import bringup
from lauv_bringup.core.rtstats import Timing, header_stamp, latency_stats, lockstep_breakdown
from lauv_bringup.processes import (BadInput, Interrupted, NodeProcess, ProcessSet, RunError,
                                    child_env, find_executable, log_tail, recorded_truth,
                                    simulator_timeouts)
from lauv_bringup.core.scenario import NODES, Scenario, ScenarioError, event_step
from lauv_bringup import graph as graphspec
from lauv_bringup.provenance import software_version

NAMESPACE = topics.DEFAULT_NAMESPACE


# ----------------------------------------------------------------------------- parameters


def read_node_config(config: Path, node: str) -> dict[str, Any]:
    """The effective parameters of ``node``: defaults + ``config/<node>.yaml`` overrides."""
    try:
        return bringup.node_config(config, node, NAMESPACE)
    except bringup.BringupError as exc:
        raise BadInput(str(exc)) from None


def check_out_dir(out: Path) -> Path:
    """Create ``out`` and prove it writable, else BadInput."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "params").mkdir(exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise BadInput(f"output directory {out} cannot be written: "
                       f"{exc.strerror or exc}") from None
    return out


# ----------------------------------------------------------------------------- the runner node


class _Driver:
    """The runner's rclpy node: setpoint publishers, lockstep ack, raw timing subscriptions."""

    def __init__(self, context, scenario: Scenario, lockstep: bool, measure: bool):
        from rclpy.node import Node
        from std_msgs.msg import Float64, UInt64
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        from lauv_msgs_py.qos import qos_profile

        self.Float64, self.UInt64 = Float64, UInt64
        self.node = Node(L.RUNNER, namespace=NAMESPACE, context=context,
                         start_parameter_services=False)
        self.scenario = scenario
        self.lockstep = lockstep
        self.period = scenario.period_s
        self.timing = Timing()
        self.setpoint_pubs = {t: self.node.create_publisher(Float64, t, qos_profile(topics.QOS_SETPOINT))
                              for t in topics.SETPOINT_TOPICS}
        self.ack_qos = qos_profile(L.QOS_ACK)
        self.ack_pub = None   # created by enable_ack(): the simulator starts when it matches
        stream = qos_profile(topics.QOS_STREAM)
        act = qos_profile(topics.QOS_ACTUATOR)
        self.measure = measure
        self.subs = [self.node.create_subscription(Odometry, topics.TRUTH_ODOMETRY, self._on_truth,
                                                   stream, raw=True)]
        self.counts = [0, 0, 0]         # actuator messages received, per topic
        self.count_offset = [0, 0, 0]   # commands missed (see _resync)
        for i, t in enumerate(topics.ACTUATOR_TOPICS):
            self.subs.append(self.node.create_subscription(
                Float64, t, (lambda raw, info, i=i: self._on_actuator(i, raw, info)), act, raw=True))
        # every node's matched-endpoint counts (lauv_msgs_py.matched), for the connect check
        from std_msgs.msg import String
        from lauv_msgs_py import matched

        self.matched: dict[str, dict] = {}
        self.subs.append(self.node.create_subscription(String, matched.TOPIC, self._on_matched,
                                                       matched.READER_QOS))
        if measure:
            self.subs.append(self.node.create_subscription(Imu, topics.SENSOR_IMU, self._on_imu,
                                                           stream, raw=True))
            self.subs.append(self.node.create_subscription(Odometry, topics.NAV_ODOMETRY,
                                                           self._on_nav, stream, raw=True))
        # setpoint events by the period index at which they apply (ceil(t/dt))
        self.events: dict[int, list] = {}
        for e in scenario.schedule:
            n = event_step(e.t_s, self.period)
            self.events.setdefault(n, []).append(e)
        self.next_event_step = 0
        self.k = -1            # index of the last truth message
        self.t_sim = 0.0
        self.last_acked = -1
        self.end_step = int(round(scenario.duration_s / self.period))
        self.done = False
        self.t_final = None            # (wall, sim) time of the final truth message
        self.n_truth = 0
        self.ack_ready = False

    def enable_ack(self) -> None:
        """Create the ``lockstep/ack`` publisher (the simulator holds truth 0 until it exists)."""
        if self.ack_pub is None:
            self.ack_pub = self.node.create_publisher(self.UInt64, L.ACK_TOPIC, self.ack_qos)

    # -- setpoints
    def publish_setpoints_through(self, step: int) -> None:
        """Publish every not yet published event applying at period index <= step."""
        while self.next_event_step <= step:
            for e in self.events.get(self.next_event_step, ()):
                self.setpoint_pubs[e.topic].publish(self.Float64(data=float(e.value)))
            self.next_event_step += 1

    # -- callbacks
    def _on_truth(self, raw: bytes, info: dict) -> None:
        w = time.perf_counter()
        t = header_stamp(raw)
        if self.measure:
            self.timing.src["truth"].append((info["source_timestamp"] * 1e-9, t))
        k = int(round(t / self.period))
        if self.n_truth == 0:
            self.timing.t_start_wall, self.timing.t_start_sim = w, t
        self.n_truth += 1
        self.timing.truth.append((w, t))
        self.k, self.t_sim = k, t
        self._resync(k)
        if k >= self.end_step:
            if self.t_final is None:
                self.t_final = (w, t)
            self.maybe_finish()
            return
        if not self.lockstep:
            self.publish_setpoints_through(k)
        else:
            self.maybe_ack()

    def _on_actuator(self, i: int, raw: bytes, info: dict) -> None:
        self.timing.actuators[i].append(time.perf_counter())
        if i == 0 and self.measure:
            self.timing.src["rudder"].append(info["source_timestamp"] * 1e-9)
        self.counts[i] += 1
        self.maybe_ack()
        self.maybe_finish()

    def maybe_finish(self) -> None:
        """Done once the final truth is in and (lockstep) the commands answering it too, so
        every run ends on the same complete period: the recording and the report numbers of a
        repeated run do not depend on when the graph was stopped."""
        if self.done or self.t_final is None:
            return
        if not self.lockstep or self._commands_in(self.end_step):
            self.done = True
            self.timing.t_end_wall, self.timing.t_end_sim = self.t_final

    def _commands_in(self, k: int) -> bool:
        """The commands answering truth k are in: in lockstep each controller sends exactly one
        command per nav/odometry, i.e. per truth message, so that is the (k+1)-th on each topic
        (``count_offset``: commands this runner missed, see :meth:`_resync`)."""
        return all(c + o >= k + 1 for c, o in zip(self.counts, self.count_offset))

    def _resync(self, k: int) -> None:
        """Truth k arrived although period k - 1 was never acked: the simulator went on after
        its lockstep timeout (counted and reported as non-deterministic). If this runner missed
        commands, count them as in, so one lost message costs one timeout, not every period."""
        if self.lockstep and self.last_acked < k - 1 and not self._commands_in(k - 1):
            self.count_offset = [max(o, k - c) for c, o in zip(self.counts, self.count_offset)]

    def _next_event_after(self, step: int) -> int:
        later = [n for n in self.events if n > step]
        return min(later) if later else self.end_step + 1

    def maybe_ack(self) -> None:
        """Lockstep: once truth k and the commands answering it are in (in either order: they
        arrive by different transports), publish the setpoints due at t_{k+1}, then
        ``lockstep/ack`` = the last period the simulator may finish without hearing from the
        runner again: k + ACK_WINDOW, but never past m - 2 when the next setpoint event is at
        period m (the setpoints of t_{m-1} and earlier are out, those of t_m are not), nor past
        the final period. So the runner is off the lockstep loop's critical path except around
        setpoint events, and the simulator is never more than ACK_WINDOW + 1 periods ahead of
        what the runner has taken: its subscription queues (depth 10 and 50) cannot overflow,
        and the count of commands stays exact. Held until the simulator's ack subscription is
        matched."""
        k = self.k
        if (not self.lockstep or self.done or k >= self.end_step
                or not self._commands_in(k) or not self._ack_matched()):
            return
        self.publish_setpoints_through(k + 1)
        ack = max(k, min(k + L.ACK_WINDOW, self._next_event_after(k + 1) - 2, self.end_step - 1))
        if ack <= self.last_acked:
            return
        self.ack_pub.publish(self.UInt64(data=ack))
        self.last_acked = ack
        self.timing.acks += 1

    def _ack_matched(self) -> bool:
        """The simulator's ack subscription is matched (checked until it first is)."""
        if not self.ack_ready and self.ack_pub is not None:
            self.ack_ready = self.ack_pub.get_subscription_count() > 0
        return self.ack_ready

    def _on_matched(self, msg) -> None:
        from lauv_msgs_py import matched

        got = matched.parse(msg.data)
        if got is not None:
            self.matched[got[0]] = got[1]

    def unmatched(self, edges) -> list[str]:
        """Edges not matched at both ends (each node's ``graph/matched`` counts, this node's own)."""
        from lauv_msgs_py import matched

        return graphspec.unmatched({**self.matched, L.RUNNER: matched.counts(self.node)},
                                   edges, NAMESPACE)

    def _on_imu(self, raw: bytes, info: dict) -> None:
        t = header_stamp(raw)
        self.timing.imu.append((time.perf_counter(), t))
        self.timing.src["imu"].append((info["source_timestamp"] * 1e-9, t))

    def _on_nav(self, raw: bytes, info: dict) -> None:
        self.timing.nav.append(time.perf_counter())
        self.timing.src["nav"].append((info["source_timestamp"] * 1e-9, header_stamp(raw)))


# ----------------------------------------------------------------------------- the run


@dataclass
class RunOptions:
    """What ``lauv run`` was asked for (validated by :func:`prepare`)."""

    scenario: Scenario
    out_dir: Path
    lockstep: bool = True
    speed_factor: float = 0.0        # 0 = as fast as lockstep allows; 1 = real time
    domain_id: int | None = None     # None: keep the environment's ROS_DOMAIN_ID
    progress: bool = False           # \r progress line on stderr
    connect_timeout_s: float = 90.0  # wall s for the graph to connect (paced: the observer designs its
    #                                  gains before it subscribes; docs/realtime.md, known limits)
    stall_timeout_s: float = 20.0    # wall s without a truth message = failure
    measure_latency: bool = False    # subscribe to imu/nav for the latency figures
    rt_priority: int = 0             # SCHED_FIFO priority of the chain nodes (bringup.RT_NODES), 0 = off
    lockstep_timeout_s: float = 5.0  # simulator's wall timeout per period
    foxglove_port: int | None = None # also start lauv_foxglove on 127.0.0.1:port (0 = any); None = off
    report: bool = True              # build the report from run.mcap (tests of fakes: False)
    #: node -> command prefix replacing the node's console script (tests use fake nodes)
    executables: dict[str, list[str]] | None = None


@dataclass
class RunResult:
    report: dict
    out_dir: Path
    mcap: Path
    wall_s: float
    timing: dict
    warnings: list
    samples: Timing | None = None   # the runner's raw wall-clock observations


def node_specs(opts: RunOptions, config: Path) -> list[bringup.NodeSpec]:
    """Every node of the run with its parameters (:func:`lauv_bringup.core.bringup.graph_nodes`:
    config file, graph settings, the scenario's conditions, the run's lockstep settings, the
    scenario's overrides last)."""
    from lauv_bringup.core.scenario import condition_parameters

    sc = opts.scenario
    layers = condition_parameters(sc)
    # truth and /clock to the sensors, the recorder and the runner: all matched before truth 0
    layers[L.SIMULATOR] = {**layers.get(L.SIMULATOR, {}),
                                "lockstep_gate": bool(opts.lockstep), "lockstep_min_subscribers": 3,
                                "lockstep_timeout_s": float(opts.lockstep_timeout_s)}
    layers[L.RECORDER] = {"metadata_file": str((opts.out_dir / "metadata.json").resolve())}
    try:
        gopts = bringup.GraphOptions(namespace=NAMESPACE, law=sc.law, nav_mode=sc.nav, use_sim_time=True,
                                     speed_factor=float(opts.speed_factor), lockstep=bool(opts.lockstep),
                                     record=True, output=str((opts.out_dir / "run.mcap").resolve()),
                                     rt_priority=int(opts.rt_priority), overrides=sc.overrides,
                                     foxglove=opts.foxglove_port is not None,
                                     foxglove_port=int(opts.foxglove_port or 0))
        return bringup.graph_nodes(gopts, config, layers)
    except bringup.BringupError as exc:
        raise BadInput(str(exc)) from None


def node_parameters(opts: RunOptions, config: Path) -> dict[str, dict[str, Any]]:
    """node -> its parameters for this run (see :func:`node_specs`)."""
    return {s.name: s.parameters for s in node_specs(opts, config)}


def prepare(opts: RunOptions) -> tuple[dict[str, list[str]], dict]:
    """Validate and write the parameter files; return (node -> command, env). No process yet."""
    from lauv_msgs_py.core.paths import config_dir

    try:
        config = config_dir()
    except FileNotFoundError as exc:
        raise BadInput(str(exc)) from None
    out = check_out_dir(opts.out_dir)
    if opts.speed_factor < 0 or not math.isfinite(opts.speed_factor):
        raise BadInput(f"--speed-factor must be >= 0, got {opts.speed_factor}")
    specs = node_specs(opts, config)
    if opts.foxglove_port is not None:
        import importlib.util

        if importlib.util.find_spec("foxglove") is None:
            raise BadInput("--foxglove needs the foxglove-sdk package (pip install foxglove-sdk)")
    why = bringup.rt_priority_problem(opts.rt_priority)
    if why is not None:
        raise BadInput(f"--rt-priority {opts.rt_priority}: {why}")
    params = {sp.name: sp.parameters for sp in specs}
    known = {n: read_node_config(config, n) for n in NODES if (config / f"{n}.yaml").is_file()}
    from lauv_bringup.core.scenario import check_overrides_against

    try:
        check_overrides_against(opts.scenario.overrides, known, opts.scenario.source)
    except ScenarioError as exc:
        raise BadInput(str(exc)) from None
    cmds = node_commands(specs, out / "params", opts.executables)
    write_metadata(out / "metadata.json", opts, params, cmds, config)
    (out / "run.yaml").write_text(yaml.safe_dump(
        {"scenario": opts.scenario.name, "source": opts.scenario.source, "law": opts.scenario.law,
         "nav": opts.scenario.nav, "seed": opts.scenario.seed, "lockstep": opts.lockstep,
         "speed_factor": opts.speed_factor, "commands": cmds, "parameters": params},
        sort_keys=False))
    return cmds, child_env(opts.domain_id)


def node_commands(specs: list[bringup.NodeSpec], params_dir: Path,
                  executables: dict[str, list[str]] | None = None,
                  namespace: str = NAMESPACE) -> dict[str, list[str]]:
    """node -> command line: its console script (or ``executables[node]``) with the ``--ros-args``
    of :func:`lauv_bringup.core.bringup.ros_args`; writes ``params_dir/<node>.yaml``."""
    cmds: dict[str, list[str]] = {}
    for sp in specs:
        exe_cmd = list(executables[sp.name]) if executables and sp.name in executables \
            else [find_executable(sp.executable)]
        pfile = params_dir / f"{sp.name}.yaml"
        pfile.write_text(bringup.params_file_text(sp, namespace))
        cmds[sp.name] = [*sp.prefix, *exe_cmd, *bringup.ros_args(sp, namespace, str(pfile))]
    return cmds


def write_metadata(path: Path, opts: RunOptions, params: dict, cmds: dict, config: Path) -> None:
    """The recorder's ``metadata_file``: run, parameters, vehicle and scenario records."""
    import json

    sc = opts.scenario
    vehicle = config / "lauv.yaml"
    try:
        scen_text = Path(sc.source).read_text() if sc.source else ""
    except OSError:
        scen_text = ""
    records = {
        "lauv_run": {"scenario": sc.name, "law": sc.law, "nav": sc.nav, "seed": sc.seed,
                     "duration_s": sc.duration_s, "control_rate_hz": sc.control_rate_hz,
                     "lockstep": opts.lockstep, "speed_factor": opts.speed_factor,
                     "software_version": software_version(),
                     "commands": {n: " ".join(c) for n, c in cmds.items()}},
        "lauv_parameters": {n: json.dumps(p, sort_keys=True) for n, p in params.items()},
        "lauv_vehicle": {"path": str(vehicle),
                         "yaml": vehicle.read_text() if vehicle.is_file() else ""},
        "lauv_scenario": {"path": sc.source, "yaml": scen_text},
    }
    path.write_text(json.dumps(records, indent=1, default=str))


def _progress_line(driver: _Driver, t0: float, duration: float) -> str:
    wall = time.perf_counter() - t0
    rtf = driver.t_sim / wall if wall > 0 else 0.0
    return f"\r  t = {driver.t_sim:7.2f} / {duration:.1f} s sim   {wall:6.1f} s wall   {rtf:5.1f}x real time "


class _Session:
    """The runner's own ROS side of one run: context, driver node and executor (torn down by
    :meth:`close` on every path out)."""

    def __init__(self):
        self.ctx = None
        self.driver: _Driver | None = None
        self.executor = None

    def open(self, opts: RunOptions, env: dict) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        from lauv_msgs_py.core.dds import ensure_local_discovery
        from lauv_msgs_py.spin import LeanExecutor

        self.ctx = Context()
        dom = int(env.get("ROS_DOMAIN_ID", "0") or 0)
        ensure_local_discovery()   # LOCALHOST unless the user chose a range (empty = unset)
        rclpy.init(context=self.ctx, domain_id=dom, signal_handler_options=SignalHandlerOptions.NO)
        self.driver = _Driver(self.ctx, opts.scenario, opts.lockstep, opts.measure_latency)
        # the same lean loop as every node: subscriptions on a minimal wait set, drained per
        # wake-up (the actuators -> ack hot path), the rest polled every 50 ms
        self.executor = LeanExecutor(self.driver.node, self.ctx)

    def close(self) -> None:
        import rclpy

        if self.ctx is None:
            return
        try:
            if self.executor is not None:
                self.executor.shutdown()
            if self.driver is not None:
                self.driver.node.destroy_node()
            rclpy.shutdown(context=self.ctx)
        except Exception:  # pragma: no cover
            pass


def _connect(opts: RunOptions, cmds: dict, env: dict, procs: ProcessSet, ses: _Session, say) -> None:
    """Start every node, the simulator once the rest of the graph is connected and matched; return
    when the whole graph is (module doc)."""
    # the simulator starts once the rest of the graph is connected and matched (below);
    # truth 0 then waits until its own edges have matched too and the ack writer exists
    # (starting it with the others, before the matched check existed, lost the first
    # command to the runner in one run of about twenty)
    for node in cmds:   # NODES, then the optional live view
        if node != L.SIMULATOR:
            procs.start(NodeProcess(node, cmds[node], opts.out_dir / f"{node}.log", env))
    if opts.foxglove_port is not None:
        from lauv_bringup.core.liveview import HOST

        say(f"Foxglove live view: ws://{HOST}:{opts.foxglove_port or '<port in lauv_foxglove.log>'}")
    ses.open(opts, env)
    driver, executor = ses.driver, ses.executor

    def spin_until(pred, timeout, what):
        deadline = time.monotonic() + timeout
        while not pred():
            procs.check()
            if time.monotonic() > deadline:
                raise RunError(f"graph not connected after {timeout:.0f} s: {what()}")
            executor.spin_once(timeout_sec=0.05)

    spec = graphspec.expected_edges(opts.scenario, lockstep=opts.lockstep,
                                    foxglove=opts.foxglove_port is not None)
    pre = [e for e in spec if L.SIMULATOR not in (e.publisher, e.subscriber)]
    # the ack edge matches last: the simulator holds truth 0 until the ack writer exists
    body = [e for e in spec if e.topic != L.ACK_TOPIC]

    def connected(edges):
        return not graphspec.missing(driver.node, edges, NAMESPACE) and not driver.unmatched(edges)

    def why(edges):
        miss = graphspec.missing(driver.node, edges, NAMESPACE)
        return graphspec.describe(miss) if miss else graphspec.describe_unmatched(driver.unmatched(edges))

    say("waiting for the graph to connect")
    spin_until(lambda: connected(pre), opts.connect_timeout_s, lambda: why(pre))
    # initial setpoints (transient local: also reach late joiners)
    driver.publish_setpoints_through(0)
    procs.start(NodeProcess(L.SIMULATOR, cmds[L.SIMULATOR], opts.out_dir / "lauv_simulator.log", env))
    spin_until(lambda: connected(body) or driver.n_truth > 0, opts.connect_timeout_s,
               lambda: why(body))
    driver.enable_ack()
    other = graphspec.other_graph(driver.node, NAMESPACE)
    if other:
        raise RunError(other)
    say("graph connected; running")


def _drive(opts: RunOptions, procs: ProcessSet, ses: _Session) -> None:
    """Spin the runner until the final period is answered, checking the children every 0.1 s
    and failing on a stall of ``stall_timeout_s``; the progress line on stderr if asked."""
    driver, executor = ses.driver, ses.executor
    t0 = time.perf_counter()
    last_check = last_truth_wall = t0
    last_n = 0
    show = opts.progress
    while not driver.done:
        executor.spin_once(timeout_sec=0.05)
        if not driver.ack_ready:
            driver.maybe_ack()
        now = time.perf_counter()
        if now - last_check > 0.1:
            last_check = now
            procs.check(driver.t_sim if driver.n_truth else None)
            if driver.n_truth != last_n:
                last_n, last_truth_wall = driver.n_truth, now
            elif now - last_truth_wall > opts.stall_timeout_s:
                raise RunError(f"no truth/odometry for {opts.stall_timeout_s:.0f} s "
                               f"(stalled at t={driver.t_sim:.2f} s); see the logs in {opts.out_dir}")
            if show and int(now * 2) != int((now - 0.1) * 2):
                sys.stderr.write(_progress_line(driver, t0, opts.scenario.duration_s))
                sys.stderr.flush()
    if show:
        sys.stderr.write(_progress_line(driver, t0, opts.scenario.duration_s) + "\n")
    procs.check(driver.t_sim)


def run(opts: RunOptions, on_event: Callable[[str], None] | None = None) -> RunResult:
    """Run the graph on ``opts.scenario``; raise RunError (BadInput before any start)."""
    from lauv_msgs_py import matched

    cmds, env = prepare(opts)
    say = on_event or (lambda s: None)
    procs = ProcessSet()
    wall0 = time.perf_counter()
    cpu0 = time.process_time()   # this run's share only (`lauv bench` runs other work first)
    old_term = signal.getsignal(signal.SIGTERM)

    def _term(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _term)
    ses = _Session()
    try:
        _connect(opts, cmds, env, procs, ses, say)
        _drive(opts, procs, ses)
        cpu = procs.cpu_seconds()
        cpu[L.RUNNER] = time.process_time() - cpu0
        readers = graphspec.readers_per_topic({**ses.driver.matched, L.RUNNER: matched.counts(ses.driver.node)})
        if opts.lockstep:
            # the simulator now waits for an ack that will not come: stop it before tearing
            # down this node (participant deletion can take seconds on a loaded machine), or
            # its lockstep timeout runs out, it counts a timeout and integrates one more period
            procs.procs[L.SIMULATOR].signal(signal.SIGINT)
    except KeyboardInterrupt:
        procs.stop_all(sigint_timeout=5.0)
        raise Interrupted("interrupted; all nodes stopped") from None
    except BaseException:
        procs.stop_all(sigint_timeout=3.0)
        raise
    finally:
        signal.signal(signal.SIGTERM, old_term)
        ses.close()
    procs.stop_all()
    return _finish(opts, ses.driver, procs, cpu, readers, wall0)


def _finish(opts: RunOptions, driver: _Driver, procs: ProcessSet, cpu: dict, readers: dict,
            wall0: float) -> RunResult:
    """After every node has stopped: timing, the report and its warnings, report.json and
    timing.json."""
    import json

    warnings: list[str] = list(procs.stop_notes)
    for name, p in procs.procs.items():
        code = p.poll()
        if code not in (0, None, -signal.SIGINT, 130):
            warnings.append(f"{name} exited with code {code} on stop: {log_tail(p.log_path, 1)}")
    tm = driver.timing
    sim_span = tm.t_end_sim - tm.t_start_sim
    wall_span = tm.t_end_wall - tm.t_start_wall
    timing = {"runner_real_time_factor": (sim_span / wall_span) if wall_span > 0 else None,
              "wall_s_graph": wall_span, "sim_s": sim_span, "acks": tm.acks,
              **latency_stats(tm, opts.scenario.period_s)}
    if opts.lockstep:
        timing.update(lockstep_breakdown(tm))
        timing["lockstep_timeouts"] = simulator_timeouts(opts.out_dir / "lauv_simulator.log")
        if timing["lockstep_timeouts"]:
            warnings.append(f"the simulator counted {timing['lockstep_timeouts']} lockstep timeouts "
                            "(a period ran without its commands or ack): not deterministic")
    timing["cpu_s"] = {k: round(v, 2) for k, v in cpu.items()}
    timing["readers"] = readers
    mcap = opts.out_dir / "run.mcap"
    if opts.report:
        report = build_report(mcap, opts, timing, warnings)
        lost = (report.get("timing") or {}).get("messages_dropped")
        if lost:   # e.g. the recorder was stopped (SIGSTOP) while the graph ran on
            warnings.append(f"the recorder lost {lost} messages (per topic in {opts.out_dir / 'lauv_recorder.log'}): "
                            "the report is computed from an incomplete recording")
        have, want = recorded_truth(opts.out_dir / "lauv_recorder.log"), driver.end_step + 1
        if opts.lockstep and have is not None and have < want:   # a tail no sequence gap reveals
            warnings.append(f"run.mcap holds {have} of the run's {want} truth messages (the recorder "
                            "missed the rest): the report is computed from an incomplete recording")
    else:
        report = {"scenario": opts.scenario.name, "timing": timing}
    (opts.out_dir / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (opts.out_dir / "timing.json").write_text(json.dumps(timing, indent=2) + "\n")
    return RunResult(report=report, out_dir=opts.out_dir, mcap=mcap,
                     wall_s=time.perf_counter() - wall0, timing=timing, warnings=warnings,
                     samples=tm)


def build_report(mcap: Path, opts: RunOptions, timing: dict, warnings: list) -> dict:
    """The docs/design.md report of ``run.mcap``: ``report_from_mcap`` of the file, so it equals
    ``lauv report run.mcap --json``; the runner's wall-clock figures (``timing``) stay in
    timing.json under their own names."""
    sc = opts.scenario
    if not mcap.is_file():
        raise RunError(f"the recorder wrote no {mcap}; see {opts.out_dir / 'lauv_recorder.log'}")
    try:
        from lauv_bringup.report import ReportError, report_from_mcap
    except ImportError as exc:
        warnings.append(f"no report module yet ({exc}); timing only")
        rep = {"heading": None, "pitch": None, "depth": None, "observer": None, "timing": {}}
    else:
        try:
            rep = report_from_mcap(str(mcap))
        except ReportError as exc:
            raise RunError(f"report of {mcap} failed: {exc}") from None
    rep = dict(rep)
    rep["scenario"], rep["law"], rep["nav"] = sc.name, sc.law, sc.nav
    rep.setdefault("duration_s", sc.duration_s)
    # the file's figures only (as `lauv report`): the runner's are in timing.json by other names
    tblock = dict(rep.get("timing") or {})
    tblock.setdefault("real_time_factor", None)
    tblock.setdefault("control_period_jitter_ms_p99", None)
    tblock.setdefault("messages_recorded", None)
    tblock.setdefault("messages_dropped", None)
    rep["timing"] = tblock
    order = ["scenario", "law", "nav", "seed", "software_version", "duration_s", "heading", "pitch", "depth", "observer", "timing"]
    return {k: rep[k] for k in order if k in rep} | {k: v for k, v in rep.items() if k not in order}
