# Condition 3 of docs/design.md: constant irrotational 0.5 m/s current flowing towards east, across
# the initial northward track.
extends: pitch_nominal
description: "pitch steps +10/-10/0 deg at 1.2 m/s from 25 m; 0.5 m/s cross current"
conditions: {current_speed_mps: 0.5, current_direction_deg: 90.0}
