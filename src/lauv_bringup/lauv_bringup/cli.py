"""The ``lauv`` command: run, up, scenarios, report, replay, setpoint, recover, rerun, bench, campaign,
config.

Exit codes: 0 success; 1 a run failed (a node died, the graph did not connect, ...);
2 bad input (unknown scenario or law, malformed YAML, unwritable output directory), reported
on one line before any process is started; 3 ``lauv run`` completed but the simulator counted
lockstep timeouts, so the run is not deterministic (report printed, warning on stderr);
4 ``lauv rerun``: the rerun's outputs differ from the recording's (docs/recording.md);
130 interrupted (SIGINT/SIGTERM; every node stopped).

DDS: every process started sets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless the user set
it; the ROS_DOMAIN_ID is the user's (default 0) unless ``--domain-id N`` is given.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lauv_bringup.core.scenario import NAV_MODES, ScenarioError
from lauv_bringup.up import domain_id
from lauv_control.core.laws import law_names


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message):  # noqa: D401 - argparse API
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def _fail(prog: str, msg: str, code: int) -> int:
    sys.stderr.write(f"{prog}: error: {' '.join(str(msg).split())}\n")
    return code


# ----------------------------------------------------------------------------- formatting


def format_report(rep: dict) -> str:
    """The report as a text table (one line per metric)."""
    from lauv_bringup.report import format_table

    return format_table(rep)


# ----------------------------------------------------------------------------- subcommands


def _cmd_scenarios(args) -> int:
    from lauv_bringup.core.scenario import list_scenarios

    try:
        scs = list_scenarios()
    except (ScenarioError, FileNotFoundError) as exc:
        return _fail("lauv scenarios", exc, 2)
    if args.json:
        print(json.dumps([{"name": s.name, "description": s.description, "duration_s": s.duration_s,
                           "nav": s.nav, "axes": list(s.axes)} for s in scs], indent=1))
        return 0
    width = max(len(s.name) for s in scs) if scs else 0
    for s in scs:
        print(f"{s.name:{width}s}  {s.duration_s:6.0f} s  {s.nav:14s}  {s.description}")
    return 0


def _run_options(args, scenario_name: str | None = None):
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.run import RunOptions

    name = scenario_name or args.scenario or "default"
    sc = load_scenario(name)
    sc = sc.with_changes(law=args.law, nav=args.nav, seed=args.seed, duration_s=args.duration)
    speed = 0.0
    if args.realtime:
        speed = 1.0
    elif args.speed_factor is not None:
        speed = args.speed_factor
    out = Path(args.out) if args.out else Path("runs") / sc.name
    return RunOptions(scenario=sc, out_dir=out, lockstep=(speed == 0.0), speed_factor=speed,
                      domain_id=args.domain_id, progress=(not args.json and sys.stderr.isatty()),
                      measure_latency=(speed > 0.0), rt_priority=args.rt_priority,
                      foxglove_port=(args.foxglove_port if getattr(args, "foxglove", False) else None))


def _cmd_run(args) -> int:
    from lauv_bringup.run import RunError, run

    prog = "lauv run"
    try:
        opts = _run_options(args)
    except ScenarioError as exc:
        return _fail(prog, exc, 2)
    if args.speed_factor is not None and args.speed_factor < 0:
        return _fail(prog, f"--speed-factor must be >= 0, got {args.speed_factor}", 2)
    if args.engine == "twin":
        from lauv_bringup.twinrun import run_twin_to

        res = run_twin_to(opts.scenario, opts.out_dir)
        print(json.dumps(res["report"], indent=2) if args.json else format_report(res["report"]))
        if not args.json:
            print(f"twin: {res['timing']['twin_real_time_factor']:.1f}x real time; wrote {opts.out_dir}/run.mcap")
        return 0
    try:
        res = run(opts, on_event=(None if args.json else
                                  (lambda s: sys.stderr.write(f"lauv run: {s}\n"))))
    except RunError as exc:
        return _fail(prog, exc, exc.exit_code)
    for w in res.warnings:
        sys.stderr.write(f"lauv run: warning: {w}\n")
    if args.json:
        print(json.dumps(res.report, indent=2))
    else:
        print(format_report(res.report))
        print(f"recorded {res.mcap} ({res.wall_s:.1f} s wall); logs in {res.out_dir}/")
    return 3 if opts.lockstep and res.timing.get("lockstep_timeouts") else 0


def _delegate(module: str, argv: list[str]) -> int:
    import importlib

    try:
        mod = importlib.import_module(f"lauv_bringup.{module}")
    except ImportError as exc:
        return _fail(f"lauv {module}", f"not available: {exc}", 1)
    return int(mod.cli_main(argv) or 0)


def _cmd_bench(args) -> int:
    from lauv_bringup.bench import main as bench_main

    return bench_main(quick=args.quick, as_json=args.json, realtime_s=args.realtime_s,
                      domain_id=args.domain_id)


def _cmd_up(args) -> int:
    from lauv_bringup.up import up

    return up(args)


def _cmd_recover(args) -> int:
    """``lauv recover IN OUT``: a cut recording rewritten complete (lauv_msgs_py.bag.recover)."""
    from lauv_msgs_py.bag import BagError, recover

    try:
        s = recover(args.input, args.output, compression=args.compression)
    except BagError as exc:
        return _fail("lauv recover", exc, 2)
    how = "complete" if s["source_complete"] else f"cut: {s['source_error']}"
    print(f"{args.output}: {s['messages']} messages on {s['channels']} channels, "
          f"{s['metadata']} metadata records ({s['salvaged_from_cut_chunk']} records from a cut "
          f"chunk); input {args.input} was {how}")
    return 0


def _cmd_rerun(args) -> int:
    """``lauv rerun RUN.mcap --out DIR``: lauv_bringup.rerun (exit 0 identical, 4 different)."""
    from lauv_bringup.rerun import rerun

    return rerun(args)


def _cmd_campaign(args) -> int:
    if args.seeds is not None:          # Monte Carlo (lauv_bringup.montecarlo)
        if args.seeds < 1 or args.workers < 1:
            return _fail("lauv campaign", "--seeds and --workers must be >= 1", 2)
        from lauv_bringup.montecarlo import main as mc_main

        return mc_main(args)
    if args.workers < 1:
        return _fail("lauv campaign", "--workers must be >= 1", 2)
    from lauv_bringup.campaign import campaign_main

    return campaign_main(args)


def _cmd_config(args) -> int:
    """``lauv config dump [NODE]``: the node's (every node's) effective params file."""
    from lauv_bringup.core import bringup, nodeparams
    from lauv_msgs_py.core.paths import config_dir

    nodes = [args.node] if args.node else list(nodeparams.NODES)
    if args.node and args.node not in nodeparams.NODES:
        return _fail("lauv config dump", f"unknown node '{args.node}' (one of: {', '.join(nodeparams.NODES)})", 2)
    try:
        config = Path(args.config) if args.config else config_dir()
        over = {n: bringup.read_params_file(config / f"{n}.yaml", n) for n in nodes}
    except FileNotFoundError:
        over = {}
    except bringup.BringupError as exc:
        return _fail("lauv config dump", str(exc), 2)
    print("\n".join(nodeparams.dump(n, over.get(n)) for n in nodes), end="")
    return 0


def _add_run_parser(sub) -> None:
    r = sub.add_parser("run", help="run the whole node graph on a scenario")
    r.add_argument("scenario", nargs="?", help="scenario name (see `lauv scenarios`) or YAML path; "
                   "default: default")
    r.add_argument("--law", choices=law_names(), help="heading/pitch control law (default: the scenario's)")
    r.add_argument("--nav", choices=NAV_MODES, help="navigation mode (default: the scenario's)")
    r.add_argument("--out", help="output directory (default runs/<scenario>)")
    r.add_argument("--seed", type=int, help="seed of uncertainty, noise, disturbance")
    r.add_argument("--duration", type=float, help="override the scenario's simulated duration, s")
    g = r.add_mutually_exclusive_group()
    g.add_argument("--realtime", action="store_true", help="pace at real time (no lockstep)")
    g.add_argument("--speed-factor", type=float, metavar="X",
                   help="pace at X times real time (no lockstep); default: lockstep, as fast as "
                   "the graph allows")
    r.add_argument("--domain-id", type=domain_id, metavar="N",
                   help="ROS_DOMAIN_ID for the run (default: the environment's)")
    r.add_argument("--json", action="store_true", help="print the report as JSON")
    r.add_argument("--engine", choices=("graph", "twin"), default="graph",
                   help="graph: the node processes (default); twin: the in-process twin (docs/twin.md)")
    r.add_argument("--rt-priority", type=int, default=0, metavar="N",
                   help="paced runs: SCHED_FIFO priority 1-99 of the simulator, sensors, observer and "
                        "controllers (needs root, CAP_SYS_NICE or an rtprio limit); default 0: normal")
    from lauv_bringup.up import add_foxglove_arguments

    add_foxglove_arguments(r)
    r.set_defaults(func=_cmd_run)


def _add_campaign_parser(sub) -> None:
    c = sub.add_parser("campaign", help="every scenario x every law -> docs/results.md/.csv")
    c.add_argument("--laws", nargs="+", choices=law_names(), default=list(law_names()))
    c.add_argument("--scenarios", nargs="+", help="scenario names (default: all but default/ci_*)")
    c.add_argument("--out", default="runs/campaign", help="run directories")
    c.add_argument("--md", default="docs/results.md",
                   help="table campaign's Markdown (with --seeds: OUT/summary.md instead)")
    c.add_argument("--csv", default="docs/results.csv",
                   help="table campaign's CSV (with --seeds: OUT/summary.csv instead)")
    c.add_argument("--domain-id", type=domain_id, metavar="N")
    c.add_argument("--resume", action="store_true",
                   help="reuse runs whose DIR/report.json already exists")
    c.add_argument("--seeds", type=int, help="Monte Carlo: seeds per scenario x law (plant, noise, "
                   "current direction drawn per seed; docs/twin.md); without it the table campaign above")
    c.add_argument("--workers", type=int, default=1, help="parallel runs (process pool; twin engine only)")
    c.add_argument("--engine", choices=("twin", "graph"), default="twin",
                   help="table and Monte Carlo: the in-process twin (default; docs/twin.md) or the node graph")
    c.add_argument("--duration", type=float, help="override every scenario's duration, s")
    dk = c.add_mutually_exclusive_group()
    dk.add_argument("--dask-local", action="store_true", help="Monte Carlo on a local Dask cluster of --workers processes")
    dk.add_argument("--dask", metavar="ADDRESS", help="Monte Carlo on an existing Dask scheduler (tcp://host:8786)")
    c.set_defaults(func=_cmd_campaign)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="lauv", description="LAUV GNC: run scenarios of the ROS 2 node graph, "
                "report, replay, benchmarks.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    _add_run_parser(sub)

    u = sub.add_parser("up", help="the graph in real time until Ctrl-C (the launch file's twin)")
    from lauv_bringup.up import add_arguments

    add_arguments(u)
    u.set_defaults(func=_cmd_up)

    s = sub.add_parser("scenarios", help="list the scenarios")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_scenarios)

    for name, helptext in (("report", "metrics (and plots) from a recorded run.mcap"),
                           ("replay", "republish a recording on its topics"),
                           ("setpoint", "publish one setpoint by hand: lauv setpoint heading 90")):
        q = sub.add_parser(name, help=helptext, add_help=False)
        q.add_argument("rest", nargs=argparse.REMAINDER)
        q.set_defaults(func=(lambda a, m=name: _delegate(m, a.rest)))

    v = sub.add_parser("recover", help="rewrite a recording cut short (SIGKILL) with its summary "
                       "and indexes, so every MCAP reader opens it")
    v.add_argument("input", help="the cut recording")
    v.add_argument("output", help="the complete file written (not the input)")
    v.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd")
    v.set_defaults(func=_cmd_recover)

    rr = sub.add_parser("rerun", help="feed a lockstep run's recorded inputs into a live observer and "
                        "compare its outputs with the original (exit 0 identical, 4 different)")
    from lauv_bringup.rerun import add_arguments as add_rerun_arguments

    add_rerun_arguments(rr)
    rr.set_defaults(func=_cmd_rerun)

    b = sub.add_parser("bench", help="performance benchmarks (cores and the node graph)")
    b.add_argument("--json", action="store_true")
    b.add_argument("--quick", action="store_true", help="short versions")
    b.add_argument("--realtime-s", type=float, default=None,
                   help="length of the real-time run for jitter/latency (default 120, quick 20)")
    b.add_argument("--domain-id", type=domain_id, metavar="N")
    b.set_defaults(func=_cmd_bench)

    _add_campaign_parser(sub)

    cf = sub.add_parser("config", help="node parameters: `lauv config dump [NODE]` prints the effective "
                        "params file (defaults + config/<node>.yaml overrides)")
    cfs = cf.add_subparsers(dest="config_command", required=True, parser_class=_Parser)
    d = cfs.add_parser("dump", help="the node's (default: every node's) params file, ROS 2 format")
    d.add_argument("node", nargs="?", help="node name, e.g. lauv_observer")
    d.add_argument("--config", metavar="DIR", help="config directory (default: the installed/LAUV_CONFIG_DIR one)")
    d.set_defaults(func=_cmd_config)
    return p


def main(argv: list[str] | None = None) -> int:
    from lauv_msgs_py.core.dds import ensure_local_discovery

    ensure_local_discovery()        # before any rclpy.init of any subcommand (empty = unset)
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    # report/replay take their own options: hand everything after the subcommand over
    if argv and argv[0] in ("report", "replay", "setpoint"):
        return _delegate(argv[0], argv[1:])
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
