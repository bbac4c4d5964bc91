# lauv_observer: sliding-mode observer (Slotine, Hedrick & Misawa 1987) + GPS / dead-reckoning
# navigation. Defaults equal the node's declared defaults (tests/test_observer_node.py checks).
# SI units; angles in degrees only where the key says _deg.
lauv_observer:
  ros__parameters:
    lockstep: false                 # true: lockstep protocol (reliable sensor subscriptions, guard-ordered);
                                    # false: real time (best effort); one nav/odometry per sensors/imu either way
    nav_mode: "gps"                 # gps | dead_reckoning (dead_reckoning ignores every fix)
    origin_lat_deg: 41.185          # deg, NED origin; MUST equal the sensors node's (Porto)
    origin_lon_deg: -8.706         # deg
    vehicle_file: ""                # observer model YAML ("" = config/lauv.yaml)
    water_density: 1000.0           # kg/m^3, pressure -> depth; MUST equal the sensors node's
    atmospheric_pressure_pa: 101325.0  # Pa, likewise
    use_gyro: false                 # true: rates from the gyro; false: rates ESTIMATED by the observer

    # Steering SMO, states [v, r, psi, d_r] (d_r: yaw-acceleration disturbance), output psi.
    steering_poles: [-0.8, -1.2, -2.0, -6.0]          # 1/s, eig(A - L C): Luenberger gain L
    steering_sliding_poles: [-2.0, -2.5, -3.0, -6.0]  # 1/s, eig(A - (L + K/Phi) C) inside the layer
    steering_boundary_layer_deg: 0.5                  # deg, Phi of the heading innovation
    steering_switching_scale: 1.0                     # -, K factor; 0 = Luenberger only (baseline)
    # Switching gain K along the family K(s) = Phi (L(poles + s (sliding_poles - poles)) - L):
    # level s = |heading innovation low-passed over innovation_tau_s| / innovation_layer, capped
    # at the smallest s with K_r >= switching_scale (F + eta), F = model_error_rel x the model's
    # yaw-acceleration terms (lauv_observer/core/smo.py design_for_bound), and at max_level.
    steering_model_error_rel: 0.2                     # -, +-20 % coefficient bound (F); 0 = eta only
    steering_switching_margin_rad_s2: 0.01            # rad/s^2, eta
    steering_max_level: 3.0                           # -, largest level s (0..4)
    steering_innovation_tau_s: 0.5                    # s; 0 = level from the cap only (K_r >= F + eta)
    steering_innovation_layer_deg: 0.1                # deg, |filtered innovation| at level 1
    steering_model_noise_time_s: 0.001                # s, covariance: model-error process noise F^2 T
                                                      # on v and r (F from model_error_rel)
    steering_deadzone_sigma: 0.0                      # -, level from |filtered innovation| minus this many of
                                                      # its noise std (0 = no dead zone)
    steering_noise_tau_s: 0.0                         # s, online heading-noise estimate for the dead zone
                                                      # (0 = heading_noise_deg)
    steering_adapt: true                              # adapt rudder effectiveness and yaw damping (least
                                                      # squares, projected onto +-steering_model_error_rel);
                                                      # the shipped default by the observer decision over
                                                      # 50 +-20 % plants (docs/observer_decision.md)
    steering_adapt_random_walk: 0.0                   # 1/sqrt(s), random walk of the adapted parameters
    # Diving SMO, states [w, q, theta, z, d_q], outputs (theta, z).
    diving_poles: [-0.8, -2.0, -3.0, -4.0, -6.0]
    diving_sliding_poles: [-1.6, -2.5, -3.0, -4.0, -6.0]
    diving_boundary_layer_pitch_deg: 0.5              # deg
    diving_boundary_layer_depth_m: 0.05               # m
    diving_switching_scale: 1.0
    diving_model_error_rel: 0.2                       # -, F of K_q >= F + eta (no innovation level:
    diving_switching_margin_rad_s2: 0.01              #    the diving K is the cap, at most max_level)
    diving_max_level: 1.0                             # -
    roll_poles: [-6.0, -7.0, -8.0]  # 1/s, linear roll observer [phi, p, d] (d: roll-moment disturbance) from the AHRS roll
    surge_gain: 0.0                 # 1/s, surge correction from DVL minus current (0 = rpm model only,
                                    # so the current stays observable along the body x axis)
    surge_coupling: true            # surge model with the turn's Coriolis speed loss (m - Y_vdot) v r - (m - Z_wdot) w q

    # nav/odometry covariance: heading, roll, pitch, q, r and depth variances are PROPAGATED by the
    # observer (linear error dynamics, grow while coasting; roll, pitch and depth plus the squared
    # bias of their innovations, low-passed over steering_innovation_tau_s); these 1-sigma floors are added.
    heading_sigma_deg: 0.02
    pitch_sigma_deg: 0.02           # also roll (roll: floor + propagated roll variance + coast growth)
    rate_sigma_deg_s: 0.02
    velocity_sigma_mps: 0.05        # u, v, w: this sigma plus the current-estimate variance
    depth_sigma_m: 0.005            # floor; the pressure-sensor noise (depth_noise_m) is in the propagated variance
    # Measurement noise (R) of the covariance propagation; MUST equal the sensors node's.
    heading_noise_deg: 0.5          # deg, AHRS yaw
    pitch_noise_deg: 0.1            # deg, AHRS roll/pitch
    depth_noise_m: 0.02             # m, pressure-sensor depth
    gyro_noise_deg_s: 0.05          # deg/s, gyro white noise (the reported q, r with use_gyro)

    # Navigation filter [x_n, y_e, c_n, c_e] and GPS gates.
    gps_sigma_m: 1.5                # m, horizontal per axis
    gps_gate_m: 25.0                # m: a fix further than this ...
    gps_chi2_gate: 13.82            # ... AND beyond this Mahalanobis d^2 (2 dof, 99.9 %) is rejected
    gps_reset_count: 5              # consecutive mutually consistent rejected fixes that reset the position
    dvl_sigma_mps: 0.01             # m/s per axis; MUST equal the sensors node's dvl_sigma_m_s
    model_velocity_sigma_mps: 0.05  # m/s, water-velocity error of the model + rpm (no DVL)
    model_velocity_tau_s: 20.0      # s, its correlation time
    current_random_walk: 0.002      # m/s/sqrt(s)
    current_max_mps: 3.0            # m/s
    initial_position_sigma_m: 0.01  # m, 1-sigma of the INITIAL position, which is the NED origin (origin_lat/lon_deg):
                                    # the launch point, where the simulator starts the vehicle exactly (initial_north/east_m
                                    # 0). It is how well that point is known, not an unknown start: a prior much wider
                                    # than the real error gives the first fix after a dive a gain ~1 (the estimate jumps
                                    # to that fix's GPS noise). A start away from the origin needs a wider value here.
    initial_current_sigma_mps: 0.5  # m/s
    attitude_sigma_rad: 0.005       # rad, heading error of the dead-reckoning noise when no propagated heading
                                    # variance is given (the estimator gives its own, with 1/min|steering_poles|)

    # Bad data and sensor time-outs.
    imu_timeout_s: 0.5              # s: IMU older than this -> coast on the model
    dvl_timeout_s: 1.0              # s: DVL older -> dead reckon on the model + rpm + current
    depth_timeout_s: 1.0            # s
    max_abs_rate_rad_s: 5.0         # rad/s: gyro samples beyond are dropped
    max_abs_velocity_mps: 5.0       # m/s: DVL samples beyond are dropped
    max_depth_m: 500.0              # m: depth samples beyond are dropped
    min_depth_m: -5.0               # m: depth samples above this are dropped
    max_gap_s: 1.0                  # s: longest prediction (a clock jump is not integrated)
    coast_angle_growth: 0.01        # rad/sqrt(s): attitude variance += growth^2 * t while coasting
    coast_rate_growth: 0.02         # rad/s/sqrt(s)
    coast_depth_growth: 0.05        # m/sqrt(s)
    imu_quaternion_tolerance: 0.01  # |norm - 1| of an IMU quaternion beyond this: rejected (counted), not normalised

    # Stamp gates (lauv_msgs_py/core/stamps.py), one per sensor topic; message stamps are the
    # estimation time base, this node's clock only their reference. Rejections are counted.
    stamp_future_tolerance_s: 1.0        # s: stamps further ahead of this node's clock are rejected
    stamp_out_of_order_tolerance_s: 0.0  # s: stamps older than the topic's last accepted by more are rejected
    stamp_max_jump_s: 10.0               # s: an IMU stamp further ahead of the last accepted is held ...
    stamp_confirm_count: 5               # ... until this many consecutive consistent stamps confirm a new
                                         # time base (also for stamps jumping back): estimator reset
    stamp_clock_offset_warn_s: 1.0       # s: stamps further from this node's clock: counted, warned once
                                         # (sensors on sim time: start with -p use_sim_time:=true)
    stamp_base_window_s: 1.0             # s, real time: depth/DVL/GPS stamps further from the estimate's
                                         # time (the IMU time base) are rejected (off_base)
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
      expected_rate_hz: 50.0         # Hz, the graph's control rate (streams that run once per period)
      innovation_warn_ratio: 3.0     # -, RMS heading innovation / heading_noise_deg above this: WARN
      innovation_error_ratio: 10.0   # -, above this: ERROR
