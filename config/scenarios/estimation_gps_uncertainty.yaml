# Condition 2 of docs/design.md: plant coefficients (added mass, damping, lift, fin gains) perturbed
# by +/-20 % (seeded) against the controllers' and observer's nominal model.
extends: estimation_gps_nominal
description: "estimation at the surface with GPS, heading steps; +/-20 % plant uncertainty"
conditions: {uncertainty: 0.2}
