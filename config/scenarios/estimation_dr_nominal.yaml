# Estimation submerged with dead reckoning: the heading manoeuvres of docs/design.md at 10 m, no GPS
# fix ever, sensor noise on. Condition 1, nominal plant.
description: "estimation submerged (10 m) by dead reckoning, heading steps; nominal plant, sensor noise"
duration_s: 95.0
nav: dead_reckoning
seed: 1
initial: {depth_m: 10.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: true, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 10.0}
  - {t_s: 5.0, heading_deg: 90.0}
  - {t_s: 35.0, heading_deg: -45.0}
  - {t_s: 65.0, heading_deg: 180.0}
