"""The real-time observer designs its gain families at start (``Estimator.warm_up``): the same
gains as designed on first use, and afterwards no estimate needs a new pole placement."""
import numpy as np
import pytest

from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core import smo
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = pytest.mark.unit


def test_warm_up_gives_the_first_use_gains_and_leaves_nothing_to_design(monkeypatch):
    p, cfg = VehicleParams.default(), ObserverParams()
    smo._family_cached.cache_clear()
    lazy = {(k, u, i): smo._family_cached(k, smo.quantise_speed(u), p, g)[i].K.copy()
            for k, g in (("steering", cfg.steering), ("diving", cfg.diving)) for u in (0.0, 0.6, 1.2)
            for i in (0, 1, 3)}
    smo._family_cached.cache_clear()
    n = Estimator(p, cfg).warm_up(2.5)
    assert n == 51 * (len(smo._family_cached(  # 51 bins 0..2.5 m/s, every level of both families
        "steering", 0.0, p, cfg.steering)) + len(smo._family_cached("diving", 0.0, p, cfg.diving)))
    for (k, u, i), K in lazy.items():
        g = cfg.steering if k == "steering" else cfg.diving
        np.testing.assert_array_equal(smo._family_cached(k, smo.quantise_speed(u), p, g)[i].K, K)
    calls = []
    monkeypatch.setattr(smo, "_place", lambda *a: calls.append(a))
    for u in np.arange(0.0, 2.5, 0.013):
        for k, g in (("steering", cfg.steering), ("diving", cfg.diving)):
            smo.design_for_bound(k, u, 1e3, p, g)
    assert calls == []
