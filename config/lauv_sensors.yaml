# lauv_sensors (lauv_dynamics.nodes.sensors): IMU/AHRS, depth, DVL, GPS from truth/odometry.
# Output is driven by truth messages (order gps, dvl, depth, imu; imu + depth every message).
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_sensors` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_sensors:
  ros__parameters: {}
