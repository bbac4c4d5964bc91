# Condition 2 of docs/design.md: plant coefficients (added mass, damping, lift, fin gains) perturbed
# by +/-20 % (seeded) against the controllers' and observer's nominal model.
extends: heading_nominal
description: "heading steps 0/90/-45/180 deg at 1.2 m/s, 2 m deep; +/-20 % plant uncertainty"
conditions: {uncertainty: 0.2}
