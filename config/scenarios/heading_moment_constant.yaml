# Constant yaw moment: 1.6 N m (FRD N), the smallest moment at which the SMC of
# 1406889 lost the heading (39.8 deg standing error); on from t = 0, heading steps of
# heading_nominal. Nominal plant, no noise: the moment is the only disturbance.
extends: heading_nominal
description: "heading steps 0/90/-45/180 deg, 2 m deep, constant 1.6 N m yaw moment; nominal"
conditions: {disturbance_n_m: 1.6, disturbance_kind: constant, disturbance_axes: yaw}
