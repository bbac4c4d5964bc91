"""The lockstep protocol of ``lauv run``, one home: the node names, the ack topic, its QoS, the window.

Lockstep (``lockstep: true`` on every node): the simulator publishes truth k, waits for one new
command on each actuator topic and, with ``lockstep_gate``, for ``ACK_TOPIC`` (std_msgs/UInt64,
runner -> simulator) with data >= k, then integrates period k. The runner acks up to
``ACK_WINDOW`` periods ahead of the last truth it has taken, less before a setpoint event
(``lauv_bringup.run._Driver.maybe_ack``). The topic is relative to the graph's namespace.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from .topics import QosSpec

# --- node names (= executables), in start order ------------------------------------------------
SIMULATOR = "lauv_simulator"
SENSORS = "lauv_sensors"
OBSERVER = "lauv_observer"
HEADING_CONTROLLER = "lauv_heading_controller"
PITCH_CONTROLLER = "lauv_pitch_controller"
SPEED_CONTROLLER = "lauv_speed_controller"
RECORDER = "lauv_recorder"
#: the nodes of the graph, in start order
NODES = (SIMULATOR, SENSORS, OBSERVER, HEADING_CONTROLLER, PITCH_CONTROLLER, SPEED_CONTROLLER, RECORDER)
#: the ``lauv run`` driver's own node (setpoints, acks, timing subscriptions)
RUNNER = "lauv_runner"

# --- the ack ------------------------------------------------------------------------------------
#: std_msgs/UInt64: the last period the simulator may finish without hearing from the runner
ACK_TOPIC = "lockstep/ack"
#: reliable, volatile, keep last 10 (both ends)
QOS_ACK = QosSpec(reliable=True, transient_local=False, depth=10)
#: periods the simulator may run ahead of the runner between setpoint events
ACK_WINDOW = 4


# --- the period order, for in-process compositions (lauv_bringup.core.twin and the harnesses) ---
FEEDBACKS = ("estimate", "truth")


def check_feedback(feedback: str) -> None:
    """ValueError unless ``feedback`` is one of :data:`FEEDBACKS`."""
    if feedback not in FEEDBACKS:
        raise ValueError(f"feedback {feedback!r}: one of {', '.join(FEEDBACKS)}")


@dataclass
class Stages:
    """The stages of one lockstep period k (see :func:`run_periods`); each records what it wants.

    ``truth(k) -> x`` the plant state of period k; ``sense(k, x)`` the sensors on it;
    ``estimate(k) -> nav`` the observer's output of period k; ``control(k, feedback) -> cmd``
    the commands answering period k; ``step(k, cmd)`` period k integrated (x_k -> x_{k+1});
    ``setpoints(k)`` the setpoint events applied before period k's control.
    """

    truth: Callable[[int], Any]
    control: Callable[[int, Any], Any]
    step: Callable[[int, Any], None]
    sense: Callable[[int, Any], None] | None = None
    estimate: Callable[[int], Any] | None = None
    setpoints: Callable[[int], None] | None = None


def run_periods(end_step: int, st: Stages, feedback: str = "estimate", last: str = "command") -> None:
    """Periods k = 0 .. end_step in the graph's order: setpoints, truth, sense, estimate, control
    (on the estimate, or on the truth with ``feedback="truth"``), step. The run ends after the
    commands answering truth ``end_step`` (``last="command"``) or after its estimate
    (``last="estimate"``: no control in the last period)."""
    check_feedback(feedback)
    truth_fb = feedback == "truth"
    for k in range(end_step + 1):
        if st.setpoints is not None:
            st.setpoints(k)
        x = st.truth(k)
        if st.sense is not None:
            st.sense(k, x)
        nav = st.estimate(k) if st.estimate is not None else None
        if k == end_step and last == "estimate":
            return
        cmd = st.control(k, x if truth_fb else nav)
        if k == end_step:
            return
        st.step(k, cmd)
