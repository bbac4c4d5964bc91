# Heading schedule of docs/design.md at 1.2 m/s, 2 m deep: 0 -> 90 -> -45 -> 180 deg (the last step
# crosses +/-180). Condition 1, nominal: plant = controller model, no current, no sensor noise.
description: "heading steps 0/90/-45/180 deg at 1.2 m/s, 2 m deep; nominal"
duration_s: 95.0
nav: gps
seed: 1
initial: {depth_m: 2.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 2.0}
  - {t_s: 5.0, heading_deg: 90.0}
  - {t_s: 35.0, heading_deg: -45.0}
  - {t_s: 65.0, heading_deg: 180.0}
