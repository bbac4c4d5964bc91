"""Node health for ``/diagnostics``: status records, windowed counters and the level rules (pure,
no rclpy; the publisher is :mod:`lauv_msgs_py.diagnostics`, the reference docs/diagnostics.md).

Every node publishes one ``diagnostic_msgs/DiagnosticStatus`` per ``period_s`` of its own clock
(ROS time: simulated time under ``use_sim_time``). A status is built from the node's EXISTING
cumulative counters through a :class:`Window` (the counts since the previous status are the
difference of the totals), so the node keeps one counter per concept and the status adds none.

Level rules (each item of a status gives a level; the status has the worst, :func:`worst`):

- rate of a stream: n new messages in a window of T s (node clock) against the expected rate
  f0, i.e. n0 = f0 T messages; one message of slack for the window's edges (a message stamped
  on the boundary falls in either window): d = max(0, |n - n0| - 1) / n0; OK if d <=
  ``rate_warn_fraction``, WARN if d <= ``rate_error_fraction``, ERROR beyond; no message at all
  (n = 0 < n0) is ERROR;
- events (rejections, lockstep timeouts, stale events, GPS resets, ...): the item's level when
  at least one happened in the window, OK otherwise; the total since start is reported;
- a ratio (observer: RMS heading innovation / configured AHRS heading noise) r: OK if r <= warn,
  WARN if r <= error, ERROR beyond;
- a fraction of the window (controllers: commands at the actuator limit / commands) q: OK if
  q <= warn, WARN beyond;
- a duration (controllers: the longest run of consecutive commands at the limit, s): ERROR if
  longer than the limit (``saturation_error_s``), OK otherwise.

The first status of a run has no window (no previous status): rates, ratios and fractions are
reported only from the second one on, events from the first (their totals since start).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from . import schema
from .errors import ParameterError
from .schema import param

# --- levels (diagnostic_msgs/DiagnosticStatus byte values) --------------------------------------
OK, WARN, ERROR, STALE = 0, 1, 2, 3
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}
#: absolute topic name: rqt_robot_monitor and Foxglove's diagnostics panels read /diagnostics
TOPIC = "/diagnostics"
HARDWARE_ID = "lauv"
#: node parameter prefix: ``diagnostics.<field>``
PREFIX = "diagnostics"


def level_name(level: int) -> str:
    return LEVEL_NAMES.get(int(level), str(level))


def level_of(name: str) -> int:
    """Inverse of :func:`level_name` (ValueError for an unknown name)."""
    for k, v in LEVEL_NAMES.items():
        if v == name:
            return k
    raise ValueError(f"unknown diagnostic level '{name}'")


def worst(levels) -> int:
    """The worst level of ``levels`` (OK if empty); STALE counts as worse than ERROR."""
    return max((int(x) for x in levels), default=OK)


# --- thresholds (node parameters diagnostics.<field>) -------------------------------------------
@dataclass(frozen=True)
class DiagnosticsParams:
    """Period and thresholds of a node's status (docs/diagnostics.md). Every node declares the
    COMMON fields; :data:`NODE_FIELDS` lists the ones a node declares on top."""

    period_s: float = param(1.0, "s of this node's clock (simulated time under use_sim_time) between two "
                            "/diagnostics statuses", read_only=True)
    rate_warn_fraction: float = param(0.1, "|rate - expected| / expected above this: WARN", read_only=True)
    rate_error_fraction: float = param(0.5, "|rate - expected| / expected above this: ERROR", read_only=True)
    expected_rate_hz: float = param(50.0, "Hz, the graph's control rate: the expected rate of the streams that "
                                    "run once per period", read_only=True)
    innovation_warn_ratio: float = param(3.0, "RMS heading innovation / yaw_sigma_deg over a status period "
                                         "above this: WARN", read_only=True)
    innovation_error_ratio: float = param(10.0, "RMS heading innovation / yaw_sigma_deg above this: ERROR",
                                          read_only=True)
    saturation_warn_fraction: float = param(0.5, "fraction of the period's commands at the actuator limit above "
                                            "this: WARN", read_only=True)
    saturation_error_s: float = param(5.0, "s, consecutive commands at the actuator limit for longer than this: "
                                      "ERROR", read_only=True)

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f"{PREFIX}.{f.name}", v, "must be a finite number")
            object.__setattr__(self, f.name, float(v))
        _range("period_s", self.period_s, 0.01, 3600.0)
        _range("rate_warn_fraction", self.rate_warn_fraction, 0.0, 1.0)
        _range("rate_error_fraction", self.rate_error_fraction, 0.0, 1.0)
        _order("rate_warn_fraction", self.rate_warn_fraction, "rate_error_fraction", self.rate_error_fraction)
        _range("expected_rate_hz", self.expected_rate_hz, 0.01, 1.0e4)
        _range("innovation_warn_ratio", self.innovation_warn_ratio, 0.0, 1.0e6)
        _range("innovation_error_ratio", self.innovation_error_ratio, 0.0, 1.0e6)
        _order("innovation_warn_ratio", self.innovation_warn_ratio,
               "innovation_error_ratio", self.innovation_error_ratio)
        _range("saturation_warn_fraction", self.saturation_warn_fraction, 0.0, 1.0)
        _range("saturation_error_s", self.saturation_error_s, 0.0, 1.0e6)


def _range(name: str, v: float, lo: float, hi: float) -> None:
    if not lo <= v <= hi:
        raise ParameterError(f"{PREFIX}.{name}", v, f"must be in [{lo:g}, {hi:g}]")


def _order(a: str, va: float, b: str, vb: float) -> None:
    if not va < vb:
        raise ParameterError(f"{PREFIX}.{a}", va, f"must be below {PREFIX}.{b} = {vb:g}")


COMMON_FIELDS = ("period_s", "rate_warn_fraction", "rate_error_fraction")
#: node name -> the fields it declares besides COMMON_FIELDS (nodes with their own control_rate_hz
#: measure against that instead of expected_rate_hz)
NODE_FIELDS = {
    "lauv_simulator": (),
    "lauv_sensors": ("expected_rate_hz",),
    "lauv_observer": ("expected_rate_hz", "innovation_warn_ratio", "innovation_error_ratio"),
    "lauv_heading_controller": ("saturation_warn_fraction", "saturation_error_s"),
    "lauv_pitch_controller": ("saturation_warn_fraction", "saturation_error_s"),
    "lauv_speed_controller": ("saturation_warn_fraction", "saturation_error_s"),
    "lauv_recorder": ("expected_rate_hz",),
}


def node_fields(node: str) -> tuple:
    """The DiagnosticsParams fields ``node`` declares (COMMON_FIELDS for an unknown node)."""
    return COMMON_FIELDS + tuple(NODE_FIELDS.get(node, ()))


def param_defaults(node: str) -> dict:
    """``{"diagnostics.<field>": default}`` of the fields ``node`` declares (its ``lauv config dump`` block)."""
    d = DiagnosticsParams()
    return {f"{PREFIX}.{f}": getattr(d, f) for f in node_fields(node)}




def param_table(node: str) -> dict:
    """The ``diagnostics.*`` entries of ``node``'s parameter table (:mod:`lauv_msgs_py.core.schema`
    format; read-only)."""
    table = schema.table_of(DiagnosticsParams, PREFIX + ".")
    return {f"{PREFIX}.{f}": table[f"{PREFIX}.{f}"] for f in node_fields(node)}


def params_from(values: dict) -> DiagnosticsParams:
    """DiagnosticsParams from ``{"diagnostics.<field>": value}`` (missing fields: defaults);
    ParameterError naming the key for a bad value."""
    kw = {k[len(PREFIX) + 1:]: v for k, v in values.items() if k.startswith(PREFIX + ".")}
    unknown = set(kw) - {f.name for f in fields(DiagnosticsParams)}
    if unknown:
        k = sorted(unknown)[0]
        raise ParameterError(f"{PREFIX}.{k}", kw[k], "not a diagnostics parameter")
    return DiagnosticsParams(**kw)


# --- rules ----------------------------------------------------------------------------------------
def rate_level(n: float, dt_s: float, expected_hz: float, p: DiagnosticsParams) -> int:
    """Level of ``n`` messages in ``dt_s`` seconds against ``expected_hz`` (module doc)."""
    n0 = expected_hz * dt_s
    if not n0 > 0.0:
        return OK
    if not n > 0:
        return ERROR
    d = max(0.0, abs(n - n0) - 1.0) / n0
    if d <= p.rate_warn_fraction:
        return OK
    return WARN if d <= p.rate_error_fraction else ERROR


def ratio_level(value: float, warn: float, error: float) -> int:
    """OK if value <= warn, WARN if value <= error, ERROR beyond (NaN: ERROR)."""
    if value <= warn:
        return OK
    return WARN if value <= error else ERROR


def fraction_level(q: float, warn: float) -> int:
    """OK if q <= warn, WARN beyond."""
    return OK if q <= warn else WARN


def duration_level(duration_s: float, error_s: float) -> int:
    """ERROR if duration_s > error_s, OK otherwise."""
    return ERROR if duration_s > error_s else OK


# --- a status ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Status:
    """One DiagnosticStatus: ``name`` ``<node name>: <what>``, level, message, (key, value) pairs."""

    name: str
    level: int
    message: str
    values: tuple = ()
    hardware_id: str = HARDWARE_ID

    @property
    def node(self) -> str:
        return node_of(self.name)


def node_of(status_name: str) -> str:
    """The node part of a status name ``<node name>: <what>``."""
    return status_name.split(":", 1)[0].strip()


def _fmt(v) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


class Monitor:
    """The totals of the previous status, so each :class:`Window` knows what is new."""

    def __init__(self, params: DiagnosticsParams | None = None):
        self.params = params or DiagnosticsParams()
        self.prev: dict[str, float] = {}
        self.t_prev: float | None = None

    def window(self, t_s: float) -> "Window":
        """A status being built at node time ``t_s`` (s)."""
        return Window(self, t_s)


class Window:
    """Items of one status; :meth:`status` returns it and makes its totals the new baseline."""

    def __init__(self, monitor: Monitor, t_s: float):
        self.monitor = monitor
        self.params = monitor.params
        self.t_s = float(t_s)
        t0 = monitor.t_prev
        self.dt = (self.t_s - t0) if t0 is not None and self.t_s > t0 else None
        self.values: list[tuple[str, str]] = []
        self.problems: list[tuple[int, str]] = []
        self.totals: dict[str, float] = {}

    # ------------------------------------------------------------------ items
    def new(self, key: str, total: float) -> float:
        """``total`` minus its value at the previous status (all of it at the first)."""
        self.totals[key] = total
        return total - self.monitor.prev.get(key, 0)

    def value(self, key: str, value) -> None:
        self.values.append((key, _fmt(value)))

    def level(self, level: int, reason: str) -> None:
        """An explicit level with its reason (OK is ignored)."""
        if level > OK:
            self.problems.append((int(level), reason))

    def rate(self, key: str, total: int, expected_hz: float | None = None) -> float | None:
        """Rate of ``key`` (a cumulative message count) over the window, Hz; checked against
        ``expected_hz`` (None: reported only). None at the first status."""
        n = self.new(f"rate:{key}", total)
        if self.dt is None:
            return None
        rate = n / self.dt
        self.value(f"{key} rate (Hz)", rate)
        if expected_hz is not None:
            self.value(f"{key} expected (Hz)", float(expected_hz))
            self.level(rate_level(n, self.dt, expected_hz, self.params),
                       f"{key} at {rate:.3g} Hz, expected {expected_hz:g}")
        return rate

    def events(self, key: str, total: int, level: int = WARN) -> int:
        """Cumulative event count ``total`` (reported); ``level`` if any is new."""
        n = int(self.new(f"events:{key}", total))
        self.value(key, int(total))
        if n > 0:
            self.level(level, f"{n} new {key}")
        return n

    def rejections(self, counts: dict, level: int = WARN, ok_reasons: tuple = ()) -> None:
        """Per-(topic, reason) rejection totals (``lauv_msgs_py.core.rejections.Rejections.counts``):
        one key ``rejected <topic>: <reason>`` each, ``level`` if new (OK for ``ok_reasons``)."""
        total = 0
        for (topic, reason), n in sorted(counts.items()):
            total += n
            self.events(f"rejected {topic}: {reason}", n, OK if reason in ok_reasons else level)
        self.value("rejected (all)", total)

    def ratio(self, key: str, value: float | None, warn: float, error: float) -> None:
        if value is None:
            return
        self.value(key, value)
        self.level(ratio_level(value, warn, error), f"{key} {value:.3g} (warn > {warn:g}, error > {error:g})")

    def fraction(self, key: str, num_total: int, den_total: int, warn: float) -> float | None:
        """Windowed fraction new(num) / new(den) (None without a window or a denominator)."""
        num = self.new(f"num:{key}", num_total)
        den = self.new(f"den:{key}", den_total)
        if self.dt is None or den <= 0:
            return None
        q = num / den
        self.value(key, q)
        self.level(fraction_level(q, warn), f"{key} {q:.3g} (warn > {warn:g})")
        return q

    def duration(self, key: str, duration_s: float, error_s: float) -> None:
        self.value(key, duration_s)
        self.level(duration_level(duration_s, error_s), f"{key} {duration_s:.3g} s (error > {error_s:g} s)")

    # ------------------------------------------------------------------ result
    def status(self, name: str, hardware_id: str = HARDWARE_ID) -> Status:
        """The status (worst level of its items; message: OK or the problems, worst first) and
        the new baseline of the monitor."""
        lev = worst(lv for lv, _ in self.problems)
        if lev == OK:
            message = "OK"
        else:
            ordered = sorted(self.problems, key=lambda p: -p[0])
            message = "; ".join(f"{level_name(lv)}: {r}" for lv, r in ordered)
        self.monitor.prev.update(self.totals)
        self.monitor.t_prev = self.t_s
        return Status(name=name, level=lev, message=message, values=tuple(self.values),
                      hardware_id=hardware_id)


class RunningRms:
    """Sum of squares and count of samples (e.g. innovations) since the last :meth:`take`."""

    def __init__(self):
        self.sum_sq = 0.0
        self.n = 0

    def add(self, x: float) -> None:
        if math.isfinite(x):
            self.sum_sq += x * x
            self.n += 1

    def take(self) -> float | None:
        """RMS of the samples since the previous call (None if none), and restart."""
        out = math.sqrt(self.sum_sq / self.n) if self.n else None
        self.sum_sq, self.n = 0.0, 0
        return out


# --- a recording's statuses ------------------------------------------------------------------
@dataclass
class NodeSummary:
    """The worst status a node published in a run (the first one at that level)."""

    level: int = OK
    t_s: float | None = None
    status: str = ""
    message: str = ""
    count: int = 0
    levels: dict = field(default_factory=dict)   # level name -> number of statuses

    def as_dict(self) -> dict:
        return {"level": level_name(self.level), "t_s": self.t_s, "status": self.status,
                "message": self.message, "statuses": self.count, "levels": dict(self.levels)}


def summarise(records) -> dict[str, NodeSummary]:
    """``{node: NodeSummary}`` of ``(t_s, status name, level, message)`` records, sorted by node."""
    out: dict[str, NodeSummary] = {}
    for t_s, name, level, message in records:
        s = out.setdefault(node_of(name), NodeSummary())
        s.count += 1
        ln = level_name(level)
        s.levels[ln] = s.levels.get(ln, 0) + 1
        if s.t_s is None or int(level) > s.level:
            s.level, s.t_s, s.status, s.message = int(level), t_s, name, message
    return dict(sorted(out.items()))
