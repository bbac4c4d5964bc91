# Condition 3 of docs/design.md: constant irrotational 0.5 m/s current flowing towards east, across
# the initial northward track.
extends: heading_nominal
description: "heading steps 0/90/-45/180 deg at 1.2 m/s, 2 m deep; 0.5 m/s cross current"
conditions: {current_speed_mps: 0.5, current_direction_deg: 90.0}
