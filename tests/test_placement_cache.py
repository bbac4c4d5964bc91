"""The persistent pole-placement table (lauv_observer.core.smo: _place, load_placements,
save_placements): it only saves time. Placements read back from the file are bit-identical to
fresh ones, a warm-up from the file designs nothing, a damaged file is an empty cache, and
caching is off with LAUV_CACHE_DIR=off."""
from __future__ import annotations

import numpy as np
import pytest

from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core import smo
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.params import ObserverParams

pytestmark = [pytest.mark.unit]


@pytest.fixture
def clean_table(monkeypatch):
    monkeypatch.setattr(smo, "_PLACED", {})
    monkeypatch.setattr(smo, "_PLACED_NEW", set())
    monkeypatch.setattr(smo, "_PLACED_USED", set())
    smo._family_cached.cache_clear()
    smo._design_cached.cache_clear()
    yield
    smo._family_cached.cache_clear()
    smo._design_cached.cache_clear()


def _designs(u_max=0.3):
    """Every designed (L, K) of a warm-up to u_max, in order, and the placements it computed."""
    est = Estimator(VehicleParams.default(), ObserverParams())
    n = est.warm_up(u_max)
    out = []
    for kind, gains in (("steering", est.cfg.steering), ("diving", est.cfg.diving)):
        for i in range(int(round(u_max / smo._U_QUANTUM)) + 1):
            fam = smo._family_cached(kind, smo.quantise_speed(i * smo._U_QUANTUM), est.p, gains)
            out += [(d.L.copy(), d.K.copy()) for d in fam]
    return n, out


def test_placements_from_the_file_are_bit_identical_and_skip_the_design(clean_table, tmp_path, monkeypatch):
    path = tmp_path / "p.npz"
    n, fresh = _designs()
    computed = len(smo._PLACED_NEW)
    assert n > 20 and computed > 20
    assert smo.save_placements(path) and path.is_file()
    assert not smo.save_placements(path)            # nothing new: not rewritten

    # a new process: empty table, read the file, design again
    monkeypatch.setattr(smo, "_PLACED", {})
    monkeypatch.setattr(smo, "_PLACED_NEW", set())
    smo._family_cached.cache_clear()
    assert smo.load_placements(path) == computed
    calls = []
    real = smo.place_poles
    monkeypatch.setattr(smo, "place_poles", lambda *a, **k: calls.append(1) or real(*a, **k))
    n2, again = _designs()
    assert n2 == n and calls == []                  # every placement came from the file
    assert len(again) == len(fresh)
    for (L1, K1), (L2, K2) in zip(fresh, again):
        assert L1.tobytes() == L2.tobytes() and K1.tobytes() == K2.tobytes()


def test_a_different_model_does_not_hit_the_table(clean_table):
    A = np.array([[-1.0, 0.0], [1.0, 0.0]])
    C = np.array([[0.0, 1.0]])
    L1 = smo._place(A, C, (-1.0, -2.0))
    L2 = smo._place(A * (1 + 1e-15), C, (-1.0, -2.0))   # one ulp away: its own placement
    assert len(smo._PLACED) == 2 and L1 is not L2
    assert smo._place(A, C, (-1.0, -2.0)) is L1


def test_damaged_or_missing_file_is_an_empty_cache(clean_table, tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    assert smo.load_placements(bad) == 0
    assert smo.load_placements(tmp_path / "missing.npz") == 0


def test_oversized_table_keeps_only_this_process_placements(clean_table, tmp_path, monkeypatch):
    monkeypatch.setattr(smo, "MAX_STORED_PLACEMENTS", 3)
    for k in range(5):
        smo._PLACED[f"other{k}"] = np.zeros((2, 1))     # another process's entries
    A = np.array([[-1.0, 0.0], [1.0, 0.0]])
    smo._place(A, np.array([[0.0, 1.0]]), (-1.0, -2.0))
    path = tmp_path / "p.npz"
    assert smo.save_placements(path)
    with np.load(path) as z:
        assert len(z.files) == 1


def test_cache_dir_rules(monkeypatch, tmp_path):
    from lauv_msgs_py.core.paths import cache_dir

    monkeypatch.setenv("LAUV_CACHE_DIR", "off")
    assert cache_dir() is None and smo.placement_cache_path() is None
    monkeypatch.setenv("LAUV_CACHE_DIR", "")
    assert cache_dir() is None
    monkeypatch.setenv("LAUV_CACHE_DIR", str(tmp_path))
    assert smo.placement_cache_path().parent == tmp_path
    monkeypatch.delenv("LAUV_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert cache_dir() == tmp_path / "x" / "lauv"
