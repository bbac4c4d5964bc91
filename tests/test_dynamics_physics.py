"""Physical behaviour of the plant against the derived figures of PARAMETERS.md."""
import math

import numpy as np
import pytest

from lauv_dynamics.core import model as mdl
from lauv_dynamics.core.model import Environment, Terms
from lauv_dynamics.core.params import VehicleParams
from lauv_dynamics.core.plant import PlantState, simulate
from lauv_dynamics.core.thruster import steady_rpm
from lauv_msgs_py.core.gnc import euler_to_rotation

pytestmark = pytest.mark.unit
P = VehicleParams.default()
PN = P.replace(B=P.W)      # neutrally buoyant variant
NO_DAMP = Terms(damping=False, lift=False)


def _x(z=10.0, **kw):
    names = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    x = np.zeros(12)
    x[2] = z
    for k, v in kw.items():
        x[names.index(k)] = v
    return x


def _zero_crossing_period(t, y):
    s = np.signbit(y)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    return 2.0 * float(np.mean(np.diff(tc)))


def test_rest_rises_and_floats_terminal_speed():
    w_ref = (-23 + math.sqrt(23 ** 2 + 4 * 80 * 1.0)) / (2 * 80)
    assert w_ref == pytest.approx(0.0384, abs=1e-4)
    t, X, _ = simulate(PlantState(x=_x(z=2.5)), [0, 0, 0], 110.0, 0.01, P, record_every=10)
    steady = (t > 15) & (t < 40)
    heave = -X[steady, 8]                                 # body heave speed (up)
    climb = -np.gradient(X[:, 2], t)[steady]              # earth-frame rise rate
    v_term, v_climb = float(np.mean(heave)), float(np.mean(climb))
    print(f"buoyancy: terminal ascent (heave) {v_term:.4f} m/s vs damping balance {w_ref:.4f} m/s "
          f"({100 * (v_term / w_ref - 1):+.2f} %); earth-frame rise {v_climb:.4f} m/s; pitch "
          f"{math.degrees(np.mean(X[steady, 4])):.2f} deg; final CB depth {X[-1, 2]:.4f} m "
          f"(floating depth {mdl.floating_depth(P):.4f} m)")
    assert v_term == pytest.approx(w_ref, rel=0.05)
    # M_w w pitches the rising hull ~4 deg nose down and it glides backwards a little: the
    # earth-frame rise rate is a few % faster than the pure heave balance
    assert v_climb == pytest.approx(w_ref, rel=0.08)
    assert np.ptp(heave) < 0.05 * w_ref                   # steady, not still accelerating
    assert X[-1, 2] == pytest.approx(mdl.floating_depth(P), abs=0.005)
    assert abs(X[-1, 8]) < 1e-3
    assert X[:, 2].min() > -0.5 * P.diameter              # never leaves the water when stopped


def test_thrown_out_of_the_water_falls_back():
    t, X, _ = simulate(PlantState(x=_x(z=0.3, w=-2.0)), [0, 0, 0], 40.0, 0.005, P, record_every=20)
    print(f"surface: thrown up at 2 m/s, highest CB at {X[:, 2].min():.3f} m, final {X[-1, 2]:.4f} m")
    assert X[:, 2].min() > -0.4
    assert X[-1, 2] == pytest.approx(mdl.floating_depth(P), abs=0.01)


@pytest.mark.parametrize("rpm,u_ref", [(900, 1.0), (1150, 1.3)])
def test_propeller_steady_speed(rpm, u_ref):
    _, X, _ = simulate(PlantState(x=_x(z=5.0)), [0, 0, rpm], 40.0, 0.01, PN, record_every=100)
    u = X[-1, 6]
    print(f"propeller: {rpm} rpm -> steady surge {u:.4f} m/s (reference {u_ref})")
    assert u == pytest.approx(u_ref, rel=0.05)
    assert abs(X[-1, 6] - X[-5, 6]) < 1e-3


