"""Parameter schema (lauv_msgs_py.core.schema, lauv_bringup.core.nodeparams): every node's table
equals the snapshot of the tables before the schema (names, types, defaults, ranges, read-only);
``lauv config dump`` prints a loadable params file equal to the declared defaults; the config
files hold overrides of declared parameters only; field metadata -> table -> validated dataclass."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from lauv_bringup.core import bringup
from lauv_bringup.core import nodeparams as NP
from lauv_msgs_py.core import schema
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"
#: the tables of every node as declared before the schema (type, default, range, read_only)
SNAPSHOT = json.loads((REPO / "tests" / "data" / "param_tables.json").read_text())


def _row(entry):
    default, _, rng, ro = entry
    typ = type(default).__name__
    if isinstance(default, list):
        typ = f"list[{type(default[0]).__name__}]"
    return [typ, default, None if rng is None else list(rng), bool(ro)]


def test_every_node_has_a_table_and_the_snapshot_names_them_all():
    assert set(SNAPSHOT) == set(NP.NODES)


@pytest.mark.parametrize("node", sorted(SNAPSHOT))
def test_table_equals_the_snapshot(node):
    got = {k: _row(v) for k, v in NP.table(node).items()}
    want = SNAPSHOT[node]
    assert sorted(got) == sorted(want)
    for k in want:
        assert got[k][0] == want[k][0], k
        assert got[k][2:] == want[k][2:], k
        if want[k][0] == "float":
            assert got[k][1] == pytest.approx(want[k][1], rel=1e-12, abs=1e-15), k
        else:
            assert got[k][1] == want[k][1], k


@pytest.mark.parametrize("node", NP.NODES)
def test_config_file_holds_valid_overrides_of_declared_parameters_only(node):
    path = CONFIG / f"{node}.yaml"
    data = yaml.safe_load(path.read_text())
    assert list(data) == [node] and list(data[node]) == ["ros__parameters"]
    table = NP.table(node)
    for k, v in schema.flatten(data[node]["ros__parameters"] or {}).items():
        assert k in table, f"{path.name}: {k} is not a parameter of {node}"
        schema.check_value(k, table[k], v)


@pytest.mark.parametrize("node", NP.NODES)
def test_dump_is_a_params_file_of_the_declared_defaults(node):
    text = NP.dump(node)
    data = yaml.safe_load(text)
    assert list(data) == [node]
    flat = schema.flatten(data[node]["ros__parameters"])
    table = NP.table(node)
    assert list(flat) == list(table)
    for k, (default, desc, rng, ro) in table.items():
        assert type(flat[k]) is type(default) and flat[k] == default, k
    line = next(ln for ln in text.splitlines() if ln.strip().startswith(f"{k.split('.')[-1]}:"))
    assert desc.split()[0] in line


def test_dump_lays_the_config_overrides_on_the_defaults(tmp_path):
    node = "lauv_heading_controller"
    (tmp_path / f"{node}.yaml").write_text(f"{node}:\n  ros__parameters:\n    smc:\n      lam: 2.5\n"
                                           "    fin_max_deg: 20.0\n")
    over = bringup.read_params_file(tmp_path / f"{node}.yaml", node)
    flat = schema.flatten(yaml.safe_load(NP.dump(node, over))[node]["ros__parameters"])
    assert flat["smc.lam"] == 2.5 and flat["fin_max_deg"] == 20.0
    assert flat["smc.k"] == NP.table(node)["smc.k"][0]
    cfg = bringup.node_config(tmp_path, node)
    assert cfg["smc"]["lam"] == 2.5 and cfg["smc"]["k"] == flat["smc.k"] and cfg["law"] == "smc"
    assert schema.flatten(cfg) == flat


def test_cli_config_dump_prints_one_node_or_all(tmp_path):
    env_cmd = [sys.executable, "-m", "lauv_bringup.cli", "config", "dump"]
    over = subprocess.run([*env_cmd, "lauv_sensors", "--config", str(tmp_path)], capture_output=True, text=True,
                          timeout=120)
    assert over.returncode == 0, over.stderr
    one = subprocess.run([*env_cmd, "lauv_sensors"], capture_output=True, text=True, timeout=120)
    assert one.returncode == 0, one.stderr
    assert yaml.safe_load(one.stdout)["lauv_sensors"]["ros__parameters"]["seed"] == 0
    every = subprocess.run(env_cmd, capture_output=True, text=True, timeout=120)
    assert every.returncode == 0, every.stderr
    assert set(yaml.safe_load(every.stdout)) == set(NP.NODES)
    bad = subprocess.run([*env_cmd, "lauv_sensor"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "lauv_sensors" in bad.stderr


# --- dataclass fields with their parameter entries ------------------------------------------------

@dataclass(frozen=True)
class _Gains:
    lam: float = schema.param(1.0, "sliding-surface slope, 1/s", (0.0, 10.0))
    rate_max: float = schema.param(20.0, "rate limit, deg/s", (1.0, 90.0), name="rate_max_deg_s", deg=True)
    n: int = schema.param(3, "count", (1, 5), read_only=True)
    poles: list = schema.param([-1.0, -2.0], "poles, 1/s")

    def __post_init__(self):
        if self.rate_max > math.radians(60.0):
            raise ParameterError("rate_max", self.rate_max, "must be <= 60 deg/s")


def test_table_of_a_dataclass_is_in_the_parameter_units():
    t = schema.table_of(_Gains, "smc.")
    assert t == {"smc.lam": (1.0, "sliding-surface slope, 1/s", (0.0, 10.0), False),
                 "smc.rate_max_deg_s": (20.0, "rate limit, deg/s", (1.0, 90.0), False),
                 "smc.n": (3, "count", (1, 5), True),
                 "smc.poles": ([-1.0, -2.0], "poles, 1/s", None, False)}
    assert _Gains().rate_max == pytest.approx(math.radians(20.0), rel=1e-15)


def test_build_converts_degrees_and_keeps_missing_defaults():
    g = schema.build(_Gains, {"smc.rate_max_deg_s": 45.0, "other": 1}, "smc.")
    assert g.rate_max == pytest.approx(math.pi / 4, rel=1e-15) and g.lam == 1.0 and g.n == 3


@pytest.mark.parametrize("values, key, why", [
    ({"smc.lam": 11.0}, "smc.lam", "must be in [0.0, 10.0]"),
    ({"smc.lam": "fast"}, "smc.lam", "must be of type float"),
    ({"smc.n": 2.0}, "smc.n", "must be of type int"),
    ({"smc.n": True}, "smc.n", "must be of type int"),
    ({"smc.rate_max_deg_s": 80.0}, "smc.rate_max_deg_s", "must be <= 60 deg/s"),   # the dataclass's check
])
def test_build_names_the_parameter_of_a_bad_value(values, key, why):
    with pytest.raises(ParameterError) as e:
        schema.build(_Gains, values, "smc.")
    assert e.value.key == key and why in str(e.value)


def test_merge_and_nest_round_trip():
    base = schema.nest({"a": 1, "g.x": 2.0, "g.y": [1, 2]})
    assert base == {"a": 1, "g": {"x": 2.0, "y": [1, 2]}}
    assert schema.merge(base, {"g": {"x": 3.0}, "g.y": [3]}) == {"a": 1, "g": {"x": 3.0, "y": [3]}}
    assert base["g"]["x"] == 2.0                       # not modified


def test_sensors_and_observer_share_one_declaration_of_the_pressure_model():
    from lauv_msgs_py.core.pressure import PressureParams

    shared = schema.table_of(PressureParams)
    assert set(shared) == {"water_density", "atmospheric_pressure_pa"}
    for k, entry in shared.items():
        assert NP.table("lauv_sensors")[k] == NP.table("lauv_observer")[k] == entry
    p = schema.build(PressureParams, {"water_density": 1025.0, "atmospheric_pressure_pa": 101000.0})
    assert (p.rho, p.p_atm, p.g) == (1025.0, 101000.0, PressureParams().g)
    with pytest.raises(ParameterError, match="water_density"):
        schema.build(PressureParams, {"water_density": 3000.0})


def test_control_gains_in_degrees_convert_exactly_and_name_the_parameter():
    from lauv_control.core import config as C

    d = C.axis_param_defaults("heading")
    assert d["reference.rate_max_deg_s"] == 13.0 and d["pid.i_max_deg"] == 10.0
    g = C.axis_gains_from("heading", d, math.radians(25.0))
    assert g.reference.rate_max == math.radians(13.0)
    assert C.depth_param_defaults()["depth.theta_max_deg"] == 15.0      # radians(15) back to 15.0
    with pytest.raises(ParameterError, match=r"smc\.k"):
        C.axis_gains_from("heading", {"smc.k": -1.0}, 0.4)


def test_sensor_noise_is_one_declaration_for_the_sensors_and_the_observer():
    """The noise figures (lauv_msgs_py.core.sensornoise): the same names, defaults, descriptions
    and ranges in both nodes (read-only in the sensors only), and the same values in both cores;
    a 0 is an exact sensor in the sensors node and refused (naming the key) by the observer."""
    from lauv_dynamics.core.sensors import SensorParams, sensor_params_from
    from lauv_msgs_py.core.sensornoise import SensorNoise
    from lauv_observer.core.params import ObserverParams

    shared = schema.table_of(SensorNoise)
    assert sorted(shared) == ["attitude_sigma_deg", "depth_sigma_m", "dvl_sigma_mps", "gps_sigma_m",
                              "gyro_sigma_deg_s", "yaw_sigma_deg"]
    sens, obs = NP.table("lauv_sensors"), NP.table("lauv_observer")
    for k, (default, desc, rng, _) in shared.items():
        assert sens[k][:3] == obs[k][:3] == (default, desc, rng), k
        assert (sens[k][3], obs[k][3]) == (True, False), k
    assert "depth_floor_sigma_m" in obs and "depth_floor_sigma_m" not in sens
    s, o = SensorParams(), ObserverParams()
    assert (s.yaw_sigma_rad, s.attitude_sigma_rad, s.gyro_sigma_rad_s, s.depth_sigma_m) == \
        (o.heading_noise_rad, o.pitch_noise_rad, o.gyro_noise_rad_s, o.depth_noise_m) == \
        (math.radians(0.5), math.radians(0.1), math.radians(0.05), 0.02)
    assert (s.gps_sigma_m, s.dvl_sigma_mps) == (o.navigation.gps_sigma_m, o.navigation.dvl_sigma_mps) == (1.5, 0.01)
    assert o.depth_floor_sigma_m == 0.005
    assert sensor_params_from({"yaw_sigma_deg": 2.0}).yaw_sigma_rad == math.radians(2.0)
    assert ObserverParams.from_mapping({"yaw_sigma_deg": 2.0}).heading_noise_rad == math.radians(2.0)
    assert sensor_params_from({"depth_sigma_m": 0.0}).depth_sigma_m == 0.0
    for key in ("depth_sigma_m", "gps_sigma_m"):
        with pytest.raises(ParameterError) as ei:
            ObserverParams.from_mapping({key: 0.0})
        assert ei.value.key == key
