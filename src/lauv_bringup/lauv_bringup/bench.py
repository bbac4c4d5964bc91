"""``lauv bench [--json] [--quick]``: the packages' core benchmarks plus the node-graph figures.

Core figures: ``run_benchmarks(quick)`` of ``lauv_msgs_py.bench``, ``lauv_dynamics.bench``,
``lauv_control.bench`` and
``lauv_observer.bench`` where those modules exist.

Twin and pool figures: ``twin_benchmarks`` (the in-process twin's simulated / CPU seconds, cold
and warm) and ``pool_benchmarks`` (the campaign pool's wall-time speed-up on 2 workers against
the same runs in one process).

Graph figures, measured by the runner on the wall clock (see ``lauv_bringup.run``):
- ``lockstep``: the default scenario in lockstep at 50 Hz control: real-time factor (simulated
  / wall time from the first to the last truth message) and where a period's wall time goes
  (truth k -> the three commands k; commands -> truth k+1).
- ``realtime_idle`` and ``realtime_busy_loop``: the default scenario paced at real time (no
  lockstep; the observer publishes per IMU message, the controllers command per estimate) for
  120 s (20 s with --quick), on the machine as it is and beside one CPU-bound busy loop (a
  second Python process spinning ``while True: pass``):
  - ``nav_rate_hz``, ``nav_largest_gap_ms`` (largest interval between nav/odometry arrivals at
    the runner, from the first estimate on), ``nav_largest_gap_ms_published`` (the same from the
    DDS source timestamps: the stream as the observer published it, without the runner's own
    scheduling delay) and ``nav_per_imu`` (nav messages per IMU message);
  - sensor-to-actuator latency p50/p90/p99/max, from DDS source timestamps: from the simulator
    publishing the true state of t_k to the heading controller publishing the rudder command
    computed from the estimate of t_k (through the sensors' IMU sample and the observer's
    estimate, both stamped t_k), and the three hops (``lauv_bringup.core.rtstats.source_latency``);
  - control period jitter p99 (|interval - 20 ms| of the rudder commands' arrival times);
  - ``cpu_share``: each node's CPU seconds over the graph's wall seconds (1.0 = one core).
- ``realtime_idle_fifo`` and ``realtime_busy_loop_fifo``: the same with the sensor-to-actuator
  chain under SCHED_FIFO (``rt_priority`` :data:`RT_BENCH_PRIORITY`, as ``lauv up
  --rt-priority 20``), where this process may do that; otherwise ``skipped`` with the reason.
"""
from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CORE_BENCHES = ("lauv_msgs_py", "lauv_dynamics", "lauv_control", "lauv_observer")
#: SCHED_FIFO priority of the ``*_fifo`` real-time parts (``lauv up --rt-priority``)
RT_BENCH_PRIORITY = 20


def _graph_run(scenario: str, duration_s: float, speed_factor: float, domain_id, out: Path,
               rt_priority: int = 0) -> dict:
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.run import RunOptions, run

    sc = load_scenario(scenario)
    sc = sc.with_changes(duration_s=min(duration_s, sc.duration_s) if speed_factor == 0 else duration_s)
    opts = RunOptions(scenario=sc, out_dir=out, lockstep=(speed_factor == 0.0),
                      speed_factor=speed_factor, domain_id=domain_id,
                      measure_latency=(speed_factor > 0.0), rt_priority=rt_priority)
    t0 = time.perf_counter()
    res = run(opts)
    fig = {k: v for k, v in res.timing.items() if v is not None}
    fig["sim_s"] = sc.duration_s
    fig["control_rate_hz"] = sc.control_rate_hz
    fig["wall_s_total"] = time.perf_counter() - t0
    wall = res.timing.get("wall_s_graph") or 0.0
    if wall > 0:
        fig["cpu_share"] = {k: round(v / wall, 3) for k, v in res.timing.get("cpu_s", {}).items()}
    fig.pop("readers", None)
    fig["streams"] = graph_streams(res.mcap, res.timing, sc.duration_s * sc.control_rate_hz)
    return fig


