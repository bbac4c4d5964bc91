# lauv_simulator (lauv_dynamics.nodes.simulator): the 6-DOF LAUV plant.
# Defaults here EQUAL the node's declared defaults (tests/test_simulator_node.py checks).
lauv_simulator:
  ros__parameters:
    vehicle_file: ""                 # '' = config/lauv.yaml (the vehicle file of the config dir)
    control_rate_hz: 50.0            # Hz: /clock + truth/odometry once per period k, t_k = k / rate
    physics_rate_hz: 200.0           # Hz: RK4 substeps (integer multiple of control_rate_hz)
    lockstep: false                  # wait for the commands (and ack) of each period
    lockstep_gate: false             # lockstep: also wait for std_msgs/UInt64 lockstep/ack == k
    lockstep_timeout_s: 5.0          # s (wall): give up waiting, count a timeout, use the latest commands
    lockstep_min_subscribers: 1      # lockstep: matched truth/odometry and /clock subscribers before truth 0 (lauv run: 3)
    lockstep_startup_timeout_s: 30.0 # s (wall): lockstep: wait for matched peers before truth 0
    speed_factor: 1.0                # without lockstep: 1 = real time, 0 = as fast as possible
    seed: 0                          # plant RNG (uncertainty draw, Gauss-Markov current, random disturbance)
    uncertainty: 0.0                 # relative: added mass, damping, lift, fin gains x U(1-u, 1+u)
    current_speed_mps: 0.0           # m/s, mean current
    current_direction_deg: 0.0       # deg, compass direction the current flows TOWARD (90 = eastward)
    current_tau_s: 0.0               # s, Gauss-Markov time constant (0 = constant current)
    current_speed_sigma_mps: 0.0     # m/s, stationary std of the speed
    current_direction_sigma_deg: 0.0 # deg, stationary std of the direction
    disturbance_kind: "none"         # none | constant | sinusoidal | random (Gauss-Markov) | step
    disturbance_amplitude: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # [X, Y, Z, K, M, N] N, N m, body FRD
    disturbance_period_s: 20.0       # s, sinusoidal period
    disturbance_tau_s: 30.0          # s, random: correlation time
    disturbance_start_s: 0.0         # s, step: switch-on time (simulated)
    start_at_surface: true           # at rest floating at the surface (initial_depth_m ignored)
    initial_north_m: 0.0
    initial_east_m: 0.0
    initial_depth_m: 0.0             # m, CB depth when start_at_surface is false
    initial_roll_deg: 0.0
    initial_pitch_deg: 0.0           # deg, nose up positive
    initial_heading_deg: 0.0         # deg, compass (0 = north)
    initial_surge_mps: 0.0           # m/s through the water; the vehicle starts drifting with the current
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
