# Heading steps SUBMERGED by dead reckoning with realistic sensor errors, condition 4 of
# docs/design.md plus the errors below; the twin of heading_surface_gps_realistic. (heading_all
# runs at 2 m with the GPS antenna wet, so its rows equal estimation_dr_all's; this pair differs
# from every other scenario by the sensor errors, and from each other by the GPS fixes.)
# The default suite has no AHRS heading bias, no constant gyro bias beyond the 0.01 deg/s random
# one and no DVL scale error, so its dead-reckoning drift is optimistic. Values (deterministic;
# not in the sensor covariances; the observer's bias priors below):
# - ahrs_yaw_bias_deg 0.75: a residual heading error after magnetic calibration; MEMS AHRS
#   datasheets give about 0.5-1 deg RMS heading in a clean magnetic field (e.g. the Xsens MTi
#   series, about 1 deg), and the vehicle's own motor and battery currents add to it.
# - gyro_bias_deg_s 0.02 (72 deg/h) on each axis: the turn-on bias of an uncalibrated MEMS gyro
#   is of the order of 0.01-0.1 deg/s (in-run stability is better, about 10 deg/h and below).
# - dvl_scale_factor 0.005 (+0.5 %): the order of the long-term velocity accuracy of bottom-track
#   DVLs (a few tenths of a percent to 1 % in Teledyne RDI and Nortek datasheets), mostly from
#   the sound-speed assumption and transducer misalignment.
extends: heading_all
description: "heading steps 0/90/-45/180 deg, 2 m deep, dead reckoning; all + AHRS/gyro bias, DVL scale"
nav: dead_reckoning
conditions: {ahrs_yaw_bias_deg: 0.75, gyro_bias_deg_s: 0.02, dvl_scale_factor: 0.005}
# The observer's navigation filter models these errors as bias states (navigation.py) with the
# sensors' values as its 1-sigma priors: heading bias 0.75 deg, DVL scale factor 0.005; a
# correlation time of 200 s (Gauss-Markov) keeps it from taking the heading observer's slow
# turn errors for bias information and becoming overconfident at the surface.
overrides:
  lauv_observer: {heading_bias_sigma_deg: 0.75, dvl_scale_sigma: 0.005, bias_correlation_time_s: 200.0}
