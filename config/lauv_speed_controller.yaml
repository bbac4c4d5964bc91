# lauv_speed_controller: propeller rpm = steady speed map + PI on the surge error (lauv_control.nodes.speed).
lauv_speed_controller:
  ros__parameters:
    lockstep: false
    control_rate_hz: 50.0
    stale_timeout_s: 0.5
    vehicle_file: ''
    max_speed_mps: 2.0
    speed:
      kp: 300.0
      ki: 60.0
      i_max_rpm: 400.0
