"""Scenarios of ``lauv run``: YAML schema, validation, setpoint schedule (pure, no rclpy).

A scenario file (``config/scenarios/<name>.yaml`` or any user path) is a mapping::

    description: one line shown by `lauv scenarios`
    extends: heading_nominal      # optional: start from another scenario of the same directory
    duration_s: 95.0              # simulated seconds
    nav: gps                      # gps | dead_reckoning (the default of `lauv run --nav`)
    law: smc                      # smc | mss | dsc | pid (the default of `lauv run --law`)
    seed: 1                       # seeds plant uncertainty, sensor noise, disturbance
    control_rate_hz: 50.0         # lockstep period = 1 / control_rate_hz
    initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 0.0}
    conditions:
      uncertainty: 0.0            # relative plant-coefficient perturbation (0.2 = +/-20 %)
      current_speed_mps: 0.0      # constant, irrotational ocean current speed
      current_direction_deg: 90.0 # compass direction the current flows TOWARDS
      sensor_noise: false         # sensor noise on/off
      disturbance_n_m: 0.0        # amplitude of the yaw/pitch disturbance moment (N m)
      disturbance_period_s: 60.0  # its period (sinusoidal)
      disturbance_kind: sinusoidal  # sinusoidal | constant | step (step: 0 before disturbance_start_s)
      disturbance_start_s: 0.0    # step: simulated switch-on time, s
      disturbance_axes: both      # both | yaw | pitch: which moments (FRD N, M) get the amplitude
      ahrs_yaw_bias_deg: 0.0      # constant AHRS heading bias, deg (realistic-sensor condition)
      gyro_bias_deg_s: 0.0        # constant gyro bias on each axis, deg/s (added to the random one)
      dvl_scale_factor: 0.0       # DVL velocity scale-factor error (0.005 = +0.5 %)
    schedule:                     # setpoints, published when simulated time reaches t_s
      - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
      - {t_s: 5.0, heading_deg: 90.0}
      - {t_s: 35.0, heading_sine: {offset: 90.0, amplitude: 30.0, period_s: 30.0, end_s: 95.0}}
    overrides:                    # raw parameters per node, applied last
      lauv_observer: {use_gyro: true}

A ``<axis>_sine`` entry (``heading_sine``, ``pitch_sine``, ``depth_sine``; values in the axis'
unit, deg or m) is a sine reference r(t) = offset + amplitude sin(2 pi (t - t_s) / period_s),
published as setpoints every 1/rate_hz (default: the control rate) from t_s while t < end_s
(default duration_s); no other setpoint of that axis may fall inside [t_s, end_s).

Every error is a :class:`ScenarioError` (a ParameterError, so a ValueError) whose ``key`` is
the dotted path of the offending key, e.g. ``schedule[2].heading_deg``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from lauv_control.core.laws import law_names
from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics
from lauv_msgs_py.core.errors import ParameterError

from .bringup import NAV_MODES, NODES  # noqa: F401 - one home: the graph's node list

#: schedule key -> (setpoint topic, factor to SI)
SETPOINT_KEYS = {
    "heading_deg": (topics.SETPOINT_HEADING, math.pi / 180.0),
    "pitch_deg": (topics.SETPOINT_PITCH, math.pi / 180.0),
    "depth_m": (topics.SETPOINT_DEPTH, 1.0),
    "speed_mps": (topics.SETPOINT_SPEED, 1.0),
}
_TOP_KEYS = ("description", "extends", "duration_s", "nav", "law", "seed", "control_rate_hz",
             "initial", "conditions", "schedule", "overrides")
_INITIAL_KEYS = ("depth_m", "heading_deg", "surge_mps", "north_m", "east_m")
_CONDITION_KEYS = ("uncertainty", "current_speed_mps", "current_direction_deg", "sensor_noise",
                   "disturbance_n_m", "disturbance_period_s", "disturbance_kind",
                   "disturbance_start_s", "disturbance_axes", "ahrs_yaw_bias_deg",
                   "gyro_bias_deg_s", "dvl_scale_factor")
DISTURBANCE_KINDS = ("sinusoidal", "constant", "step")
DISTURBANCE_AXES = ("both", "yaw", "pitch")
#: sine schedule key -> the setpoint key whose unit and checks it uses
SINE_KEYS = {"heading_sine": "heading_deg", "pitch_sine": "pitch_deg", "depth_sine": "depth_m"}
_SINE_FIELDS = ("offset", "amplitude", "period_s", "end_s", "rate_hz")


class ScenarioError(ParameterError):
    """A scenario file is unreadable, malformed or has a bad key; ``key`` is its dotted path."""

    def __init__(self, source: str, key: str, value, reason: str):
        self.source = source
        ParameterError.__init__(self, key, value, reason)
        self.args = (f"scenario {source}: key '{key}' = {value!r}: {reason}",)

    def __str__(self) -> str:
        return self.args[0]


@dataclass(frozen=True)
class InitialState:
    """Initial vehicle state given to the simulator (NED earth frame)."""

    depth_m: float = 0.0      # m, positive down
    heading_deg: float = 0.0  # deg, compass
    surge_mps: float = 0.0    # m/s, body x
    north_m: float = 0.0      # m
    east_m: float = 0.0       # m


@dataclass(frozen=True)
class Conditions:
    """The docs/design.md test conditions: uncertainty, current, sensor noise, disturbance."""

    uncertainty: float = 0.0            # 1, relative perturbation amplitude of plant coefficients
    current_speed_mps: float = 0.0      # m/s
    current_direction_deg: float = 90.0  # deg, compass direction the current flows towards
    sensor_noise: bool = False          # sensor noise on/off
    disturbance_n_m: float = 0.0        # N m, amplitude of the slowly varying moment
    disturbance_period_s: float = 60.0  # s
    disturbance_kind: str = "sinusoidal"  # sinusoidal | constant | step
    disturbance_start_s: float = 0.0    # s, step switch-on (simulated time)
    disturbance_axes: str = "both"      # both | yaw | pitch
    ahrs_yaw_bias_deg: float = 0.0      # deg, constant AHRS heading bias
    gyro_bias_deg_s: float = 0.0        # deg/s, constant gyro bias on each axis
    dvl_scale_factor: float = 0.0       # 1, DVL velocity scale-factor error

    def __post_init__(self):
        if not 0.0 <= self.uncertainty <= 0.9:
            raise ParameterError("conditions.uncertainty", self.uncertainty, "must be in [0, 0.9]")
        if not 0.0 <= self.current_speed_mps <= 3.0:
            raise ParameterError("conditions.current_speed_mps", self.current_speed_mps,
                                 "must be in [0, 3] m/s")
        if self.disturbance_n_m < 0.0:
            raise ParameterError("conditions.disturbance_n_m", self.disturbance_n_m, "must be >= 0")
        if self.disturbance_period_s <= 0.0:
            raise ParameterError("conditions.disturbance_period_s", self.disturbance_period_s,
                                 "must be > 0")
        if self.disturbance_kind not in DISTURBANCE_KINDS:
            raise ParameterError("conditions.disturbance_kind", self.disturbance_kind,
                                 f"expected one of {', '.join(DISTURBANCE_KINDS)}")
        if self.disturbance_axes not in DISTURBANCE_AXES:
            raise ParameterError("conditions.disturbance_axes", self.disturbance_axes,
                                 f"expected one of {', '.join(DISTURBANCE_AXES)}")
        if self.disturbance_start_s < 0.0:
            raise ParameterError("conditions.disturbance_start_s", self.disturbance_start_s, "must be >= 0")
        if abs(self.ahrs_yaw_bias_deg) > 10.0:
            raise ParameterError("conditions.ahrs_yaw_bias_deg", self.ahrs_yaw_bias_deg,
                                 "must be within +/-10 deg")
        if abs(self.gyro_bias_deg_s) > 1.0:
            raise ParameterError("conditions.gyro_bias_deg_s", self.gyro_bias_deg_s,
                                 "must be within +/-1 deg/s")
        if abs(self.dvl_scale_factor) > 0.1:
            raise ParameterError("conditions.dvl_scale_factor", self.dvl_scale_factor,
                                 "must be within +/-0.1")


@dataclass(frozen=True)
class SetpointEvent:
    """One setpoint: publish ``value`` (SI: rad, m, m/s) on ``topic`` at simulated ``t_s``."""

    t_s: float   # s, simulated time
    topic: str   # relative setpoint topic
    value: float  # SI value


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see module docstring for the YAML form)."""

    name: str
    description: str
    duration_s: float                 # s, simulated
    nav: str = "gps"
    law: str = "smc"
    seed: int = 1
    control_rate_hz: float = 50.0     # Hz
    initial: InitialState = field(default_factory=InitialState)
    conditions: Conditions = field(default_factory=Conditions)
    schedule: tuple[SetpointEvent, ...] = ()
    overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    source: str = ""

    @property
    def period_s(self) -> float:
        """Control (lockstep) period, s."""
        return 1.0 / self.control_rate_hz

    @property
    def axes(self) -> tuple[str, ...]:
        """Axes the schedule exercises: subset of heading, pitch, depth, speed."""
        used = {e.topic for e in self.schedule}
        names = (("heading", topics.SETPOINT_HEADING), ("pitch", topics.SETPOINT_PITCH),
                 ("depth", topics.SETPOINT_DEPTH), ("speed", topics.SETPOINT_SPEED))
        return tuple(n for n, t in names if t in used)

    def due(self, t_prev: float, t_now: float) -> list[SetpointEvent]:
        """Events with t_prev < t_s <= t_now (t_prev = -inf for the first call), in order."""
        eps = 1e-9
        return [e for e in self.schedule if t_prev + eps < e.t_s <= t_now + eps]

    def initial_setpoints(self) -> list[SetpointEvent]:
        """Events due at or before t = 0."""
        return [e for e in self.schedule if e.t_s <= 1e-9]

    def with_changes(self, *, law: str | None = None, nav: str | None = None,
                     seed: int | None = None, duration_s: float | None = None) -> "Scenario":
        """A copy with the command-line choices applied (validated)."""
        import dataclasses

        src = self.source or self.name
        if law is not None and law not in law_names():
            raise ScenarioError(src, "law", law, f"unknown law (expected one of {', '.join(law_names())})")
        if nav is not None and nav not in NAV_MODES:
            raise ScenarioError(src, "nav", nav,
                                f"unknown nav mode (expected one of {', '.join(NAV_MODES)})")
        if seed is not None and (not isinstance(seed, int) or seed < 0):
            raise ScenarioError(src, "seed", seed, "must be an integer >= 0")
        if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
            raise ScenarioError(src, "duration_s", duration_s, "must be > 0")
        return dataclasses.replace(
            self,
            law=self.law if law is None else law,
            nav=self.nav if nav is None else nav,
            seed=self.seed if seed is None else seed,
            duration_s=self.duration_s if duration_s is None else duration_s)


