# lauv_recorder: records every topic of the design (docs/design.md) to one MCAP file (ROS 2 profile).
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_recorder` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_recorder:
  ros__parameters: {}
