# lauv_heading_controller: heading autopilot (lauv_control.nodes.heading).
# law: smc | mss | dsc | pid (switchable at run time: ros2 param set ... law mss).
# Gains SI (rad, rad/s, 1/s) unless the name says _deg...; see lauv_control/core/{smc,mss,dsc,pid,reference}.py.
# smc: s = e_dot + lam e + lam_i int e; delta = (ref_acc - f_hat - lam e_dot - lam_i e - k sat(s/phi)) / b_hat,
#      k from the reachability condition s s_dot <= -eta |s| (core/gains.py documents the numbers).
# mss/dsc: S1 = e + lam_i int e -> virtual rate -> S2 = rate - rate_v -> fin; dsc filters rate_v (tau).
# pid: cascaded angle P(I) -> rate PID, anti-windup.
# OVERRIDES ONLY: every parameter, its default, unit, range and description is in code
# (lauv_bringup.core.nodeparams); `lauv config dump lauv_heading_controller` prints them all. A key set here
# replaces that default in every launch (ros2 launch, lauv up, lauv run).
lauv_heading_controller:
  ros__parameters: {}
