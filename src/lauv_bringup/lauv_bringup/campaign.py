"""``lauv campaign``: every scenario for every law, one results table (Markdown and CSV).

Rows are scenario x law; columns the docs/design.md report metrics. The CSV is one wide table;
the Markdown has one table per block (heading, pitch, depth, observer, timing) holding the
rows where that block was exercised, like the design source's result tables.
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
    return ["scenario", "law", "nav", "status"] + [f"{b}.{k}" for b, ks in BLOCKS.items() for k in ks]


def flatten(rep: dict) -> dict:
    row = {"scenario": rep.get("scenario"), "law": rep.get("law"), "nav": rep.get("nav"),
           "status": rep.get("status", "ok")}
    for b, ks in BLOCKS.items():
        blk = rep.get(b) or {}
        for k in ks:
            row[f"{b}.{k}"] = blk.get(k)
    return row


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return str(v)


def write_tables(rows: list[dict], md: Path, csv_path: Path, command: str, wall_s: float,
                 commit: str | None = None) -> None:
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
        f"{len(rows)} runs in {wall_s / 60:.1f} min of wall time, lockstep at 50 Hz control.",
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
        lines += [f"## {b}", "", "| scenario | law | " + " | ".join(ks) + " |",
                  "|---|---|" + "---:|" * len(ks)]
        for r in sub:
            lines.append(f"| {r['scenario']} | {r['law']} | "
                         + " | ".join(_fmt(r.get(f'{b}.{k}')) for k in ks) + " |")
        lines.append("")
    md.parent.mkdir(parents=True, exist_ok=True)
    md.write_text("\n".join(lines))


def campaign_main(args) -> int:
    from lauv_bringup.core.scenario import ScenarioError, load_scenario
    from lauv_bringup.run import RunError, RunOptions, run

    names = args.scenarios or default_scenarios()
    try:
        scs = [load_scenario(n) for n in names]
    except ScenarioError as exc:
        sys.stderr.write(f"lauv campaign: error: {exc}\n")
        return 2
    command = "lauv campaign" + (f" --scenarios {' '.join(args.scenarios)}" if args.scenarios else "") \
        + (f" --laws {' '.join(args.laws)}" if list(args.laws) != list(law_names()) else "")
    rows = []
    commit = source_commit()
    t0 = time.perf_counter()
    total = len(scs) * len(args.laws)
    i = 0
    for sc in scs:
        for law in args.laws:
            i += 1
            s = sc.with_changes(law=law)
            out = Path(args.out) / f"{sc.name}-{law}"
            t1 = time.perf_counter()
            done = out / "report.json"
            try:
                if getattr(args, "resume", False) and done.is_file():
                    rep = json.loads(done.read_text())
                else:
                    rep = dict(run(RunOptions(scenario=s, out_dir=out, domain_id=args.domain_id)).report)
                rep["status"] = "ok"
                tj = out / "timing.json"     # the runner's own figures beside the report
                if tj.is_file():
                    rep["timing"] = {**(rep.get("timing") or {}),
                                     "lockstep_timeouts": json.loads(tj.read_text()).get("lockstep_timeouts")}
            except RunError as exc:
                rep = {"scenario": sc.name, "law": law, "nav": s.nav,
                       "status": " ".join(str(exc).split())[:200]}
            rows.append(flatten(rep))
            sys.stderr.write(f"[{i}/{total}] {sc.name} {law}: {rep['status']} "
                             f"({time.perf_counter() - t1:.1f} s)\n")
            write_tables(rows, Path(args.md), Path(args.csv), command, time.perf_counter() - t0, commit)
    print(f"wrote {args.md} and {args.csv} ({len(rows)} runs, "
          f"{sum(r['status'] == 'ok' for r in rows)} ok)")
    return 0 if all(r["status"] == "ok" for r in rows) else 1
