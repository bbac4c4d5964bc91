# Condition 2 of docs/design.md: plant coefficients (added mass, damping, lift, fin gains) perturbed
# by +/-20 % (seeded) against the controllers' and observer's nominal model.
extends: pitch_nominal
description: "pitch steps +10/-10/0 deg at 1.2 m/s from 25 m; +/-20 % plant uncertainty"
conditions: {uncertainty: 0.2}
