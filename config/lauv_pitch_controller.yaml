# lauv_pitch_controller: pitch / depth autopilot (lauv_control.nodes.pitch).
# setpoint/depth -> depth loop (vertical LOS + integral trim) -> pitch reference (|.| <= depth.theta_max_deg <= 15)
# -> selected pitch law; setpoint/pitch -> the law directly (until the next depth setpoint).
# Same law parameters as the heading controller (pitch-axis values). Positive elevator = nose down.
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_pitch_controller` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_pitch_controller:
  ros__parameters: {}
