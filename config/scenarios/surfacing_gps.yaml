# Surfacing: start at the surface with GPS fixes, dive to 5 m, a dead-reckoning leg of
# 80 s with one 90 deg turn, surface, GPS fixes again (first one gps_fix_delay_s = 5 s after the
# antenna is out). Sensor noise and a 0.3 m/s current so the dead-reckoning error is visible;
# nominal plant. Judges the navigation covariance at the first fixes after the leg.
description: "surfacing: dive to 5 m, 80 s dead-reckoning leg with a 90 deg turn, surface, GPS fixes"
duration_s: 160.0
nav: gps
seed: 1
initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.3, current_direction_deg: 90.0,
             sensor_noise: true, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
  - {t_s: 15.0, depth_m: 5.0}
  - {t_s: 50.0, heading_deg: 90.0}
  - {t_s: 95.0, depth_m: 0.0}
