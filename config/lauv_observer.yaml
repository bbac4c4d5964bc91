# lauv_observer: sliding-mode observer (Slotine, Hedrick & Misawa 1987) + GPS / dead-reckoning
# navigation.
# SI units; angles in degrees only where the key says _deg.
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_observer` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_observer:
  ros__parameters: {}
