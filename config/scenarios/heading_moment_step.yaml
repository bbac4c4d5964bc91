# Step yaw moment: 1.6 N m (FRD N) switched on at t = 50 s, 45 s into the 90 deg hold
# (the reference has settled): the report gives the disturbance peak and recovery time.
description: "heading 0 -> 90 deg at 5 s, 2 m deep, 1.6 N m yaw moment step at 50 s; nominal"
duration_s: 95.0
nav: gps
seed: 1
initial: {depth_m: 2.0, heading_deg: 0.0, surge_mps: 1.2}
conditions: {uncertainty: 0.0, current_speed_mps: 0.0, sensor_noise: false, disturbance_n_m: 1.6,
             disturbance_kind: step, disturbance_start_s: 50.0, disturbance_axes: yaw}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 2.0}
  - {t_s: 5.0, heading_deg: 90.0}