def test_pitch_free_decay_period_undamped():
    T_ref = 2 * math.pi * math.sqrt((P.Iyy - P.M_qdot) / (P.z_g * P.W))
    assert T_ref == pytest.approx(6.85, abs=0.01)
    t, X, _ = simulate(PlantState(x=_x(theta=math.radians(5))), [0, 0, 0], 30.0, 0.01, PN,
                       terms=NO_DAMP)
    T = _zero_crossing_period(t, X[:, 4])
    print(f"pitch: undamped period {T:.3f} s (linearised {T_ref:.3f} s)")
    assert T == pytest.approx(T_ref, rel=0.05)


def test_pitch_overdamped_with_damping():
    t, X, _ = simulate(PlantState(x=_x(theta=math.radians(5))), [0, 0, 0], 30.0, 0.01, PN)
    th = X[:, 4]
    assert np.all(th > -1e-4)          # overdamped: no zero crossing (zeta ~ 2.5)
    assert th[-1] < 0.2 * th[0]


def test_roll_free_decay_periods():
    I = P.Ixx - P.K_pdot
    k = P.z_g * P.W
    wn = math.sqrt(k / I)
    zeta = -P.K_p / (2 * math.sqrt(k * I))
    T0 = 2 * math.pi / wn
    Td = T0 / math.sqrt(1 - zeta ** 2)
    assert T0 == pytest.approx(0.95, abs=0.01) and Td == pytest.approx(1.14, abs=0.02)
    t, X, _ = simulate(PlantState(x=_x(phi=math.radians(5))), [0, 0, 0], 8.0, 0.002, PN, terms=NO_DAMP)
    T_u = _zero_crossing_period(t, X[:, 3])
    t, X, _ = simulate(PlantState(x=_x(phi=math.radians(5))), [0, 0, 0], 4.0, 0.002, PN)
    # heavily damped (zeta ~ 0.56) and coupled to a slow, real sway mode: fit
    # phi = exp(s t) (a cos wt + b sin wt) + c exp(mu t) instead of counting zero crossings
    from scipy.optimize import curve_fit

    def f(tt, s, w, a, b, c, mu):
        return np.exp(s * tt) * (a * np.cos(w * tt) + b * np.sin(w * tt)) + c * np.exp(mu * tt)

    popt, _ = curve_fit(f, t, X[:, 3], p0=[-3.0, 2 * math.pi / Td, 0.08, 0.0, 0.0, -0.5], maxfev=20000)
    T_d = 2 * math.pi / abs(popt[1])
    print(f"roll: undamped period {T_u:.3f} s (linearised {T0:.3f}); damped {T_d:.3f} s (linearised {Td:.3f})")
    assert T_u == pytest.approx(T0, rel=0.05)
    assert T_d == pytest.approx(Td, rel=0.05)


def _circle_fit(xy):
    A = np.c_[xy, np.ones(len(xy))]
    b = -(xy ** 2).sum(axis=1)
    D, E, F = np.linalg.lstsq(A, b, rcond=None)[0]
    return math.sqrt(D * D / 4 + E * E / 4 - F)


def test_rudder_sign_and_turning_diameter():
    rpm = steady_rpm(1.2, P)
    rud = math.radians(15)
    t, X, _ = simulate(PlantState(x=_x(u=1.2)), [rud, 0, rpm], 100.0, 0.01, PN, record_every=10)
    r = X[-1, 11]
    assert r < 0 and X[-1, 5] < X[0, 5] - 1.0        # +rudder: heading decreases (turns to port)
    radius = _circle_fit(X[t > 50][:, :2])
    U = math.hypot(X[-1, 6], X[-1, 7])
    print(f"turning: 15 deg rudder at 1.2 m/s ({rpm:.0f} rpm): steady rate {math.degrees(r):.2f} deg/s, "
          f"speed {U:.3f} m/s, diameter {2 * radius:.2f} m (2U/r = {2 * U / abs(r):.2f} m)")
    assert 2 * radius == pytest.approx(2 * U / abs(r), rel=0.03)
    assert 4.0 < 2 * radius < 40.0
    _, Xm, _ = simulate(PlantState(x=_x(u=1.2)), [-rud, 0, rpm], 20.0, 0.01, PN, record_every=100)
    assert Xm[-1, 11] > 0                             # and the other way round


