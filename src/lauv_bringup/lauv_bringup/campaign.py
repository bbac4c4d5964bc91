"""``lauv campaign``: every scenario for every law, one results table (Markdown and CSV).

Rows are scenario x law; columns the report's metrics (docs/design.md, docs/metrics.md), read from
each run's ``report.json``. The CSV is one wide table; the Markdown has one table per block
(heading, pitch, depth, observer, timing) holding the rows where that block was exercised, and
under it a table of the block's EXTRA keys where a run has them.
Engines: ``twin`` (default; the in-process twin, docs/twin.md, in a process pool of ``--workers``
processes, lauv_bringup.pool.run_pool) or ``graph`` (``lauv run``'s lockstep node graph, one at a time).
"""
from __future__ import annotations

import csv
import json
import datetime as _dt
import os
import platform
import sys
import time
from pathlib import Path

from lauv_control.core.laws import law_names

BLOCKS = {
    "heading": ("rms_error_deg", "max_abs_error_deg", "overshoot_pct", "settling_time_s",
                "steady_state_error_deg", "rudder_tv_rad_s", "rudder_saturation_pct"),
    "pitch": ("rms_error_deg", "max_abs_error_deg", "overshoot_pct", "settling_time_s",
              "steady_state_error_deg", "elevator_tv_rad_s", "elevator_saturation_pct"),
    "depth": ("rms_error_m", "max_abs_error_m", "overshoot_m", "settling_time_s",
              "steady_state_error_m"),
    "observer": ("yaw_rms_error_deg", "yaw_rate_rms_error_deg_s", "position_rms_error_m",
                 "final_position_error_m", "pitch_rms_error_deg"),
    "timing": ("real_time_factor", "messages_recorded", "messages_dropped", "lockstep_timeouts"),
}


def _axis_extra(unit: str) -> tuple:
    return (f"tracking_rms_error_{unit}", f"tracking_max_abs_error_{unit}",
            f"steady_state_error_after_first_step_worst_{unit}",
            f"steady_state_error_after_first_step_mean_{unit}",
            f"disturbance_peak_{unit}", "disturbance_peak_time_s", "disturbance_recovery_time_s")


# The discriminating report keys (docs/metrics.md): error against the reference trajectory x_d, the
# steady state after every step from the first one, the step disturbance's peak and recovery; the
# observer's NEES. Their own Markdown table under the block's (the CSV has them all in one row).
EXTRA = {
    "heading": _axis_extra("deg"),
    "pitch": _axis_extra("deg"),
    "depth": _axis_extra("m") + ("pitch_tracking_rms_error_deg", "pitch_tracking_max_abs_error_deg"),
    "observer": ("nees_attitude_fraction_in_95", "nees_attitude_mean",
                 "nees_position_fraction_in_95", "nees_position_mean"),
}


def block_keys(b: str) -> tuple:
    """Every report key of block ``b`` the table holds (main columns, then EXTRA)."""
    return BLOCKS[b] + EXTRA.get(b, ())


def source_commit(where: Path | None = None) -> str | None:
    """Short git commit of the checkout the campaign runs in ("+dirty" with uncommitted changes
    to tracked files), or None outside a checkout."""
    from lauv_bringup.provenance import git_revision

    return git_revision(where or Path.cwd())


def default_scenarios() -> list[str]:
    from lauv_bringup.core.scenario import list_scenarios

    return [s.name for s in list_scenarios()
            if s.name != "default" and not s.name.startswith("ci_")]


def columns() -> list[str]:
    return ["scenario", "law", "nav", "engine", "status"] + [f"{b}.{k}" for b in BLOCKS for k in block_keys(b)]


def flatten(rep: dict) -> dict:
    row = {"scenario": rep.get("scenario"), "law": rep.get("law"), "nav": rep.get("nav"),
           "engine": rep.get("engine"), "status": rep.get("status", "ok")}
    for b in BLOCKS:
        blk = rep.get(b) or {}
        for k in block_keys(b):
            row[f"{b}.{k}"] = blk.get(k)
    return row


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return str(v)


