"""``lauv rerun``: replay a lockstep run's recorded inputs into a live node, one period at a time
(pure: no rclpy; the ROS side is ``lauv_bringup.rerun``, docs/recording.md "lauv rerun").

Node selection: ``--nodes observer`` or ``observer,controllers`` (:func:`parse_nodes`). The
observer's inputs, from the recording, are
grouped into periods k = 0..N by :func:`observer_periods`, in the graph's lockstep order
(``lauv_bringup.core.twin``): for period k the feeder publishes /clock t_k, the GPS and DVL
messages stamped t_k (applied by the observer with the batch of period k + 1,
``lauv_observer.core.batch``), depth k and IMU k; waits for nav/odometry stamped t_k; then
publishes the commands of period k (the k-th message on each actuator topic: in lockstep every
controller answers nav k with one command, applied by the observer at the estimate's time t_k).
With the controllers the commands come from them instead, and the setpoints of period k
(``Period.setpoints``) are published before /clock t_k, as the runner does.

Parameters: the run's own (the MCAP's ``lauv_parameters`` record), changed by ``-p NODE:KEY:=VALUE``
(:func:`parse_override`, :func:`apply_overrides`; KEY may be dotted for a nested parameter,
VALUE is YAML).

Exit codes (:data:`EXIT_SAME` ...): 0 every compared topic bit-identical; 1 the rerun failed
(the node died, did not connect or did not answer a period); 2 bad input (one line);
4 the outputs differ from the original.
"""
from __future__ import annotations

import copy
import struct
from dataclasses import dataclass, field

import yaml

from lauv_msgs_py.core import lockstep as L
from lauv_msgs_py.core import topics

EXIT_SAME = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_DIFFERENT = 4

#: --nodes names -> node names
NODE_ALIASES = {"observer": L.OBSERVER}
CONTROLLERS = (L.HEADING_CONTROLLER, L.PITCH_CONTROLLER, L.SPEED_CONTROLLER)
#: the controllers' outputs compared (one message per period each)
CONTROLLER_OUTPUTS = (*topics.ACTUATOR_TOPICS, *topics.CONTROL_STATE_TOPICS)
#: input topics of the observer (relative names) and the outputs compared
OBSERVER_SENSORS = (topics.SENSOR_GPS, topics.SENSOR_DVL, topics.SENSOR_DEPTH, topics.SENSOR_IMU)
OBSERVER_INPUTS = (topics.CLOCK, *OBSERVER_SENSORS, *topics.ACTUATOR_TOPICS)
OBSERVER_OUTPUTS = (topics.NAV_ODOMETRY,)
#: field names of the compared nav/odometry vector (NED/FRD, m, rad, m/s, rad/s; then the pose
#: covariance diagonal, NED, m^2 / rad^2) and the angle fields among them (wrapped differences)
ODOMETRY_FIELDS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                   "var_x", "var_y", "var_z", "var_phi", "var_theta", "var_psi")
ODOMETRY_WRAP = (3, 4, 5)


class RerunInputError(ValueError):
    """Bad input to ``lauv rerun`` (exit code 2, one line)."""


def parse_nodes(text: str) -> list[str]:
    """``observer`` or ``observer,controllers`` -> node names; RerunInputError otherwise."""
    names = [w.strip() for w in str(text).split(",") if w.strip()]
    if not names:
        raise RerunInputError("--nodes: empty")
    for n in names:
        if n not in ("observer", "controllers"):
            raise RerunInputError(f"--nodes: unknown node '{n}' (observer, controllers)")
    if "observer" not in names:
        raise RerunInputError("--nodes controllers: needs observer too (observer,controllers)")
    return [L.OBSERVER, *(CONTROLLERS if "controllers" in names else ())]


def parse_override(text: str) -> tuple[str, str, object]:
    """``NODE:KEY:=VALUE`` -> (node name, key, value). NODE: ``observer`` or the node's name
    (``lauv_observer``); VALUE parsed as YAML (``0.0``, ``[-1.0, -2.0]``, ``true``)."""
    head, sep, value = str(text).partition(":=")
    node, sep2, key = head.partition(":")
    if not sep or not sep2 or not node or not key:
        raise RerunInputError(f"-p {text}: expected NODE:KEY:=VALUE")
    try:
        val = yaml.safe_load(value)
    except yaml.YAMLError:
        raise RerunInputError(f"-p {text}: VALUE is not YAML") from None
    return NODE_ALIASES.get(node, node), key, val


