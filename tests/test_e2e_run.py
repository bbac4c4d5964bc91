"""End to end: `lauv run` of the whole graph (seven node processes) on the short CI scenarios.

- each law (observer in the loop) meets the nominal heading and depth limits;
- a dead-reckoning run (no GPS fix ever) keeps its position error small;
- the same scenario + law + seed twice gives identical report numbers (1e-9);
- a node killed mid-run fails the run at once, one line naming it, nothing left running.
Runs are cached per module, so the SMC run serves both its law test and the repeat test.
"""
import json
import math
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from conftest import tagged_processes
from lauv_control.core.laws import law_names

pytestmark = pytest.mark.e2e

LAUV = str(Path(sys.executable).parent / "lauv")
_DOMAINS = iter(range(201 + (os.getpid() % 3) * 10, 232))


def lauv_run(tmp: Path, *args, timeout=600, env_extra=None):
    tag = uuid.uuid4().hex
    env = dict(os.environ, LAUV_TEST_TAG=tag, **(env_extra or {}))
    t0 = time.monotonic()
    p = subprocess.run([LAUV, "run", *args, "--json", "--domain-id", str(next(_DOMAINS))],
                       capture_output=True, text=True, env=env, timeout=timeout)
    wall = time.monotonic() - t0
    left = tagged_processes(tag)
    assert left == [], f"processes left behind: {left}"
    assert p.returncode == 0, p.stderr[-2000:]
    rep = json.loads(p.stdout)
    timing = json.loads((tmp / "timing.json").read_text())
    print(f"\nlauv run {' '.join(args)}: {wall:.1f} s wall, RTF {timing['runner_real_time_factor']:.2f}, "
          f"lockstep timeouts {timing.get('lockstep_timeouts')}")
    return rep, timing


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    cache = {}

    def get(key, *args):
        if key not in cache:
            out = tmp_path_factory.mktemp(key)
            cache[key] = (*lauv_run(out, *args, "--out", str(out)), out)
        return cache[key]

    return get


def _nominal_limits(rep):
    h, d = rep["heading"], rep["depth"]
    assert h is not None and d is not None
    assert h["settling_time_s"] is not None and h["settling_time_s"] <= 20.0, h
    assert h["overshoot_pct"] <= 5.0, h
    assert abs(h["steady_state_error_deg"]) <= 0.5, h
    assert d["overshoot_m"] <= 0.5, d
    assert abs(d["steady_state_error_m"]) <= 0.1, d
    assert rep["observer"] is not None and rep["observer"]["yaw_rms_error_deg"] < 1.0


@pytest.mark.parametrize("law", law_names())
def test_law_meets_nominal_limits_with_observer(runs, law):
    rep, timing, out = runs(law, "ci_heading_depth", "--law", law, "--seed", "3")
    assert rep["scenario"] == "ci_heading_depth" and rep["law"] == law and rep["nav"] == "gps"
    assert timing["lockstep_timeouts"] == 0
    assert rep["timing"]["messages_dropped"] == 0
    # matched readers per topic at the end of the run (the transport floor of `lauv bench`):
    # truth to the sensors, recorder and runner; nav to the three controllers and the recorder;
    # the propeller command also to the heading and pitch controllers
    readers = timing["readers"]
    assert readers["/lauv/truth/odometry"] == 3 and readers["/lauv/nav/odometry"] == 4, readers
    assert readers["/lauv/actuators/rudder"] == 4 and readers["/lauv/actuators/propeller"] == 6, readers
    _nominal_limits(rep)
    assert (out / "run.mcap").stat().st_size > 0
    for n in ("lauv_simulator", "lauv_sensors", "lauv_observer", "lauv_heading_controller",
              "lauv_pitch_controller", "lauv_speed_controller", "lauv_recorder"):
        assert (out / f"{n}.log").is_file()


def test_same_seed_same_numbers(runs):
    a, _, _ = runs("smc", "ci_heading_depth", "--law", "smc", "--seed", "3")
    b, tb, _ = runs("smc_again", "ci_heading_depth", "--law", "smc", "--seed", "3")
    assert tb["lockstep_timeouts"] == 0
    for block in ("heading", "pitch", "depth", "observer"):
        if a[block] is None:
            assert b[block] is None
            continue
        for k, v in a[block].items():
            w = b[block][k]
            if v is None or w is None:
                assert v == w, (block, k)
            else:
                assert math.isclose(v, w, rel_tol=1e-9, abs_tol=1e-9), (block, k, v, w)
    assert a["duration_s"] == b["duration_s"]


