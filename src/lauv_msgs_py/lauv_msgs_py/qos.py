"""rclpy QoS profiles from the rclpy-free ``QosSpec`` descriptions of ``core.topics``."""
from __future__ import annotations

from dataclasses import replace

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .core.topics import (QOS_ACTUATOR, QOS_CLOCK, QOS_SETPOINT, QOS_STREAM, TOPIC_TABLE,
                          QosSpec)

__all__ = ["qos_profile", "qos_for_topic", "sensor_qos_spec", "sensor_qos", "SETPOINT_QOS", "ACTUATOR_QOS",
           "STREAM_QOS", "CLOCK_QOS"]


def qos_profile(spec: QosSpec) -> QoSProfile:
    """A new ``QoSProfile`` (KEEP_LAST ``spec.depth``) with the spec's reliability and durability."""
    if not isinstance(spec, QosSpec):
        raise TypeError(f"qos_profile: expected QosSpec, got {type(spec).__name__}")
    if int(spec.depth) < 1:
        raise ValueError(f"qos_profile: depth must be >= 1, got {spec.depth!r}")
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=int(spec.depth),
        reliability=ReliabilityPolicy.RELIABLE if spec.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local
                    else DurabilityPolicy.VOLATILE),
    )


def qos_for_topic(topic: str) -> QoSProfile:
    """The profile of a topic of ``TOPIC_TABLE`` (relative name, e.g. ``'setpoint/heading'``)."""
    name = topic.split("/", 2)[-1] if topic.startswith("/lauv/") else topic
    for t, _type, spec in TOPIC_TABLE:
        if t == name or t == topic:
            return qos_profile(spec)
    raise KeyError(f"qos_for_topic: '{topic}' is not a topic of the design (core.topics.TOPIC_TABLE)")


def sensor_qos_spec(lockstep: bool) -> QosSpec:
    """QoS of a SUBSCRIPTION to a sensor stream (sensors/*; ``core.topics.QOS_STREAM`` otherwise).

    Lockstep: reliable, as published, so no period's sample is lost. Real time: best effort
    (same depth), which matches both reliable and best-effort (sensor-data QoS) publishers:
    a real driver publishing best effort connects, and a late sample is not re-sent.
    """
    return replace(QOS_STREAM, reliable=bool(lockstep))


def sensor_qos(lockstep: bool) -> QoSProfile:
    """``qos_profile(sensor_qos_spec(lockstep))``: the rclpy profile of a sensor subscription."""
    return qos_profile(sensor_qos_spec(lockstep))


SETPOINT_QOS = qos_profile(QOS_SETPOINT)
ACTUATOR_QOS = qos_profile(QOS_ACTUATOR)
STREAM_QOS = qos_profile(QOS_STREAM)
CLOCK_QOS = qos_profile(QOS_CLOCK)
