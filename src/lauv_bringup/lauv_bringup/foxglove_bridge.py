"""``lauv_foxglove``: the graph's topics served over the Foxglove WebSocket protocol
(foxglove-sdk) on ``ws://127.0.0.1:<port>``, for a live view in the Foxglove app.

A thin node: it subscribes (best effort, shallow queues; setpoints transient local) to the
graph's topics and the diagnostics topic, hands the decoded numbers to
:mod:`lauv_bringup.core.liveview` and logs the results on the SDK's channels (the module doc
there lists them). It is its own process and no node waits for it (lockstep needs only the
runner's ack), so a slow or absent client cannot slow the graph; the SDK's server drops the
oldest messages for a client that falls behind. The server binds 127.0.0.1 only.

Parameters: :data:`lauv_bringup.core.nodeparams.FOXGLOVE_PARAMS` (the fields of :class:`lauv_bringup.core.liveview.BridgeConfig`); a bad
value or a port already in use stops the node with one line naming the key, exit 2. The URL is
logged at start (``foxglove live view on ws://127.0.0.1:PORT``; with ``port`` 0, the port the
system chose).
"""
from __future__ import annotations

import sys
import time

from rclpy.node import Node

from lauv_bringup.core import liveview as LV
from lauv_bringup.core.nodeparams import FOXGLOVE_PARAMS
from lauv_msgs_py import bag as bagmod
from lauv_msgs_py.core import msgdef, topics
from lauv_msgs_py.core.errors import ConversionError, ParameterError
from lauv_msgs_py.core.topics import QosSpec
from lauv_msgs_py.parameters import declare_table
from lauv_msgs_py.qos import qos_profile

NODE_NAME = "lauv_foxglove"
#: streams: best effort (compatible with every writer, no repairs asked of it), shallow
QOS_VIEW = QosSpec(reliable=False, transient_local=False, depth=5)
_NS = 1_000_000_000


def _foxglove():
    try:
        import foxglove
    except ImportError:
        raise ParameterError("foxglove", "", "the foxglove-sdk package is not installed "
                             "(pip install foxglove-sdk; it is in requirements.txt)") from None
    return foxglove


