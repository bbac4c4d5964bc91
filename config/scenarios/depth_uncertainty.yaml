# Condition 2 of docs/design.md: plant coefficients (added mass, damping, lift, fin gains) perturbed
# by +/-20 % (seeded) against the controllers' and observer's nominal model.
extends: depth_nominal
description: "depth steps 0/5/15/2 m at 1.2 m/s; +/-20 % plant uncertainty"
conditions: {uncertainty: 0.2}
