"""The in-process twin (lauv_bringup.core.twin) equals the graph: for three shipped scenarios (GPS at
the surface, dead reckoning, an ``*_all``), the twin's report equals `lauv run`'s report within 1e-9
relative on every metric (the timing block is wall-clock, and ``diagnostics`` / ``diagnostics_worst``
are the health of the graph's node processes, which the twin does not have (null in its report):
not compared), and its truth, estimate
and command series equal the recording's. The largest relative difference found is printed."""
import json
import math
import os
import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest

from conftest import tagged_processes

pytestmark = pytest.mark.e2e

LAUV = str(Path(sys.executable).parent / "lauv")
SCENARIOS = ("heading_surface_gps_realistic", "ci_dead_reckoning", "heading_all")
DURATION_S = 12.0
REL_TOL = 1e-9


def metrics(rep: dict, path: str = ""):
    """(path, value) of every metric of a report (all blocks but timing)."""
    for k, v in rep.items():
        if k in ("timing", "software_version", "diagnostics", "diagnostics_worst") and not path:
            continue        # wall clock; provenance; node health (the twin has no nodes)
        p = f"{path}.{k}"
        if isinstance(v, dict):
            yield from metrics(v, p)
        else:
            yield p, v


def rel_diff(a, b) -> float:
    if a is None or b is None or isinstance(a, str) or isinstance(b, str):
        return 0.0 if a == b else math.inf
    if a == b:
        return 0.0
    return abs(a - b) / max(abs(a), abs(b))


@pytest.mark.parametrize("name", SCENARIOS)
def test_twin_report_equals_graph(name, tmp_path, ros_domain):
    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.report import load_run
    from lauv_bringup.twinrun import run_twin

    tag = uuid.uuid4().hex
    env = dict(os.environ, LAUV_TEST_TAG=tag, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.run([LAUV, "run", name, "--duration", str(DURATION_S), "--json", "--out", str(tmp_path),
                        "--domain-id", str(ros_domain)], capture_output=True, text=True, env=env, timeout=600)
    assert tagged_processes(tag) == []
    assert p.returncode == 0, p.stderr[-2000:]
    graph = json.loads(p.stdout)
    twin = run_twin(load_scenario(name).with_changes(duration_s=DURATION_S))
    # the series the report is computed from, first (a failure names the first diverging one)
    g, d = load_run(tmp_path / "run.mcap"), twin["data"]
    for lab, x, y in (("truth", g.truth_eta, d.truth_eta), ("truth_nu", g.truth_nu, d.truth_nu),
                      ("nav", g.nav_eta, d.nav_eta), ("nav_nu", g.nav_nu, d.nav_nu),
                      *((k, g.actuators[k], d.actuators[k]) for k in g.actuators),
                      *((f"setpoint {k}", g.setpoints[k], d.setpoints[k]) for k in g.setpoints)):
        assert x.t.shape == y.t.shape, (lab, x.t.shape, y.t.shape)
        np.testing.assert_array_equal(x.t, y.t, err_msg=lab)
        if x.t.size == 0:
            continue
        bad = np.nonzero(np.any(np.abs(np.asarray(y.v) - np.asarray(x.v)).reshape(len(x.t), -1) >
                                REL_TOL * np.abs(np.asarray(x.v)).reshape(len(x.t), -1) + 1e-12, axis=1))[0]
        assert bad.size == 0, f"{lab} differs first at t = {x.t[bad[0]]:.2f} s ({bad.size} samples)"
    a, b = dict(metrics(graph)), dict(metrics(twin["report"]))
    assert a.keys() == b.keys()
    diffs = {k: rel_diff(a[k], b[k]) for k in a}
    worst = max(diffs, key=diffs.get)
    n_num = sum(isinstance(v, float) for v in a.values())
    where = worst if diffs[worst] > 0 else "all equal"
    print(f"\n{name}: {n_num} numeric metrics, largest relative difference {diffs[worst]:.3g} ({where})")
    assert diffs[worst] <= REL_TOL, {k: (a[k], b[k]) for k, d in diffs.items() if d > REL_TOL}
    assert isinstance(a[".heading.rms_error_deg"], float)   # the comparison covered real numbers
