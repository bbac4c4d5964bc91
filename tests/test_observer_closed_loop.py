"""Issue 5 "must show": the estimator against the lauv_dynamics plant and sensor models in-process.

The vehicle is steered by a PD on the TRUE state (lauv_observer.core.closed_loop.pd_on_truth),
so the figures are the observer's own. Scenarios as docs/design.md / config/scenarios: heading
schedule 0/90/-45/180 deg at 1.2 m/s, 2 m deep; pitch schedule +10/-10/0 deg from 25 m;
scenario 2 = plant perturbed +/-20 % (uncertainty.perturb, seeds 1..6, noise seed 100 + seed),
scenario 3 = 0.5 m/s current towards east (across the initial northward track). Default sensor
noise (lauv_dynamics.core.sensors.SensorParams()).

The default observer is the SMO with steering adaptation (``steering_adapt`` true: the issue-17
decision over 50 +-20 % plants, docs/observer_decision.md, ``lauv_observer.core.decision``). Its
variants come from ``decision.observer_configs``: ``smo_plain`` (adaptation off, the default
before that decision), the plain Luenberger observer (switching 0, adaptation off), the adapted
Luenberger observer (switching 0, adaptation on) and the LPF derivative. Measured (95 s heading
schedule, yaw-rate RMS deg/s, seeds 1..6): default SMO 0.192/0.143/0.143/0.146/0.178/0.137;
SMO without adaptation 0.219/0.145/0.233/0.237/0.342/0.160 (seed 5 misses 0.3: strict xfail);
plain Luenberger 0.256/0.198/0.561/0.521/0.971/0.261; LPF derivative 1.76-1.93; adapted
Luenberger lower than the default on seeds 1, 2, 3, 4, 6 (0.183/0.088/0.094/0.093/0.080, strict
xfails) but 0.209 on seed 5, so the default has the lowest worst case of the six, which is the
decision's criterion (judged over 50 seeds there).
"""
import math
from dataclasses import replace

import numpy as np
import pytest

from lauv_dynamics.core import reduced, sensors
from lauv_dynamics.core.model import Environment
from lauv_dynamics.core.params import VehicleParams
from lauv_msgs_py.core.gnc import STEER_PSI, STEER_R
from lauv_observer.core import closed_loop as cl
from lauv_observer.core import decision
from lauv_observer.core.baselines import DerivativeBaseline
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = pytest.mark.unit

P = VehicleParams.default()
CFG = ObserverParams()                     # the shipped default (steering adaptation on)
VARIANTS = decision.observer_configs(CFG)  # smo (no adaptation), smo_adapt, luenberger, luenberger_adapt
#: the comparison run of every scenario-2 heading seed: name -> config (plus the LPF derivative)
COMPARE = {"smo": CFG, "smo_plain": VARIANTS["smo"], "luenberger": VARIANTS["luenberger"],
           "luenberger_adapt": VARIANTS["luenberger_adapt"]}
DEG = np.degrees
SUBSTEPS = 2   # physics at 100 Hz (RK4) under the 50 Hz loop: keeps the suite fast


def _x0(depth, heading=0.0, u=1.2):
    x = np.zeros(12)
    x[2], x[5], x[6] = depth, heading, u
    return x


def _simulate(scenario: str, schedule: str, configs: dict, seed: int = 1, baselines: bool = False):
    """(run, plant): the issue's scenario (2: +-20 % plant of ``seed``, 3: current) and schedule,
    one Estimator per ``configs`` entry (name -> ObserverParams), plus the LPF-derivative baseline
    if ``baselines``; default sensor noise, noise seed 100 + seed."""
    plant = decision.plant_for_seed(seed, 0.2, P) if scenario == "2" else P
    env = Environment(current_ned=np.array([0.0, 0.5, 0.0])) if scenario == "3" else None
    sched, x0 = ((cl.heading_schedule(), _x0(2.0)) if schedule == "heading"
                 else (cl.pitch_schedule(), _x0(25.0)))
    if env is not None:
        x0[7] = 0.5   # cruising in the current: ground sway = current, water-relative sway 0
    ests = {}
    for name, cfg in configs.items():
        E = Estimator(P, cfg)
        ests[name] = (E, E.initial(eta=x0[:6], u=1.2))
    if baselines:
        for tau in (0.3,):
            D = DerivativeBaseline(Estimator(P, CFG), tau)
            ests[f"lpf_derivative_{tau}s"] = (D, D.initial(eta=x0[:6], u=1.2))
    rng = np.random.default_rng(100 + seed)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(plant, sched, 95.0, ests, suite, rng, env=env, x0=x0, substeps=SUBSTEPS,
                      record_cov=True)
    return run, plant


