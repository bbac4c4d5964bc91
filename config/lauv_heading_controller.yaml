# lauv_heading_controller: heading autopilot (lauv_control.nodes.heading). Defaults of the node.
# law: smc | mss | dsc | pid (switchable at run time: ros2 param set ... law mss).
# Gains SI (rad, rad/s, 1/s) unless the name says _deg...; see lauv_control/core/{smc,mss,dsc,pid,reference}.py.
# smc: s = e_dot + lam e + lam_i int e; delta = (ref_acc - f_hat - lam e_dot - lam_i e - k sat(s/phi)) / b_hat,
#      k from the reachability condition s s_dot <= -eta |s| (core/gains.py documents the numbers).
# mss/dsc: S1 = e + lam_i int e -> virtual rate -> S2 = rate - rate_v -> fin; dsc filters rate_v (tau).
# pid: cascaded angle P(I) -> rate PID, anti-windup.
lauv_heading_controller:
  ros__parameters:
    lockstep: false
    control_rate_hz: 50.0
    stale_hold_s: 0.5        # s, newest fresh estimate older (by its stamp): hold the last command
    stale_timeout_s: 2.0     # s, older: fins neutral, propeller stale_rpm, controller reset (stale event)
    stamp_future_tol_s: 1.0  # s, estimates stamped further ahead of the node clock (and newest estimate) are rejected
    publish_state: true      # internals on control/<axis>/state each period (lauv_control.core.internals)
    vehicle_file: ''
    law: smc
    fin_max_deg: 25.0
    heading_max_abs_deg: 720.0   # deg, larger |heading setpoints| are rejected (counted, logged)
    reference:               # from the turn authority at 1.2 m/s (core/gains.py): 0.75 x the 17.4 deg/s
      omega: 1.5             # full-rudder turn, spin-up rudder <= 0.85 fin_max
      zeta: 1.0
      rate_max_deg_s: 13.0
      accel_max_deg_s2: 6.0
      governor_bandwidth: 3.0  # 1/s, rudder saturated along the turn: no spin-up, x_d rate pulled to r (0 = off)
    smc:
      lam: 1.0
      lam_i: 0.2
      k: 0.5
      phi: 0.1
      sigma_max: 0.2
      int_rate_gate: 0.02
      int_band: 0.1
      gamma: 10.0            # 1/s, disturbance adaptation d_hat_dot = gamma s (0 = off)
      d_margin: 1.5          # -, |d_hat| <= d_margin * steady-state fin authority (core/common.py)
    mss:
      k1: 0.8
      eta1: 0.02
      phi1: 0.05
      lam_i: 0.2
      sigma_max: 0.2
      int_rate_gate: 0.02
      int_band: 0.1
      k2: 3.0
      eta2: 0.3
      phi2: 0.15
      rate_max_deg_s: 20.0
      gamma: 10.0            # 1/s, disturbance adaptation d_hat_dot = gamma S2 (0 = off)
      d_margin: 1.5
    dsc:
      k1: 0.8
      eta1: 0.02
      phi1: 0.05
      lam_i: 0.2
      sigma_max: 0.2
      int_rate_gate: 0.02
      int_band: 0.1
      k2: 3.0
      eta2: 0.3
      phi2: 0.15
      rate_max_deg_s: 20.0
      tau: 0.1
      gamma: 10.0
      d_margin: 1.5
    pid:
      kp_angle: 0.8
      ki_angle: 0.0
      rate_i_max_deg_s: 2.0
      kp_rate: 3.0
      ki_rate: 2.0
      kd_rate: 0.0
      i_max_deg: 10.0
      rate_max_deg_s: 20.0
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
      saturation_warn_fraction: 0.5  # -, commands at the actuator limit / commands above this: WARN
      saturation_error_s: 5.0        # s, consecutive commands at the limit for longer: ERROR
