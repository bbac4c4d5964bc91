# Constant pitch moment: 1.6 N m (FRD M, nose up), on from t = 0, the pitch steps of
# pitch_nominal. Nominal plant, no noise.
extends: pitch_nominal
description: "pitch steps +10/-10/0 deg from 25 m, constant 1.6 N m pitch moment; nominal"
conditions: {disturbance_n_m: 1.6, disturbance_kind: constant, disturbance_axes: pitch}
