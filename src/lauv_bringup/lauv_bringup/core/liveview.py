"""The live view's pure part (no rclpy, no foxglove): what ``lauv_foxglove`` serves over the
Foxglove WebSocket protocol, as plain numbers and dicts.

Channels (``ns`` = the graph's namespace, default ``/lauv``), see :func:`channel_topics`:

- every topic of :data:`lauv_msgs_py.core.topics.TOPIC_TABLE` but ``/clock`` and ``/diagnostics``, and the
  configured diagnostics topic (``diagnostics_topic``), passed through unchanged: CDR bytes with the ``ros2msg`` schema, under the
  topic's ROS name (``/lauv/nav/odometry``, ``/diagnostics``);
- ``{ns}/tf/truth`` and ``{ns}/tf/nav``: foxglove.FrameTransform ``odom`` -> ``base_link``
  (the simulator's true pose) and ``odom`` -> ``base_link_nav`` (the observer's estimate), ENU
  position (m) and ENU/FLU orientation, as the odometry messages carry them;
- ``{ns}/track/truth`` and ``{ns}/track/nav``: foxglove.PosesInFrame in ``odom``, the path so
  far, one pose per ``track_spacing_s`` of message time, at most ``track_max_poses``;
- JSON channels for the plots, marine units: ``{ns}/view/truth`` and ``{ns}/view/nav``
  (:func:`pose_view`), ``{ns}/view/setpoint`` (:func:`setpoint_view`), ``{ns}/view/actuators``
  (:func:`actuator_view`).

Message time (the Foxglove ``log_time``) is the stamp of the message (simulated time on the
simulator's graph); messages without a header (setpoints, commands) take the latest
truth/nav stamp. High-rate streams are decimated on the wall clock to ``max_rate_hz`` per topic
(:class:`Throttle`), so the view costs the graph a bounded, small share of the CPU whatever the
simulator's pace.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from lauv_msgs_py.core import frames, schema, topics
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.schema import param

#: the only address the server binds: the live view is never reachable from another machine
HOST = "127.0.0.1"
#: Foxglove's usual WebSocket port
DEFAULT_PORT = 8765
WORLD_FRAME = topics.FRAME_WORLD
#: the WebSocket subprotocol foxglove-sdk's server speaks (the Foxglove app asks for it); the
#: older name ``foxglove.websocket.v1`` of the same JSON/binary protocol is not accepted by it
SUBPROTOCOL = "foxglove.sdk.v1"

#: topics passed through as they are (relative names, under the namespace), with their types
PASSTHROUGH = tuple((t, ty) for t, ty, _ in topics.TOPIC_TABLE if t not in (topics.CLOCK, topics.DIAGNOSTICS))
DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"


@dataclass(frozen=True)
class BridgeConfig:
    """``lauv_foxglove`` settings: its parameters (all read-only), validated in ``__post_init__``."""

    port: int = param(DEFAULT_PORT, "TCP port on 127.0.0.1 (0 = any free port, logged)", read_only=True)
    max_rate_hz: float = param(25.0, "largest rate per stream, messages per wall-clock s (0 = every message)",
                               read_only=True)
    track_spacing_s: float = param(0.5, "message time between two poses of a track, s", read_only=True)
    track_max_poses: int = param(5000, "poses kept per track (the oldest are dropped)", read_only=True)
    track_rate_hz: float = param(2.0, "track messages per wall-clock s", read_only=True)
    truth_frame: str = param("base_link", "child frame of odom for the simulator's true pose", read_only=True)
    nav_frame: str = param("base_link_nav", "child frame of odom for the observer's estimate", read_only=True)
    diagnostics_topic: str = param("/diagnostics", "diagnostic_msgs/DiagnosticArray topic passed through "
                                   "('' = none)", read_only=True)

    def __post_init__(self):
        if isinstance(self.port, bool) or not isinstance(self.port, int) or not 0 <= self.port <= 65535:
            raise ParameterError("port", self.port, "must be an integer 0-65535 (0 = any free port)")
        if not (math.isfinite(self.max_rate_hz) and 0.0 <= self.max_rate_hz <= 10000.0):
            raise ParameterError("max_rate_hz", self.max_rate_hz, "must be in [0, 10000] Hz (0 = no limit)")
        if not (math.isfinite(self.track_spacing_s) and 0.0 < self.track_spacing_s <= 3600.0):
            raise ParameterError("track_spacing_s", self.track_spacing_s, "must be in (0, 3600] s")
        if isinstance(self.track_max_poses, bool) or not 2 <= int(self.track_max_poses) <= 1_000_000:
            raise ParameterError("track_max_poses", self.track_max_poses, "must be an integer in [2, 1000000]")
        if not (math.isfinite(self.track_rate_hz) and 0.01 <= self.track_rate_hz <= 100.0):
            raise ParameterError("track_rate_hz", self.track_rate_hz, "must be in [0.01, 100] Hz")
        for key in ("truth_frame", "nav_frame"):
            name = getattr(self, key)
            if not name or name == WORLD_FRAME or any(c.isspace() for c in name):
                raise ParameterError(key, name, f"must be a frame name other than '{WORLD_FRAME}'")
        if self.truth_frame == self.nav_frame:
            raise ParameterError("nav_frame", self.nav_frame, "must differ from truth_frame")


#: parameter -> default (the lauv_foxglove node table: the BridgeConfig fields)
DEFAULTS = schema.defaults(schema.table_of(BridgeConfig))


def _fqn(topic: str, ns: str) -> str:
    return topic if topic.startswith("/") else f"/{ns.strip('/')}/{topic}"


def derived_topics(ns: str = topics.DEFAULT_NAMESPACE) -> dict[str, str]:
    """key -> Foxglove topic of the channels the bridge computes (module doc)."""
    base = "/" + ns.strip("/")
    return {"tf_truth": f"{base}/tf/truth", "tf_nav": f"{base}/tf/nav",
            "track_truth": f"{base}/track/truth", "track_nav": f"{base}/track/nav",
            "view_truth": f"{base}/view/truth", "view_nav": f"{base}/view/nav",
            "view_setpoint": f"{base}/view/setpoint", "view_actuators": f"{base}/view/actuators"}


def channel_topics(ns: str = topics.DEFAULT_NAMESPACE, diagnostics_topic: str = DEFAULTS["diagnostics_topic"]
                   ) -> list[str]:
    """Every Foxglove topic the bridge advertises: the passed-through ROS topics (fully
    qualified), the diagnostics topic if any, then the derived channels."""
    out = [_fqn(t, ns) for t, _ in PASSTHROUGH]
    if diagnostics_topic:
        out.append(_fqn(diagnostics_topic, ns))
    return out + list(derived_topics(ns).values())


class Throttle:
    """At most one event per ``1 / rate_hz`` s of the caller's clock (rate 0: every event)."""

    def __init__(self, rate_hz: float):
        self.interval = 1.0 / rate_hz if rate_hz > 0 else 0.0
        self.last = -math.inf

    def allow(self, now: float) -> bool:
        if now - self.last < self.interval:
            return False
        self.last = now
        return True