ENGINE_TEXT = {
    "graph": "the node graph, lockstep at 50 Hz control",
    "twin": "the in-process twin at 50 Hz control (docs/twin.md; it computes the lockstep graph's "
            "report, tests/test_twin_equivalence.py)",
}


def write_tables(rows: list[dict], md: Path, csv_path: Path, command: str, wall_s: float,
                 commit: str | None = None, engine: str = "graph") -> None:
    cols = columns()
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in cols})
    lines = [
        "# Results: every scenario x every law",
        "",
        f"Made by `{command}` on {_dt.date.today().isoformat()}"
        + (f" at commit {commit}" if commit else "") + " "
        f"({platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}); "
        f"{len(rows)} runs in {wall_s / 60:.1f} min of wall time; engine {engine}: "
        f"{ENGINE_TEXT.get(engine, engine)}.",
        f"Machine-readable: [{csv_path.name}]({csv_path.name}). Metrics as defined in docs/design.md "
        "(errors: setpoint minus TRUE state; observer: estimate minus truth; settling time: worst "
        "step, 2 % band; '-' = not exercised or never settled).",
        "",
    ]
    failed = [r for r in rows if r.get("status") != "ok"]
    if failed:
        lines += ["Failed runs: " + "; ".join(f"{r['scenario']}/{r['law']}: {r['status']}"
                                               for r in failed), ""]
    for b, ks in BLOCKS.items():
        sub = [r for r in rows if any(r.get(f"{b}.{k}") is not None for k in ks)]
        if not sub:
            continue
        lines += [f"## {b}", ""] + _md_table(sub, b, ks)
        ex = EXTRA.get(b, ())
        sub = [r for r in rows if any(r.get(f"{b}.{k}") is not None for k in ex)]
        if sub:
            lines += [f"### {b}: " + ("NEES (fraction inside the 95 % bounds, mean)" if b == "observer" else
                                      "tracking x_d, steady state from the first step, step disturbance"),
                      ""] + _md_table(sub, b, ex)
    md.parent.mkdir(parents=True, exist_ok=True)
    md.write_text("\n".join(lines))


def _md_table(rows: list[dict], b: str, ks: tuple) -> list[str]:
    lines = ["| scenario | law | " + " | ".join(ks) + " |", "|---|---|" + "---:|" * len(ks)]
    for r in rows:
        lines.append(f"| {r['scenario']} | {r['law']} | "
                     + " | ".join(_fmt(r.get(f'{b}.{k}')) for k in ks) + " |")
    return lines + [""]


def _table_row(out: Path, scenario: str, law: str, nav: str, engine: str, status: str = "ok") -> dict:
    """One table row from a run directory: ``report.json`` (the source of every metric), with the
    runner's own ``timing.json`` figures (graph: lockstep timeouts; twin: its real-time factor)."""
    if status != "ok":
        return flatten({"scenario": scenario, "law": law, "nav": nav, "engine": engine, "status": status})
    rep = json.loads((out / "report.json").read_text())
    rep["status"] = "ok"
    tj = out / "timing.json"
    if tj.is_file():
        t = json.loads(tj.read_text())
        timing = dict(rep.get("timing") or {})
        if t.get("engine") == "twin":
            engine = "twin"
            timing["real_time_factor"] = t.get("twin_real_time_factor")
        else:
            timing["lockstep_timeouts"] = t.get("lockstep_timeouts")
        rep["timing"] = timing
    rep["engine"] = engine
    return flatten(rep)


def twin_table_run(job: tuple) -> dict:
    """One table run on the twin (module level: the process pool pickles it).
    ``job`` = (the Scenario with the row's law, run directory); writes report.json and timing.json
    into the run directory; returns {"scenario", "law", "out", "status", "wall_s"}."""
    from lauv_bringup.twinrun import run_twin

    sc, out = job
    name, law = sc.name, sc.law
    t0 = time.perf_counter()
    try:
        run_twin(sc, Path(out))
        status = "ok"
    except Exception as exc:                 # one failing run is a table row, not the campaign's end
        status = f"{type(exc).__name__}: " + " ".join(str(exc).split())[:200]
    return {"scenario": name, "law": law, "out": str(out), "status": status,
            "wall_s": time.perf_counter() - t0}


