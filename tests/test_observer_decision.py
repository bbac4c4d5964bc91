"""lauv_observer.core.decision: the observer comparison of issue 17 (short runs; the 50-seed figures
are in docs/observer_decision.md)."""
import csv
import json

import pytest

from lauv_observer.core import decision as d

pytestmark = pytest.mark.unit

SHORT = {"duration_s": 2.0}


def test_seed_rows_table_and_one_plant_per_seed():
    rows = d.seed_rows(1, "heading", **SHORT)
    assert [r["observer"] for r in rows] == list(d.OBSERVERS)
    for r in rows:
        assert set(r) == {"seed", "schedule", "observer", "plant", "noise_seed", *d.METRICS}
        assert (r["seed"], r["schedule"], r["noise_seed"]) == (1, "heading", 1001)
        assert all(0.0 <= r[m] < 10.0 for m in d.METRICS)
    assert len({r["plant"] for r in rows}) == 1
    assert rows[0]["plant"] == d.plant_digest(d.plant_for_seed(1, 0.2))
    assert d.plant_digest(d.plant_for_seed(1, 0.2)) != d.plant_digest(d.plant_for_seed(2, 0.2))
    assert d.plant_digest(d.plant_for_seed(1, 0.0)) == d.plant_digest(d.plant_for_seed(2, 0.0))
    # each observer alone gets exactly the figures it gets beside the others: same plant, trajectory
    # and sensor samples (no observer draws from the noise generator or steers the vehicle)
    for name in ("smo_adapt", "lpf_derivative"):
        alone = d.seed_rows(1, "heading", (name,), **SHORT)[0]
        beside = next(r for r in rows if r["observer"] == name)
        assert alone == beside
    assert d.seed_rows(1, "heading", **SHORT) == rows


def test_variants_differ_only_where_named():
    c = d.observer_configs()
    assert (c["smo"].steering.adapt, c["smo_adapt"].steering.adapt) == (False, True)
    assert (c["luenberger"].steering.adapt, c["luenberger_adapt"].steering.adapt) == (False, True)
    for k in ("luenberger", "luenberger_adapt"):
        assert c[k].steering.switching_scale == 0.0 and c[k].diving.switching_scale == 0.0
    assert c["smo"].steering.switching_scale == c["smo_adapt"].steering.switching_scale > 0.0
    assert c["smo_adapt"] == d.observer_configs(c["smo"])["smo_adapt"]   # independent of the base's adapt


def _rows(table):
    """rows from {observer: [heading yaw-rate RMS per seed]} with yaw 0.1 and pitch 0.1."""
    return [{"seed": i + 1, "schedule": "heading", "observer": o, "plant": "x", "noise_seed": 0,
             "yaw_rms_deg": 0.1, "yaw_rate_rms_deg_s": v, "pitch_rms_deg": 0.1}
            for o, vals in table.items() for i, v in enumerate(vals)]


def test_judge_counts_wins_losses_and_the_worst_case():
    rows = _rows({"smo": [0.20, 0.31, 0.10], "smo_adapt": [0.15, 0.25, 0.12],
                  "luenberger": [0.30, 0.40, 0.20], "luenberger_adapt": [0.10, 0.28, 0.11],
                  "lpf_derivative": [2.0, 2.0, 2.0]})
    rows.append({**rows[0], "seed": 3, "schedule": "pitch", "observer": "smo_adapt", "pitch_rms_deg": 0.6})
    v = d.judge(rows)
    smo, ad = v["smo"], v["smo_adapt"]
    assert not smo["bounds_ok"] and smo["violations"] == [(2, "heading", "yaw_rate_rms_deg_s", 0.31, 0.3)]
    assert smo["worst"] == 0.31 and smo["worst_seed"] == 2
    assert not smo["baselines"]["luenberger_adapt"]["worst_lower"] and not smo["meets_all"]
    la = ad["baselines"]["luenberger_adapt"]
    assert (la["wins"], la["losses"], la["loss_seeds"]) == (1, 2, [1, 3])
    assert la["largest_loss"] == pytest.approx(0.05)
    assert la["worst_lower"] and ad["lowest_worst"]
    assert ad["violations"] == [(3, "pitch", "pitch_rms_deg", 0.6, 0.5)] and not ad["meets_all"]
    assert ad["baselines"]["luenberger"]["wins"] == 3


def test_campaign_writes_per_seed_csv_and_summary_and_resumes(tmp_path, monkeypatch):
    rows, verdict = d.campaign([1, 2], tmp_path, **SHORT)
    with open(tmp_path / "per_seed.csv") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 2 * (len(d.OBSERVERS) + len(d.CANDIDATES)) == len(rows)
    assert {(int(r["seed"]), r["schedule"]) for r in table} == {(s, sc) for s in (1, 2) for sc in ("heading", "pitch")}
    md = (tmp_path / "summary.md").read_text()
    assert "## Verdict" in md and "| 2 |" in md
    assert set(json.loads((tmp_path / "summary.json").read_text())["verdict"]) == set(d.CANDIDATES)
    monkeypatch.setattr(d, "_job", lambda j: pytest.fail("a finished run was recomputed"))
    again, verdict2 = d.campaign([1, 2], tmp_path, **SHORT)
    assert sorted(map(json.dumps, again)) == sorted(map(json.dumps, rows)) and verdict2 == verdict


@pytest.mark.parametrize("args", [["--seeds", "0"], ["--schedules", "pitch"], ["--uncertainty", "1.5"]])
def test_main_rejects_bad_arguments(tmp_path, args, capsys):
    assert d.main([*args, "--out", str(tmp_path)]) == 2
    assert "decision:" in capsys.readouterr().err
