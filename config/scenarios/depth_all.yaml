# Condition 4 of docs/design.md: +/-20 % plant uncertainty, 0.5 m/s cross current, sensor noise and a
# slowly varying disturbance moment (0.3 N m, 60 s period) together.
extends: depth_nominal
description: "depth steps 0/5/15/2 m at 1.2 m/s; all: uncertainty, current, noise, disturbance"
conditions: {uncertainty: 0.2, current_speed_mps: 0.5, current_direction_deg: 90.0,
             sensor_noise: true, disturbance_n_m: 0.3, disturbance_period_s: 60.0}
