"""``lauv run --engine twin`` writes what ``lauv run`` writes (report.json, timing.json, run.mcap), and
``lauv report`` of that run.mcap gives the twin's report (every metric; the timing block differs by
nature: the file's recorder record and message count)."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e

LAUV = str(Path(sys.executable).parent / "lauv")


def test_engine_twin_writes_report_timing_and_a_readable_mcap(tmp_path):
    p = subprocess.run([LAUV, "run", "ci_dead_reckoning", "--engine", "twin", "--duration", "3",
                        "--out", str(tmp_path), "--json"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    rep = json.loads(p.stdout)
    assert json.loads((tmp_path / "report.json").read_text()) == rep
    timing = json.loads((tmp_path / "timing.json").read_text())
    assert timing["engine"] == "twin" and timing["sim_s"] == pytest.approx(3.0)
    assert timing["twin_real_time_factor_cpu"] > 0.0
    q = subprocess.run([LAUV, "report", str(tmp_path / "run.mcap"), "--json"], capture_output=True, text=True,
                       timeout=600)
    assert q.returncode == 0, q.stderr
    from_file = json.loads(q.stdout)
    for block in ("heading", "depth", "observer"):
        for k, v in rep[block].items():
            w = from_file[block][k]
            assert (v is None and w is None) or math.isclose(v, w, rel_tol=1e-12, abs_tol=1e-15), (block, k, v, w)
    assert from_file["scenario"] == "ci_dead_reckoning" and from_file["seed"] == 1
    assert isinstance(rep["heading"]["rms_error_deg"], float)
