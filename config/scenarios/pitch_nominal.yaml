# Pitch schedule of docs/design.md at 1.2 m/s, starting 25 m deep: 0 -> +10 -> -10 -> 0 deg
# (nose-up positive; direct pitch mode). Condition 1, nominal.
description: "pitch steps +10/-10/0 deg at 1.2 m/s from 25 m; nominal"
duration_s: 95.0
nav: gps
seed: 1
initial: {depth_m: 25.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, pitch_deg: 0.0}
  - {t_s: 5.0, pitch_deg: 10.0}
  - {t_s: 35.0, pitch_deg: -10.0}
  - {t_s: 65.0, pitch_deg: 0.0}