# ----------------------------------------------------------------------------- loading


def event_step(t_s: float, period_s: float) -> int:
    """Lockstep period index at which a setpoint event of time ``t_s`` applies: ceil(t_s / period)."""
    return max(0, math.ceil(t_s / period_s - 1e-6))


def scenario_dir(config: Path | None = None) -> Path:
    """``config/scenarios`` of the installed or source tree."""
    if config is None:
        from lauv_msgs_py.core.paths import config_dir

        config = config_dir()
    return Path(config) / "scenarios"


def list_scenarios(directory: Path | None = None) -> list[Scenario]:
    """Every shipped scenario, sorted by name (raises ScenarioError on a bad file)."""
    d = scenario_dir() if directory is None else Path(directory)
    return [load_scenario(p) for p in sorted(d.glob("*.yaml"))]


def resolve(name_or_path: str, directory: Path | None = None) -> Path:
    """Path of a scenario given by name (``config/scenarios/<name>.yaml``) or as a file path."""
    d = scenario_dir() if directory is None else Path(directory)
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or "/" in name_or_path:
        if not p.is_file():
            raise ScenarioError(name_or_path, "scenario", name_or_path, "no such file")
        return p
    cand = d / f"{name_or_path}.yaml"
    if not cand.is_file():
        known = ", ".join(sorted(q.stem for q in d.glob("*.yaml")))
        raise ScenarioError(name_or_path, "scenario", name_or_path,
                            f"unknown scenario (known: {known}; or give a .yaml path)")
    return cand