def graph_streams(mcap: Path, timing: dict, periods: float) -> list[tuple[str, float, int, bool]]:
    """(topic, messages per control period, matched readers, reliable) of every topic of a run
    with readers: the counts from its ``run.mcap`` (``lockstep/ack``, not recorded: the runner's
    ``acks``), the readers from ``timing.json`` ``readers``, the reliability from the topic table."""
    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core import lockstep as L
    from lauv_msgs_py.core.topics import CLOCK, TOPIC_TABLE

    reliable = {t: spec.reliable for t, _, spec in TOPIC_TABLE}
    reliable[L.ACK_TOPIC] = True
    reader = BagReader(mcap)
    out = []
    for fqn, k in (timing.get("readers") or {}).items():
        rel = fqn if fqn == CLOCK else fqn.split("/", 2)[-1]
        if rel == L.ACK_TOPIC:
            n = timing.get("acks") or 0
        else:
            found = reader.find_topic(fqn)
            n = reader.count(found) if found else 0
        if k and n and rel in reliable:
            out.append((fqn, n / periods, int(k), bool(reliable[rel])))
    return out


def transport_floor(costs: dict, lockstep: dict) -> dict:
    """The lockstep part's transport floor (``lauv_bringup.transport``): CPU of its messages
    alone per simulated s, and the graph's measured CPU per simulated s as a multiple of it."""
    from lauv_bringup.transport import floor_per_period

    streams = lockstep.get("streams") or []
    if any("error" in v for v in costs.values()) or not streams:
        return {"skipped": "no transport costs or no streams"}
    floor = floor_per_period(costs, [(m, k, r) for _, m, k, r in streams]) * 1e-6 * lockstep["control_rate_hz"]
    cpu = sum((lockstep.get("cpu_s") or {}).values()) / lockstep["sim_s"]
    return {"floor_core_s_per_sim_s": floor, "graph_core_s_per_sim_s": cpu,
            "graph_over_floor": cpu / floor if floor > 0 else None,
            "messages_per_period": sum(m for _, m, _, _ in streams),
            "deliveries_per_period": sum(m * k for _, m, k, _ in streams)}


def graph_benchmarks(quick: bool = False, realtime_s: float | None = None,
                     domain_id: int | None = None, scenario: str = "default") -> dict:
    """The node-graph figures (lockstep RTF; real-time jitter and latency)."""
    from lauv_bringup.run import RunError

    out: dict = {}
    rt = realtime_s if realtime_s is not None else (20.0 if quick else 120.0)
    from lauv_bringup.core.bringup import rt_priority_problem

    parts = [("lockstep", 30.0 if quick else 1e9, 0.0, False, 0)]
    if rt > 0:
        parts += [("realtime_idle", rt, 1.0, False, 0), ("realtime_busy_loop", rt, 1.0, True, 0)]
        why = rt_priority_problem(RT_BENCH_PRIORITY)
        if why is None:
            parts += [("realtime_idle_fifo", rt, 1.0, False, RT_BENCH_PRIORITY),
                      ("realtime_busy_loop_fifo", rt, 1.0, True, RT_BENCH_PRIORITY)]
        else:
            out["realtime_idle_fifo"] = out["realtime_busy_loop_fifo"] = {"skipped": why}
    from lauv_bringup.transport import main as transport_costs

    costs = transport_costs(domain_id if domain_id is not None else _env_domain(), n=500 if quick else 2000)
    out["transport"] = costs
    with tempfile.TemporaryDirectory(prefix="lauv-bench-") as tmp:
        for name, dur, speed, busy, prio in parts:
            loop = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
            try:
                out[name] = _graph_run(scenario, dur, speed, domain_id, Path(tmp) / name, prio)
            except RunError as exc:
                out[name] = {"error": str(exc)}
            finally:
                if loop is not None:
                    loop.kill()
                    loop.wait()
    if "error" not in out.get("lockstep", {"error": ""}):
        out["transport"]["lockstep_floor"] = transport_floor(costs, out["lockstep"])
    return out