class FoxgloveBridge(Node):
    """Subscriptions -> :mod:`lauv_bringup.core.liveview` -> foxglove-sdk channels."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.cfg = self._read_parameters()
        fg = _foxglove()
        from foxglove import channels as fch
        from foxglove import messages as fm
        from foxglove.websocket import Capability

        self.fm = fm
        self.ctx = fg.Context()
        ns = self.get_namespace()
        self.topics = LV.derived_topics(ns)
        self.ch = {"tf_truth": fch.FrameTransformChannel(self.topics["tf_truth"], context=self.ctx),
                   "tf_nav": fch.FrameTransformChannel(self.topics["tf_nav"], context=self.ctx),
                   "track_truth": fch.PosesInFrameChannel(self.topics["track_truth"], context=self.ctx),
                   "track_nav": fch.PosesInFrameChannel(self.topics["track_nav"], context=self.ctx)}
        for key, schema in LV.JSON_SCHEMAS.items():
            self.ch[key] = fg.Channel(self.topics[key], schema=schema, context=self.ctx)
        self.counts = {"forwarded": 0, "rejected": 0}
        self.stamp_ns = 0                      # latest truth (or nav) stamp: time of headerless messages
        self.truth_seen = False
        self.setpoints: dict[str, float] = {}
        self.actuators: dict[str, float] = {}
        self.tracks = {k: LV.Track(self.cfg.track_spacing_s, self.cfg.track_max_poses) for k in ("truth", "nav")}
        self.track_gate = {k: LV.Throttle(self.cfg.track_rate_hz) for k in ("truth", "nav")}
        self._last_reject_log = -1e9
        self.subs = []
        rows = list(LV.PASSTHROUGH)
        if self.cfg.diagnostics_topic:
            rows.append((self.cfg.diagnostics_topic, LV.DIAGNOSTICS_TYPE))
        for topic, type_name in rows:
            self._passthrough(fg, topic, type_name)
        try:
            self.server = fg.start_server(name=f"lauv {ns}", host=LV.HOST, port=self.cfg.port,
                                          capabilities=[Capability.Time], context=self.ctx)
        except Exception as exc:  # noqa: BLE001 - the SDK raises its own error types
            raise ParameterError("port", self.cfg.port, f"cannot serve on {LV.HOST}: {exc}") from None
        self.url = f"ws://{LV.HOST}:{self.server.port}"
        self.get_logger().info(f"foxglove live view on {self.url} ({len(rows)} topics passed through, "
                               f"{len(self.ch)} derived channels; at most {self.cfg.max_rate_hz:g} Hz per stream)")

    # ------------------------------------------------------------------ parameters
    def _read_parameters(self) -> LV.BridgeConfig:
        values = declare_table(self, FOXGLOVE_PARAMS)
        return LV.BridgeConfig(**values)

    # ------------------------------------------------------------------ subscriptions
    def _passthrough(self, fg, topic: str, type_name: str) -> None:
        try:
            cls = bagmod.message_class(type_name)
            schema = fg.Schema(name=msgdef.normalize_type(type_name), encoding="ros2msg",
                               data=msgdef.full_definition(type_name).encode())
            stamped = msgdef.has_leading_header(type_name)
        except (bagmod.BagError, FileNotFoundError) as exc:
            self.get_logger().warning(f"{topic}: not served ({exc})")
            return
        fqn = self.resolve_topic_name(topic)
        channel = fg.Channel(fqn, schema=schema, message_encoding="cdr", context=self.ctx)
        setpoint = topic in LV.SETPOINT_FIELDS
        gate = LV.Throttle(0.0 if setpoint or topic == self.cfg.diagnostics_topic else self.cfg.max_rate_hz)
        qos = qos_profile(topics.QOS_SETPOINT if setpoint else QOS_VIEW)

        def callback(raw: bytes, topic=topic, channel=channel, gate=gate, stamped=stamped):
            if not gate.allow(time.monotonic()):
                return
            stamp = bagmod.header_stamp_ns(raw) if stamped else None
            self._on_message(topic, raw, stamp)
            channel.log(bytes(raw), log_time=max(0, stamp if stamp is not None else self.stamp_ns))
            self.counts["forwarded"] += 1

        self.subs.append(self.create_subscription(cls, topic, callback, qos, raw=True))

    def _on_message(self, topic: str, raw: bytes, stamp: int | None) -> None:
        if topic == topics.TRUTH_ODOMETRY:
            self._on_odometry("truth", raw)
        elif topic == topics.NAV_ODOMETRY:
            self._on_odometry("nav", raw)
        elif topic in LV.SETPOINT_FIELDS or topic in LV.ACTUATOR_FIELDS:
            self._on_float(topic, raw)

    def _reject(self, topic: str, why: str) -> None:
        self.counts["rejected"] += 1
        now = time.monotonic()
        if now - self._last_reject_log > 5.0:
            self._last_reject_log = now
            self.get_logger().warning(f"{topic}: not shown ({why}); {self.counts['rejected']} rejected so far")

    def _on_float(self, topic: str, raw: bytes) -> None:
        import math
        import struct

        try:
            (value,) = struct.unpack_from("<d", raw, 4)
        except struct.error:
            return self._reject(topic, "truncated std_msgs/Float64")
        if not math.isfinite(value):
            return self._reject(topic, f"non-finite value {value}")
        if topic in LV.SETPOINT_FIELDS:
            self.setpoints[topic] = value
            self.ch["view_setpoint"].log(LV.setpoint_view(self.setpoints, self.stamp_ns), log_time=self.stamp_ns)
        else:
            self.actuators[topic] = value

    def _on_odometry(self, which: str, raw: bytes) -> None:
        from lauv_msgs_py.converters import eta_nu_from_odometry_cdr

        try:
            eta, nu, _, _, stamp = eta_nu_from_odometry_cdr(raw, covariances=False)
        except ConversionError as exc:
            return self._reject(which, str(exc))
        if stamp < 0:
            return self._reject(which, f"negative stamp {stamp} ns")
        fm = self.fm
        pos, quat = LV.transform(eta, nu)
        ts = fm.Timestamp(stamp // _NS, stamp % _NS)
        frame = self.cfg.truth_frame if which == "truth" else self.cfg.nav_frame
        self.ch[f"tf_{which}"].log(fm.FrameTransform(
            timestamp=ts, parent_frame_id=LV.WORLD_FRAME, child_frame_id=frame,
            translation=fm.Vector3(x=pos[0], y=pos[1], z=pos[2]),
            rotation=fm.Quaternion(x=quat[0], y=quat[1], z=quat[2], w=quat[3])), log_time=stamp)
        self.ch[f"view_{which}"].log(LV.pose_view(eta, nu, stamp), log_time=stamp)
        track = self.tracks[which]
        if track.add(stamp, pos, quat) and self.track_gate[which].allow(time.monotonic()):
            self.ch[f"track_{which}"].log(fm.PosesInFrame(
                timestamp=ts, frame_id=LV.WORLD_FRAME,
                poses=[fm.Pose(position=fm.Vector3(x=p[0], y=p[1], z=p[2]),
                               orientation=fm.Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))
                       for p, q in track.poses]), log_time=stamp)
        # the time axis of the headerless streams: truth when the simulator runs, else nav
        if which == "truth" or not self.truth_seen:
            self.truth_seen = self.truth_seen or which == "truth"
            self.stamp_ns = stamp
            self.ch["view_setpoint"].log(LV.setpoint_view(self.setpoints, stamp), log_time=stamp)
            self.ch["view_actuators"].log(LV.actuator_view(self.actuators, stamp), log_time=stamp)
            self.server.broadcast_time(stamp)

    def close(self) -> None:
        server = getattr(self, "server", None)
        if server is not None:
            server.stop()
            self.server = None
        self.get_logger().info(f"foxglove live view stopped: {self.counts['forwarded']} messages forwarded, "
                               f"{self.counts['rejected']} rejected")


def main(args=None) -> int:
    """Console script ``lauv_foxglove``."""
    from lauv_msgs_py.node_main import run_node

    return run_node(FoxgloveBridge, NODE_NAME, args, finish=lambda node: node.close())


if __name__ == "__main__":
    sys.exit(main())
