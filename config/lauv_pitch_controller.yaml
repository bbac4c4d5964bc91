# lauv_pitch_controller: pitch / depth autopilot (lauv_control.nodes.pitch). Defaults of the node.
# setpoint/depth -> depth loop (vertical LOS + integral trim) -> pitch reference (|.| <= depth.theta_max_deg <= 15)
# -> selected pitch law; setpoint/pitch -> the law directly (until the next depth setpoint).
# Same law parameters as the heading controller (pitch-axis values). Positive elevator = nose down.
lauv_pitch_controller:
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
    reference:
      omega: 1.0
      zeta: 1.0
      rate_max_deg_s: 10.0
      accel_max_deg_s2: 20.0
      governor_bandwidth: 0.0  # 1/s, saturation governor of the reference (core/reference.py), off for pitch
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
      kp_angle: 1.2
      ki_angle: 0.1
      rate_i_max_deg_s: 2.0
      kp_rate: 3.0
      ki_rate: 2.0
      kd_rate: 0.0
      i_max_deg: 10.0
      rate_max_deg_s: 20.0
    max_depth_m: 100.0
    pitch_max_deg: 15.0
    depth:
      lookahead_m: 4.0
      kd: 0.2
      ki: 0.01
      theta_i_max_deg: 5.0
      theta_max_deg: 15.0
      aoa_feedforward: 0.0
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
      saturation_warn_fraction: 0.5  # -, commands at the actuator limit / commands above this: WARN
      saturation_error_s: 5.0        # s, consecutive commands at the limit for longer: ERROR
