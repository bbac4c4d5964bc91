"""The nodes' ``diagnostics.*`` parameters: every node's ``lauv config dump`` block holds the
code defaults; a bad value stops the node with one line naming the key, exit 2."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lauv_msgs_py.core import diagnostics as D
from lauv_msgs_py.core import lockstep

CONFIG = Path(__file__).resolve().parents[1] / "config"


@pytest.mark.unit
@pytest.mark.parametrize("node", lockstep.NODES)
def test_dump_block_equals_code_defaults(node):
    from lauv_bringup.core import nodeparams

    params = yaml.safe_load(nodeparams.dump(node))[node]["ros__parameters"]
    block = {f"diagnostics.{k}": v for k, v in params["diagnostics"].items()}
    want = D.param_defaults(node)
    assert block == want
    assert all(type(block[k]) is type(v) for k, v in want.items())
    assert set(D.NODE_FIELDS) == set(lockstep.NODES)


@pytest.mark.ros
@pytest.mark.faults
@pytest.mark.parametrize("exe, arg", [
    ("lauv_sensors", "diagnostics.period_s:=0.0"),
    ("lauv_speed_controller", "diagnostics.saturation_warn_fraction:=1.5"),
    ("lauv_simulator", "diagnostics.rate_warn_fraction:=fast"),
])
def test_bad_value_one_line_exit_2(processes, exe, arg):
    p = processes.start(exe, "--ros-args", "-p", arg)
    assert p.wait(60) == 2
    lines = [ln for ln in processes.log(0).splitlines() if ln.strip()]
    key = arg.split(":=")[0]
    assert len(lines) == 1 and key in lines[0] and "bad parameter" in lines[0], lines
