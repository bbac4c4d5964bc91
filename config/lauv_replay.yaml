# lauv_replay: republishes an MCAP recording on its original topics with its original timing.
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_replay` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_replay:
  ros__parameters: {}
