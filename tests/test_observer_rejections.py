"""Observer input faults are never silent: a non-unit IMU quaternion is rejected (not
normalised) and counted; a GPS position reset after consecutive out-of-gate fixes is a WARN with
the jump size and counted; rejections per topic and reason in the exit summary."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lauv_msgs_py import converters as conv


def _imu(t, q=None):
    msg = conv.imu_from_euler_rates([0.0, 0.0, 0.5], [0.0, 0.0, 0.0], t)
    if q is not None:
        msg.orientation.w, msg.orientation.x, msg.orientation.y, msg.orientation.z = q
    return msg


@pytest.mark.unit
@pytest.mark.faults
def test_converter_rejects_a_non_unit_quaternion_only_with_a_tolerance():
    bad = _imu(0.0, (4.0, 3.0, 0.0, 0.0))                # norm 5: a 73.7 deg roll once normalised
    with pytest.raises(conv.ConversionError, match=conv.NON_UNIT_QUATERNION):
        conv.imu_to_arrays(bad, quat_tol=0.01)
    roll = conv.imu_to_arrays(bad).euler[0]              # without a tolerance: normalised (as before)
    assert math.degrees(abs(roll)) == pytest.approx(73.74, abs=0.01)
    near = _imu(0.0)
    near.orientation.w *= 1.001                          # |norm - 1| < 0.01: accepted
    assert conv.imu_to_arrays(near, quat_tol=0.01).euler is not None


@pytest.mark.unit
@pytest.mark.faults
def test_navigation_reset_counts_and_measures_the_jump():
    from lauv_observer.core import navigation as nav
    from lauv_observer.core.params import NavigationParams

    p = NavigationParams()
    s = nav.NavState.initial(np.zeros(2), p)
    for _ in range(p.gps_reset_count - 1):
        s, ok = nav.update_gps(s, np.array([500.0, 0.0]), p)
        assert not ok and s.position_resets == 0
    s, ok = nav.update_gps(s, np.array([500.0, 0.0]), p)
    assert ok and s.position_resets == 1 and s.last_reset_jump_m == pytest.approx(500.0, abs=1e-6)
    np.testing.assert_allclose(s.position, [500.0, 0.0])


@pytest.mark.ros
@pytest.mark.faults
def test_observer_rejects_counts_and_logs(rclpy_context, capfd):
    from rclpy.parameter import Parameter

    from lauv_observer.nodes.observer import ObserverNode

    node = ObserverNode(context=rclpy_context, parameter_overrides=[
        Parameter("lockstep", value=True), Parameter("nav_mode", value="gps")])
    try:
        node._on_imu(_imu(0.02, (4.0, 3.0, 0.0, 0.0)))
        assert node.state is None                       # never initialised from it
        node._on_imu(_imu(0.04))
        assert node.state is not None and math.isclose(node.state.t, 0.04)
        node._on_imu(_imu(0.06, (0.0, 0.0, 0.0, 2.0)))
        roll = conv.eta_nu_from_odometry(conv.odometry_from_eta_nu(*node.est.output(node.state)[:2], 0.0))[0][3]
        assert abs(roll) < 1e-6                          # the bad attitude never reached the estimate
        assert node.rejections.counts[("imu", conv.NON_UNIT_QUATERNION)] == 2
        node._on_imu(_imu(0.06, (math.nan, 0.0, 0.0, 1.0)))   # a new reason inside the window
        assert node.rejections.counts[("imu", "invalid")] == 1
        # GPS 500 m away for 20 fixes: after gps_reset_count the position resets, WARN + count
        t = 0.06
        for _ in range(20):
            t += 0.02
            node._on_imu(_imu(t))
            node._on_gps(conv.navsatfix_from_ned([500.0, 0.0, 0.0], t, node.origin))
        assert node.counts["gps_resets"] == 1
        eta = node.est.output(node.state)[0]
        assert eta[0] == pytest.approx(500.0, abs=1.0)
        summary = node.summary()
        assert "gps position resets 1" in summary and "imu: 1 invalid, 2 non-unit quaternion" in summary
        assert "gps: 5 out of gate" in summary
    finally:
        node.destroy_node()
    err = capfd.readouterr().err
    assert "non-unit quaternion (norm 5" in err, err
    assert "non-unit quaternion (norm 2" not in err       # the repeat within 5 s: counted only
    assert "(1 invalid so far)" in err                    # the new reason: logged at once
    jump = [ln for ln in err.splitlines() if "position reset after 5 consecutive" in ln]
    assert len(jump) == 1 and "jumped 500." in jump[0] and " m " in jump[0]
    assert "gps fix rejected: further than gps_gate_m = 25 m" in err