def _run(scenario: str, schedule: str, with_baselines: bool = False, seed: int = 1):
    """{name: RMS errors} (the default's with its yaw-rate variance ratio), and for the default
    its final adapted parameters, their sigma and the plant's errors along them."""
    configs = COMPARE if with_baselines else {"smo": CFG}
    run, plant = _simulate(scenario, schedule, configs, seed, baselines=with_baselines)
    out = {k: cl.rms_errors(run, k) for k in run.est}
    m = run.t >= 5.0
    err_r = run.est["smo"][m, 11] - run.truth[m, 11]
    out["smo"]["yaw_rate_var_ratio"] = float(np.mean(run.extra["var"]["smo"][m, 1]) / np.mean(err_r ** 2))
    fin = run.extra["final_states"]["smo"]
    adapt = {"theta": fin.steering.adapt, "sigma": np.sqrt(np.diag(fin.steering.P_adapt)), "true": _effective_errors(plant)}
    return out, adapt


SEEDS = (1, 2, 3, 4, 5, 6)
#: seeds where the SMO WITHOUT adaptation misses the yaw-rate bound (measured, see module doc)
PLAIN_RATE_BOUND_MISSED = {5}
#: seeds where the adapted Luenberger baseline (the default with switching 0) is lower than the
#: default (measured: an adapted model leaves the switching term little to do)
ADAPTED_NOT_LOWEST = {1, 2, 3, 4, 6}


@pytest.fixture(scope="module")
def adapted():
    """seed -> the default's adaptation at the end of the scenario-2 heading run."""
    return {}


@pytest.fixture(scope="module")
def figures(adapted):
    out = {}
    for seed in SEEDS:
        out[("2", "heading", seed)], adapted[seed] = _run("2", "heading", with_baselines=True, seed=seed)
        out[("2", "pitch", seed)] = _run("2", "pitch", seed=seed)[0]
    out[("3", "heading", 1)] = _run("3", "heading")[0]
    out[("3", "pitch", 1)] = _run("3", "pitch")[0]
    print("\nobserver RMS errors (estimate - truth), default sensor noise:")
    for (sc, sched, seed), res in out.items():
        for name, r in res.items():
            print(f"  scenario {sc} {sched:7s} seed {seed} {name:22s} yaw {r['yaw_rms_deg']:.3f} deg  "
                  f"yaw rate {r['yaw_rate_rms_deg_s']:.3f} deg/s  pitch {r['pitch_rms_deg']:.3f} deg  "
                  f"pitch rate {r['pitch_rate_rms_deg_s']:.3f} deg/s"
                  + (f"  reported/empirical yaw-rate variance {r['yaw_rate_var_ratio']:.2f}"
                     if "yaw_rate_var_ratio" in r else ""))
    for seed, f in adapted.items():
        print(f"  seed {seed}: default's adapted (fin, damping) {f['theta'][0]:+.3f}, {f['theta'][1]:+.3f} "
              f"(sigma {f['sigma'][0]:.3f}, {f['sigma'][1]:.3f}); plant {f['true'][0]:+.3f}, {f['true'][1]:+.3f}")
    return out


def _seed_params(bad: set, why: str):
    return [pytest.param(s, marks=pytest.mark.xfail(strict=True, reason=why)) if s in bad else s
            for s in SEEDS]


@pytest.mark.parametrize("turn", [False, True], ids=["straight", "turn"])
def test_convergence_from_20_deg_and_5_deg_s_error_noise_free(turn):
    """Estimates enter 0.5 deg / 0.2 deg/s within 5 s and stay (20 s at 1.2 m/s), on a straight
    run and in the docs/design.md 0 -> 90 deg heading step started at t = 0 (saturated turn)."""
    x0 = _x0(2.0)
    sched = cl.Schedule(heading=((0.0, math.radians(90.0)),)) if turn else cl.Schedule()
    E = Estimator(P, CFG)
    s0 = E.initial(eta=x0[:6], u=1.2)
    steer = s0.steering.x.copy()
    steer[STEER_PSI] += math.radians(20.0)
    steer[STEER_R] += math.radians(5.0)
    s0 = replace(s0, steering=replace(s0.steering, x=steer))
    rng = np.random.default_rng(0)
    suite = cl.SensorSuite(sensors.SensorParams(noise_scale=0.0), rng)
    run = cl.simulate(P, sched, 20.0, {"smo": (E, s0)}, suite, rng, x0=x0,
                      substeps=SUBSTEPS)
    e = run.est["smo"] - run.truth
    yaw_err = np.abs(DEG((e[:, 5] + np.pi) % (2 * np.pi) - np.pi))
    rate_err = np.abs(DEG(e[:, 11]))
    out = (yaw_err > 0.5) | (rate_err > 0.2)
    t_in = run.t[np.nonzero(out)[0][-1] + 1] if out.any() else run.t[0]
    after = run.t >= 5.0
    print(f"\nconvergence ({'turn' if turn else 'straight'}): in band from t = {t_in:.2f} s; after 5 s max yaw error "
          f"{yaw_err[after].max():.3f} deg, max yaw-rate error {rate_err[after].max():.3f} deg/s")
    assert t_in <= 5.0


