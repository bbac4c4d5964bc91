"""`lauv campaign`'s results table: rows scenario x law, one Markdown block per exercised metric
group, the commit it was made at, the lockstep timeouts of every run."""
from __future__ import annotations

import csv

import pytest

from lauv_bringup import campaign



def _rep(scenario, law, rms, timeouts):
    return {"scenario": scenario, "law": law, "nav": "gps", "status": "ok",
            "heading": {"rms_error_deg": rms, "overshoot_pct": 1.5},
            "timing": {"real_time_factor": 3.4, "lockstep_timeouts": timeouts}}


@pytest.mark.unit
def test_tables_have_the_commit_the_blocks_and_the_timeouts(tmp_path):
    rows = [campaign.flatten(_rep("heading_nominal", "smc", 0.51234, 0)),
            campaign.flatten(_rep("heading_nominal", "pid", 1.25, 2)),
            campaign.flatten({"scenario": "pitch_all", "law": "dsc", "nav": "gps",
                              "status": "node lauv_observer exited with code 3"})]
    md, cs = tmp_path / "r.md", tmp_path / "r.csv"
    campaign.write_tables(rows, md, cs, "lauv campaign", 125.0, commit="abc1234")
    text = md.read_text()
    assert "at commit abc1234" in text and "3 runs in 2.1 min" in text
    assert "Failed runs: pitch_all/dsc: node lauv_observer exited with code 3" in text
    assert "| heading_nominal | smc | 0.512 | - | 1.5 |" in text
    assert "## pitch" not in text                      # a block nobody exercised has no table
    timing = text.split("## timing")[1]
    assert "lockstep_timeouts" in timing and "| heading_nominal | pid | 3.4 | - | - | 2 |" in timing
    with open(cs) as f:
        got = list(csv.DictReader(f))
    assert [r["timing.lockstep_timeouts"] for r in got] == ["0", "2", ""]
    assert got[0]["heading.rms_error_deg"] == "0.51234"


@pytest.mark.unit
def test_source_commit_outside_a_checkout_is_none(tmp_path):
    assert campaign.source_commit(tmp_path) is None


@pytest.mark.unit
def test_the_tracking_keys_have_columns_and_their_own_markdown_table(tmp_path):
    """Tracking x_d, steady state from the first step and the step disturbance come from the report
    (docs/metrics.md), in the CSV row and under the block's table; rows without them are left out."""
    rep = {"scenario": "heading_moment_step", "law": "pid", "nav": "gps", "engine": "twin",
           "heading": {"rms_error_deg": 1.0, "tracking_rms_error_deg": 0.25,
                       "tracking_max_abs_error_deg": 0.75,
                       "steady_state_error_after_first_step_worst_deg": 0.5,
                       "steady_state_error_after_first_step_mean_deg": 0.125,
                       "disturbance_peak_deg": 4.5, "disturbance_peak_time_s": 2.25,
                       "disturbance_recovery_time_s": None},
           "observer": {"yaw_rms_error_deg": 0.1, "nees_attitude_fraction_in_95": 0.9375}}
    rows = [campaign.flatten(rep), campaign.flatten(_rep("heading_nominal", "smc", 0.5, 0))]
    assert rows[0]["heading.disturbance_peak_deg"] == 4.5 and rows[0]["engine"] == "twin"
    assert set(campaign.columns()) >= {"heading.tracking_rms_error_deg", "pitch.disturbance_peak_deg",
                                       "depth.steady_state_error_after_first_step_worst_m",
                                       "observer.nees_position_fraction_in_95"}
    md, cs = tmp_path / "r.md", tmp_path / "r.csv"
    campaign.write_tables(rows, md, cs, "lauv campaign --engine twin", 60.0, engine="twin")
    text = md.read_text()
    assert "engine twin: the in-process twin" in text and "tests/test_twin_equivalence.py" in text
    extra = text.split("### heading: tracking x_d")[1].split("##")[0]
    assert "| heading_moment_step | pid | 0.25 | 0.75 | 0.5 | 0.125 | 4.5 | 2.25 | - |" in extra
    assert "heading_nominal" not in extra               # no tracking key in that report
    assert "| heading_moment_step | pid | 0.938 | - | - | - |" in text.split("### observer: NEES")[1]
    with open(cs) as f:
        got = list(csv.DictReader(f))
    assert got[0]["heading.tracking_max_abs_error_deg"] == "0.75" and got[1]["engine"] == ""


@pytest.mark.unit
def test_run_pool_in_process_and_in_a_process_pool_keeps_every_result():
    from lauv_bringup.pool import run_pool

    for workers in (1, 2):
        got = []
        run_pool(abs, [-3, 1, -2], got.append, workers=workers)
        assert sorted(got) == [1, 2, 3]


@pytest.mark.e2e
def test_twin_table_row_is_the_report_of_lauv_run_engine_twin(tmp_path):
    """A short copy of heading_moment_step (the moment step at 12 s of a 20 s run): the campaign's
    row for smc, made on the twin with 2 workers next to pid, holds the values of ``lauv run
    --engine twin``'s report; --resume writes the same table without running again."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    from lauv_msgs_py.core.paths import config_dir

    lauv = str(Path(sys.executable).parent / "lauv")
    src = (config_dir() / "scenarios" / "heading_moment_step.yaml").read_text()
    assert "disturbance_start_s: 50.0" in src
    sc = tmp_path / "hms_short.yaml"
    sc.write_text(src.replace("disturbance_start_s: 50.0", "disturbance_start_s: 12.0"))
    p = subprocess.run([lauv, "run", str(sc), "--engine", "twin", "--law", "smc", "--duration", "20",
                        "--out", str(tmp_path / "run"), "--json"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    rep = json.loads(p.stdout)
    assert rep["heading"]["disturbance_peak_deg"] > 0.0      # the step is in the run
    cmd = [lauv, "campaign", "--scenarios", str(sc), "--laws", "smc", "pid", "--duration", "20",
           "--workers", "2", "--out", str(tmp_path / "c"), "--md", str(tmp_path / "r.md"),
           "--csv", str(tmp_path / "r.csv")]
    q = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert q.returncode == 0, q.stderr[-2000:]
    assert "engine twin" in q.stdout
    with open(tmp_path / "r.csv") as f:
        rows = {r["law"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"smc", "pid"} and rows["smc"]["engine"] == "twin"
    want = campaign.flatten(rep)
    metric_cols = [c for c in campaign.columns() if "." in c and not c.startswith("timing.")]
    for col in metric_cols:
        v = want[col]
        assert rows["smc"][col] == ("" if v is None else str(v)), col
    assert sum(want[c] is not None for c in metric_cols) >= 20
    assert rows["smc"]["heading.disturbance_peak_deg"] != rows["pid"]["heading.disturbance_peak_deg"]
    mtime = (tmp_path / "c" / "hms_short-smc" / "report.json").stat().st_mtime_ns
    first = (tmp_path / "r.csv").read_text()
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "r.csv").read_text() == first
    assert (tmp_path / "c" / "hms_short-smc" / "report.json").stat().st_mtime_ns == mtime
