# Estimation at the surface with GPS: the heading manoeuvres of docs/design.md at depth 0, observer
# in the loop with GPS fixes, sensor noise on (the observer's problem). Condition 1, nominal plant.
description: "estimation at the surface with GPS, heading steps; nominal plant, sensor noise"
duration_s: 95.0
nav: gps
seed: 1
initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: true, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
  - {t_s: 5.0, heading_deg: 90.0}
  - {t_s: 35.0, heading_deg: -45.0}
  - {t_s: 65.0, heading_deg: 180.0}
