# Sine heading reference: 30 deg amplitude, 30 s period around north, from 5 s to
# 95 s, sampled at the control rate; 2 m deep, nominal. The tracking metrics (true heading
# against the controller's reference x_d) tell the laws apart; step metrics are null.
description: "sine heading 30 deg, 30 s period, at 1.2 m/s, 2 m deep; nominal"
duration_s: 95.0
nav: gps
seed: 1
initial: {depth_m: 2.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 0.0}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 2.0}
  - {t_s: 5.0, heading_sine: {offset: 0.0, amplitude: 30.0, period_s: 30.0, end_s: 95.0}}