def apply_overrides(params: dict, overrides) -> dict:
    """A copy of ``params`` (node -> parameter mapping, nested for dotted names) with each
    (node, key, value) set; the key must exist in the recorded parameters (a typo would
    otherwise rerun the original silently) and a number stays a number (int -> float allowed)."""
    out = copy.deepcopy(params)
    for node, key, val in overrides:
        node = {"heading_controller": L.HEADING_CONTROLLER, "pitch_controller": L.PITCH_CONTROLLER,
                "speed_controller": L.SPEED_CONTROLLER}.get(node, node)
        if node not in out:
            raise RerunInputError(f"-p {node}:{key}: node {node} has no recorded parameters")
        d = out[node]
        parts = key.split(".")
        for p in parts[:-1]:
            if not isinstance(d.get(p), dict):
                raise RerunInputError(f"-p {node}:{key}: no such parameter in the run")
            d = d[p]
        if parts[-1] not in d or isinstance(d[parts[-1]], dict):
            raise RerunInputError(f"-p {node}:{key}: no such parameter in the run")
        old = d[parts[-1]]
        if isinstance(old, float) and isinstance(val, int) and not isinstance(val, bool):
            val = float(val)
        if isinstance(old, list) and isinstance(val, list) and all(isinstance(x, float) for x in old):
            val = [float(x) if isinstance(x, int) and not isinstance(x, bool) else x for x in val]
        if type(val) is not type(old):
            raise RerunInputError(f"-p {node}:{key}:={val!r}: the run's value {old!r} is a "
                                  f"{type(old).__name__}, got a {type(val).__name__}")
        d[parts[-1]] = val
    return out


def clock_ns(data: bytes) -> int:
    """The time of a CDR-serialised rosgraph_msgs/Clock, ns."""
    if len(data) < 12:
        raise RerunInputError("a /clock message is truncated")
    fmt = "<iI" if data[1] == 1 else ">iI"
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nsec


@dataclass
class Period:
    """One lockstep period of the observer's inputs: raw CDR bytes, in feeding order."""

    stamp_ns: int                                   # t_k, the IMU stamp = nav/odometry's stamp
    clock: bytes | None = None                      # /clock t_k
    sensors: list = field(default_factory=list)     # (relative topic, bytes): gps, dvl, depth, imu
    commands: list = field(default_factory=list)    # (relative topic, bytes): the answers to nav k
    setpoints: list = field(default_factory=list)   # (relative topic, bytes): published before /clock t_k


def observer_periods(messages) -> list[Period]:
    """Periods of the observer's inputs from recorded ``messages``: (relative topic, header stamp
    or publish time ns, CDR bytes) in the file's log-time order. Period k: IMU k (by stamp);
    /clock, GPS, DVL, depth with the same stamp; the k-th message of each actuator topic; the
    setpoints logged at t_{k-1} (k >= 1) or at 0 (k = 0), the controllers' input.
    RerunInputError when the recording has no IMU, a sensor stamp without an IMU of that stamp,
    or fewer commands than periods minus one (the last period's answer may be missing)."""
    imu = [(s, d) for t, s, d in messages if t == topics.SENSOR_IMU]
    if not imu:
        raise RerunInputError("the recording has no sensors/imu messages: nothing to rerun")
    periods = [Period(stamp_ns=s) for s, _ in imu]
    by_stamp = {p.stamp_ns: p for p in periods}
    if len(by_stamp) != len(periods):
        raise RerunInputError("two sensors/imu messages with one stamp: not a lockstep recording")
    order = {t: i for i, t in enumerate(OBSERVER_SENSORS)}
    sensors: dict[int, list] = {}
    cmds = {t: [] for t in topics.ACTUATOR_TOPICS}
    period_ns = periods[1].stamp_ns - periods[0].stamp_ns if len(periods) > 1 else 0
    index = {p.stamp_ns: k for k, p in enumerate(periods)}
    for t, s, d in messages:
        if t in topics.SETPOINT_TOPICS:
            # the runner publishes period n's setpoints after the commands n-1, before /clock n:
            # logged at t_{n-1} (n >= 1), at 0 for n = 0 (lauv_bringup.core.twin)
            k = index.get(s)
            if k is None:
                raise RerunInputError(f"{t} logged at {s / 1e9:.3f} s, not at a period: not a lockstep recording")
            periods[min(len(periods) - 1, k + 1 if s > 0 and period_ns else 0)].setpoints.append((t, d))
            continue
        if t == topics.CLOCK:
            p = by_stamp.get(clock_ns(d))
            if p is not None and p.clock is None:
                p.clock = d
        elif t in order:
            if s not in by_stamp:
                raise RerunInputError(f"{t} stamped {s / 1e9:.3f} s has no sensors/imu of that stamp: "
                                      "not a lockstep recording")
            sensors.setdefault(s, []).append((order[t], len(sensors.get(s, ())), t, d))
        elif t in cmds:
            cmds[t].append(d)
    for p in periods:
        p.sensors = [(t, d) for _, _, t, d in sorted(sensors.get(p.stamp_ns, []), key=lambda e: e[:2])]
    for t, lst in cmds.items():
        if len(lst) < len(periods) - 1:
            raise RerunInputError(f"{t}: {len(lst)} commands for {len(periods)} periods: not a lockstep recording")
        for p, d in zip(periods, lst):
            p.commands.append((t, d))
    return periods


def exit_code(diffs: dict) -> int:
    """EXIT_SAME when every topic has all its messages paired and bit-identical, else EXIT_DIFFERENT."""
    same = all(d["bit_identical"] is True and d["only_first"] == 0 and d["only_second"] == 0
               for d in diffs.values())
    return EXIT_SAME if diffs and same else EXIT_DIFFERENT