def test_elevator_sign_nose_down():
    rpm = steady_rpm(1.2, P)
    _, X, _ = simulate(PlantState(x=_x(u=1.2)), [0, math.radians(10), rpm], 5.0, 0.01, PN, record_every=10)
    print(f"elevator: +10 deg for 5 s -> pitch {math.degrees(X[-1, 4]):.2f} deg, depth change {X[-1, 2] - 10:.2f} m")
    assert X[-1, 4] < -math.radians(2)            # nose down
    _, X, _ = simulate(PlantState(x=_x(u=1.2)), [0, -math.radians(10), rpm], 5.0, 0.01, PN, record_every=10)
    assert X[-1, 4] > math.radians(2)             # nose up


def _ground_velocity(x):
    return euler_to_rotation(*x[3:6]) @ x[6:9]


def test_current_drift_converges_to_current():
    vc = np.array([0.2, 0.4, 0.0])
    env = Environment(current_ned=vc)
    _, X, _ = simulate(PlantState(x=_x()), [0, 0, 0], 60.0, 0.01, PN, env, record_every=100)
    vg = _ground_velocity(X[-1])
    print(f"current: drifting ground velocity {vg.round(5)} vs current {vc}")
    np.testing.assert_allclose(vg, vc, atol=2e-3)


def test_current_adds_to_water_velocity():
    rpm = steady_rpm(1.2, P)
    vc = np.array([0.0, 0.5, 0.0])       # flowing east, across a northward track
    x0 = _x(u=1.2)
    x0c = x0.copy()
    x0c[7] = 0.5                         # same water-relative start: nu_r = nu - R^T v_c = x0
    _, Xc, _ = simulate(PlantState(x=x0c), [0, 0, rpm], 30.0, 0.01, PN, Environment(current_ned=vc), record_every=100)
    _, X0, _ = simulate(PlantState(x=x0), [0, 0, rpm], 30.0, 0.01, PN, record_every=100)
    # the water-relative motion is the same as in calm water (irrotational, uniform current)
    vg_c, vg_0 = _ground_velocity(Xc[-1]), _ground_velocity(X0[-1])
    print(f"current: ground velocity {vg_c.round(4)} = water velocity {vg_0.round(4)} + current {vc}")
    np.testing.assert_allclose(vg_c, vg_0 + vc, atol=1e-3)
    np.testing.assert_allclose(Xc[-1, 3:6], X0[-1, 3:6], atol=1e-3)
    assert np.linalg.norm(vg_c) == pytest.approx(math.hypot(np.linalg.norm(vg_0), 0.5), rel=1e-3)


def test_surface_running_stays_level():
    # sliced-hull buoyancy: a bow out of the water pitches back; without it the Munk moment
    # would pitch the surfaced vehicle up (CB pinned at the waterline)
    Be, xb = mdl.buoyancy(P, mdl.floating_depth(P), math.radians(2))
    assert Be < P.W and xb < 0.0                      # bow up: buoyancy lost forward
    x = PlantState.at_rest_surface(p=P).x.copy()
    x[6], x[4] = 1.2, math.radians(8)
    t, X, _ = simulate(PlantState(x=x), [0, 0, steady_rpm(1.2, P)], 20.0, 0.005, P, record_every=20)
    print(f"surface running: pitch 8 deg -> {math.degrees(X[-1, 4]):.3f} deg after 20 s, "
          f"CB depth in [{X[:, 2].min():.4f}, {X[:, 2].max():.4f}] m")
    assert abs(X[-1, 4]) < math.radians(0.5)
    assert -0.075 < X[:, 2].min() and X[:, 2].max() < 0.2
    assert X[-1, 6] == pytest.approx(1.2, rel=0.01)
