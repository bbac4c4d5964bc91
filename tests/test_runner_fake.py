"""`lauv run` process management and lockstep driver on fake nodes (tests/fake_node.py):
the run completes, acked only around setpoint events; a node that dies fails the run at once with a
one-line reason and leaves no process behind."""
import sys
import textwrap
import uuid
from pathlib import Path

import pytest

from conftest import tagged_processes

from lauv_bringup.core.scenario import NODES, load_scenario
from lauv_bringup.processes import NodeDied
from lauv_bringup.run import RunOptions, run

pytestmark = pytest.mark.ros

FAKE = [sys.executable, str(Path(__file__).with_name("fake_node.py"))]


@pytest.fixture
def short(tmp_path):
    p = tmp_path / "short.yaml"
    p.write_text(textwrap.dedent("""
        description: fake graph test
        duration_s: 3.0
        schedule:
          - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
          - {t_s: 1.0, heading_deg: 90.0}
    """))
    return load_scenario(str(p))


def _opts(sc, tmp_path, ros_domain):
    return RunOptions(scenario=sc, out_dir=tmp_path / "out", report=False, domain_id=ros_domain,
                      executables={n: FAKE + [n] for n in NODES})


def test_lockstep_run_completes(short, tmp_path, ros_domain, monkeypatch):
    tag = uuid.uuid4().hex
    monkeypatch.setenv("LAUV_TEST_TAG", tag)
    res = run(_opts(short, tmp_path, ros_domain))
    # at most one ack per truth k = 0..149 (t_k < 3 s), each ACK_WINDOW = 4 periods ahead but
    # never past 48 before the setpoint event at period 50 nor past the final period 149, so
    # k = 45..48 and 146..149 add none (a truth that arrives with the next one adds none either)
    assert 2 <= res.timing["acks"] <= 45 + 97
    assert res.timing["sim_s"] == pytest.approx(3.0)
    assert res.timing["runner_real_time_factor"] > 0
    for n in NODES:
        assert (tmp_path / "out" / f"{n}.log").is_file()
        params = (tmp_path / "out" / "params" / f"{n}.yaml").read_text()
        assert params.startswith("/lauv/" + n) and "use_sim_time: true" in params
    assert "lockstep_gate: true" in (tmp_path / "out" / "params" / "lauv_simulator.yaml").read_text()
    assert (tmp_path / "out" / "run.mcap").read_text().startswith("fake recording")
    assert (tmp_path / "out" / "metadata.json").is_file()
    assert tagged_processes(tag) == []


def test_dying_node_fails_cleanly(short, tmp_path, ros_domain, monkeypatch):
    tag = uuid.uuid4().hex
    monkeypatch.setenv("LAUV_TEST_TAG", tag)
    monkeypatch.setenv("FAKE_EXIT_AT", "lauv_observer:1.5")
    sc = short.with_changes(duration_s=60.0)
    with pytest.raises(NodeDied) as exc:
        run(_opts(sc, tmp_path, ros_domain))
    msg = str(exc.value)
    assert exc.value.node == "lauv_observer" and exc.value.code == 3
    assert "node lauv_observer exited with code 3" in msg and "fake failure" in msg
    assert "\n" not in msg
    left = tagged_processes(tag)
    assert left == [], f"processes left behind: {left}"


def test_sigint_to_the_runner_stops_everything_with_130(short, tmp_path, ros_domain, monkeypatch):
    """SIGINT mid-run: every node stopped, nothing left behind, `Interrupted` (exit code 130)."""
    import os
    import signal
    import threading

    from lauv_bringup.processes import Interrupted

    tag = uuid.uuid4().hex
    monkeypatch.setenv("LAUV_TEST_TAG", tag)
    sc = short.with_changes(duration_s=600.0)
    # `lauv run` is a process of its own with Python's default SIGINT handler (KeyboardInterrupt);
    # this test runs it inside pytest, whose earlier tests may have left another handler
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(8.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(Interrupted) as exc:
            run(_opts(sc, tmp_path, ros_domain))
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)
    assert exc.value.exit_code == 130
    assert tagged_processes(tag) == []