def load_scenario(name_or_path: str | Path, directory: Path | None = None) -> Scenario:
    """Load and validate a scenario by name or path."""
    path = resolve(str(name_or_path), directory)
    raw = _read_merged(path, directory if directory is not None else path.parent, ())
    return parse_scenario(raw, name=path.stem, source=str(path))


def _read_yaml(path: Path) -> dict:
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(str(path), "scenario", str(path), f"cannot read: {exc.strerror}")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ScenarioError(str(path), "<yaml>", None, f"malformed YAML{where}: {problem}")
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError(str(path), "<top>", type(data).__name__, "must be a mapping")
    return data


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def _read_merged(path: Path, directory: Path, seen: tuple) -> dict:
    data = _read_yaml(path)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str):
        raise ScenarioError(str(path), "extends", parent, "must be a scenario name")
    if parent in seen or parent == path.stem:
        raise ScenarioError(str(path), "extends", parent, "circular extends")
    ppath = Path(directory) / f"{parent}.yaml"
    if not ppath.is_file():
        raise ScenarioError(str(path), "extends", parent, "no such scenario")
    base = _read_merged(ppath, directory, seen + (path.stem,))
    base.pop("description", None)
    return _merge(base, data)


def _num(src: str, key: str, v, *, lo: float | None = None, hi: float | None = None,
         lo_open: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(src, key, v, "must be a number")
    x = float(v)
    if not math.isfinite(x):
        raise ScenarioError(src, key, v, "must be finite")
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise ScenarioError(src, key, v, f"must be {'>' if lo_open else '>='} {lo:g}")
    if hi is not None and x > hi:
        raise ScenarioError(src, key, v, f"must be <= {hi:g}")
    return x


def _check_keys(src: str, prefix: str, d, allowed) -> dict:
    if not isinstance(d, dict):
        raise ScenarioError(src, prefix, d, "must be a mapping")
    for k in d:
        if k not in allowed:
            raise ScenarioError(src, f"{prefix}.{k}" if prefix else str(k), d[k],
                                f"unknown key (expected one of {', '.join(allowed)})")
    return d


def _parse_conditions(src: str, cond) -> Conditions:
    """The ``conditions`` mapping of a scenario, validated."""
    cond = _check_keys(src, "conditions", cond, _CONDITION_KEYS)
    cargs: dict[str, Any] = {}
    for k, v in cond.items():
        if k == "sensor_noise":
            if not isinstance(v, bool):
                raise ScenarioError(src, "conditions.sensor_noise", v, "must be true or false")
            cargs[k] = v
        elif k in ("disturbance_kind", "disturbance_axes"):
            if not isinstance(v, str):
                raise ScenarioError(src, f"conditions.{k}", v, "must be a string")
            cargs[k] = v
        else:
            cargs[k] = _num(src, f"conditions.{k}", v)
    try:
        return Conditions(**cargs)
    except ParameterError as exc:
        raise ScenarioError(src, exc.key, exc.value, exc.reason) from None


def _parse_overrides(src: str, ov) -> dict[str, dict[str, Any]]:
    """The ``overrides`` mapping (node -> parameter -> value), validated in form."""
    ov = _check_keys(src, "overrides", ov, NODES)
    overrides: dict[str, dict[str, Any]] = {}
    for node, params in ov.items():
        if not isinstance(params, dict):
            raise ScenarioError(src, f"overrides.{node}", params, "must be a mapping of parameters")
        for pk, pv in params.items():
            if not isinstance(pk, str) or not pk:
                raise ScenarioError(src, f"overrides.{node}.{pk}", pv, "parameter name must be a string")
            if not isinstance(pv, (bool, int, float, str, list)):
                raise ScenarioError(src, f"overrides.{node}.{pk}", pv,
                                    "must be a bool, number, string or list")
        overrides[node] = dict(params)
    return overrides


def _parse_schedule(src: str, sched, duration: float, rate: float, limits) -> list[SetpointEvent]:
    """The ``schedule`` list: setpoint events in time order, sine references expanded, every
    value checked against the receiving node's ``limits``."""
    if not isinstance(sched, list) or not sched:
        raise ScenarioError(src, "schedule", sched, "must be a non-empty list of setpoints")
    events: list[SetpointEvent] = []
    t_last = -math.inf
    sines: list[tuple[str, float, float]] = []   # (topic, start, end) of the sine references
    sine_ids: set[int] = set()                   # id() of the events a sine generated
    for i, entry in enumerate(sched):
        key = f"schedule[{i}]"
        _check_keys(src, key, entry, ("t_s", *SETPOINT_KEYS, *SINE_KEYS))
        if "t_s" not in entry:
            raise ScenarioError(src, f"{key}.t_s", None, "missing (simulated time of the setpoint)")
        t = _num(src, f"{key}.t_s", entry["t_s"], lo=0.0)
        if t < t_last:
            raise ScenarioError(src, f"{key}.t_s", entry["t_s"], "times must not decrease")
        if t > duration:
            raise ScenarioError(src, f"{key}.t_s", entry["t_s"], f"after duration_s={duration:g}")
        t_last = t
        if len(entry) == 1:
            raise ScenarioError(src, key, entry, "no setpoint given")
        for k in SETPOINT_KEYS:
            if k in entry:
                topic, scale = SETPOINT_KEYS[k]
                v = _num(src, f"{key}.{k}", entry[k])
                _check_setpoint(src, f"{key}.{k}", entry[k], topic, v * scale, limits)
                events.append(SetpointEvent(t, topic, v * scale))
        for k, sp_key in SINE_KEYS.items():
            if k in entry:
                sine = _sine_events(src, f"{key}.{k}", sp_key, entry[k], t, duration, rate, limits)
                sines.append((SETPOINT_KEYS[sp_key][0], t, sine[-1].t_s + 1e-9))
                sine_ids.update(id(e) for e in sine)
                events.extend(sine)
    for topic, a, b in sines:
        clash = [e for e in events if e.topic == topic and a - 1e-9 <= e.t_s < b and id(e) not in sine_ids]
        if clash:
            raise ScenarioError(src, "schedule", clash[0].t_s,
                                f"a setpoint of {topic} inside its sine reference [{a:g}, {b:g}) s")
    events.sort(key=lambda e: e.t_s)   # stable: same-time events keep their order
    return events


def parse_scenario(raw: Mapping[str, Any], name: str, source: str = "",
                   config: Path | None = None) -> Scenario:
    """Validate a scenario mapping (``extends`` already merged) into a :class:`Scenario`.

    Setpoints are checked against the limits of the nodes that will receive them
    (:func:`setpoint_limits`, from ``config`` or :func:`lauv_msgs_py.core.paths.config_dir`)."""
    src = source or name
    raw = _check_keys(src, "", dict(raw), _TOP_KEYS)
    if "duration_s" not in raw:
        raise ScenarioError(src, "duration_s", None, "missing (simulated seconds)")
    duration = _num(src, "duration_s", raw["duration_s"], lo=0.0, lo_open=True, hi=86400.0)
    desc = raw.get("description", "")
    if not isinstance(desc, str):
        raise ScenarioError(src, "description", desc, "must be a string")
    nav = raw.get("nav", "gps")
    if nav not in NAV_MODES:
        raise ScenarioError(src, "nav", nav, f"expected one of {', '.join(NAV_MODES)}")
    law = raw.get("law", "smc")
    if law not in law_names():
        raise ScenarioError(src, "law", law, f"expected one of {', '.join(law_names())}")
    seed = raw.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(src, "seed", seed, "must be an integer >= 0")
    rate = _num(src, "control_rate_hz", raw.get("control_rate_hz", 50.0), lo=1.0, hi=1000.0)

    ini = _check_keys(src, "initial", raw.get("initial", {}) or {}, _INITIAL_KEYS)
    initial = InitialState(**{k: _num(src, f"initial.{k}", v) for k, v in ini.items()})
    if initial.depth_m < 0.0:
        raise ScenarioError(src, "initial.depth_m", initial.depth_m, "must be >= 0 (positive down)")

    conditions = _parse_conditions(src, raw.get("conditions", {}) or {})
    overrides = _parse_overrides(src, raw.get("overrides", {}) or {})
    events = _parse_schedule(src, raw.get("schedule"), duration, rate, setpoint_limits(overrides, config))

    return Scenario(name=name, description=desc.strip(), duration_s=duration, nav=nav, law=law,
                    seed=seed, control_rate_hz=rate, initial=initial, conditions=conditions,
                    schedule=tuple(events), overrides=overrides, source=src)


def sine_values(t0: float, offset: float, amplitude: float, period_s: float, end_s: float,
                rate_hz: float) -> list[tuple[float, float]]:
    """(t, r) samples of r(t) = offset + amplitude sin(2 pi (t - t0) / period_s) every 1/rate_hz
    from t0 while t < end_s (units of offset/amplitude)."""
    n = max(1, int(math.ceil((end_s - t0) * rate_hz - 1e-9)))
    out = []
    for j in range(n):
        t = t0 + j / rate_hz
        out.append((t, offset + amplitude * math.sin(2.0 * math.pi * (t - t0) / period_s)))
    return out


def _sine_events(src: str, key: str, sp_key: str, raw, t0: float, duration: float,
                 control_rate: float, limits) -> list[SetpointEvent]:
    _check_keys(src, key, raw, _SINE_FIELDS)
    for req in ("amplitude", "period_s"):
        if req not in raw:
            raise ScenarioError(src, f"{key}.{req}", None, "missing")
    offset = _num(src, f"{key}.offset", raw.get("offset", 0.0))
    amp = _num(src, f"{key}.amplitude", raw["amplitude"], lo=0.0)
    period = _num(src, f"{key}.period_s", raw["period_s"], lo=0.0, lo_open=True)
    end = _num(src, f"{key}.end_s", raw.get("end_s", duration), hi=duration)
    if end <= t0:
        raise ScenarioError(src, f"{key}.end_s", end, f"must be > t_s = {t0:g}")
    rate_hz = _num(src, f"{key}.rate_hz", raw.get("rate_hz", control_rate), lo=0.0, lo_open=True,
                   hi=control_rate)
    topic, scale = SETPOINT_KEYS[sp_key]
    for v in (offset - amp, offset + amp):      # the extremes, against the node's own limits
        _check_setpoint(src, key, raw, topic, v * scale, limits)
    return [SetpointEvent(t, topic, v * scale)
            for t, v in sine_values(t0, offset, amp, period, end, rate_hz)]


def setpoint_limits(overrides: Mapping[str, Mapping[str, Any]] | None = None,
                    config: Path | None = None) -> dict[str, dict[str, Any]]:
    """node -> the setpoint-limit parameters it will run with (``lauv_control.core.setpoints``):
    its effective config (defaults + ``config/<node>.yaml``), then the scenario's ``overrides``
    of them. Without a config directory nothing is returned: each node then checks alone."""
    from lauv_control.core.setpoints import LIMITS

    from .bringup import node_config

    if config is None:
        from lauv_msgs_py.core.paths import config_dir

        try:
            config = config_dir()
        except FileNotFoundError:
            return {}
    out: dict[str, dict[str, Any]] = {}
    for node, pname in LIMITS.values():
        vals = {**node_config(Path(config), node), **(overrides or {}).get(node, {})}
        if pname in vals:
            out.setdefault(node, {})[pname] = vals[pname]
    return out


def _check_setpoint(src: str, key: str, given, topic: str, value: float, limits) -> None:
    """ScenarioError naming ``key`` if the node of ``topic`` would reject ``value`` (SI)."""
    from lauv_control.core.setpoints import LIMITS, check

    node, pname = LIMITS[topic]
    if pname not in limits.get(node, {}):
        return
    try:
        bad = check(topic, value, limits[node])
    except (TypeError, ValueError):     # a bad limit override: the node reports it at start
        return
    if bad is not None:
        raise ScenarioError(src, key, given, f"{bad[1]} ({node}, config/{node}.yaml or overrides): "
                            "the node would reject it")


def check_overrides_against(params: Mapping[str, Mapping[str, Any]],
                            known: Mapping[str, Mapping[str, Any]], source: str) -> None:
    """Raise ScenarioError if an override names a parameter the node does not have.

    ``known`` maps node name -> its effective parameters (:func:`lauv_bringup.core.bringup.node_config`;
    nodes absent from it are not checked).
    """
    for node, p in params.items():
        if node not in known:
            continue
        for k, v in p.items():
            if k not in known[node]:
                raise ScenarioError(source, f"overrides.{node}.{k}", v,
                                    f"{node} has no such parameter (lauv config dump {node})")


def condition_parameters(sc: Scenario) -> dict[str, dict[str, Any]]:
    """Node parameters that realise the scenario's law, nav mode, seed, initial state and
    conditions (before the scenario's raw ``overrides``). Names follow each node's
    ``config/<node>.yaml``: the simulator's current direction is the compass direction the
    current flows TOWARD; the disturbance is a sinusoidal pitch and yaw moment (FRD M and N)."""
    c, ini = sc.conditions, sc.initial
    amp = float(c.disturbance_n_m)
    m_amp = amp if c.disturbance_axes in ("both", "pitch") else 0.0
    n_amp = amp if c.disturbance_axes in ("both", "yaw") else 0.0
    sim = {
        "control_rate_hz": float(sc.control_rate_hz),
        "seed": int(sc.seed),
        "uncertainty": float(c.uncertainty),
        "current_speed_mps": float(c.current_speed_mps),
        "current_direction_deg": float(c.current_direction_deg),
        "disturbance_kind": c.disturbance_kind if amp > 0.0 else "none",
        "disturbance_amplitude": [0.0, 0.0, 0.0, 0.0, m_amp, n_amp],
        "disturbance_period_s": float(c.disturbance_period_s),
        "disturbance_start_s": float(c.disturbance_start_s),
        "start_at_surface": ini.depth_m == 0.0,
        "initial_depth_m": float(ini.depth_m),
        "initial_heading_deg": float(ini.heading_deg),
        "initial_surge_mps": float(ini.surge_mps),
        "initial_north_m": float(ini.north_m),
        "initial_east_m": float(ini.east_m),
    }
    sensors = {"seed": int(sc.seed) + 1000, "noise": bool(c.sensor_noise), "nav_mode": sc.nav,
               "yaw_bias_deg": float(c.ahrs_yaw_bias_deg),
               "gyro_bias_offset_deg_s": float(c.gyro_bias_deg_s),
               "dvl_scale_factor": float(c.dvl_scale_factor)}
    observer = {"nav_mode": sc.nav}
    ctrl = {"law": sc.law}
    return {L.SIMULATOR: sim, L.SENSORS: sensors, L.OBSERVER: observer,
            L.HEADING_CONTROLLER: dict(ctrl), L.PITCH_CONTROLLER: dict(ctrl), L.SPEED_CONTROLLER: {}}
