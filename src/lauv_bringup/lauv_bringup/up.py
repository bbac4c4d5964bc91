"""``lauv up``: the graph in real time until Ctrl-C (the launch file's twin for PyPI installs).

The node list and parameters are :func:`lauv_bringup.core.bringup.graph_nodes` (the launch
file's and ``lauv run``'s too). Each node is its own process (logs in ``--out``, default
``runs/up``); the command waits until the graph is up (every node's ``graph/matched`` report
seen), prints one line, then runs until SIGINT/SIGTERM or until a node dies. The stop is
SIGINT to every node (then SIGTERM, SIGKILL after timeouts; the recorder last, so its file is
complete). Exit code 0 when every node exited 0, 1 if a node died or exited non-zero, 2 for
bad arguments (one line, before anything starts).
"""
from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from lauv_bringup.core import bringup
from lauv_control.core.laws import law_names


def _int_in(text: str, lo: int, hi: int, what: str = "") -> int:
    """``text`` as an integer in lo..hi, else argparse's one-line error."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(f"{v} is out of range {lo}..{hi}{what}")
    return v


def domain_id(text: str) -> int:
    """argparse type of ``--domain-id``: 0..232, the range Fast DDS can map to ports (on Linux
    0..101 and 215..232 stay clear of the ephemeral ports)."""
    return _int_in(text, 0, 232, " (ROS_DOMAIN_ID)")


def port(text: str) -> int:
    """argparse type of ``--foxglove-port``: a TCP port 0..65535 (0 = any free port)."""
    return _int_in(text, 0, 65535)


def add_foxglove_arguments(p: argparse.ArgumentParser) -> None:
    """``--foxglove`` and ``--foxglove-port`` of ``lauv up`` and ``lauv run`` (docs/liveview.md)."""
    p.add_argument("--foxglove", action="store_true",
                   help="also serve the topics over the Foxglove WebSocket protocol on 127.0.0.1 "
                        "(lauv_foxglove; connect the Foxglove app to ws://127.0.0.1:PORT)")
    p.add_argument("--foxglove-port", type=port, default=bringup.DEFAULT_FOXGLOVE_PORT, metavar="P",
                   help=f"its TCP port on 127.0.0.1 (default {bringup.DEFAULT_FOXGLOVE_PORT}; 0 = any free port, "
                        "logged by lauv_foxglove)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """``lauv up``'s options: the launch file's arguments, plus where the logs go."""
    p.add_argument("--law", choices=law_names(), default="smc", help="heading and pitch law")
    p.add_argument("--nav", choices=bringup.NAV_MODES, default="gps", help="navigation mode")
    p.add_argument("--namespace", default=bringup.DEFAULT_NAMESPACE, help="ROS namespace (default lauv)")
    p.add_argument("--speed-factor", type=float, default=1.0, metavar="X",
                   help="simulator pacing, 1 = real time (default)")
    p.add_argument("--no-simulator", action="store_true",
                   help="leave out the simulator and sensor models (real drivers publish sensors/*)")
    p.add_argument("--no-sim-time", action="store_true", help="nodes on the wall clock instead of /clock")
    p.add_argument("--record", metavar="FILE", help="also record every topic to this MCAP file")
    p.add_argument("--params-file", metavar="FILE", help="ROS 2 parameter file of overrides")
    p.add_argument("--out", default="runs/up", help="directory of the node logs and parameter files")
    p.add_argument("--domain-id", type=domain_id, metavar="N", help="ROS_DOMAIN_ID (default: the environment's)")
    p.add_argument("--rt-priority", type=int, default=0, metavar="N",
                   help="SCHED_FIFO priority 1-99 of the simulator, sensors, observer and controllers "
                        "(needs root, CAP_SYS_NICE or an rtprio limit); default 0: normal scheduling")
    add_foxglove_arguments(p)


def options(args) -> bringup.GraphOptions:
    """GraphOptions from parsed arguments, through the launch file's own parser."""
    values = {"law": args.law, "nav_mode": args.nav, "namespace": args.namespace,
              "speed_factor": str(args.speed_factor),
              "simulator": "false" if args.no_simulator else "true",
              "use_sim_time": "false" if args.no_sim_time else "auto",
              "record": "true" if args.record else "false",
              "output": str(Path(args.record).resolve()) if args.record else "run.mcap",
              "params_file": args.params_file or "", "rt_priority": str(args.rt_priority),
              "foxglove": "true" if args.foxglove else "false", "foxglove_port": str(args.foxglove_port)}
    return bringup.options_from_strings(values)


