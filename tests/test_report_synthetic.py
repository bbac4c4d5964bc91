"""`lauv report` on a synthetic recording whose answers are computed by hand (closed forms of a
first-order and a second-order step response), the plots, and the one-line errors."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from lauv_bringup import report as R
from lauv_bringup.synthetic import SyntheticSpec, write_synthetic_run

pytestmark = pytest.mark.ros  # rclpy.serialization decodes (no ROS graph)

REL = 1e-6


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    path = tmp_path_factory.mktemp("syn") / "run.mcap"
    spec = write_synthetic_run(path)
    return path, spec


@pytest.fixture(scope="module")
def report(synthetic):
    return R.report_from_mcap(synthetic[0])


def close(a, b, rel=REL, abs_=1e-9):
    assert a is not None
    assert a == pytest.approx(b, rel=rel, abs=abs_)


def hand_heading(spec: SyntheticSpec) -> dict:
    """First-order step of size D at t_step: e_j = D q^j (j >= 0), q = exp(-dt/tau); 0 before."""
    n_all = int(round(spec.duration_s / spec.dt)) + 1                 # 1501 samples
    n = n_all - int(round(spec.t_step / spec.dt))                     # 1001 samples after the step
    d = math.degrees(abs((spec.psi1 - spec.psi0 + math.pi) % (2 * math.pi) - math.pi))  # 20 deg
    q = math.exp(-spec.dt / spec.tau)
    rms = d * math.sqrt((1 - q ** (2 * n)) / (1 - q * q) / n_all)
    j_settle = math.ceil(spec.tau * math.log(50.0) / spec.dt)       # first j with q^j <= 0.02
    # steady state: the last 5 s of the hold after the step, t >= 25 s (exact on the 1/64 s grid)
    j0 = math.ceil(round((spec.duration_s - 5.0 - spec.t_step) / spec.dt, 6))
    sse = d * q ** j0 * (1 - q ** (n - j0)) / (1 - q) / (n - j0)
    # fins: base everywhere except the limit on [t_sat0, t_sat1): two jumps of (limit - base)
    n_sat = int(round((spec.t_sat1 - spec.t_sat0) / spec.dt))
    return {"rms_error_deg": rms, "max_abs_error_deg": d, "overshoot_pct": 0.0,
            "settling_time_s": j_settle * spec.dt, "steady_state_error_deg": sse,
            "rudder_tv_rad_s": 2 * (spec.fin_limit - spec.fin_base) / spec.duration_s,
            "rudder_saturation_pct": 100.0 * n_sat / n_all}


def test_heading_block_matches_hand_computation(synthetic, report):
    path, spec = synthetic
    rep = report
    want = hand_heading(spec)
    assert set(want) <= set(rep["heading"])
    # the synthetic recording has no controller internals and no step disturbance
    assert rep["heading"]["tracking_rms_error_deg"] is None
    assert rep["heading"]["disturbance_peak_deg"] is None
    for k, v in want.items():
        close(rep["heading"][k], v)
    assert rep["heading"]["settling_time_s"] == pytest.approx(501 / 64, rel=REL)
    assert rep["heading"]["rudder_saturation_pct"] == pytest.approx(100 * 64 / 1921, rel=REL)


def test_pitch_block_second_order(synthetic, report):
    path, spec = synthetic
    rep = report["pitch"]
    z = spec.zeta
    # the peak at pi/omega_d = 2 s lies on the sample grid: sampled overshoot = continuous one
    close(rep["overshoot_pct"], 100.0 * math.exp(-z * math.pi / math.sqrt(1 - z * z)))
    close(rep["max_abs_error_deg"], math.degrees(spec.theta1))
    t = spec.t
    e = np.where(t >= spec.t_step, spec.theta1 - spec.pitch_true(t), 0.0)
    close(rep["rms_error_deg"], math.degrees(math.sqrt(np.sum(e ** 2) / t.size)))
    # settling: last sample outside 2 % of the step, from the closed-form response
    after = t >= spec.t_step
    outside = np.flatnonzero(np.abs(e[after]) > 0.02 * spec.theta1)
    close(rep["settling_time_s"], (outside[-1] + 1) * spec.dt)
    close(rep["elevator_tv_rad_s"], 2 * (spec.fin_limit - spec.fin_base) / spec.duration_s)
    assert {"rms_error_deg", "max_abs_error_deg", "overshoot_pct", "settling_time_s",
            "steady_state_error_deg", "elevator_tv_rad_s", "elevator_saturation_pct"} <= set(rep)
    assert rep["tracking_rms_error_deg"] is None    # no controller internals in the file


def test_depth_not_exercised_is_null_and_top_level(synthetic, report):
    path, spec = synthetic
    rep = report
    assert rep["depth"] is None
    assert (rep["scenario"], rep["law"], rep["nav"]) == ("synthetic", "smc", "gps")
    close(rep["duration_s"], spec.duration_s)
    assert list(rep) == ["scenario", "law", "nav", "seed", "software_version", "duration_s",
                         "heading", "pitch", "depth", "observer", "diagnostics", "diagnostics_worst", "timing"]
    assert rep["diagnostics"] is None and rep["diagnostics_worst"] is None   # no /diagnostics recorded


def test_depth_block_second_order(tmp_path):
    from PIL import Image

    from lauv_bringup import plots

    spec = write_synthetic_run(tmp_path / "depth.mcap", SyntheticSpec(vertical="depth"))
    data = R.load_run(tmp_path / "depth.mcap")
    rep = R.compute_report(data)
    assert rep["pitch"] is None
    d = rep["depth"]
    assert {"rms_error_m", "max_abs_error_m", "overshoot_m", "settling_time_s",
            "steady_state_error_m"} <= set(d)
    z = spec.zeta
    close(d["overshoot_m"], spec.depth1 * math.exp(-z * math.pi / math.sqrt(1 - z * z)))
    close(d["max_abs_error_m"], spec.depth1)
    t = spec.t
    e = np.where(t >= spec.t_step, spec.depth1 - spec.pitch_true(t, spec.depth1), 0.0)
    close(d["rms_error_m"], math.sqrt(np.sum(e ** 2) / t.size))
    outside = np.flatnonzero(np.abs(e[t >= spec.t_step]) > 0.02 * spec.depth1)
    close(d["settling_time_s"], (outside[-1] + 1) * spec.dt)
    written = plots.write_plots(data, rep, tmp_path / "fig")
    assert sorted(p.name for p in written) == ["depth.png", "heading.png", "observer.png", "track.png"]
    with Image.open(tmp_path / "fig" / "depth.png") as im:
        assert np.asarray(im.convert("L"), dtype=float).std() > 5.0
    assert not (tmp_path / "fig" / "pitch.png").exists()


def test_observer_block_constant_offsets(synthetic, report):
    path, spec = synthetic
    obs = report["observer"]
    close(obs["yaw_rms_error_deg"], math.degrees(spec.yaw_offset))
    close(obs["yaw_rate_rms_error_deg_s"], math.degrees(spec.yaw_rate_offset))
    close(obs["position_rms_error_m"], math.hypot(*spec.pos_offset))
    close(obs["final_position_error_m"], 5.0)
    close(obs["pitch_rms_error_deg"], abs(math.degrees(spec.pitch_offset)))


def test_timing_block(synthetic, report):
    path, spec = synthetic
    tim = report["timing"]
    n = int(round(spec.duration_s / spec.dt)) + 1
    assert tim["messages_recorded"] == 6 * n + 4   # clock, truth, nav, 3 actuators; 4 setpoints
    assert tim["messages_dropped"] == 0
    close(tim["real_time_factor"], spec.rtf)
    # 2 of every 25 intervals are 3 ms off the median period: the 99th percentile is 3 ms
    close(tim["control_period_jitter_ms_p99"], spec.jitter_ms)


def test_json_and_table_cli(synthetic, report, capsys):
    path, _ = synthetic
    assert R.cli_main([str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == json.loads(json.dumps(report))
    table = R.format_table(report)
    assert "heading:" in table and "(not exercised)" in table and "rms_error_deg" in table


def test_plots_written_and_non_empty(synthetic, tmp_path):
    from PIL import Image

    path, _ = synthetic
    assert R.cli_main([str(path), "--plots", str(tmp_path / "fig")]) == 0
    pngs = sorted(p.name for p in (tmp_path / "fig").glob("*.png"))
    assert pngs == ["heading.png", "observer.png", "pitch.png", "track.png"]
    for p in (tmp_path / "fig").glob("*.png"):
        with Image.open(p) as im:
            im.load()
            a = np.asarray(im.convert("L"), dtype=float)
        assert im.size[0] > 400 and im.size[1] > 300
        assert a.std() > 5.0, f"{p.name} looks blank"


def _run_cli(*args):
    code = ("import sys; from lauv_bringup.report import cli_main; "
            "sys.exit(cli_main(sys.argv[1:]))")
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          timeout=120)


def test_bad_inputs_one_line_exit_2(synthetic, tmp_path):
    path, spec = synthetic
    text = tmp_path / "notes.mcap"
    text.write_text("this is not an MCAP file\n")
    cut = tmp_path / "cut.mcap"
    raw = path.read_bytes()
    cut.write_bytes(raw[: len(raw) // 2])
    # a valid recording without truth/odometry
    from lauv_msgs_py.bag import BagWriter
    from std_msgs.msg import Float64

    notruth = tmp_path / "notruth.mcap"
    with BagWriter(notruth) as w:
        w.add_topic("/lauv/actuators/rudder", "std_msgs/msg/Float64")
        w.write_message("/lauv/actuators/rudder", Float64(data=0.1), 1)
    cases = {
        "not mcap": [str(text)],
        "truncated": [str(cut)],
        "no truth": [str(notruth)],
        "missing": [str(tmp_path / "nope.mcap")],
        "bad option": [str(path), "--bogus"],
        "empty": [str(tmp_path)],
    }
    for name, args in cases.items():
        res = _run_cli(*args)
        assert res.returncode == 2, (name, res.stdout, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1, (name, res.stderr)
        assert "Traceback" not in res.stderr and lines[0].startswith("lauv report: error:")
    assert "truncated" in _run_cli(str(cut)).stderr
    assert "truth" in _run_cli(str(notruth)).stderr


def test_partial_recording_reports_with_flag(tmp_path):
    path = tmp_path / "killed.mcap"
    write_synthetic_run(path, close=False)
    with pytest.raises(R.ReportError, match="truncated"):
        R.report_from_mcap(path)
    rep = R.report_from_mcap(path, partial=True)
    assert rep["heading"] is not None
    assert rep["timing"]["real_time_factor"] is None and rep["timing"]["messages_dropped"] is None


def test_run_report_equals_lauv_report_of_its_file(synthetic, report, tmp_path):
    """`lauv run`'s report.json is the file's report: a runner timing with other figures
    (its own real-time factor and rudder arrival jitter) changes nothing in it; seed and
    software version come from the lauv_run record."""
    import dataclasses

    from lauv_bringup.core.scenario import load_scenario
    from lauv_bringup.run import RunOptions, build_report

    path, spec = synthetic
    sc = dataclasses.replace(load_scenario("ci_heading_depth"), name=spec.scenario, law=spec.law,
                             nav=spec.nav)
    timing = {"runner_real_time_factor": 9.9, "rudder_arrival_jitter_ms_p99": 278.5}
    for lockstep in (True, False):
        run_rep = build_report(path, RunOptions(scenario=sc, out_dir=tmp_path, lockstep=lockstep),
                               timing, [])
        assert json.loads(json.dumps(run_rep)) == json.loads(json.dumps(report))
    assert report["seed"] == 0 and report["software_version"] == "synthetic"
