# lauv_foxglove: the graph's topics over the Foxglove WebSocket protocol on 127.0.0.1 (docs/liveview.md).
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_foxglove` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_foxglove:
  ros__parameters: {}
