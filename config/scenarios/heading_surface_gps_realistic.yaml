# Heading steps at the SURFACE with GPS fixes and realistic sensor errors, condition 4
# of docs/design.md plus the sensor errors of heading_submerged_dr_realistic (AHRS heading bias
# 0.75 deg, gyro bias 0.02 deg/s on each axis, DVL scale factor +0.5 %; values and sources there).
# The observer gets a fix every second.
extends: heading_submerged_dr_realistic
description: "heading steps 0/90/-45/180 deg at the surface with GPS fixes; all + AHRS/gyro bias, DVL scale"
nav: gps
initial: {depth_m: 0.0, heading_deg: 0.0, surge_mps: 1.2}
schedule:
  - {t_s: 0.0, speed_mps: 1.2, heading_deg: 0.0, depth_m: 0.0}
  - {t_s: 5.0, heading_deg: 90.0}
  - {t_s: 35.0, heading_deg: -45.0}
  - {t_s: 65.0, heading_deg: 180.0}
