"""``lauv campaign --seeds N``: Monte Carlo over plants, sensor noise and current direction (docs/twin.md).

Runs: every scenario x law x seed i = 1..N, on the in-process twin by default (``--engine graph``:
``lauv run``'s graph, one run at a time: concurrent graphs would share one DDS domain). Per seed, the draw (documented distribution):
- plant: the simulator's seed = i, so ``uncertainty.perturb`` draws each perturbed coefficient
  (added mass, damping, lift, fin gains) uniformly in +/- the scenario's ``conditions.uncertainty``
  (none if 0), and the random disturbance/current processes, if any, from that seed;
- sensor noise: the sensors' seed = i + 1000 (the scenario convention), the noise of every sensor;
- current direction: uniform in [0, 360) deg (``default_rng([i, 0xC0])``), when the scenario has a
  current (``conditions.current_speed_mps`` > 0); otherwise unchanged.
Each finished run is one JSON file ``OUT/runs/<scenario>__<law>__s<i>.json`` (its flattened
metrics): a repeated campaign skips runs whose file exists (resumable). Workers: a
``concurrent.futures`` process pool (``--workers K``), or Dask distributed (``--dask-local``: a
LocalCluster of K worker processes on 127.0.0.1; ``--dask ADDRESS``: an existing scheduler). The
numbers do not depend on the executor (each run is a pure function of its job).
Output: per scenario and law, for every metric: n, mean, p95, worst (max; min for the NEES
``*fraction_in_95``), the 95 % confidence interval of the mean (Student t), as
``OUT/summary.csv``, ``OUT/summary.md`` and box plots ``OUT/box_<family>.png`` (one figure per
metric family: heading, pitch, depth, observer; laws side by side).
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np

from lauv_bringup.pool import run_pool

FAMILIES = ("heading", "pitch", "depth", "observer")


@dataclasses.dataclass(frozen=True)
class Job:
    scenario: str
    law: str
    seed: int
    duration_s: float | None = None
    engine: str = "twin"

    @property
    def key(self) -> str:
        return f"{self.scenario}__{self.law}__s{self.seed}"


def draw_current_direction(seed: int) -> float:
    """Current direction of seed i, deg in [0, 360)."""
    return float(np.random.default_rng([int(seed), 0xC0]).uniform(0.0, 360.0))


def job_scenario(job: Job):
    """The scenario of a job: the shipped one with the job's law, seed, duration and draws."""
    from lauv_bringup.core.scenario import load_scenario

    sc = load_scenario(job.scenario).with_changes(law=job.law, seed=job.seed, duration_s=job.duration_s)
    if sc.conditions.current_speed_mps > 0.0:
        sc = dataclasses.replace(sc, conditions=dataclasses.replace(
            sc.conditions, current_direction_deg=draw_current_direction(job.seed)))
    return sc


def flatten(rep: dict) -> dict:
    """block.metric -> value of the numeric metrics of a report (timing left out)."""
    out = {}
    for fam in FAMILIES:
        for k, v in (rep.get(fam) or {}).items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                out[f"{fam}.{k}"] = float(v)
    return out


def run_job(job: Job) -> dict:
    """One run -> {"key", "scenario", "law", "seed", "metrics", "wall_s", "sim_s"} (picklable)."""
    t0 = time.perf_counter()
    sc = job_scenario(job)
    if job.engine == "twin":
        from lauv_bringup.twinrun import run_twin

        rep = run_twin(sc)["report"]
    else:
        import tempfile

        from lauv_bringup.run import RunOptions, run

        with tempfile.TemporaryDirectory(prefix="lauv-mc-") as d:
            rep = run(RunOptions(scenario=sc, out_dir=Path(d))).report
    return {"key": job.key, "scenario": job.scenario, "law": job.law, "seed": job.seed,
            "metrics": flatten(rep), "wall_s": time.perf_counter() - t0, "sim_s": float(sc.duration_s)}


def jobs_for(scenarios, laws, seeds: int, duration_s=None, engine="twin") -> list[Job]:
    return [Job(s, law, i, duration_s, engine) for s in scenarios for law in laws for i in range(1, seeds + 1)]


def _progress(total: int, initial: int):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", desc="campaign", smoothing=0.1)


def execute(jobs: list[Job], out: Path, workers: int = 1, dask: str | None = None,
            dask_local: bool = False, progress: bool = True) -> dict:
    """Run the jobs not yet done (``out/runs/<key>.json``); returns {key: result} of all jobs."""
    runs = Path(out) / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    done = {j.key: json.loads((runs / f"{j.key}.json").read_text()) for j in jobs
            if (runs / f"{j.key}.json").is_file()}
    todo = [j for j in jobs if j.key not in done]
    bar = _progress(len(jobs), len(done)) if progress else None

    def keep(res: dict) -> None:
        tmp = runs / f".{res['key']}.json.tmp"
        tmp.write_text(json.dumps(res, indent=1))
        tmp.replace(runs / f"{res['key']}.json")     # atomic: a killed campaign leaves no half file
        done[res["key"]] = res
        if bar is not None:
            bar.update(1)

    try:
        run_pool(run_job, todo, keep, workers=workers, dask=dask, dask_local=dask_local)
    finally:
        if bar is not None:
            bar.close()
    return done


