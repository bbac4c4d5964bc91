"""The simulator and sensors nodes' parameters (pure): typed frozen dataclasses whose fields carry
their parameter entries (:func:`lauv_msgs_py.core.schema.param`), and the tables built from them
(format :mod:`lauv_msgs_py.core.schema`).

lauv_sensors: its switches (:class:`SensorsSwitches`), the suite (:class:`lauv_dynamics.core.sensors.SensorParams`,
with the noise figures shared with the observer, :class:`lauv_msgs_py.core.sensornoise.SensorNoise`), the
NED origin (:class:`lauv_msgs_py.core.geodesy.OriginParams`) and the pressure model
(:class:`lauv_msgs_py.core.pressure.PressureParams`), the last three shared with the observer.
"""
from __future__ import annotations

from dataclasses import dataclass

from lauv_msgs_py.core import schema
from lauv_msgs_py.core.geodesy import ORIGIN_PARAMS
from lauv_msgs_py.core.pressure import PressureParams
from lauv_msgs_py.core.schema import param

from .sensors import SensorParams

_BIG = 1.0e9


@dataclass(frozen=True)
class SimulatorNodeParams:
    """The lauv_simulator node's parameters (units in the descriptions; the node reads them as
    name -> value, :class:`lauv_dynamics.core.simulator.SimulatorCore`)."""

    vehicle_file: str = param("", "vehicle YAML (config/lauv.yaml format); '' = config/lauv.yaml itself",
                              read_only=True)
    control_rate_hz: float = param(50.0, "control/publish rate: /clock and truth/odometry per period, Hz",
                                   (1.0, 1000.0), read_only=True)
    physics_rate_hz: float = param(200.0, "RK4 rate, Hz; an integer multiple of control_rate_hz", (1.0, 10000.0),
                                   read_only=True)
    lockstep: bool = param(False, "wait for the commands of each period (see module doc)", read_only=True)
    lockstep_gate: bool = param(False, "in lockstep also wait for lockstep/ack == k", read_only=True)
    lockstep_timeout_s: float = param(5.0, "wall time to wait for commands/ack in lockstep, s", (0.001, 3600.0))
    lockstep_min_subscribers: int = param(1, "lockstep: matched truth/odometry and /clock subscribers needed "
                                          "before truth 0 (a late subscriber misses the first periods)", (1, 100),
                                          read_only=True)
    lockstep_startup_timeout_s: float = param(30.0, "lockstep: wall time to wait for matched peers before truth "
                                              "0, s", (0.0, 3600.0), read_only=True)
    speed_factor: float = param(1.0, "pacing without lockstep: 1 = real time, 0 = as fast as possible",
                                (0.0, 1000.0))
    seed: int = param(0, "seed of the plant's random generators (uncertainty, current, disturbance)",
                      (0, 2**31 - 1), read_only=True)
    uncertainty: float = param(0.0, "relative perturbation of added mass, damping, lift, fin gains (uniform +/-)",
                               (0.0, 0.9), read_only=True)
    current_speed_mps: float = param(0.0, "mean ocean current speed, m/s", (0.0, 5.0))
    current_direction_deg: float = param(0.0, "compass direction the current flows TOWARD, deg (90 = to the east)",
                                         (-720.0, 720.0))
    current_tau_s: float = param(0.0, "Gauss-Markov time constant of the current, s (0 = constant)", (0.0, 1.0e6),
                                 read_only=True)
    current_speed_sigma_mps: float = param(0.0, "stationary std of the current speed, m/s", (0.0, 5.0),
                                           read_only=True)
    current_direction_sigma_deg: float = param(0.0, "stationary std of the current direction, deg", (0.0, 180.0),
                                               read_only=True)
    disturbance_kind: str = param("none", "additive body-frame disturbance: none|constant|sinusoidal|random|step",
                                  read_only=True)
    disturbance_amplitude: list = param([0.0] * 6, "disturbance amplitude [X, Y, Z, K, M, N], N and N m (FRD)",
                                        read_only=True)
    disturbance_period_s: float = param(20.0, "sinusoidal disturbance period, s", (0.01, 1.0e6), read_only=True)
    disturbance_tau_s: float = param(30.0, "random disturbance correlation time, s", (0.01, 1.0e6), read_only=True)
    disturbance_start_s: float = param(0.0, "step disturbance switch-on time (simulated), s", (0.0, 1.0e6),
                                       read_only=True)
    start_at_surface: bool = param(True, "start at rest floating at the surface (initial_depth_m ignored)",
                                   read_only=True)
    initial_north_m: float = param(0.0, "initial north position, m", (-_BIG, _BIG), read_only=True)
    initial_east_m: float = param(0.0, "initial east position, m", (-_BIG, _BIG), read_only=True)
    initial_depth_m: float = param(0.0, "initial depth of the CB, m (positive down)", (-1.0, 1000.0), read_only=True)
    initial_roll_deg: float = param(0.0, "initial roll, deg", (-80.0, 80.0), read_only=True)
    initial_pitch_deg: float = param(0.0, "initial pitch, deg (nose up positive)", (-80.0, 80.0), read_only=True)
    initial_heading_deg: float = param(0.0, "initial compass heading, deg (0 = north)", (-720.0, 720.0),
                                       read_only=True)
    initial_surge_mps: float = param(0.0, "initial surge speed through the water (body x), m/s; the vehicle "
                                     "starts drifting with the current", (-5.0, 5.0), read_only=True)


@dataclass(frozen=True)
class SensorsSwitches:
    """The lauv_sensors node's own switches (the suite's parameters are :class:`SensorParams`)."""

    lockstep: bool = param(False, "lockstep protocol flag (no effect: output is always driven by truth)",
                           read_only=True)
    seed: int = param(0, "seed of the sensor noise generator", (0, 2**31 - 1), read_only=True)
    noise: bool = param(True, "sensor noise on (false = exact sensors, zero covariances)", read_only=True)


#: lauv_simulator
SIMULATOR_PARAMS = schema.table_of(SimulatorNodeParams)

#: lauv_sensors
SENSORS_PARAMS = {
    **schema.table_of(SensorsSwitches),
    **schema.table_of(SensorParams),
    **ORIGIN_PARAMS,                                    # origin_lat_deg, origin_lon_deg
    **schema.table_of(PressureParams),                  # water_density, atmospheric_pressure_pa
}