def test_editing_config_lauv_yaml_changes_the_run(runs, tmp_path):
    """config/lauv.yaml is the vehicle of every node (vehicle_file '' ->
    lauv_dynamics.core.params.vehicle_from_parameter), not only a copy in the metadata: the
    same scenario, law and seed with the rudder lift coefficient N_uudr halved in a copy of the
    config dir gives a different heading response, and the file's metadata holds the edit."""
    import shutil

    from lauv_msgs_py.bag import VEHICLE_RECORD, BagReader
    from lauv_msgs_py.core.paths import config_dir

    base, _, _ = runs("smc", "ci_heading_depth", "--law", "smc", "--seed", "3")
    cfg = tmp_path / "config"
    shutil.copytree(config_dir(), cfg)
    text = (cfg / "lauv.yaml").read_text()
    assert "  N_uudr: -3.84 " in text
    (cfg / "lauv.yaml").write_text(text.replace("  N_uudr: -3.84 ", "  N_uudr: -1.92 "))
    out = tmp_path / "out"
    rep, timing = lauv_run(out, "ci_heading_depth", "--law", "smc", "--seed", "3", "--out", str(out),
                           env_extra={"LAUV_CONFIG_DIR": str(cfg)})
    assert timing["lockstep_timeouts"] == 0
    a, b = base["heading"], rep["heading"]
    diff = {k: (a[k], b[k]) for k in a if isinstance(a[k], float) and isinstance(b[k], float)
            and not math.isclose(a[k], b[k], rel_tol=1e-6, abs_tol=1e-9)}
    print("heading metrics that changed with N_uudr halved:", diff)
    assert len(diff) >= 2, (a, b)
    meta = BagReader(out / "run.mcap").metadata[VEHICLE_RECORD]
    assert "N_uudr: -1.92" in meta["yaml"] and meta["path"] == str(cfg / "lauv.yaml")


def test_report_json_is_lauv_report_of_the_file(runs):
    """One definition per metric name: report.json (and `lauv run --json`) equal `lauv report
    run.mcap --json` on every key; the runner's own wall-clock figures are in timing.json under
    other names; seed and software version are in the report."""
    rep, timing, out = runs("smc", "ci_heading_depth", "--law", "smc", "--seed", "3")
    p = subprocess.run([LAUV, "report", str(out / "run.mcap"), "--json"], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    from_file = json.loads(p.stdout)
    saved = json.loads((out / "report.json").read_text())
    assert saved == rep
    assert set(saved) == set(from_file) and set(saved["timing"]) == set(from_file["timing"])
    assert saved == from_file
    assert saved["seed"] == 3 and saved["software_version"].startswith("0.")
    assert saved["timing"]["real_time_factor"] > 0
    assert not {"real_time_factor", "control_period_jitter_ms_p99"} & set(timing)
    assert timing["runner_real_time_factor"] > 0


def test_dead_reckoning_run(runs):
    from lauv_msgs_py.bag import BagReader

    rep, timing, out = runs("dr", "ci_dead_reckoning")
    assert rep["nav"] == "dead_reckoning" and timing["lockstep_timeouts"] == 0
    reader = BagReader(out / "run.mcap")
    gps = reader.find_topic("sensors/gps")
    assert gps is None or reader.count(gps) == 0          # no fix ever
    distance = 1.2 * 40.0
    assert rep["observer"]["final_position_error_m"] <= 0.05 * distance, rep["observer"]
    h = rep["heading"]
    assert h["settling_time_s"] is not None and h["settling_time_s"] <= 20.0, h


def test_killed_node_fails_cleanly(tmp_path):
    tag = uuid.uuid4().hex
    env = dict(os.environ, LAUV_TEST_TAG=tag)
    p = subprocess.Popen([LAUV, "run", "ci_heading_depth", "--out", str(tmp_path),
                          "--domain-id", str(next(_DOMAINS))],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        # wait until the run is under way (the simulator has published a few seconds)
        deadline = time.monotonic() + 120
        observer = None
        while time.monotonic() < deadline:
            procs = tagged_processes(tag)
            observer = next((pid for pid, cmd in procs if b"lauv_observer" in cmd.split(b" ")[0]
                             or b"bin/lauv_observer" in cmd), None)
            if (tmp_path / "lauv_simulator.log").is_file() and observer and \
                    "plant ready" in (tmp_path / "lauv_simulator.log").read_text():
                break
            time.sleep(0.2)
        assert observer, tagged_processes(tag)
        time.sleep(2.0)   # mid-run: let the lockstep loop run a while
        children = tagged_processes(tag)
        assert len(children) >= 8, children   # runner + seven nodes
        os.kill(observer, signal.SIGKILL)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 1, err
    lines = err.strip().splitlines()
    assert "node lauv_observer exited with code -9" in lines[-1], err
    assert "Traceback" not in err
    left = tagged_processes(tag)
    assert left == [], f"processes left behind: {left}"
