# lauv_speed_controller: propeller rpm = steady speed map + PI on the surge error (lauv_control.nodes.speed).
lauv_speed_controller:
  ros__parameters:
    lockstep: false
    control_rate_hz: 50.0
    stale_hold_s: 0.5        # s, newest fresh estimate older (by its stamp): hold the last command
    stale_timeout_s: 2.0     # s, older: fins neutral, propeller stale_rpm, controller reset (stale event)
    stamp_future_tol_s: 1.0  # s, estimates stamped further ahead of the node clock (and newest estimate) are rejected
    publish_state: true      # internals on control/<axis>/state each period (lauv_control.core.internals)
    vehicle_file: ''
    max_speed_mps: 2.0
    stale_rpm: 0.0           # rpm while stale (0: the positively buoyant LAUV floats up)
    speed:
      kp: 300.0
      ki: 60.0
      i_max_rpm: 400.0
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
      saturation_warn_fraction: 0.5  # -, commands at the actuator limit / commands above this: WARN
      saturation_error_s: 5.0        # s, consecutive commands at the limit for longer: ERROR
