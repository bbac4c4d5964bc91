"""One validation: the controller nodes and `lauv run`'s scenario loader accept the same
setpoints (lauv_control.core.setpoints with the nodes' parameters from config/<node>.yaml)."""
from __future__ import annotations

import math

import pytest

from lauv_bringup.core import scenario as S
from lauv_control.core import setpoints as sp
from lauv_msgs_py.core import topics

LIM = {"heading_max_abs_deg": 720.0, "pitch_max_deg": 15.0, "max_depth_m": 100.0, "max_speed_mps": 2.0}


@pytest.mark.unit
@pytest.mark.parametrize("topic,value,reason", [
    (topics.SETPOINT_HEADING, 1e300, sp.OUT_OF_RANGE), (topics.SETPOINT_HEADING, math.radians(721.0), sp.OUT_OF_RANGE),
    (topics.SETPOINT_HEADING, -math.radians(719.0), None), (topics.SETPOINT_HEADING, math.nan, sp.NOT_FINITE),
    (topics.SETPOINT_PITCH, math.radians(15.5), sp.OUT_OF_RANGE), (topics.SETPOINT_PITCH, -0.2, None),
    (topics.SETPOINT_DEPTH, 10000.0, sp.OUT_OF_RANGE), (topics.SETPOINT_DEPTH, -0.1, sp.OUT_OF_RANGE),
    (topics.SETPOINT_DEPTH, 100.0, None), (topics.SETPOINT_DEPTH, math.inf, sp.NOT_FINITE),
    (topics.SETPOINT_SPEED, 2.5, sp.OUT_OF_RANGE), (topics.SETPOINT_SPEED, 1.2, None),
])
def test_rules(topic, value, reason):
    bad = sp.check(topic, value, LIM)
    assert (bad is None) if reason is None else (bad[0] == reason)
    if bad is not None and reason == sp.OUT_OF_RANGE:
        assert sp.LIMITS[topic][1] in bad[1]         # the text names the limit parameter


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return p


@pytest.mark.unit
@pytest.mark.faults
@pytest.mark.parametrize("entry,key,param", [
    ("depth_m: 10000", "schedule[1].depth_m", "max_depth_m"),
    ("heading_deg: 1.0e+300", "schedule[1].heading_deg", "heading_max_abs_deg"),
    ("pitch_deg: 20", "schedule[1].pitch_deg", "pitch_max_deg"),
    ("speed_mps: 2.5", "schedule[1].speed_mps", "max_speed_mps"),
])
def test_scenario_rejected_at_load_with_the_nodes_limits(tmp_path, entry, key, param):
    p = _write(tmp_path, f"duration_s: 5\nschedule: [{{t_s: 0, heading_deg: 1}}, {{t_s: 1, {entry}}}]\n")
    with pytest.raises(S.ScenarioError) as exc:
        S.load_scenario(str(p))
    assert exc.value.key == key and param in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.unit
def test_scenario_limits_follow_the_config_and_the_overrides(tmp_path):
    assert S.setpoint_limits() == {"lauv_heading_controller": {"heading_max_abs_deg": 720.0},
                                   "lauv_pitch_controller": {"pitch_max_deg": 15.0, "max_depth_m": 100.0},
                                   "lauv_speed_controller": {"max_speed_mps": 2.0}}
    deep = ("duration_s: 5\noverrides: {lauv_pitch_controller: {max_depth_m: 300.0}}\n"
            "schedule: [{t_s: 0, depth_m: 250}]\n")
    assert S.load_scenario(str(_write(tmp_path, deep))).schedule[0].value == 250.0


@pytest.mark.ros
def test_limits_are_the_node_parameter_defaults():
    from lauv_control.nodes import heading, pitch, speed

    tables = {"lauv_heading_controller": heading.PARAMS, "lauv_pitch_controller": pitch.PARAMS,
              "lauv_speed_controller": speed.PARAMS}
    for node, params in S.setpoint_limits().items():
        for name, value in params.items():
            assert tables[node][name][0] == value
