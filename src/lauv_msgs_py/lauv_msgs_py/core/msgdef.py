"""Pure helpers for the ROS 2 MCAP profile: full ``ros2msg`` schema text, header detection,
and the ``offered_qos_profiles`` YAML, written the way rosbag2's MCAP storage writes them.

Schema text (rosbag2 ``docs/message_definition_encoding.md``): the top-level ``.msg`` text,
then for every nested dependency, depth first, each type once, dependencies of one message in
sorted order: a line of 80 ``=``, a line ``MSG: pkg/msg/Type``, and that type's ``.msg`` text.
No rclpy here: ``.msg`` files are read from the installed ``share/<pkg>/msg/`` directories.
"""
from __future__ import annotations

import re
from functools import lru_cache
from typing import Callable, Iterable, Mapping

from lauv_msgs_py.core.paths import msg_definition_path

SEPARATOR = "=" * 80

PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})

# "<type>[<array>] <name> ..." ; type is "pkg/Type", "pkg/msg/Type", "Type" or a primitive,
# possibly a bounded string "string<=10"
_FIELD_RE = re.compile(r"^\s*([A-Za-z][A-Za-z0-9_]*(?:/[A-Za-z][A-Za-z0-9_]*){0,2})"
                       r"(?:<=\d+)?(?:\[[^\]]*\])?\s+[A-Za-z]")


def normalize_type(type_name: str, package_context: str | None = None) -> str:
    """``pkg/Type`` / ``pkg/msg/Type`` / ``Type`` (in ``package_context``) -> ``pkg/msg/Type``."""
    parts = type_name.strip().split("/")
    if len(parts) == 3:
        return "/".join(parts)
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    if len(parts) == 1 and package_context:
        return f"{package_context}/msg/{parts[0]}"
    raise ValueError(f"cannot resolve message type '{type_name}'")


def _strip_comment(line: str) -> str:
    return line.split("#", 1)[0]


def field_types(text: str) -> list[str]:
    """Type tokens of the fields and constants of a ``.msg`` text, in file order."""
    out = []
    for line in text.splitlines():
        m = _FIELD_RE.match(_strip_comment(line))
        if m:
            out.append(m.group(1))
    return out


def dependencies(text: str, package: str) -> list[str]:
    """Direct non-primitive dependencies of a ``.msg`` text of ``package``, sorted, unique."""
    deps = set()
    for t in field_types(text):
        if t in PRIMITIVE_TYPES:
            continue
        deps.add(normalize_type(t, package))
    return sorted(deps)


@lru_cache(maxsize=None)
def _installed_text(type_name: str) -> str:
    return msg_definition_path(type_name).read_text()


def full_definition(type_name: str, load: Callable[[str], str] | None = None) -> str:
    """Complete ``ros2msg`` text of ``pkg/msg/Type`` with every nested dependency.

    ``load(type_name) -> str`` returns one ``.msg`` text (default: the installed file).
    Raises FileNotFoundError when a definition is not installed.
    """
    load = load or _installed_text
    root = normalize_type(type_name)
    seen = {root}

    def render(name: str) -> str:
        text = load(name)
        out = text
        for dep in dependencies(text, name.split("/")[0]):
            if dep in seen:
                continue
            seen.add(dep)
            out += f"\n{SEPARATOR}\nMSG: {dep}\n" + render(dep)
        return out

    return render(root)


def has_leading_header(type_name: str, load: Callable[[str], str] | None = None) -> bool:
    """True if the first field of the type is a ``std_msgs/Header`` (CDR stamp at bytes 4..12)."""
    load = load or _installed_text
    name = normalize_type(type_name)
    text = load(name)
    for line in text.splitlines():
        body = _strip_comment(line).strip()
        if not body:
            continue
        m = _FIELD_RE.match(body)
        if not m:
            continue
        if "=" in body.split(None, 1)[1]:  # a constant, not a field
            continue
        return normalize_type(m.group(1), name.split("/")[0]) == "std_msgs/msg/Header"
    return False


# ---------------------------------------------------------------- offered_qos_profiles YAML
# rmw enum values, as rosbag2 stores them (integers)
HISTORY = {"system_default": 0, "keep_last": 1, "keep_all": 2, "unknown": 3}
RELIABILITY = {"system_default": 0, "reliable": 1, "best_effort": 2, "unknown": 3,
               "best_available": 4}
DURABILITY = {"system_default": 0, "transient_local": 1, "volatile": 2, "unknown": 3,
              "best_available": 4}
LIVELINESS = {"system_default": 0, "automatic": 1, "manual_by_node": 2, "manual_by_topic": 3,
              "unknown": 4, "best_available": 5}
#: RMW_DURATION_INFINITE as rosbag2 writes it
INFINITE_DURATION = (9223372036, 854775807)


def _duration_ns(value) -> tuple[int, int]:
    if value is None:
        return INFINITE_DURATION
    ns = int(value)
    if ns >= 9223372036854775807 or ns < 0:
        return INFINITE_DURATION
    return ns // 1_000_000_000, ns % 1_000_000_000


def qos_profiles_yaml(profiles: Iterable[Mapping]) -> str:
    """rosbag2 ``offered_qos_profiles`` YAML for a list of profiles.

    Each mapping has integer ``history``, ``depth``, ``reliability``, ``durability``,
    ``liveliness`` and optional ``deadline_ns``, ``lifespan_ns``,
    ``liveliness_lease_duration_ns`` (None or >= 2**63-1 means infinite),
    ``avoid_ros_namespace_conventions`` (bool).
    """
    lines = []
    for p in profiles:
        lines.append(f"- history: {int(p.get('history', HISTORY['unknown']))}")
        lines.append(f"  depth: {int(p.get('depth', 0))}")
        lines.append(f"  reliability: {int(p['reliability'])}")
        lines.append(f"  durability: {int(p['durability'])}")
        for key in ("deadline", "lifespan"):
            s, ns = _duration_ns(p.get(f"{key}_ns"))
            lines += [f"  {key}:", f"    sec: {s}", f"    nsec: {ns}"]
        lines.append(f"  liveliness: {int(p.get('liveliness', LIVELINESS['automatic']))}")
        s, ns = _duration_ns(p.get("liveliness_lease_duration_ns"))
        lines += ["  liveliness_lease_duration:", f"    sec: {s}", f"    nsec: {ns}"]
        avoid = "true" if p.get("avoid_ros_namespace_conventions", False) else "false"
        lines.append(f"  avoid_ros_namespace_conventions: {avoid}")
    return "\n".join(lines) + ("\n" if lines else "[]\n")


def parse_qos_profiles_yaml(text: str) -> list[dict]:
    """Inverse of :func:`qos_profiles_yaml` (integers; durations as ``{sec, nsec}`` dicts)."""
    import yaml

    data = yaml.safe_load(text) or []
    if not isinstance(data, list):
        raise ValueError("offered_qos_profiles is not a YAML list")
    return [dict(d) for d in data]


def spec_profile(reliable: bool, transient_local: bool, depth: int) -> dict:
    """A profile mapping for a project QosSpec-like description (keep_last ``depth``)."""
    return {
        "history": HISTORY["keep_last"], "depth": int(depth),
        "reliability": RELIABILITY["reliable" if reliable else "best_effort"],
        "durability": DURABILITY["transient_local" if transient_local else "volatile"],
        "liveliness": LIVELINESS["automatic"],
    }
