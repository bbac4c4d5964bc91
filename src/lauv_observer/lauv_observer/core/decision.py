"""Observer decision (docs/observer_decision.md): the observer variants against each other over seeded plants.

``python -m lauv_observer.core.decision --seeds 50 --uncertainty 0.2 --out DIR [--workers K]``

Method (``closed_loop.simulate``, a composition of the twin's loop ``lauv_bringup.core.twin
.lockstep`` with a PD on the true state; ``twin_runs`` runs the same observers on the graph's twin
instead, one run per observer, ``Twin(feedback="truth", observer=twin_observer(name))``):

- plant of seed i: ``uncertainty.perturb(P, uncertainty, default_rng(i))``, the same draw as the
  simulator's with seed i (the campaign's plant of seed i); sensor noise: the sensors node's suite
  (``closed_loop.SensorSuite``, default ``SensorParams``) seeded ``i + noise_offset`` (1000: the
  campaign's convention);
- the vehicle is steered by the PD on the TRUE state (``closed_loop.pd_on_truth``), so the trajectory
  does not depend on the observers: every observer of a (seed, schedule) runs in ONE simulation and
  sees the same plant, the same trajectory and the same sensor samples;
- schedules (``SCHEDULES``): ``heading`` = docs/design.md heading schedule 0/90/-45/180 deg
  (``closed_loop.heading_schedule``) at 1.2 m/s, 2 m deep; ``pitch`` = +10/-10/0 deg from 25 m
  (``closed_loop.pitch_schedule``); physics ``substeps`` RK4 steps per 20 ms control period;
- figures: ``closed_loop.rms_errors`` (estimate minus truth over the whole run) of yaw (deg),
  yaw rate (deg/s) and pitch (deg).

Observers (``observer_configs``; ``steering_adapt`` set explicitly, so the table does not depend on
the shipped default): ``smo`` (sliding-mode observer, adaptation off), ``smo_adapt`` (on),
``luenberger`` (switching scale 0 on both subsystems, adaptation off: the plain Luenberger
observer), ``luenberger_adapt`` (switching 0, adaptation on), ``lpf_derivative``
(``baselines.DerivativeBaseline``, tau ``LPF_TAU_S``, wrapping ``smo`` for everything but the
yaw rate).

Criteria (``judge``), for each candidate (``CANDIDATES``): (1) ``BOUNDS`` on every seed and every
schedule it ran; (2) its worst (largest over seeds) heading-schedule yaw-rate RMS strictly below
the worst of each baseline (``BASELINES``). Wins and losses per seed on the heading yaw-rate RMS
are counted against each baseline (a win: strictly lower).

Outputs in ``--out``: ``per_seed.csv`` (one row per seed x schedule x observer), ``summary.md``,
``summary.json``, and ``runs/s<i>_<schedule>.json`` (one per simulation; a repeated command skips
those that exist, so it resumes).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import hashlib
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from lauv_dynamics.core import sensors
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.uncertainty import perturb, perturbation_factors

from . import closed_loop as cl
from .baselines import DerivativeBaseline
from .estimator import Estimator
from .params import ObserverParams

OBSERVERS = ("smo", "smo_adapt", "luenberger", "luenberger_adapt", "lpf_derivative")
CANDIDATES = ("smo", "smo_adapt")
BASELINES = ("luenberger", "luenberger_adapt", "lpf_derivative")
#: the decision's bounds, on every seed: metric -> largest allowed RMS (deg, deg/s, deg)
BOUNDS = {"yaw_rms_deg": 0.5, "yaw_rate_rms_deg_s": 0.3, "pitch_rms_deg": 0.5}
METRICS = tuple(BOUNDS)
LPF_TAU_S = 0.3          # s, low-pass time constant of the derivative baseline
SPEED_MPS = 1.2          # m/s, surge reference and the estimators' initial u
#: schedule name -> (closed_loop schedule factory, initial depth m)
SCHEDULES = {"heading": (cl.heading_schedule, 2.0), "pitch": (cl.pitch_schedule, 25.0)}


def observer_configs(base: ObserverParams | None = None) -> dict:
    """name -> ObserverParams of the four Estimator variants, from ``base`` (default ObserverParams())."""
    base = ObserverParams() if base is None else base

    def variant(adapt: bool, switching: bool) -> ObserverParams:
        st = replace(base.steering, adapt=adapt)
        dv = base.diving
        if not switching:
            st, dv = replace(st, switching_scale=0.0), replace(dv, switching_scale=0.0)
        return replace(base, steering=st, diving=dv)

    return {"smo": variant(False, True), "smo_adapt": variant(True, True),
            "luenberger": variant(False, False), "luenberger_adapt": variant(True, False)}


def plant_for_seed(seed: int, uncertainty: float, p_nominal: VehicleParams | None = None) -> VehicleParams:
    """The perturbed plant of seed i (each uncertain coefficient times U(1 - u, 1 + u))."""
    p = VehicleParams.default() if p_nominal is None else p_nominal
    return perturb(p, float(uncertainty), np.random.default_rng(int(seed)))


def plant_digest(plant: VehicleParams, p_nominal: VehicleParams | None = None) -> str:
    """Short hex digest of the plant's perturbation factors (identifies the drawn plant)."""
    p = VehicleParams.default() if p_nominal is None else p_nominal
    f = perturbation_factors(p, plant)
    text = ",".join(f"{k}={f[k]!r}" for k in sorted(f))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def build_estimators(observers, x0, p_nominal: VehicleParams, base: ObserverParams | None = None) -> dict:
    """name -> (estimator, initial state) for ``closed_loop.simulate``; all on the nominal model."""
    cfgs = observer_configs(base)
    out = {}
    for name in observers:
        if name == "lpf_derivative":
            obs = DerivativeBaseline(Estimator(p_nominal, cfgs["smo"]), LPF_TAU_S)
        elif name in cfgs:
            obs = Estimator(p_nominal, cfgs[name])
        else:
            raise ValueError(f"unknown observer {name!r}; known: {', '.join(OBSERVERS)}")
        out[name] = (obs, obs.initial(eta=x0[:6], u=SPEED_MPS))
    return out


