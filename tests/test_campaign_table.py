"""`lauv campaign`'s results table: rows scenario x law, one Markdown block per exercised metric
group, the commit it was made at, the lockstep timeouts of every run."""
from __future__ import annotations

import csv

import pytest

from lauv_bringup import campaign

pytestmark = pytest.mark.unit


def _rep(scenario, law, rms, timeouts):
    return {"scenario": scenario, "law": law, "nav": "gps", "status": "ok",
            "heading": {"rms_error_deg": rms, "overshoot_pct": 1.5},
            "timing": {"real_time_factor": 3.4, "lockstep_timeouts": timeouts}}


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


def test_source_commit_outside_a_checkout_is_none(tmp_path):
    assert campaign.source_commit(tmp_path) is None
