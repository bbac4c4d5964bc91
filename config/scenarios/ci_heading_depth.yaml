# Short CI end-to-end run: one heading step (0 -> 90 deg) and one depth step (0 -> 4 m) at
# 1.2 m/s, observer in the loop, nominal condition (no noise).
description: "CI: heading 0->90 deg and depth 0->4 m, 50 s, observer in the loop, nominal"
duration_s: 50.0
nav: gps
seed: 1
initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
  - {t_s: 2.0, heading_deg: 90.0, depth_m: 4.0}
