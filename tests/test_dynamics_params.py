"""VehicleParams: defaults equal config/lauv.yaml; bad keys, signs, values are rejected by name."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from lauv_dynamics.core.params import (FIELD_NAMES, VehicleParams, load_vehicle, mass_matrix,
                                        params_from_mapping)
from lauv_dynamics.core.uncertainty import UNCERTAIN_FIELDS, perturb, perturbation_factors
from lauv_msgs_py.core.errors import ParameterError

pytestmark = pytest.mark.unit
YAML = Path(__file__).resolve().parents[1] / "config" / "lauv.yaml"


def _mapping():
    return yaml.safe_load(YAML.read_text())["vehicle"]


def test_default_equals_yaml():
    assert load_vehicle(YAML) == VehicleParams.default()


def test_yaml_has_every_field_with_a_source_comment():
    text = YAML.read_text()
    for name in FIELD_NAMES:
        key = {"fin_max_rad": "fin_max_deg", "fin_rate_max_rad_s": "fin_rate_max_deg_s"}.get(name, name)
        line = next(l for l in text.splitlines() if l.strip().startswith(key + ":"))
        assert "#" in line, f"{key} has no comment"


def test_totals_match_sources():
    p = VehicleParams.default()
    M = mass_matrix(p)
    np.testing.assert_allclose(np.diag(M), [19, 34, 34, 0.04, 2.1, 2.1])
    np.testing.assert_allclose(M, M.T)
    assert p.fin_max_rad == pytest.approx(math.radians(25))
    assert p.B - p.W == pytest.approx(1.0)


@pytest.mark.parametrize("key", ["X_u", "Z_ww", "M_qdot"])
def test_positive_damping_or_added_mass_rejected(key):
    d = _mapping()
    d[key] = abs(d[key]) + 1.0
    with pytest.raises(ParameterError, match=key):
        params_from_mapping(d)


def test_missing_unknown_nonfinite_keys():
    d = _mapping()
    del d["Y_uv"]
    with pytest.raises(ParameterError, match="Y_uv"):
        params_from_mapping(d)
    d = _mapping()
    d["X_uuu"] = 1.0
    with pytest.raises(ParameterError, match="X_uuu"):
        params_from_mapping(d)
    d = _mapping()
    d["N_r"] = float("nan")
    with pytest.raises(ParameterError, match="N_r"):
        params_from_mapping(d)
    d = _mapping()
    d["m"] = "heavy"
    with pytest.raises(ParameterError, match="'m'"):
        params_from_mapping(d)
    d = _mapping()
    del d["fin_max_deg"]
    with pytest.raises(ParameterError, match="fin_max_deg"):
        params_from_mapping(d)


def test_non_positive_definite_mass_rejected():
    # off-diagonal m*z_g coupling larger than the diagonal makes M indefinite
    with pytest.raises(ParameterError, match="'z_g'.*positive definite"):
        VehicleParams(z_g=2.0, Ixx=0.001, Iyy=0.001, K_pdot=0.0, M_qdot=0.0)


def test_weight_consistency():
    with pytest.raises(ParameterError, match="'W'"):
        VehicleParams(W=150.0)


def test_perturb_seeded_bounded_sign_preserving():
    p = VehicleParams.default()
    a = perturb(p, 0.2, np.random.default_rng(7))
    b = perturb(p, 0.2, np.random.default_rng(7))
    c = perturb(p, 0.2, np.random.default_rng(8))
    assert a == b and a != c
    f = perturbation_factors(p, a)
    assert set(f) == set(UNCERTAIN_FIELDS)
    vals = np.array([v for k, v in f.items() if getattr(p, k) != 0.0])
    assert np.all(vals >= 0.8) and np.all(vals <= 1.2) and vals.std() > 0.05
    assert a.m == p.m and a.Iyy == p.Iyy and a.T_nn == p.T_nn
    with pytest.raises(ParameterError, match="relative"):
        perturb(p, 1.5, np.random.default_rng(0))
