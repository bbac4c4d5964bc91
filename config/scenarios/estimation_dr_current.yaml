# Condition 3 of docs/design.md: constant irrotational 0.5 m/s current flowing towards east, across
# the initial northward track.
extends: estimation_dr_nominal
description: "estimation submerged (10 m) by dead reckoning, heading steps; 0.5 m/s cross current"
conditions: {current_speed_mps: 0.5, current_direction_deg: 90.0}