def campaign_main(args) -> int:
    from lauv_bringup.core.scenario import ScenarioError, load_scenario
    from lauv_bringup.run import RunError, RunOptions, run

    engine = getattr(args, "engine", "twin")
    workers = int(getattr(args, "workers", 1) or 1)
    duration = getattr(args, "duration", None)
    names = args.scenarios or default_scenarios()
    try:
        scs = [load_scenario(n).with_changes(duration_s=duration) for n in names]
    except ScenarioError as exc:
        sys.stderr.write(f"lauv campaign: error: {exc}\n")
        return 2
    if engine == "graph" and workers > 1:
        sys.stderr.write("lauv campaign: --engine graph runs one graph at a time (--workers 1)\n")
        workers = 1
    command = "lauv campaign" + (f" --scenarios {' '.join(args.scenarios)}" if args.scenarios else "") \
        + (f" --laws {' '.join(args.laws)}" if list(args.laws) != list(law_names()) else "") \
        + f" --engine {engine}" + (f" --workers {workers}" if workers > 1 else "") \
        + (f" --duration {duration:g}" if duration is not None else "")
    commit = source_commit()
    t0 = time.perf_counter()
    order = [(sc.name, law) for sc in scs for law in args.laws]
    navs = {sc.name: sc.with_changes(law=law).nav for sc in scs for law in args.laws}
    total = len(order)
    rows: dict = {}

    def keep(key, row, wall_s) -> None:
        rows[key] = row
        sys.stderr.write(f"[{len(rows)}/{total}] {key[0]} {key[1]}: {row['status']} ({wall_s:.1f} s)\n")
        write_tables([rows[k] for k in order if k in rows], Path(args.md), Path(args.csv), command,
                     time.perf_counter() - t0, commit, engine)

    def out_of(key) -> Path:
        return Path(args.out) / f"{key[0]}-{key[1]}"

    by_name = {sc.name: sc for sc in scs}
    resume = bool(getattr(args, "resume", False))
    todo = []
    for key in order:
        if resume and (out_of(key) / "report.json").is_file():
            keep(key, _table_row(out_of(key), *key, navs[key[0]], engine), 0.0)
        else:
            todo.append(key)
    if engine == "twin":
        from lauv_bringup.pool import run_pool

        def keep_twin(res: dict) -> None:
            key = (res["scenario"], res["law"])
            keep(key, _table_row(Path(res["out"]), *key, navs[key[0]], engine, res["status"]), res["wall_s"])

        run_pool(twin_table_run, [(by_name[k[0]].with_changes(law=k[1]), str(out_of(k))) for k in todo],
                 keep_twin, workers=workers)
    else:
        for key in todo:
            t1 = time.perf_counter()
            try:
                run(RunOptions(scenario=by_name[key[0]].with_changes(law=key[1]), out_dir=out_of(key),
                               domain_id=args.domain_id))
                row = _table_row(out_of(key), *key, navs[key[0]], engine)
            except RunError as exc:
                row = _table_row(out_of(key), *key, navs[key[0]], engine, " ".join(str(exc).split())[:200])
            keep(key, row, time.perf_counter() - t1)
    out_rows = [rows[k] for k in order]
    write_tables(out_rows, Path(args.md), Path(args.csv), command, time.perf_counter() - t0, commit, engine)
    print(f"wrote {args.md} and {args.csv} ({len(out_rows)} runs, "
          f"{sum(r['status'] == 'ok' for r in out_rows)} ok, engine {engine}, "
          f"{time.perf_counter() - t0:.1f} s wall)")
    return 0 if all(r["status"] == "ok" for r in out_rows) else 1
