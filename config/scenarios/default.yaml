# The default of `lauv run`: heading and depth control together with the observer in the loop
# (controllers act on nav/odometry), nominal plant, sensor noise on. 55 s simulated, so the
# whole run (start-up, lockstep, report) stays under a minute of wall time.
description: "default: heading 0/90/-45 deg and depth 0/5 m at 1.2 m/s, observer in the loop"
duration_s: 55.0
nav: gps
seed: 1
initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: true, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
  - {t_s: 2.0, heading_deg: 90.0, depth_m: 5.0}
  - {t_s: 32.0, heading_deg: -45.0}