def compass_deg(rad: float) -> float:
    """Angle (rad) -> compass degrees in [0, 360)."""
    d = math.degrees(rad) % 360.0
    return 0.0 if d >= 360.0 else d


def pose_view(eta, nu, stamp_ns: int) -> dict:
    """The plot fields of one odometry, from NED/FRD ``eta`` (6,) and ``nu`` (6,): message time
    ``t_s`` (s), ``east_m``/``north_m`` (ENU x/y, m), ``depth_m`` (m, down), ``heading_deg``
    (compass, [0, 360)), ``pitch_deg`` (nose up +), ``roll_deg`` (starboard down +), ``surge_mps``
    (body forward speed, m/s)."""
    return {"t_s": stamp_ns * 1e-9, "east_m": float(eta[1]), "north_m": float(eta[0]),
            "depth_m": float(eta[2]), "heading_deg": compass_deg(float(eta[5])),
            "pitch_deg": math.degrees(float(eta[4])), "roll_deg": math.degrees(float(eta[3])),
            "surge_mps": float(nu[0])}


def transform(eta, nu) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    """The frame transform ``odom`` -> body of NED/FRD ``(eta, nu)``: ENU translation (m) and the
    ENU/FLU orientation as ``(x, y, z, w)`` (Foxglove's order)."""
    p, q, _, _ = frames.eta_nu_to_enu(eta, nu)
    return (float(p[0]), float(p[1]), float(p[2])), (float(q[1]), float(q[2]), float(q[3]), float(q[0]))


