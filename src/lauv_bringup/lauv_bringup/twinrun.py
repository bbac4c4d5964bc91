"""``lauv run --engine twin``: the in-process twin (``lauv_bringup.core.twin``) on a scenario, with the
same parameters as the graph (:func:`lauv_bringup.run.node_parameters`), reported by the same code
(:func:`lauv_bringup.report.compute_report` of a :class:`~lauv_bringup.rundata.RunData`).

Writes into the run directory what ``lauv run`` writes: ``report.json``, ``timing.json`` (the twin's
wall time and real-time factor) and, with ``mcap``, ``run.mcap`` (truth, nav, actuators,
setpoints, controller internals as the recorder would log them; ``lauv report`` and the plots read it).
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from lauv_bringup.core.scenario import Scenario
from lauv_bringup.core.twin import Twin, TwinSeries
from lauv_bringup.provenance import software_version
from lauv_bringup.rundata import RunData, Series
from lauv_control.core import internals
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics


def twin_params(scenario: Scenario, out_dir: Path | None = None) -> dict:
    """node -> parameter values of the graph for ``scenario`` (as ``lauv run`` would write them)."""
    from lauv_msgs_py.core.paths import config_dir
    from lauv_bringup.run import RunOptions, node_parameters

    opts = RunOptions(scenario=scenario, out_dir=Path(out_dir or "/nonexistent"))
    return node_parameters(opts, config_dir())


def run_data(series: TwinSeries, scenario: Scenario, params: dict) -> RunData:
    """The RunData the report would load from the graph's recording of this run."""
    from lauv_bringup.report import DEFAULT_FIN_LIMIT_RAD  # noqa: F401 (same default)
    from lauv_bringup import report as R

    d = RunData(info={"scenario": scenario.name, "law": scenario.law, "nav": scenario.nav,
                      "seed": scenario.seed, "software_version": software_version()},
                recorder={"real_time_factor": None, "messages_dropped": 0})
    d.truth_eta = Series(series.t_truth, series.truth[:, :6])
    d.truth_nu = Series(series.t_truth, series.truth[:, 6:])
    d.nav_eta = Series(series.t_nav, series.nav[:, :6])
    d.nav_nu = Series(series.t_nav, series.nav[:, 6:])
    d.nav_pose_cov = series.nav_pose_cov
    for axis in ("heading", "pitch", "speed"):
        names = internals.FIELDS[axis]
        a = np.asarray(series.internals[axis], dtype=float)
        d.internals[axis] = {n: a[:, i] for i, n in enumerate(names)} if a.size else {}
    d.simulator = dict(params.get(L.SIMULATOR, {}))
    for name, topic in (("heading", topics.SETPOINT_HEADING), ("depth", topics.SETPOINT_DEPTH),
                        ("pitch", topics.SETPOINT_PITCH), ("speed", topics.SETPOINT_SPEED)):
        rows = [r for r in series.setpoints[topic] if math.isfinite(r[1])]
        d.setpoints[name] = (Series(np.array([r[0] for r in rows]), np.array([r[1] for r in rows]))
                             if rows else Series(np.zeros(0), np.zeros(0)))
    for i, name in enumerate(("rudder", "elevator", "propeller")):
        d.actuators[name] = Series(series.t_act, series.actuators[:, i])
    d.t0 = float(series.t_truth[0])
    d.fin_limit_rad = R.fin_limit_from_config()
    d.messages_recorded = int(sum(series.counts.values()))
    return d


def run_twin(scenario: Scenario, out_dir: Path | None = None, write: bool = True) -> dict:
    """Run the twin; returns {"report", "timing", "data", "series"}; writes report.json and
    timing.json into ``out_dir`` when given and ``write``."""
    from lauv_bringup.report import compute_report

    params = twin_params(scenario, out_dir)
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    series = Twin(params, scenario).run()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - cpu0
    data = run_data(series, scenario, params)
    rep = compute_report(data)
    sim = float(series.t_truth[-1] - series.t_truth[0])
    timing = {"engine": "twin", "wall_s_twin": wall, "cpu_s_twin": cpu, "sim_s": sim,
              "twin_real_time_factor": sim / wall if wall > 0 else None,
              # simulated / CPU time of this process: the figure on one core, whatever the load
              "twin_real_time_factor_cpu": sim / cpu if cpu > 0 else None}
    if out_dir is not None and write:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.json").write_text(json.dumps(rep, indent=2) + "\n")
        (out / "timing.json").write_text(json.dumps(timing, indent=2) + "\n")
    return {"report": rep, "timing": timing, "data": data, "series": series}