#: the twin composition of ``twin_runs``: heading schedule 0/90/-45/180 deg, 2 m deep, +-20 % plant
TWIN_SCENARIO = "heading_uncertainty"


def twin_observer(name: str):
    """``Twin(observer=...)`` factory of observer ``name`` (``OBSERVERS``): the variant of
    ``observer_configs`` built on the observer node's vehicle and ObserverParams."""
    if name not in OBSERVERS:
        raise ValueError(f"unknown observer {name!r}; known: {', '.join(OBSERVERS)}")

    def make(vehicle, params: ObserverParams):
        cfgs = observer_configs(params)
        if name == "lpf_derivative":
            return DerivativeBaseline(Estimator(vehicle, cfgs["smo"]), LPF_TAU_S)
        return Estimator(vehicle, cfgs[name])
    return make


def twin_runs(seed: int, observers=OBSERVERS, scenario: str = TWIN_SCENARIO, duration_s: float = 95.0) -> dict:
    """name -> ``closed_loop.Run`` (decoded truth, nav) of observer ``name`` on the twin of
    ``scenario`` with ``seed`` (the simulator's plant draw and the sensors' noise of that seed): the
    scenario's three controllers on the TRUE state (``feedback="truth"``), so every observer sees
    the same plant, trajectory and sensor samples."""
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.core.twin import Twin
    from lauv_bringup.twinrun import twin_params

    sc = load_scenario(scenario).with_changes(seed=int(seed), duration_s=float(duration_s))
    params = twin_params(sc)
    out = {}
    for name in observers:
        s = Twin(params, sc, feedback="truth", observer=twin_observer(name)).run()
        out[name] = cl.Run(t=s.t_nav, truth=s.truth, est={name: s.nav})
    return out


