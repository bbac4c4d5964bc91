# Condition 4 of docs/design.md on the sine heading reference: +/-20 % plant uncertainty, 0.5 m/s
# cross current, sensor noise and the 0.3 N m, 60 s disturbance moment.
extends: heading_sine_nominal
description: "sine heading 30 deg, 30 s period, at 1.2 m/s, 2 m deep; all conditions"
conditions: {uncertainty: 0.2, current_speed_mps: 0.5, current_direction_deg: 90.0,
             sensor_noise: true, disturbance_n_m: 0.3, disturbance_period_s: 60.0}
