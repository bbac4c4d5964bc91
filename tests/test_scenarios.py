"""Scenario schema (lauv_bringup.core.scenario): every shipped scenario loads; errors name the key."""
import math
import textwrap

import pytest

from lauv_bringup.core import scenario as S
from lauv_control.core.laws import law_names
from lauv_msgs_py.core import topics

pytestmark = pytest.mark.unit

CONDITIONS = ("nominal", "uncertainty", "current", "all")
FAMILIES = ("heading", "pitch", "depth", "estimation_gps", "estimation_dr")


def test_every_shipped_scenario_loads():
    scs = {s.name: s for s in S.list_scenarios()}
    for fam in FAMILIES:
        for cond in CONDITIONS:
            assert f"{fam}_{cond}" in scs
    for name in ("default", "ci_heading_depth", "ci_dead_reckoning"):
        assert name in scs
    for s in scs.values():
        assert s.description and "\n" not in s.description
        assert s.schedule and s.duration_s > 0
        assert s.law in law_names() and s.nav in S.NAV_MODES


def test_conditions_of_design():
    sc = {s.name: s for s in S.list_scenarios()}
    nom, unc, cur, al = (sc[f"heading_{c}"].conditions for c in CONDITIONS)
    assert (nom.uncertainty, nom.current_speed_mps, nom.sensor_noise, nom.disturbance_n_m) == (0, 0, False, 0)
    assert unc.uncertainty == pytest.approx(0.2) and unc.current_speed_mps == 0
    assert cur.current_speed_mps == pytest.approx(0.5) and cur.uncertainty == 0
    # the current crosses the initial (northward) track
    assert abs(math.sin(math.radians(cur.current_direction_deg))) == pytest.approx(1.0)
    assert al.uncertainty == pytest.approx(0.2) and al.current_speed_mps == pytest.approx(0.5)
    assert al.sensor_noise and al.disturbance_n_m > 0
    assert sc["estimation_dr_nominal"].nav == "dead_reckoning"
    assert sc["estimation_gps_nominal"].nav == "gps"
    assert sc["estimation_gps_nominal"].initial.depth_m == 0.0
    assert sc["estimation_dr_nominal"].initial.depth_m > 1.0


def test_design_schedules():
    sc = {s.name: s for s in S.list_scenarios()}
    hdg = [e.value for e in sc["heading_nominal"].schedule if e.topic == topics.SETPOINT_HEADING]
    np_deg = [round(math.degrees(v), 9) for v in hdg]
    assert np_deg == [0.0, 90.0, -45.0, 180.0]
    pit = [round(math.degrees(e.value), 9) for e in sc["pitch_nominal"].schedule
           if e.topic == topics.SETPOINT_PITCH]
    assert pit == [0.0, 10.0, -10.0, 0.0]
    dep = [e.value for e in sc["depth_nominal"].schedule if e.topic == topics.SETPOINT_DEPTH]
    assert dep == [0.0, 5.0, 15.0, 2.0]
    spd = [e.value for e in sc["heading_nominal"].schedule if e.topic == topics.SETPOINT_SPEED]
    assert spd == [1.2]
    assert sc["default"].axes == ("heading", "depth", "speed")


def _write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


GOOD = """
    description: test
    duration_s: 10.0
    schedule:
      - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0}
      - {t_s: 2.0, heading_deg: 90.0}
"""


def test_user_file_and_schedule(tmp_path):
    sc = S.load_scenario(str(_write(tmp_path, GOOD)))
    assert sc.name == "s" and sc.duration_s == 10.0
    assert [e.t_s for e in sc.initial_setpoints()] == [0.0, 0.0]
    due = sc.due(1.98, 2.0)
    assert len(due) == 1 and due[0].topic == topics.SETPOINT_HEADING
    assert due[0].value == pytest.approx(math.pi / 2)
    assert sc.due(2.0, 5.0) == []