#: setpoint topic -> (field of view/setpoint, rad -> deg conversion)
SETPOINT_FIELDS = {topics.SETPOINT_HEADING: ("heading_deg", True), topics.SETPOINT_DEPTH: ("depth_m", False),
                   topics.SETPOINT_PITCH: ("pitch_deg", True), topics.SETPOINT_SPEED: ("speed_mps", False)}
#: actuator topic -> (field of view/actuators, rad -> deg conversion)
ACTUATOR_FIELDS = {topics.ACTUATOR_RUDDER: ("rudder_deg", True), topics.ACTUATOR_ELEVATOR: ("elevator_deg", True),
                   topics.ACTUATOR_PROPELLER: ("propeller_rpm", False)}


def setpoint_view(latest: dict, stamp_ns: int) -> dict:
    """view/setpoint from the latest value (SI: rad, m, m/s) per setpoint topic: ``heading_deg``
    (compass, [0, 360)), ``depth_m``, ``pitch_deg``, ``speed_mps``; a setpoint not yet received is
    absent. The depth and pitch setpoints are both shown; the pitch controller follows the
    newer one."""
    out = {"t_s": stamp_ns * 1e-9}
    for topic, value in latest.items():
        name, deg = SETPOINT_FIELDS[topic]
        out[name] = (compass_deg(value) if topic == topics.SETPOINT_HEADING else math.degrees(value)) if deg else value
    return out


def actuator_view(latest: dict, stamp_ns: int) -> dict:
    """view/actuators from the latest command per actuator topic: ``rudder_deg``,
    ``elevator_deg`` (commanded fin angles, deg) and ``propeller_rpm``; absent until received."""
    out = {"t_s": stamp_ns * 1e-9}
    for topic, value in latest.items():
        name, deg = ACTUATOR_FIELDS[topic]
        out[name] = math.degrees(value) if deg else value
    return out


def _object_schema(title: str, fields: dict[str, str]) -> dict:
    return {"title": title, "type": "object",
            "properties": {k: {"type": "number", "description": d} for k, d in fields.items()}}


_POSE_FIELDS = {"t_s": "message time, s", "east_m": "ENU x, m", "north_m": "ENU y, m", "depth_m": "depth, m (down)",
                "heading_deg": "compass heading, deg [0, 360)", "pitch_deg": "pitch, deg (nose up +)",
                "roll_deg": "roll, deg (starboard down +)", "surge_mps": "surge speed, m/s"}
#: JSON schema of each JSON channel (key of :func:`derived_topics`)
JSON_SCHEMAS = {
    "view_truth": _object_schema("lauv.PoseView", _POSE_FIELDS),
    "view_nav": _object_schema("lauv.PoseView", _POSE_FIELDS),
    "view_setpoint": _object_schema("lauv.SetpointView", {"t_s": "message time, s",
                                                          "heading_deg": "compass heading setpoint, deg",
                                                          "depth_m": "depth setpoint, m", "pitch_deg": "pitch setpoint, deg",
                                                          "speed_mps": "speed setpoint, m/s"}),
    "view_actuators": _object_schema("lauv.ActuatorView", {"t_s": "message time, s",
                                                           "rudder_deg": "rudder command, deg",
                                                           "elevator_deg": "elevator command, deg",
                                                           "propeller_rpm": "propeller command, rpm"}),
}


class Track:
    """A path in the world frame: one pose per ``spacing_s`` of message time, newest last, at
    most ``max_poses`` (the oldest dropped)."""

    def __init__(self, spacing_s: float, max_poses: int):
        self.spacing_ns = int(round(spacing_s * 1e9))
        self.poses: deque = deque(maxlen=int(max_poses))
        self.last_ns: int | None = None

    def add(self, stamp_ns: int, position, orientation_xyzw) -> bool:
        """Append the pose if ``spacing_s`` has passed since the last one (or time went back:
        a restarted graph starts a new track). Returns whether it was appended."""
        if self.last_ns is not None and stamp_ns < self.last_ns:
            self.poses.clear()
            self.last_ns = None
        if self.last_ns is not None and stamp_ns - self.last_ns < self.spacing_ns:
            return False
        self.poses.append((tuple(position), tuple(orientation_xyzw)))
        self.last_ns = stamp_ns
        return True