# ------------------------------------------------------------------------------- statistics
def worst(metric: str, v: np.ndarray) -> float:
    return float(v.min() if "fraction_in" in metric else v.max())


def summarise(results: dict) -> list[dict]:
    """Rows (scenario, law, metric, n, mean, p95, worst, ci95_lo, ci95_hi)."""
    from scipy import stats

    groups: dict = {}
    for r in results.values():
        groups.setdefault((r["scenario"], r["law"]), []).append(r)
    rows = []
    for (sc, law), rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r["seed"])
        names = sorted({m for r in rs for m in r["metrics"]})
        for m in names:
            v = np.array([r["metrics"][m] for r in rs if m in r["metrics"]], dtype=float)
            v = v[np.isfinite(v)]
            if v.size == 0:
                continue
            mean = float(v.mean())
            if v.size > 1:
                half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
            else:
                half = math.nan
            rows.append({"scenario": sc, "law": law, "metric": m, "n": int(v.size), "mean": mean,
                         "p95": float(np.percentile(v, 95)), "worst": worst(m, v),
                         "ci95_lo": mean - half, "ci95_hi": mean + half})
    return rows


def write_outputs(results: dict, rows: list[dict], out: Path, header: str) -> list[Path]:
    out = Path(out)
    cols = ["scenario", "law", "metric", "n", "mean", "p95", "worst", "ci95_lo", "ci95_hi"]
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    lines = [f"# Monte Carlo campaign\n\n{header}\n",
             "| scenario | law | metric | n | mean | p95 | worst | 95 % CI of the mean |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scenario']} | {r['law']} | {r['metric']} | {r['n']} | {r['mean']:.4g} | "
                     f"{r['p95']:.4g} | {r['worst']:.4g} | [{r['ci95_lo']:.4g}, {r['ci95_hi']:.4g}] |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return [out / "summary.csv", out / "summary.md", *box_plots(results, out)]


def box_plots(results: dict, out: Path) -> list[Path]:
    """One figure per metric family: a panel per metric, one box per scenario x law (laws side by side)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rs = list(results.values())
    groups = sorted({(r["scenario"], r["law"]) for r in rs})
    paths = []
    for fam in FAMILIES:
        names = sorted({m for r in rs for m in r["metrics"] if m.startswith(fam + ".")})
        names = [m for m in names if any(math.isfinite(r["metrics"].get(m, math.nan)) for r in rs)]
        if not names:
            continue
        ncol = 3
        nrow = math.ceil(len(names) / ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(5 * ncol, 3.2 * nrow), squeeze=False)
        for ax, m in zip(axes.flat, names):
            data, labels = [], []
            for g in groups:
                v = [r["metrics"][m] for r in rs if (r["scenario"], r["law"]) == g and m in r["metrics"]]
                v = [x for x in v if math.isfinite(x)]
                if v:
                    data.append(v)
                    labels.append(f"{g[0]}\n{g[1]}")
            if data:
                ax.boxplot(data)
                ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=6, rotation=90)
            ax.set_title(m.split(".", 1)[1], fontsize=8)
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        fig.suptitle(f"{fam}: per scenario and law")
        fig.tight_layout()
        p = out / f"box_{fam}.png"
        fig.savefig(p, dpi=80)
        plt.close(fig)
        paths.append(p)
    return paths


def main(args) -> int:
    """``lauv campaign --seeds N ...``."""
    import sys

    from lauv_bringup.campaign import default_scenarios
    from lauv_control.core.laws import law_names

    scenarios = args.scenarios or default_scenarios()
    laws = args.laws or list(law_names())
    out = Path(args.out)
    jobs = jobs_for(scenarios, laws, int(args.seeds), args.duration, args.engine)
    if args.engine == "graph" and (args.workers > 1 or args.dask or args.dask_local):
        # graph runs share the machine's DDS domain: one at a time
        print("lauv campaign: --engine graph runs one graph at a time (--workers 1, no Dask)", file=sys.stderr)
        args.workers, args.dask, args.dask_local = 1, None, False
    t0 = time.perf_counter()
    results = execute(jobs, out, workers=int(args.workers), dask=args.dask, dask_local=args.dask_local,
                      progress=sys.stderr.isatty() or bool(getattr(args, "progress", False)))
    wall = time.perf_counter() - t0
    rows = summarise(results)
    header = (f"{len(scenarios)} scenarios x {len(laws)} laws x {args.seeds} seeds = {len(jobs)} runs, "
              f"engine {args.engine}, workers {args.workers}"
              f"{', dask ' + (args.dask or 'local') if (args.dask or args.dask_local) else ''}; "
              f"wall {wall:.1f} s for the runs not already done.")
    paths = write_outputs(results, rows, out, header)
    print(header)
    for p in paths:
        print(f"wrote {p}")
    return 0
