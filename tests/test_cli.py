"""`lauv` command line: bad input -> one line on stderr, exit code 2, no process left behind."""
import os
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

from conftest import tagged_processes

pytestmark = pytest.mark.unit

LAUV = str(Path(sys.executable).parent / "lauv")


def lauv(*args, tmp_path=None, timeout=60):
    tag = uuid.uuid4().hex
    env = dict(os.environ, LAUV_TEST_TAG=tag, ROS_DOMAIN_ID="231")
    p = subprocess.run([LAUV, *args], capture_output=True, text=True, env=env, timeout=timeout,
                       cwd=tmp_path)
    return p, tagged_processes(tag)


def _bad(p, left, *words):
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""
    for w in words:
        assert w in lines[0], lines[0]
    assert left == []


def test_unknown_scenario(tmp_path):
    _bad(*lauv("run", "no_such_scenario", "--out", str(tmp_path / "o")), "no_such_scenario",
         "unknown scenario")


def test_unknown_law(tmp_path):
    _bad(*lauv("run", "ci_heading_depth", "--law", "lqr", "--out", str(tmp_path / "o")), "lqr")


def test_malformed_yaml(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text("duration_s: 5\nschedule: [{t_s: 0, heading_deg: 1]\n")
    _bad(*lauv("run", str(f), "--out", str(tmp_path / "o")), "malformed YAML", "broken.yaml")


def test_bad_key_named(tmp_path):
    f = tmp_path / "typo.yaml"
    f.write_text("duration_s: 5\nschedule: [{t_s: 0, headng_deg: 1}]\n")
    _bad(*lauv("run", str(f), "--out", str(tmp_path / "o")), "schedule[0].headng_deg")


def test_unwritable_out_dir(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    _bad(*lauv("run", "ci_heading_depth", "--out", str(blocker / "sub")), "cannot be written",
         str(blocker / "sub"))


def test_bad_speed_factor(tmp_path):
    _bad(*lauv("run", "ci_heading_depth", "--speed-factor", "-2", "--out", str(tmp_path / "o")),
         "speed-factor")


def test_domain_id_out_of_range(tmp_path):
    # Fast DDS cannot map a domain above 232 to ports: refused before any process starts
    _bad(*lauv("run", "ci_heading_depth", "--domain-id", "240", "--out", str(tmp_path / "o")),
         "--domain-id", "0..232")


def test_scenarios_one_line_each():
    p, left = lauv("scenarios")
    assert p.returncode == 0 and left == []
    rows = p.stdout.strip().splitlines()
    names = [r.split()[0] for r in rows]
    assert "default" in names and "heading_nominal" in names and "estimation_dr_all" in names
    assert len(rows) == len(set(names)) >= 23


def test_report_and_replay_delegate_bad_file(tmp_path):
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"not an mcap file")
    for cmd in ("report", "replay"):
        p, left = lauv(cmd, str(bad))
        assert p.returncode == 2, (cmd, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
        assert left == []