def simulate_seed(seed: int, schedule: str = "heading", observers=OBSERVERS, uncertainty: float = 0.2,
                  duration_s: float = 95.0, noise_offset: int = 1000, substeps: int = 2,
                  base: ObserverParams | None = None):
    """(Run, plant) of one seed and schedule, every observer in the same simulation."""
    p_nom = VehicleParams.default()
    plant = plant_for_seed(seed, uncertainty, p_nom)
    make, depth = SCHEDULES[schedule]
    x0 = np.zeros(12)
    x0[2], x0[6] = depth, SPEED_MPS
    ests = build_estimators(observers, x0, p_nom, base)
    rng = np.random.default_rng(int(seed) + int(noise_offset))
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(plant, make(), duration_s, ests, suite, rng, x0=x0, speed_mps=SPEED_MPS,
                      substeps=substeps)
    return run, plant


def seed_rows(seed: int, schedule: str = "heading", observers=OBSERVERS, **kw) -> list[dict]:
    """One row per observer: seed, schedule, observer, plant digest, noise seed and ``METRICS``."""
    run, plant = simulate_seed(seed, schedule, observers, **kw)
    digest = plant_digest(plant)
    noise_seed = int(seed) + int(kw.get("noise_offset", 1000))
    rows = []
    for name in observers:
        r = cl.rms_errors(run, name)
        rows.append({"seed": int(seed), "schedule": schedule, "observer": name, "plant": digest,
                     "noise_seed": noise_seed, **{m: r[m] for m in METRICS}})
    return rows


def _job(args) -> list[dict]:
    seed, schedule, observers, kw = args
    return seed_rows(seed, schedule, observers, **kw)


def judge(rows: list[dict], candidates=CANDIDATES, baselines=BASELINES) -> dict:
    """The decision's criteria from per-seed rows (module doc). Per candidate: ``bounds_ok``, the
    violations [(seed, schedule, metric, value, bound)], worst/mean per baseline, wins/losses, and
    ``meets_all``."""
    head = {(r["seed"], r["observer"]): r["yaw_rate_rms_deg_s"] for r in rows if r["schedule"] == "heading"}
    seeds = sorted({s for s, _ in head})

    def series(name):
        return np.array([head[(s, name)] for s in seeds if (s, name) in head])

    out = {}
    for c in candidates:
        viol = [(r["seed"], r["schedule"], m, r[m], b) for r in rows if r["observer"] == c
                for m, b in BOUNDS.items() if not r[m] <= b]
        cs = series(c)
        vs = {}
        for b in baselines:
            common = [s for s in seeds if (s, c) in head and (s, b) in head]
            d = np.array([head[(s, c)] - head[(s, b)] for s in common])
            bs = series(b)
            vs[b] = {"worst": float(bs.max()), "mean": float(bs.mean()),
                     "wins": int(np.sum(d < 0)), "losses": int(np.sum(d > 0)), "ties": int(np.sum(d == 0)),
                     "loss_seeds": [s for s, x in zip(common, d) if x > 0],
                     "largest_loss": float(d.max()) if d.size else 0.0,
                     "worst_lower": bool(cs.max() < bs.max()), "mean_lower": bool(cs.mean() < bs.mean())}
        out[c] = {"worst": float(cs.max()), "worst_seed": seeds[int(np.argmax(cs))], "mean": float(cs.mean()),
                  "bounds_ok": not viol, "violations": viol, "baselines": vs,
                  "lowest_worst": all(v["worst_lower"] for v in vs.values())}
        out[c]["meets_all"] = out[c]["bounds_ok"] and out[c]["lowest_worst"]
    return out


def _stats(rows, observer, schedule, metric):
    v = [(r[metric], r["seed"]) for r in rows if r["observer"] == observer and r["schedule"] == schedule]
    if not v:
        return None
    x = np.array([a for a, _ in v])
    worst = max(v)
    return {"n": len(v), "mean": float(x.mean()), "worst": worst[0], "worst_seed": worst[1],
            "over": sum(1 for a, _ in v if not a <= BOUNDS[metric])}


