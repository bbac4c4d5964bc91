"""The observer node's parameter table (pure; format :mod:`lauv_msgs_py.core.schema`): the
entries of the dataclasses with :func:`lauv_msgs_py.core.schema.param` fields come from them
(:mod:`lauv_observer.core.params`, :class:`lauv_msgs_py.core.stamps.StampGateParams`,
:class:`lauv_msgs_py.core.pressure.PressureParams`, shared with the sensors node, and the sliding-mode gains
:class:`~lauv_observer.core.params.SteeringGains` / ``DivingGains`` under ``steering_`` / ``diving_``);
the node's own switches are :class:`ObserverNodeParams`."""
from __future__ import annotations

from dataclasses import dataclass

from lauv_msgs_py.core import schema
from lauv_msgs_py.core.errors import ParameterError
from lauv_msgs_py.core.geodesy import ORIGIN_PARAMS
from lauv_msgs_py.core.pressure import PressureParams
from lauv_msgs_py.core.schema import param
from lauv_msgs_py.core.stamps import StampGateParams

from .params import DivingGains, FaultParams, NavigationParams, ObserverParams, SteeringGains

#: the values of ``nav_mode``
NAV_MODES = ("gps", "dead_reckoning")


@dataclass(frozen=True)
class ObserverNodeParams:
    """The lauv_observer node's own switches (the estimator's parameters are
    :class:`~lauv_observer.core.params.ObserverParams`)."""

    lockstep: bool = param(False, "one nav/odometry per imu message (the lockstep protocol, "
                           "lauv_msgs_py.core.lockstep)", read_only=True)
    nav_mode: str = param("gps", "gps: use GPS fixes at the surface; dead_reckoning: ignore them")
    vehicle_file: str = param("", "vehicle YAML of the observer's model ('' = config/lauv.yaml)", read_only=True)
    imu_quaternion_tolerance: float = param(0.01, "IMU orientations whose quaternion norm differs from 1 by "
                                            "more are rejected (counted, logged), not normalised", (1e-9, 1.0))
    stamp_base_window_s: float = param(1.0, "without lockstep: depth/DVL/GPS stamps further from the "
                                       "estimate's time are rejected, s", (1e-3, 1e6), read_only=True)

    def __post_init__(self):
        if self.nav_mode not in NAV_MODES:
            raise ParameterError("nav_mode", self.nav_mode, "must be 'gps' or 'dead_reckoning'")


PARAMS = {
    **schema.table_of(ObserverNodeParams),
    **ORIGIN_PARAMS,                                    # origin_lat_deg, origin_lon_deg
    **schema.table_of(PressureParams),                  # water_density, atmospheric_pressure_pa
    # the sliding-mode observers' gains (SteeringGains / DivingGains fields, one parameter each)
    **schema.table_of(SteeringGains, "steering_"),
    **schema.table_of(DivingGains, "diving_"),
}
# the top-level ObserverParams fields, the navigation filter and the fault gates: from their
# dataclass fields (lauv_observer.core.params)
PARAMS.update(schema.table_of(ObserverParams))
PARAMS.update(schema.table_of(NavigationParams))
PARAMS.update(schema.table_of(FaultParams))

# stamp gates (lauv_msgs_py.core.stamps.StampGateParams fields)
PARAMS.update(schema.table_of(StampGateParams))
