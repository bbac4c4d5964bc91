# Condition 3 of docs/design.md: constant irrotational 0.5 m/s current flowing towards east, across
# the initial northward track.
extends: depth_nominal
description: "depth steps 0/5/15/2 m at 1.2 m/s; 0.5 m/s cross current"
conditions: {current_speed_mps: 0.5, current_direction_deg: 90.0}