@pytest.mark.parametrize("text,key", [
    ("duration_s: 5\nschedul: []\n", "schedul"),
    ("schedule: [{t_s: 0, heading_deg: 1}]\n", "duration_s"),
    ("duration_s: 5\nschedule: [{t_s: 0, headng_deg: 1}]\n", "schedule[0].headng_deg"),
    ("duration_s: 5\nschedule: [{t_s: 0, heading_deg: 1}, {t_s: 1, depth_m: -2}]\n", "schedule[1].depth_m"),
    ("duration_s: 5\nschedule: [{t_s: 3, heading_deg: 1}, {t_s: 1, heading_deg: 2}]\n", "schedule[1].t_s"),
    ("duration_s: 5\nschedule: [{t_s: 9, heading_deg: 1}]\n", "schedule[0].t_s"),
    ("duration_s: 5\nschedule: [{heading_deg: 1}]\n", "schedule[0].t_s"),
    ("duration_s: 5\nschedule: [{t_s: 0, heading_deg: abc}]\n", "schedule[0].heading_deg"),
    ("duration_s: -1\nschedule: [{t_s: 0, heading_deg: 1}]\n", "duration_s"),
    ("duration_s: 5\nlaw: lqr\nschedule: [{t_s: 0, heading_deg: 1}]\n", "law"),
    ("duration_s: 5\nnav: ins\nschedule: [{t_s: 0, heading_deg: 1}]\n", "nav"),
    ("duration_s: 5\nseed: 1.5\nschedule: [{t_s: 0, heading_deg: 1}]\n", "seed"),
    ("duration_s: 5\nconditions: {uncertainty: 2.0}\nschedule: [{t_s: 0, heading_deg: 1}]\n",
     "conditions.uncertainty"),
    ("duration_s: 5\nconditions: {curent_speed_mps: 0.5}\nschedule: [{t_s: 0, heading_deg: 1}]\n",
     "conditions.curent_speed_mps"),
    ("duration_s: 5\nconditions: {sensor_noise: maybe}\nschedule: [{t_s: 0, heading_deg: 1}]\n",
     "conditions.sensor_noise"),
    ("duration_s: 5\ninitial: {depth: 3}\nschedule: [{t_s: 0, heading_deg: 1}]\n", "initial.depth"),
    ("duration_s: 5\noverrides: {lauv_foo: {a: 1}}\nschedule: [{t_s: 0, heading_deg: 1}]\n",
     "overrides.lauv_foo"),
    ("duration_s: 5\nextends: no_such_one\nschedule: [{t_s: 0, heading_deg: 1}]\n", "extends"),
    ("duration_s: 5\nschedule: [{t_s: 0, heading_deg: 1]\n", "<yaml>"),
    ("- 1\n- 2\n", "<top>"),
])
def test_schema_errors_name_the_key(tmp_path, text, key):
    p = _write(tmp_path, text)
    with pytest.raises(S.ScenarioError) as exc:
        S.load_scenario(str(p))
    assert exc.value.key == key
    msg = str(exc.value)
    assert f"'{key}'" in msg and str(p) in msg and "\n" not in msg
    assert isinstance(exc.value, ValueError)


def test_unknown_scenario_lists_known():
    with pytest.raises(S.ScenarioError, match="unknown scenario.*heading_nominal"):
        S.load_scenario("no_such_scenario")


def test_extends_merges(tmp_path):
    _write(tmp_path, GOOD, "base.yaml")
    p = _write(tmp_path, "extends: base\ndescription: child\nconditions: {uncertainty: 0.2}\n",
               "child.yaml")
    sc = S.load_scenario(str(p))
    assert sc.description == "child" and sc.conditions.uncertainty == 0.2 and len(sc.schedule) == 3


def test_with_changes_validates():
    sc = S.load_scenario("ci_heading_depth")
    assert sc.with_changes(law="pid", nav="dead_reckoning", seed=4).law == "pid"
    with pytest.raises(S.ScenarioError, match="'law'"):
        sc.with_changes(law="lqr")
    with pytest.raises(S.ScenarioError, match="'nav'"):
        sc.with_changes(nav="ins")


def test_condition_parameters_follow_the_scenario():
    sc = S.load_scenario("heading_all").with_changes(law="dsc", seed=7)
    p = S.condition_parameters(sc)
    assert p["lauv_heading_controller"]["law"] == "dsc"
    assert p["lauv_pitch_controller"]["law"] == "dsc"
    sim = p["lauv_simulator"]
    assert sim["seed"] == 7 and sim["control_rate_hz"] == 50.0
    assert set(p) <= set(S.NODES)
    s_noise = p["lauv_sensors"]
    assert s_noise["nav_mode"] == "gps" and p["lauv_observer"]["nav_mode"] == "gps"


def test_override_names_checked_against_config():
    with pytest.raises(S.ScenarioError, match="overrides.lauv_observer.no_such"):
        S.check_overrides_against({"lauv_observer": {"no_such": 1}},
                                  {"lauv_observer": {"use_gyro": False}}, "x.yaml")
    S.check_overrides_against({"lauv_observer": {"use_gyro": True}},
                              {"lauv_observer": {"use_gyro": False}}, "x.yaml")