def summary_markdown(rows: list[dict], verdict: dict, meta: dict) -> str:
    """The summary tables (per observer and schedule; wins/losses; per-seed heading yaw rate; verdict)."""
    L = [f"# Observer decision: {meta['seeds'][0]}..{meta['seeds'][-1]} seeds, +-{meta['uncertainty'] * 100:g} % plants",
         "", f"Command: `{meta['command']}`", "",
         f"Schedules {', '.join(meta['schedules'])}, {meta['duration_s']:g} s each, physics {meta['substeps']} "
         f"RK4 substeps per 20 ms, noise seed = seed + {meta['noise_offset']}. RMS over the whole run. "
         "Bounds: " + ", ".join(f"{m} <= {b:g}" for m, b in BOUNDS.items()) + ".", "",
         "## Mean / worst (worst seed) per observer", "",
         "| schedule | observer | yaw RMS deg mean / worst | yaw-rate RMS deg/s mean / worst | pitch RMS deg mean / worst | seeds over a bound |",
         "|---|---|---|---|---|---|"]
    for sched in meta["schedules"]:
        for ob in OBSERVERS:
            st = [_stats(rows, ob, sched, m) for m in METRICS]
            if st[0] is None:
                continue
            over = sorted({r["seed"] for r in rows if r["observer"] == ob and r["schedule"] == sched
                           and any(not r[m] <= b for m, b in BOUNDS.items())})
            cells = [f"{s['mean']:.3f} / {s['worst']:.3f} (s{s['worst_seed']})" for s in st]
            L.append(f"| {sched} | {ob} | " + " | ".join(cells) + f" | {len(over)}"
                     + (f": {', '.join(map(str, over))}" if over else "") + " |")
    L += ["", "## Candidates against the baselines (heading schedule, yaw-rate RMS)", "",
          "| candidate | baseline | candidate worst | baseline worst | worst lower | candidate mean | baseline mean "
          "| wins | losses | loss seeds | largest loss deg/s |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c, v in verdict.items():
        for b, w in v["baselines"].items():
            L.append(f"| {c} | {b} | {v['worst']:.3f} | {w['worst']:.3f} | {'yes' if w['worst_lower'] else 'NO'} | "
                     f"{v['mean']:.3f} | {w['mean']:.3f} | {w['wins']} | {w['losses']} | "
                     f"{', '.join(map(str, w['loss_seeds'])) or '-'} | {max(w['largest_loss'], 0.0):.3f} |")
    L += ["", "## Verdict", ""]
    for c, v in verdict.items():
        L.append(f"- **{c}**: bounds on every seed: {'yes' if v['bounds_ok'] else 'NO'}; lowest worst-case "
                 f"yaw-rate RMS against all three baselines: {'yes' if v['lowest_worst'] else 'NO'}; "
                 f"meets all: {'YES' if v['meets_all'] else 'no'}.")
        for seed, sched, m, val, b in v["violations"]:
            L.append(f"  - seed {seed} {sched}: {m} {val:.3f} > {b:g} (by {val - b:.3f})")
    L += ["", "## Per seed, heading schedule, yaw-rate RMS deg/s", "",
          "| seed | plant | " + " | ".join(OBSERVERS) + " |", "|---|---|" + "---|" * len(OBSERVERS)]
    head = {(r["seed"], r["observer"]): r for r in rows if r["schedule"] == "heading"}
    for s in meta["seeds"]:
        if (s, OBSERVERS[0]) not in head:
            continue
        L.append(f"| {s} | {head[(s, OBSERVERS[0])]['plant']} | "
                 + " | ".join(f"{head[(s, o)]['yaw_rate_rms_deg_s']:.3f}" if (s, o) in head else "-"
                              for o in OBSERVERS) + " |")
    return "\n".join(L) + "\n"


def write_csv(path: Path, rows: list[dict]) -> None:
    cols = ["seed", "schedule", "observer", "plant", "noise_seed", *METRICS]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in sorted(rows, key=lambda r: (r["schedule"], r["seed"], OBSERVERS.index(r["observer"]))):
            w.writerow({k: (f"{r[k]:.6f}" if isinstance(r[k], float) else r[k]) for k in cols})


def campaign(seeds, out: Path, *, schedules=("heading", "pitch"), pitch_observers=CANDIDATES,
             uncertainty: float = 0.2, duration_s: float = 95.0, noise_offset: int = 1000,
             substeps: int = 2, workers: int = 1, command: str = "", progress=None) -> tuple[list, dict]:
    """Run (or resume) every seed x schedule, write the outputs, return (rows, verdict).

    The heading schedule runs every observer; the pitch schedule ``pitch_observers`` (the
    candidates: the bounds are judged on them; the baselines are compared on the heading yaw rate).
    """
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    kw = {"uncertainty": uncertainty, "duration_s": duration_s, "noise_offset": noise_offset, "substeps": substeps}
    jobs = [(int(s), sc, tuple(OBSERVERS if sc == "heading" else pitch_observers), kw)
            for s in seeds for sc in schedules]
    rows, todo = [], []
    for j in jobs:
        f = out / "runs" / f"s{j[0]}_{j[1]}.json"
        if f.is_file():
            rows += json.loads(f.read_text())
        else:
            todo.append(j)

    def done(j, r):
        f = out / "runs" / f"s{j[0]}_{j[1]}.json"
        tmp = f.with_suffix(".tmp")
        tmp.write_text(json.dumps(r))
        os.replace(tmp, f)
        rows.extend(r)
        if progress:
            progress(f"seed {j[0]} {j[1]} done ({len(rows)} rows)")

    if workers <= 1:
        for j in todo:
            done(j, _job(j))
    else:
        with cf.ProcessPoolExecutor(max_workers=workers) as ex:
            futs = {ex.submit(_job, j): j for j in todo}
            for fu in cf.as_completed(futs):
                done(futs[fu], fu.result())
    verdict = judge(rows)
    meta = {"seeds": sorted(int(s) for s in seeds), "uncertainty": uncertainty, "duration_s": duration_s,
            "noise_offset": noise_offset, "substeps": substeps, "schedules": list(schedules),
            "command": command}
    write_csv(out / "per_seed.csv", rows)
    (out / "summary.md").write_text(summary_markdown(rows, verdict, meta))
    (out / "summary.json").write_text(json.dumps({"meta": meta, "verdict": verdict}, indent=1))
    return rows, verdict


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m lauv_observer.core.decision", description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50, help="seeds 1..N")
    ap.add_argument("--uncertainty", type=float, default=0.2, help="relative plant uncertainty (0.2 = +-20 %%)")
    ap.add_argument("--duration", type=float, default=95.0, help="s per schedule")
    ap.add_argument("--noise-offset", type=int, default=1000, help="sensor-noise seed = seed + this")
    ap.add_argument("--substeps", type=int, default=2, help="physics RK4 steps per 20 ms period")
    ap.add_argument("--schedules", default="heading,pitch", help="comma list of: " + ", ".join(SCHEDULES))
    ap.add_argument("--workers", type=int, default=1, help="processes")
    ap.add_argument("--out", required=True, help="output directory")
    a = ap.parse_args(argv)
    schedules = tuple(s for s in a.schedules.split(",") if s)
    if a.seeds < 1 or a.workers < 1 or a.duration <= 0 or a.substeps < 1 or not 0 <= a.uncertainty < 1 \
            or "heading" not in schedules or any(s not in SCHEDULES for s in schedules):
        print("decision: --seeds/--workers/--substeps >= 1, --duration > 0, 0 <= --uncertainty < 1, "
              "--schedules must include heading", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    cmd = "python -m lauv_observer.core.decision " + " ".join(argv if argv is not None else sys.argv[1:])
    _, verdict = campaign(range(1, a.seeds + 1), Path(a.out), schedules=schedules, uncertainty=a.uncertainty,
                          duration_s=a.duration, noise_offset=a.noise_offset, substeps=a.substeps,
                          workers=a.workers, command=cmd,
                          progress=lambda m: print(f"[{time.perf_counter() - t0:7.1f} s] {m}", flush=True))
    for c, v in verdict.items():
        print(f"{c}: worst yaw-rate RMS {v['worst']:.3f} deg/s (seed {v['worst_seed']}), mean {v['mean']:.3f}; "
              f"bounds {'ok' if v['bounds_ok'] else 'FAIL (' + str(len(v['violations'])) + ')'}; "
              f"lowest worst {'yes' if v['lowest_worst'] else 'no'}; meets all {v['meets_all']}")
    print(f"outputs in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
