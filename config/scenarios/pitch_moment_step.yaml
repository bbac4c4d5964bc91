# Step pitch moment: 1.6 N m (FRD M, nose up) switched on at t = 50 s, 45 s into the
# +10 deg pitch hold: disturbance peak and recovery time in the report.
description: "pitch 0 -> +10 deg at 5 s from 25 m, 1.6 N m pitch moment step at 50 s; nominal"
duration_s: 95.0
nav: gps
seed: 1
initial: {depth_m: 25.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 1.6,
             disturbance_kind: step, disturbance_start_s: 50.0, disturbance_axes: pitch}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, pitch_deg: 0.0}
  - {t_s: 5.0, pitch_deg: 10.0}
