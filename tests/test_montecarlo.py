"""Monte Carlo campaigns (lauv_bringup.montecarlo) on the twin: the per-seed draws, resumability,
the statistics, and the executors: a process pool and a real Dask LocalCluster (2 worker
processes on 127.0.0.1, no dashboard) give the same numbers as one process."""
import json
import math
import time

import numpy as np
import pytest

from lauv_bringup import montecarlo as mc


SCEN, LAWS, SEEDS, DUR = ["heading_all"], ["smc", "pid"], 2, 1.0


@pytest.mark.unit
def test_draws_are_per_seed_and_documented():
    a, b = mc.job_scenario(mc.Job("heading_all", "smc", 1)), mc.job_scenario(mc.Job("heading_all", "smc", 2))
    assert a.seed == 1 and b.seed == 2
    d = [mc.draw_current_direction(i) for i in range(1, 200)]
    assert all(0.0 <= x < 360.0 for x in d) and 150.0 < np.mean(d) < 210.0
    assert a.conditions.current_direction_deg == mc.draw_current_direction(1)
    # no current in the scenario: the direction is left alone
    c = mc.job_scenario(mc.Job("ci_dead_reckoning", "smc", 3))
    assert c.conditions.current_direction_deg == 90.0


@pytest.mark.unit
def test_summary_statistics():
    res = {f"k{i}": {"scenario": "s", "law": "smc", "seed": i, "metrics": {"heading.rms_error_deg": float(v),
           "observer.nees_attitude_fraction_in_95": 1.0 - v / 10}} for i, v in enumerate([1.0, 2.0, 3.0, 4.0])}
    rows = {r["metric"]: r for r in mc.summarise(res)}
    h = rows["heading.rms_error_deg"]
    assert h["n"] == 4 and h["mean"] == 2.5 and h["worst"] == 4.0
    assert h["p95"] == pytest.approx(3.85)
    half = 3.182446305284263 * np.std([1, 2, 3, 4], ddof=1) / 2.0     # t(0.975, 3) s / sqrt(n)
    assert h["ci95_lo"] == pytest.approx(2.5 - half) and h["ci95_hi"] == pytest.approx(2.5 + half)
    assert rows["observer.nees_attitude_fraction_in_95"]["worst"] == pytest.approx(0.6)   # the smallest


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    jobs = mc.jobs_for(SCEN, LAWS, SEEDS, DUR)
    return jobs, mc.execute(jobs, out, workers=1, progress=False), out


def _numbers(res):
    return {k: r["metrics"] for k, r in res.items()}


@pytest.mark.unit
def test_resume_skips_finished_runs(serial, monkeypatch):
    jobs, res, out = serial
    assert len(res) == 4 and all(math.isfinite(r["metrics"]["heading.rms_error_deg"]) for r in res.values())
    assert len({r["metrics"]["heading.rms_error_deg"] for r in res.values()}) == 4   # seeds/laws differ
    stamp = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    def no_run(job):
        raise AssertionError(f"resumed campaign ran {job.key} again")

    monkeypatch.setattr(mc, "run_job", no_run)       # every run is finished: none may execute
    again = mc.execute(jobs, out, workers=1, progress=False)
    assert _numbers(again) == _numbers(res)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")} == stamp
    paths = mc.write_outputs(again, mc.summarise(again), out, "test")
    assert (out / "summary.csv").read_text().startswith("scenario,law,metric,n,mean,p95,worst,ci95_lo,ci95_hi")
    assert any(p.name == "box_heading.png" and p.stat().st_size > 1000 for p in paths)


@pytest.mark.e2e
def test_process_pool_equals_one_process(serial, tmp_path):
    jobs, res, _ = serial
    pool = mc.execute(jobs, tmp_path, workers=2, progress=False)
    assert _numbers(pool) == _numbers(res)


@pytest.mark.e2e
def test_dask_local_cluster_equals_the_pool(serial, tmp_path):
    pytest.importorskip("distributed")
    from distributed import Client, LocalCluster

    jobs, res, _ = serial
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        addr = cluster.scheduler_address
        assert addr.startswith("tcp://127.0.0.1:")
        with Client(addr) as c:
            assert len(c.scheduler_info()["workers"]) == 2
        t_up = time.perf_counter() - t0
        got = mc.execute(jobs, tmp_path, dask=addr, progress=False)
    print(f"\ndask LocalCluster up in {t_up:.1f} s at {addr}; {len(got)} runs in "
          f"{time.perf_counter() - t0 - t_up:.1f} s; equal to the single process: {_numbers(got) == _numbers(res)}")
    assert _numbers(got) == _numbers(res)
    assert json.loads(next((tmp_path / "runs").glob("*.json")).read_text())["metrics"]