def test_default_is_the_decided_observer():
    """The shipped default is the SMO with steering adaptation (docs/observer_decision.md)."""
    assert CFG == VARIANTS["smo_adapt"] and CFG.steering.adapt and CFG.steering.switching_scale > 0.0


@pytest.mark.parametrize("seed", SEEDS)
def test_rms_errors_under_heading_schedule_scenario_2(figures, seed):
    r = figures[("2", "heading", seed)]["smo"]
    assert r["yaw_rms_deg"] <= 0.5
    assert r["pitch_rms_deg"] <= 0.5
    assert r["yaw_rate_rms_deg_s"] <= 0.3


@pytest.mark.parametrize("seed", _seed_params(PLAIN_RATE_BOUND_MISSED, "yaw-rate RMS 0.342 > 0.3 deg/s (measured)"))
def test_smo_without_adaptation_scenario_2(figures, seed):
    """The SMO without adaptation (the default before the issue-17 decision) misses the
    yaw-rate bound on the most perturbed plant, and is below the plain Luenberger observer."""
    r = figures[("2", "heading", seed)]
    assert r["smo_plain"]["yaw_rms_deg"] <= 0.5 and r["smo_plain"]["pitch_rms_deg"] <= 0.5
    assert r["smo_plain"]["yaw_rate_rms_deg_s"] < r["luenberger"]["yaw_rate_rms_deg_s"]
    assert r["smo_plain"]["yaw_rate_rms_deg_s"] <= 0.3


def test_rms_errors_under_heading_schedule_scenario_3(figures):
    r = figures[("3", "heading", 1)]["smo"]
    assert r["yaw_rms_deg"] <= 0.5
    assert r["pitch_rms_deg"] <= 0.5
    assert r["yaw_rate_rms_deg_s"] <= 0.3


@pytest.mark.parametrize("key", [("2", "pitch", s) for s in SEEDS] + [("3", "pitch", 1)],
                         ids=lambda k: f"scenario{k[0]}-seed{k[2]}")
def test_rms_errors_under_pitch_schedule(figures, key):
    r = figures[key]["smo"]
    assert r["pitch_rms_deg"] <= 0.5
    assert r["yaw_rms_deg"] <= 0.5
    assert r["yaw_rate_rms_deg_s"] <= 0.3


@pytest.mark.parametrize("seed", SEEDS)
def test_yaw_rate_covariance_honest_scenario_2(figures, seed):
    """Reported yaw-rate variance (propagated, with the model-error noise F^2 T) not below a third
    of the empirical one (not over-confident) and at most 3.5 times it, on every +-20 % plant
    (measured with the default's adaptation 0.95/1.67/2.04/2.03/1.14/1.87, t >= 5 s; without
    it 1.34/3.03/1.30/1.33/0.67/2.54)."""
    ratio = figures[("2", "heading", seed)]["smo"]["yaw_rate_var_ratio"]
    assert 1.0 / 3.0 <= ratio <= 3.5


BASELINES = ("luenberger", "luenberger_adapt", "lpf_derivative_0.3s")


@pytest.mark.parametrize("seed", SEEDS)
def test_smo_yaw_rate_below_plain_luenberger_and_lpf_scenario_2(figures, seed):
    res = figures[("2", "heading", seed)]
    smo = res["smo"]["yaw_rate_rms_deg_s"]
    others = {k: v["yaw_rate_rms_deg_s"] for k, v in res.items() if k != "smo"}
    print(f"\nyaw-rate RMS, scenario 2 seed {seed}: smo {smo:.3f} deg/s vs "
          + ", ".join(f"{k} {v:.3f}" for k, v in others.items()))
    assert smo < others["luenberger"] and smo < others["lpf_derivative_0.3s"]


def test_smo_lowest_worst_case_yaw_rate_scenario_2(figures):
    """The decision's criterion on these six seeds: the default's largest yaw-rate RMS below
    each baseline's largest (seed by seed the adapted Luenberger is lower on five of them)."""
    worst = {k: max(figures[("2", "heading", s)][k]["yaw_rate_rms_deg_s"] for s in SEEDS)
             for k in ("smo",) + BASELINES}
    print("\nworst yaw-rate RMS over seeds 1..6: " + ", ".join(f"{k} {v:.3f}" for k, v in worst.items()))
    assert all(worst["smo"] < worst[b] for b in BASELINES)


