"""The lockstep protocol of ``lauv run``, one home: the node names, the ack topic, its QoS, the window.

Lockstep (``lockstep: true`` on every node): the simulator publishes truth k, waits for one new
command on each actuator topic and, with ``lockstep_gate``, for ``ACK_TOPIC`` (std_msgs/UInt64,
runner -> simulator) with data >= k, then integrates period k. The runner acks up to
``ACK_WINDOW`` periods ahead of the last truth it has taken, less before a setpoint event
(``lauv_bringup.run._Driver.maybe_ack``). The topic is relative to the graph's namespace.
"""
from __future__ import annotations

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
