"""lauv_observer.core.records.replace: the same records as dataclasses.replace, and its errors."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lauv_dynamics.core.params import VehicleParams
from lauv_observer.core import navigation as nav
from lauv_observer.core.estimator import Estimator
from lauv_observer.core.records import replace

pytestmark = pytest.mark.unit


def _same(a, b) -> bool:
    if dataclasses.is_dataclass(a):
        return type(a) is type(b) and all(_same(getattr(a, f.name), getattr(b, f.name))
                                          for f in dataclasses.fields(a))
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.tobytes() == b.tobytes() and a.shape == b.shape
    return a == b


def test_replace_equals_dataclasses_replace_on_the_state_records():
    s = Estimator(VehicleParams.default()).initial(eta=np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]), u=1.0)
    steering = replace(s.steering, x=np.array([0.1, 0.2, 0.3, 0.4]))
    assert _same(steering, dataclasses.replace(s.steering, x=np.array([0.1, 0.2, 0.3, 0.4])))
    changes = {"t": 2.5, "actuators": replace(s.actuators, u=1.25), "steering": steering,
               "health": replace(s.health, coast_events=3)}
    new = replace(s, **changes)
    assert _same(new, dataclasses.replace(s, **changes))
    assert new is not s and s.t == 0.0 and s.actuators.u == 1.0   # the old record is untouched
    assert new.nav is s.nav and new.sensors is s.sensors          # unchanged fields shared, as dataclasses does
    assert new.health.dropped is s.health.dropped
    ns = nav.NavState.initial((4.0, 5.0))
    assert _same(replace(ns, fixes_accepted=7), dataclasses.replace(ns, fixes_accepted=7))
    with pytest.raises(dataclasses.FrozenInstanceError):
        new.t = 0.0


def test_replace_unknown_field_and_special_classes_take_the_dataclasses_path():
    s = nav.NavState.initial()
    with pytest.raises(TypeError):
        replace(s, not_a_field=1)

    @dataclasses.dataclass(frozen=True)
    class WithPost:
        a: int
        b: int = 0

        def __post_init__(self):
            object.__setattr__(self, "b", 2 * self.a)

    @dataclasses.dataclass(frozen=True)
    class WithNoInit:
        a: int
        c: int = dataclasses.field(default=5, init=False)

    assert replace(WithPost(1), a=4).b == 8                      # __post_init__ ran
    assert replace(WithNoInit(1), a=3) == WithNoInit(3)
    with pytest.raises(ValueError):
        replace(WithNoInit(1), c=1)                              # init=False: as dataclasses.replace