def test_start_at_rest_drifting_in_a_current_no_false_yaw_rate():
    """As in the graph (`lauv run` current scenarios): the vehicle starts at rest in the water,
    drifting east with a 0.5 m/s current, and the first IMU sample comes before the first DVL.
    The first DVL's ground velocity is shared between water-relative velocity and current by
    their variances (Estimator._split_first_dvl). Measured 0-5 s: yaw-rate error RMS 0.31 deg/s,
    max |r_hat| 0.76 deg/s (true r = 0), ground-sway error 0.042 m/s over 3-5 s (without the
    adaptation 0.34 deg/s, 0.64 deg/s, 0.044 m/s); putting the whole
    ground velocity into the water-relative sway gave 2.8 deg/s RMS over the first second, max 5.0
    deg/s, 0.15 m/s."""
    x0 = _x0(2.0, u=0.0)
    x0[7] = 0.5
    env = Environment(current_ned=np.array([0.0, 0.5, 0.0]))
    E = Estimator(P, CFG)

    def hook(k, t, samples):
        if k == 0:
            samples = dict(samples)
            samples.pop("dvl", None)
        return samples

    rng = np.random.default_rng(3)
    suite = cl.SensorSuite(sensors.SensorParams(), rng)
    run = cl.simulate(P, cl.heading_schedule(), 6.0, {"smo": (E, E.initial(eta=x0[:6], u=0.0))}, suite, rng,
                      env=env, x0=x0, substeps=SUBSTEPS, hooks=hook)
    e = run.est["smo"] - run.truth
    m = run.t < 5.0
    rms = DEG(float(np.sqrt(np.mean(e[m, 11] ** 2))))
    r_max = DEG(float(np.max(np.abs(run.est["smo"][m, 11]))))
    late = (run.t >= 3.0) & (run.t < 5.0)
    sway = float(np.sqrt(np.mean(e[late, 7] ** 2)))
    print(f"\nstart in current: yaw-rate RMS {rms:.3f} deg/s, max |r_hat| {r_max:.2f} deg/s, "
          f"ground-sway error (3-5 s) {sway:.3f} m/s")
    assert float(np.max(np.abs(DEG(run.truth[m, 11])))) < 0.05
    assert rms <= 0.5 and r_max <= 1.0
    assert sway <= 0.1


# ------------------------------------------------------------ steering adaptation (the default)
def _effective_errors(plant) -> tuple:
    """The plant's relative errors along the two adapted directions: the rudder's yaw
    acceleration (g[1] of reduced.steering_accel, with the plant's own inertia) and the yaw
    damping moment (N_r + N_ur u) r + N_rr |r| r at 1.2 m/s, 20 deg/s."""
    u, r = 1.2, math.radians(20.0)
    g_true, g_nom = (reduced.steering_accel(0.0, 0.0, u, q)[1][1] for q in (plant, P))

    def damp(q):
        return (q.N_r + q.N_ur * u) * r + q.N_rr * abs(r) * r
    return g_true / g_nom - 1.0, damp(plant) / damp(P) - 1.0


@pytest.mark.parametrize("seed", SEEDS)
def test_adaptation_excited_on_every_seed(figures, adapted, seed):
    """The turns excite both adapted parameters: their sigma falls from the prior
    0.2/sqrt(3) = 0.115 to 0.039-0.063 (measured)."""
    assert np.all(adapted[seed]["sigma"] < 0.07)


def test_adaptation_identifies_the_most_perturbed_plant(figures, adapted):
    """Seed 5 (the plant the SMO without adaptation misses 0.3 deg/s on): rudder effectiveness +15.6 %
    and yaw damping -9.3 % along the adapted directions; estimated +14.5 % and -8.9 % (sigma
    5.1 % and 3.9 %). Only there do the two parameters carry nearly all of the model error; on
    other seeds they also absorb the unadapted coefficients (sway, Munk moment), so they are not
    compared with the plant there (seed 2: plant -4.7 %, -7.4 %; estimated +5.2 %, +1.6 %)."""
    f = adapted[5]
    assert np.all(np.abs(f["theta"] - np.asarray(f["true"])) <= 2.0 * f["sigma"])


@pytest.mark.parametrize("seed", _seed_params(
    ADAPTED_NOT_LOWEST, "measured: the adapted Luenberger baseline is lower on this seed"))
def test_adapted_smo_against_adapted_luenberger(figures, seed):
    rms = figures[("2", "heading", seed)]
    assert rms["smo"]["yaw_rate_rms_deg_s"] < rms["luenberger_adapt"]["yaw_rate_rms_deg_s"]
