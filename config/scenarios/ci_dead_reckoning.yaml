# Short CI run submerged by dead reckoning: 5 m deep, heading 0 -> 90 deg, no GPS fix, sensor noise.
description: "CI: dead reckoning at 5 m, heading 0->90 deg, 40 s, sensor noise"
duration_s: 40.0
nav: dead_reckoning
seed: 1
initial: {depth_m: 5.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: true, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 5.0}
  - {t_s: 2.0, heading_deg: 90.0}