def write_mcap(path: Path, series: TwinSeries, scenario: Scenario, params: dict, timing: dict) -> Path:
    """``run.mcap`` of the twin's series: the topics ``lauv report`` reads, with the log times the
    recorder would give them, and the lauv_run / lauv_parameters / lauv_vehicle / lauv_recorder
    records (``lauv_msgs_py.bag.BagWriter``, the recorder's writer)."""
    import struct

    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    from lauv_msgs_py import bag as bagmod
    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core.paths import config_dir

    ns = "/" + topics.DEFAULT_NAMESPACE.strip("/")
    full = {t: f"{ns}/{t}" for t in (topics.TRUTH_ODOMETRY, topics.NAV_ODOMETRY, *topics.ACTUATOR_TOPICS,
                                    *topics.SETPOINT_TOPICS, *topics.CONTROL_STATE_TOPICS)}
    cdr_f64 = b"\x00\x01\x00\x00"
    vehicle = config_dir() / "lauv.yaml"
    with bagmod.BagWriter(path) as w:
        w.add_metadata(bagmod.RUN_RECORD, {"scenario": scenario.name, "law": scenario.law, "nav": scenario.nav,
                                           "seed": str(scenario.seed), "duration_s": str(scenario.duration_s),
                                           "engine": "twin", "software_version": software_version()})
        w.add_metadata(bagmod.PARAMETERS_RECORD, {n: json.dumps(p, sort_keys=True) for n, p in params.items()})
        w.add_metadata(bagmod.VEHICLE_RECORD, {"path": str(vehicle),
                                               "yaml": vehicle.read_text() if vehicle.is_file() else ""})
        for t in (topics.TRUTH_ODOMETRY, topics.NAV_ODOMETRY):
            w.add_topic(full[t], "nav_msgs/msg/Odometry")
        for t in (*topics.ACTUATOR_TOPICS, *topics.SETPOINT_TOPICS):
            w.add_topic(full[t], "std_msgs/msg/Float64")
        for t in topics.CONTROL_STATE_TOPICS:
            w.add_topic(full[t], "std_msgs/msg/Float64MultiArray")
        T = [int(round(t * 1e9)) for t in series.t_truth]
        for i, t_ns in enumerate(T):
            x = series.truth_raw[i]
            w.write(full[topics.TRUTH_ODOMETRY], conv.odometry_cdr_from_eta_nu(x[:6], x[6:], conv.ns_to_stamp(t_ns)), t_ns)
            n = series.nav_raw[i]
            nav_ns = int(round(series.t_nav[i] * 1e9))
            w.write(full[topics.NAV_ODOMETRY], conv.odometry_cdr_from_eta_nu(
                n[:6], n[6:], conv.ns_to_stamp(nav_ns), pose_cov=series.nav_pose_cov_raw[i]), t_ns)
            for j, t in enumerate(topics.ACTUATOR_TOPICS):
                w.write(full[t], cdr_f64 + struct.pack("<d", float(series.actuators[i, j])), t_ns)
            for axis, t in zip(("heading", "pitch", "speed"), topics.CONTROL_STATE_TOPICS):
                msg = Float64MultiArray()
                k = len(internals.FIELDS[axis])
                msg.layout.dim = [MultiArrayDimension(label=internals.label(axis), size=k, stride=k)]
                msg.data = [float(v) for v in series.internals[axis][i]]
                w.write_message(full[t], msg, t_ns)
        for t, rows in series.setpoints.items():
            for t_s, v in rows:
                w.write(full[t], cdr_f64 + struct.pack("<d", float(v)), int(round(t_s * 1e9)))
        w.add_metadata(bagmod.RECORDER_RECORD, {"engine": "twin", "messages_dropped": "0",
                                                "real_time_factor": json.dumps(timing.get("twin_real_time_factor"))})
    return Path(path)


def run_twin_to(scenario: Scenario, out_dir: Path) -> dict:
    """``lauv run --engine twin``: run, then write report.json, timing.json and run.mcap into out_dir."""
    out = Path(out_dir)
    res = run_twin(scenario, out)
    write_mcap(out / "run.mcap", res["series"], scenario, twin_params(scenario, out), res["timing"])
    return res
