"""The control-law registry: the ONE list of heading/pitch laws.

Everything that needs the list of laws asks this module (:func:`law_names`, :func:`law_spec`): ``make_law``
and ``AxisGains`` (controller.py), the flat node parameters (config.py, ``<law>.<field>``), the
controller nodes' ``law`` parameter, ``lauv run/up/campaign --law(s)`` choices, scenario and launch
validation, the benches and the tests. Adding a law is a new module with a gains dataclass and a
class satisfying :class:`Law`, plus its entry in the tuple registered below (docs/architecture.md).

A law tracks a reference of one axis (heading psi or pitch theta, rad) from the estimate
x = [eta (6), nu (6)] (NED/FRD, ``common``) and returns a fin angle (rad).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

from lauv_msgs_py.core.errors import ParameterError

from .common import AxisModel, RefSample
from .dsc import DscLaw
from .mss import MssLaw
from .pid import PidLaw
from .smc import SmcLaw


class Law(Protocol):
    """What a control law provides; built as ``cls(axis, gains, params)``.

    ``name``: registry key and node parameter group; ``gains_type``: its frozen gains dataclass
    (every field a float, validated in ``__post_init__``; ``fin_max`` if present is set from the
    node's ``fin_max_deg``); ``model``: the nominal axis model (its ``water_speed`` is set by the
    owner); ``update(x, ref, dt) -> fin`` (rad); ``reset()`` forgets the law's state.
    """

    name: ClassVar[str]
    gains_type: ClassVar[type]
    model: AxisModel

    def __init__(self, axis: str, gains: Any, params: Any) -> None: ...

    def update(self, x, ref: RefSample, dt: float) -> float: ...

    def reset(self) -> None: ...


@dataclass(frozen=True)
class LawSpec:
    """One registered law: its name, class and gains dataclass."""

    name: str
    law: type
    gains_type: type


_REGISTRY: dict[str, LawSpec] = {}


def register(law: type) -> LawSpec:
    """Add ``law`` (a :class:`Law` class) under ``law.name``; a name is registered once."""
    name = getattr(law, "name", None)
    gains_type = getattr(law, "gains_type", None)
    if not isinstance(name, str) or not name.isidentifier() or name == "reference":
        raise ValueError(f"law name {name!r} must be an identifier other than 'reference'")
    if not isinstance(gains_type, type):
        raise ValueError(f"law {name!r} has no gains_type")
    if name in _REGISTRY:
        raise ValueError(f"law {name!r} is already registered")
    _REGISTRY[name] = s = LawSpec(name, law, gains_type)
    return s


def unregister(name: str) -> None:
    """Remove a law (for tests that register a law of their own)."""
    del _REGISTRY[name]


def law_names() -> tuple[str, ...]:
    """The registered law names, in registration order."""
    return tuple(_REGISTRY)


def law_spec(name: str) -> LawSpec:
    """The registered law ``name``; ParameterError("law") naming the choices otherwise."""
    s = _REGISTRY.get(name) if isinstance(name, str) else None
    if s is None:
        raise ParameterError("law", name, f"unknown law, expected one of {'|'.join(_REGISTRY)}")
    return s


def check_law(name: str) -> str:
    """``name`` if it is a registered law, else ParameterError("law")."""
    return law_spec(name).name


for _law in (SmcLaw, MssLaw, DscLaw, PidLaw):
    register(_law)
del _law
