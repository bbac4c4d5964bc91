# Condition 2 of docs/design.md: plant coefficients (added mass, damping, lift, fin gains) perturbed
# by +/-20 % (seeded) against the controllers' and observer's nominal model.
extends: estimation_dr_nominal
description: "estimation submerged (10 m) by dead reckoning, heading steps; +/-20 % plant uncertainty"
conditions: {uncertainty: 0.2}
