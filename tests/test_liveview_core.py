"""unit tier: the live view's pure core (lauv_bringup.core.liveview), its parameters, the optional
node in the one node list (bringup.graph_nodes, the launch argument ``foxglove``), the CLI
options, the expected graph edges, and the shipped Foxglove layout against the channels."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from lauv_bringup import graph as graphspec
from lauv_bringup.core import bringup
from lauv_bringup.core import liveview as LV
from lauv_msgs_py.core import frames, topics
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"
LAYOUT = REPO / "docs" / "foxglove" / "lauv-layout.json"


def test_config_dump_is_the_default_config():
    from lauv_bringup.core import nodeparams
    from lauv_msgs_py.core import schema

    want = schema.flatten(yaml.safe_load(nodeparams.dump("lauv_foxglove"))["lauv_foxglove"]["ros__parameters"])
    assert want == LV.DEFAULTS
    assert all(type(want[k]) is type(v) for k, v in LV.DEFAULTS.items())
    assert LV.BridgeConfig(**want) == LV.BridgeConfig()
    assert LV.DEFAULT_PORT == LV.DEFAULTS["port"] == bringup.DEFAULT_FOXGLOVE_PORT == 8765
    assert LV.HOST == "127.0.0.1"


@pytest.mark.parametrize("key, value", [("port", 65536), ("port", -1), ("port", True), ("max_rate_hz", -1.0),
                                        ("max_rate_hz", math.nan), ("track_spacing_s", 0.0),
                                        ("track_max_poses", 1), ("track_rate_hz", 0.0), ("truth_frame", "odom"),
                                        ("nav_frame", "base_link"), ("nav_frame", "a b")])
def test_bad_parameter_names_the_key(key, value):
    with pytest.raises(ParameterError, match=key):
        LV.BridgeConfig(**{key: value})


def test_pose_view_in_marine_units():
    eta = np.array([10.0, -4.0, 3.5, math.radians(5.0), math.radians(-12.0), -math.pi / 2])
    nu = np.array([1.25, 0.1, 0.0, 0.0, 0.0, 0.02])
    v = LV.pose_view(eta, nu, 2_500_000_000)
    assert v == pytest.approx({"t_s": 2.5, "east_m": -4.0, "north_m": 10.0, "depth_m": 3.5, "heading_deg": 270.0,
                               "pitch_deg": -12.0, "roll_deg": 5.0, "surge_mps": 1.25})
    assert LV.compass_deg(-1e-18) == 0.0 and LV.compass_deg(2 * math.pi + 0.5) == pytest.approx(math.degrees(0.5))


def test_transform_is_the_enu_pose_in_foxglove_order():
    rng = np.random.default_rng(7)
    for _ in range(20):
        eta = np.concatenate([rng.uniform(-100, 100, 3), rng.uniform(-0.5, 0.5, 2), rng.uniform(-3, 3, 1)])
        t, q = LV.transform(eta, np.zeros(6))
        p, qw, _, _ = frames.eta_nu_to_enu(eta, np.zeros(6))
        assert t == pytest.approx(tuple(p)) and t[2] == pytest.approx(-eta[2])   # z up = -depth
        assert q == pytest.approx((qw[1], qw[2], qw[3], qw[0]))
        # heading north (psi 0) is ENU yaw +90 deg: the body x axis along +y
    t, q = LV.transform(np.zeros(6), np.zeros(6))
    assert q == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))


def test_setpoint_and_actuator_views():
    sp = LV.setpoint_view({topics.SETPOINT_HEADING: -math.pi / 2, topics.SETPOINT_DEPTH: 5.0}, 1_000_000_000)
    assert sp == pytest.approx({"t_s": 1.0, "heading_deg": 270.0, "depth_m": 5.0})
    sp = LV.setpoint_view({topics.SETPOINT_PITCH: math.radians(-10.0), topics.SETPOINT_SPEED: 1.5}, 0)
    assert sp == pytest.approx({"t_s": 0.0, "pitch_deg": -10.0, "speed_mps": 1.5})
    act = LV.actuator_view({topics.ACTUATOR_RUDDER: math.radians(15.0), topics.ACTUATOR_ELEVATOR: -0.1,
                            topics.ACTUATOR_PROPELLER: 1200.0}, 0)
    assert act == pytest.approx({"t_s": 0.0, "rudder_deg": 15.0, "elevator_deg": math.degrees(-0.1),
                                 "propeller_rpm": 1200.0})
    assert LV.actuator_view({}, 3_000_000_000) == {"t_s": 3.0}


def test_throttle():
    th = LV.Throttle(10.0)
    assert [th.allow(t) for t in (0.0, 0.05, 0.0999, 0.1, 0.15, 0.25)] == [True, False, False, True, False, True]
    th = LV.Throttle(0.0)
    assert all(th.allow(0.0) for _ in range(5))


def test_track_spacing_cap_and_restart():
    tr = LV.Track(spacing_s=0.5, max_poses=3)
    added = [tr.add(int(t * 1e9), (t, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)) for t in (0.0, 0.2, 0.5, 0.9, 1.0, 1.6)]
    assert added == [True, False, True, False, True, True]
    assert [p[0][0] for p in tr.poses] == [0.5, 1.0, 1.6]          # the oldest dropped
    assert tr.add(0, (9.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)) and len(tr.poses) == 1   # time went back


def test_channel_topics_are_unique_and_cover_the_graph():
    ch = LV.channel_topics("/lauv")
    assert len(ch) == len(set(ch))
    assert "/lauv/truth/odometry" in ch and "/lauv/nav/odometry" in ch and "/diagnostics" in ch
    assert "/clock" not in ch and "/lauv/tf/truth" in ch and "/lauv/view/setpoint" in ch
    assert "/diagnostics" not in LV.channel_topics("/lauv", "")
    assert all(t.startswith("/auv2/") for t in LV.channel_topics("auv2", ""))


# ----------------------------------------------------------------------------- the node list
def test_foxglove_is_off_by_default_and_an_extra_node_when_asked():
    default = [s.name for s in bringup.graph_nodes(bringup.options_from_strings({}), CONFIG)]
    assert bringup.FOXGLOVE not in default and default == [n for n in bringup.NODES if n != "lauv_recorder"]
    o = bringup.options_from_strings({"foxglove": "true", "foxglove_port": "9100", "record": "true"})
    specs = bringup.graph_nodes(o, CONFIG)
    assert [s.name for s in specs] == list(bringup.NODES) + [bringup.FOXGLOVE]
    fox = specs[-1]
    assert (fox.package, fox.executable, fox.prefix) == ("lauv_bringup", "lauv_foxglove", ())
    assert fox.parameters == {**LV.DEFAULTS, "port": 9100}          # no use_sim_time: no /clock reader
    for bad in ("70000", "x", "-1"):
        with pytest.raises(bringup.BringupError, match="foxglove_port"):
            bringup.options_from_strings({"foxglove": "true", "foxglove_port": bad})
    with pytest.raises(bringup.BringupError, match="foxglove"):
        bringup.options_from_strings({"foxglove": "maybe"})


def test_the_live_view_is_counted_in_the_expected_edges():
    plain = graphspec.expected_edges(lockstep=True)
    fox = graphspec.expected_edges(lockstep=True, foxglove=True)
    extra = [e for e in fox if e not in plain]
    assert {e.subscriber for e in extra} == {bringup.FOXGLOVE}
    assert {(e.topic, e.publisher) for e in extra} == {(e.topic, e.publisher) for e in plain
                                                       if e.topic != "lockstep/ack"}
    readers, _ = graphspec._need(fox, "/lauv")
    assert readers[(graphspec.SIM, "/lauv/truth/odometry")] == 4


def test_cli_options(tmp_path):
    from lauv_bringup import up
    from lauv_bringup.cli import _run_options, build_parser

    p = build_parser()
    a = p.parse_args(["run", "ci_short", "--foxglove", "--foxglove-port", "0", "--out", str(tmp_path)])
    assert a.foxglove and a.foxglove_port == 0
    a = p.parse_args(["run", "--out", str(tmp_path)])
    assert not a.foxglove and a.foxglove_port == 8765
    assert _run_options(a).foxglove_port is None
    a = p.parse_args(["run", "--foxglove", "--out", str(tmp_path)])
    assert _run_options(a).foxglove_port == 8765
    a = p.parse_args(["up", "--foxglove", "--foxglove-port", "9200"])
    o = up.options(a)
    assert o.foxglove and o.foxglove_port == 9200
    with pytest.raises(SystemExit):
        p.parse_args(["up", "--foxglove-port", "65536"])


# ----------------------------------------------------------------------------- the layout
def _strings(obj):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield k
            yield from _strings(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _strings(v)
    elif isinstance(obj, str):
        yield obj


def test_shipped_layout_names_only_served_topics_and_fields():
    layout = json.loads(LAYOUT.read_text())
    served = set(LV.channel_topics("/lauv"))
    d = LV.derived_topics("/lauv")
    fields = {d[k]: set(s["properties"]) for k, s in LV.JSON_SCHEMAS.items()}
    refs = [s for s in _strings(layout) if s.startswith("/")]
    assert refs
    for ref in refs:
        topic, _, field = ref.partition(".")
        assert topic in served, ref
        if field:
            assert field in fields[topic], ref
    used = {r.partition(".")[0] for r in refs}
    assert {d["track_truth"], d["track_nav"], "/diagnostics", d["view_setpoint"], d["view_truth"],
            d["view_nav"], d["view_actuators"]} <= used
    panels = [o["panelType"] for o in _panels(layout["content"])]
    assert panels.count("ThreeDee") == 1 and panels.count("Plot") == 5
    assert {"DiagnosticsSummary", "DiagnosticsDetail"} <= set(panels)


def _panels(node):
    if node.get("type") == "panel":
        yield node
    for item in node.get("items", []):
        yield from _panels(item["content"])


def test_shipped_layout_is_the_generated_one():
    pytest.importorskip("foxglove.layouts")
    from lauv_bringup.liveview_layout import layout_json

    assert LAYOUT.read_text() == layout_json(), \
        "regenerate: python -m lauv_bringup.liveview_layout > docs/foxglove/lauv-layout.json"
