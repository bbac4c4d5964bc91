# lauv_sensors (lauv_dynamics.nodes.sensors): IMU/AHRS, depth, DVL, GPS from truth/odometry.
# Output is driven by truth messages (order gps, dvl, depth, imu; imu + depth every message).
# Defaults here EQUAL the node's declared defaults (tests/test_sensors_node.py checks).
lauv_sensors:
  ros__parameters:
    lockstep: false                   # declared for the protocol; no effect (always truth-driven)
    seed: 0                           # noise generator seed
    nav_mode: "gps"                   # gps | dead_reckoning (no GPS fix ever published)
    noise: true                       # sensor noise on; false = exact sensors with zero covariances
    noise_scale: 1.0                  # x every noise std; 0 = exact sensors with zero covariances
    attitude_sigma_deg: 0.1           # AHRS roll/pitch noise std, deg
    yaw_sigma_deg: 0.5                # AHRS yaw noise std, deg
    gyro_sigma_deg_s: 0.05            # gyro white noise std, deg/s
    gyro_bias_sigma0_deg_s: 0.01      # initial gyro bias std, deg/s
    gyro_bias_walk_deg_s_sqrt_s: 0.001  # bias random walk, deg/s/sqrt(s)
    accel_sigma_m_s2: 0.02            # accelerometer noise std, m/s^2
    depth_sigma_m: 0.02               # pressure sensor, depth noise std, m
    dvl_rate_hz: 5.0                  # Hz
    dvl_sigma_m_s: 0.01               # m/s per axis
    dvl_bottom_depth_m: 50.0          # m, flat bottom
    dvl_min_altitude_m: 0.3           # m, bottom lock range
    dvl_max_altitude_m: 80.0          # m
    gps_rate_hz: 1.0                  # Hz while fixed
    gps_sigma_m: 1.5                  # m, horizontal std per axis
    gps_vertical_sigma_m: 3.0         # m
    gps_antenna_max_depth_m: 0.2      # m: antenna dry while the CB is shallower (floats at 0.072 m)
    gps_fix_delay_s: 5.0              # s from surfacing to the first fix
    yaw_bias_deg: 0.0                 # constant AHRS heading bias, deg (0 = none)
    gyro_bias_offset_deg_s: 0.0       # constant gyro bias on each axis, deg/s, added to the random bias
    dvl_scale_factor: 0.0             # DVL scale-factor error: v_dvl = (1 + k) v (0.005 = +0.5 %)
    origin_lat_deg: 41.185            # NED origin (Leixoes, Porto)
    origin_lon_deg: -8.706
    water_density: 1000.0             # kg/m^3 for depth -> pressure (as the plant's rho)
    atmospheric_pressure_pa: 101325.0 # Pa
    diagnostics:                     # /diagnostics (lauv_msgs_py.core.diagnostics, docs/diagnostics.md)
      period_s: 1.0                  # s of the node's clock (simulated time in lauv run) between two statuses
      rate_warn_fraction: 0.1        # -, |rate - expected| / expected above this: WARN
      rate_error_fraction: 0.5       # -, above this: ERROR (no message at all: 1.0)
      expected_rate_hz: 50.0         # Hz, the graph's control rate (streams that run once per period)
