"""The simulator and sensors nodes' parameter tables (pure; format
:mod:`lauv_msgs_py.core.schema`)."""
from __future__ import annotations

from lauv_msgs_py.core import schema
from lauv_msgs_py.core.geodesy import ORIGIN_PARAMS
from lauv_msgs_py.core.pressure import PressureParams

_BIG = 1.0e9
#: lauv_simulator
SIMULATOR_PARAMS = {
    "vehicle_file": ("", "vehicle YAML (config/lauv.yaml format); '' = config/lauv.yaml itself", None, True),
    "control_rate_hz": (50.0, "control/publish rate: /clock and truth/odometry per period, Hz", (1.0, 1000.0), True),
    "physics_rate_hz": (200.0, "RK4 rate, Hz; an integer multiple of control_rate_hz", (1.0, 10000.0), True),
    "lockstep": (False, "wait for the commands of each period (see module doc)", None, True),
    "lockstep_gate": (False, "in lockstep also wait for lockstep/ack == k", None, True),
    "lockstep_timeout_s": (5.0, "wall time to wait for commands/ack in lockstep, s", (0.001, 3600.0), False),
    "lockstep_min_subscribers": (1, "lockstep: matched truth/odometry and /clock subscribers needed before truth 0 (a late subscriber misses the first periods)", (1, 100), True),
    "lockstep_startup_timeout_s": (30.0, "lockstep: wall time to wait for matched peers before truth 0, s", (0.0, 3600.0), True),
    "speed_factor": (1.0, "pacing without lockstep: 1 = real time, 0 = as fast as possible", (0.0, 1000.0), False),
    "seed": (0, "seed of the plant's random generators (uncertainty, current, disturbance)", (0, 2**31 - 1), True),
    "uncertainty": (0.0, "relative perturbation of added mass, damping, lift, fin gains (uniform +/-)", (0.0, 0.9), True),
    "current_speed_mps": (0.0, "mean ocean current speed, m/s", (0.0, 5.0), False),
    "current_direction_deg": (0.0, "compass direction the current flows TOWARD, deg (90 = to the east)", (-720.0, 720.0), False),
    "current_tau_s": (0.0, "Gauss-Markov time constant of the current, s (0 = constant)", (0.0, 1.0e6), True),
    "current_speed_sigma_mps": (0.0, "stationary std of the current speed, m/s", (0.0, 5.0), True),
    "current_direction_sigma_deg": (0.0, "stationary std of the current direction, deg", (0.0, 180.0), True),
    "disturbance_kind": ("none", "additive body-frame disturbance: none|constant|sinusoidal|random|step", None, True),
    "disturbance_amplitude": ([0.0] * 6, "disturbance amplitude [X, Y, Z, K, M, N], N and N m (FRD)", None, True),
    "disturbance_period_s": (20.0, "sinusoidal disturbance period, s", (0.01, 1.0e6), True),
    "disturbance_tau_s": (30.0, "random disturbance correlation time, s", (0.01, 1.0e6), True),
    "disturbance_start_s": (0.0, "step disturbance switch-on time (simulated), s", (0.0, 1.0e6), True),
    "start_at_surface": (True, "start at rest floating at the surface (initial_depth_m ignored)", None, True),
    "initial_north_m": (0.0, "initial north position, m", (-_BIG, _BIG), True),
    "initial_east_m": (0.0, "initial east position, m", (-_BIG, _BIG), True),
    "initial_depth_m": (0.0, "initial depth of the CB, m (positive down)", (-1.0, 1000.0), True),
    "initial_roll_deg": (0.0, "initial roll, deg", (-80.0, 80.0), True),
    "initial_pitch_deg": (0.0, "initial pitch, deg (nose up positive)", (-80.0, 80.0), True),
    "initial_heading_deg": (0.0, "initial compass heading, deg (0 = north)", (-720.0, 720.0), True),
    "initial_surge_mps": (0.0, "initial surge speed through the water (body x), m/s; the vehicle starts drifting with the current", (-5.0, 5.0), True),
}


#: lauv_sensors
SENSORS_PARAMS = {
    "lockstep": (False, "lockstep protocol flag (no effect: output is always driven by truth)", None, True),
    "seed": (0, "seed of the sensor noise generator", (0, 2**31 - 1), True),
    "nav_mode": ("gps", "gps | dead_reckoning (no GPS fix is ever published)", None, True),
    "noise": (True, "sensor noise on (false = exact sensors, zero covariances)", None, True),
    "noise_scale": (1.0, "multiplies every noise std (0 = exact sensors, zero covariances)", (0.0, 100.0), True),
    "attitude_sigma_deg": (0.1, "AHRS roll/pitch noise std, deg", (0.0, 90.0), True),
    "yaw_sigma_deg": (0.5, "AHRS yaw noise std, deg", (0.0, 90.0), True),
    "gyro_sigma_deg_s": (0.05, "gyro white noise std, deg/s", (0.0, 90.0), True),
    "gyro_bias_sigma0_deg_s": (0.01, "initial gyro bias std, deg/s", (0.0, 90.0), True),
    "gyro_bias_walk_deg_s_sqrt_s": (0.001, "gyro bias random walk, deg/s/sqrt(s)", (0.0, 10.0), True),
    "accel_sigma_m_s2": (0.02, "accelerometer white noise std, m/s^2", (0.0, 100.0), True),
    "depth_sigma_m": (0.02, "pressure-sensor depth noise std, m", (0.0, 100.0), True),
    "dvl_rate_hz": (5.0, "DVL rate, Hz (decimated by truth stamp)", (0.01, 1000.0), True),
    "dvl_sigma_m_s": (0.01, "DVL velocity noise std per axis, m/s", (0.0, 10.0), True),
    "dvl_bottom_depth_m": (50.0, "flat sea-bottom depth, m", (0.0, 12000.0), True),
    "dvl_min_altitude_m": (0.3, "DVL minimum altitude for bottom lock, m", (0.0, 1000.0), True),
    "dvl_max_altitude_m": (80.0, "DVL maximum altitude for bottom lock, m", (0.0, 10000.0), True),
    "gps_rate_hz": (1.0, "GPS rate while fixed, Hz (decimated by truth stamp)", (0.01, 100.0), True),
    "gps_sigma_m": (1.5, "GPS horizontal noise std per axis, m", (0.0, 1000.0), True),
    "gps_vertical_sigma_m": (3.0, "GPS vertical noise std, m", (0.0, 1000.0), True),
    "gps_antenna_max_depth_m": (0.2, "antenna above water while the CB depth is below this, m", (-1.0, 10.0), True),
    "gps_fix_delay_s": (5.0, "time from surfacing to the first fix, s", (0.0, 3600.0), True),
    "yaw_bias_deg": (0.0, "constant AHRS heading bias, deg (not in the covariance)", (-10.0, 10.0), True),
    "gyro_bias_offset_deg_s": (0.0, "constant gyro bias on each axis, deg/s (added to the random bias)",
                               (-1.0, 1.0), True),
    "dvl_scale_factor": (0.0, "DVL scale-factor error k: v_dvl = (1 + k) v", (-0.1, 0.1), True),
    **ORIGIN_PARAMS,                                    # origin_lat_deg, origin_lon_deg
    **schema.table_of(PressureParams),                  # water_density, atmospheric_pressure_pa
}