def _env_domain() -> int:
    import os

    return int(os.environ.get("ROS_DOMAIN_ID", "").strip() or 0)


def run_benchmarks(quick: bool = False) -> dict:
    """Every figure: the cores' benchmarks and the graph's."""
    res: dict = {}
    for pkg in CORE_BENCHES:
        try:
            mod = importlib.import_module(f"{pkg}.bench")
        except ImportError as exc:
            res[pkg] = {"skipped": f"no {pkg}.bench ({exc})"}
            continue
        res[pkg] = mod.run_benchmarks(quick=quick)
    return res


def twin_benchmarks(quick: bool = False, scenario: str = "heading_all") -> dict:
    """The in-process twin (full loop, observer in it) on one core: simulated / CPU seconds of this
    process, cold (a new process: the observer designs its gains on first use of each speed bin)
    and warm (the same run again: the designs cached, as in a campaign worker after its first run)."""
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.twinrun import run_twin

    sc = load_scenario(scenario).with_changes(duration_s=10.0 if quick else 60.0)
    out = {"scenario": scenario, "sim_s": sc.duration_s}
    for label in ("cold", "warm"):
        t = run_twin(sc)["timing"]
        out[f"rtf_cpu_{label}"] = t["twin_real_time_factor_cpu"]
        out[f"cpu_s_{label}"] = t["cpu_s_twin"]
    out["real_time_budget_per_period_ms_warm"] = 1e3 * out["cpu_s_warm"] / (sc.duration_s * sc.control_rate_hz)
    return out


def pool_benchmarks(quick: bool = False, workers: int = 2, scenario: str = "heading_nominal") -> dict:
    """The campaign pool's speed-up: the same twin runs (every law, two seeds' worth of runs per
    worker) in this process and on a ``workers``-process pool (``pool.run_pool``, as
    ``lauv campaign --workers``), wall time of each; the process is warmed by one run first, so
    the forked workers start as warm as the serial loop. Meaningful on an otherwise idle machine."""
    from lauv_bringup.campaign import twin_table_run
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.pool import run_pool
    from lauv_control.core.laws import law_names

    sc = load_scenario(scenario).with_changes(duration_s=5.0 if quick else 20.0)
    laws = law_names()
    n = max(len(laws), 2 * workers)
    out = {"scenario": scenario, "sim_s_per_run": sc.duration_s, "runs": n, "workers": workers,
           "cpus": os.cpu_count(), "load_average_1min_before": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        twin_table_run((sc, Path(tmp) / "warm"))
        for label, k in (("serial", 1), ("pool", workers)):
            todo = [(sc.with_changes(law=laws[i % len(laws)]), Path(tmp) / f"{label}{i}") for i in range(n)]
            t0 = time.perf_counter()
            run_pool(twin_table_run, todo, lambda r: None, workers=k)
            out[f"wall_s_{label}"] = time.perf_counter() - t0
    out["pool_speedup"] = out["wall_s_serial"] / out["wall_s_pool"]
    return out


def _flatten(d: dict, prefix: str = "") -> list[tuple[str, object]]:
    rows = []
    for k, v in d.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, dict):
            rows += _flatten(v, key)
        else:
            rows.append((key, v))
    return rows


def main(quick: bool = False, as_json: bool = False, realtime_s: float | None = None,
         domain_id: int | None = None) -> int:
    res = run_benchmarks(quick=quick)
    res["twin"] = twin_benchmarks(quick=quick)
    res["pool"] = pool_benchmarks(quick=quick)
    res["graph"] = graph_benchmarks(quick=quick, realtime_s=realtime_s, domain_id=domain_id)
    if as_json:
        print(json.dumps(res, indent=2, default=float))
    else:
        for key, v in _flatten(res):
            vs = f"{v:.4g}" if isinstance(v, float) else str(v)
            print(f"{key:60s} {vs}")
    return 1 if any("error" in v for v in res["graph"].values()) else 0


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv, as_json="--json" in sys.argv))
