# Depth schedule of docs/design.md at 1.2 m/s: 0 -> 5 -> 15 -> 2 m (depth-to-pitch outer loop,
# pitch reference limited to +/-15 deg). Condition 1, nominal.
description: "depth steps 0/5/15/2 m at 1.2 m/s; nominal"
duration_s: 175.0
nav: gps
seed: 1
initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
  - {t_s: 5.0, depth_m: 5.0}
  - {t_s: 55.0, depth_m: 15.0}
  - {t_s: 115.0, depth_m: 2.0}
