# lauv_simulator (lauv_dynamics.nodes.simulator): the 6-DOF LAUV plant.
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_simulator` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_simulator:
  ros__parameters: {}