def _wait_up(procs, names: list[str], env: dict, namespace: str, timeout_s: float, stop) -> list[str]:
    """Wait until every node has published its ``graph/matched`` report (it is spinning);
    returns the nodes not seen by then."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import String

    from lauv_msgs_py import matched
    from lauv_msgs_py.spin import LeanExecutor

    ctx = Context()
    from lauv_msgs_py.core.dds import ensure_local_discovery

    ensure_local_discovery()   # LOCALHOST unless the user chose a range (empty = unset)
    rclpy.init(context=ctx, domain_id=int(env.get("ROS_DOMAIN_ID", "0") or 0),
               signal_handler_options=SignalHandlerOptions.NO)
    seen: set[str] = set()
    try:
        node = rclpy.create_node("lauv_up", context=ctx, start_parameter_services=False)
        node.create_subscription(String, f"/{namespace}/{matched.TOPIC}", lambda m: _seen(m, seen),
                                 matched.READER_QOS)
        ex = LeanExecutor(node, ctx)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not stop() and not set(names) <= seen:
            procs.check()
            ex.spin_once(0.1)
        ex.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    return [n for n in names if n not in seen]


def _seen(msg, seen: set) -> None:
    from lauv_msgs_py import matched

    got = matched.parse(msg.data)
    if got is not None:
        seen.add(got[0])


def up(args) -> int:
    from lauv_msgs_py.core.paths import config_dir
    from lauv_bringup.processes import NodeDied, NodeProcess, ProcessSet, RunError, child_env
    from lauv_bringup.run import check_out_dir, node_commands

    prog = "lauv up"
    try:
        opts = options(args)
        config = config_dir()
        specs = bringup.graph_nodes(opts, config)
        why = bringup.rt_priority_problem(opts.rt_priority)
        if why is not None:
            raise bringup.BringupError("--rt-priority", opts.rt_priority, why)
        out = check_out_dir(Path(args.out))
        cmds = node_commands(specs, out / "params", namespace=opts.namespace)
    except (bringup.BringupError, RunError, FileNotFoundError) as exc:
        sys.stderr.write(f"{prog}: error: {exc}\n")
        return getattr(exc, "exit_code", 2)
    env = child_env(args.domain_id)
    stopping: list[int] = []

    def _stop(signum, frame):
        stopping.append(signum)

    old = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    procs = ProcessSet()
    code = 0
    try:
        for sp in specs:
            procs.start(NodeProcess(sp.name, cmds[sp.name], out / f"{sp.name}.log", env))
        missing = _wait_up(procs, [sp.name for sp in specs], env, opts.namespace, 30.0, lambda: bool(stopping))
        if not stopping:
            if missing:
                sys.stderr.write(f"{prog}: warning: not up after 30 s: {', '.join(missing)}\n")
            sys.stderr.write(f"{prog}: {len(specs)} nodes up under /{opts.namespace} (law {opts.law}, "
                             f"nav {opts.nav_mode}, sim time {opts.use_sim_time}); logs in {out}/; "
                             "Ctrl-C to stop\n")
            if opts.foxglove:
                from lauv_bringup.core.liveview import HOST

                where = (f"ws://{HOST}:{opts.foxglove_port}" if opts.foxglove_port
                         else f"the port in {out / 'lauv_foxglove.log'}")
                sys.stderr.write(f"{prog}: Foxglove live view: connect to {where} (docs/liveview.md)\n")
        while not stopping:
            procs.check()
            time.sleep(0.1)
    except NodeDied as exc:
        sys.stderr.write(f"{prog}: error: {exc}\n")
        code = 1
    finally:
        for s, h in old.items():
            signal.signal(s, signal.SIG_IGN if s == signal.SIGINT else h)
        procs.stop_all(sigint_timeout=5.0)
        for name, p in procs.procs.items():
            rc = p.poll()
            if rc not in (0, None) and code == 0:
                sys.stderr.write(f"{prog}: {name} exited with code {rc}; see {p.log_path}\n")
                code = 1
        for note in procs.stop_notes:
            sys.stderr.write(f"{prog}: warning: {note}\n")
        for s, h in old.items():
            signal.signal(s, h)
    if code == 0:
        sys.stderr.write(f"{prog}: stopped; every node exited 0\n")
    return code
