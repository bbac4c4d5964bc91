# lauv_speed_controller: propeller rpm = steady speed map + PI on the surge error (lauv_control.nodes.speed).
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_speed_controller` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_speed_controller:
  ros__parameters: {}
