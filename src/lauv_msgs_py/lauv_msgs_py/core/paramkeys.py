"""Unknown parameter names (pure, no rclpy): a misspelled key of a params file or ``-p`` is
named with the closest declared name (difflib), as a warning or, strict, an error.

Strict mode: the environment variable ``LAUV_STRICT_PARAMETERS`` set to 1/true/yes/on, or the
override ``strict_parameters:=true`` given to the node itself (``-p`` or a params file; the key
is recognised, never declared). Keys under ``qos_overrides.`` are rclpy's QoS overrides and are
never reported.
"""
from __future__ import annotations

import difflib
import os
from typing import Iterable, Mapping

STRICT_VARIABLE = "LAUV_STRICT_PARAMETERS"
STRICT_KEY = "strict_parameters"
IGNORED_PREFIXES = ("qos_overrides.",)
_TRUE = ("1", "true", "yes", "on")


def closest(key: str, known: Iterable[str]) -> str | None:
    """The declared name most like ``key`` (difflib ratio >= 0.6), or None."""
    match = difflib.get_close_matches(key, sorted(known), n=1, cutoff=0.6)
    return match[0] if match else None


def unknown_keys(given: Iterable[str], known: Iterable[str]) -> list[tuple[str, str | None]]:
    """(key, closest known name or None) for every key of ``given`` not in ``known``, sorted."""
    known = set(known)
    return [(k, closest(k, known)) for k in sorted(set(given))
            if k not in known and k != STRICT_KEY and not k.startswith(IGNORED_PREFIXES)]


def hint(suggestion: str | None) -> str:
    """``did you mean 'control_rate_hz'?`` (or that no declared name is close)."""
    return f"did you mean '{suggestion}'?" if suggestion else "no declared parameter is close"


def describe(key: str, suggestion: str | None) -> str:
    """``unknown parameter 'contrl_rate_hz' (did you mean 'control_rate_hz'?)``."""
    return f"unknown parameter '{key}' ({hint(suggestion)})"


def strict(env: Mapping[str, str] | None = None, override=None) -> bool:
    """Strict mode: ``override`` (the node's ``strict_parameters`` value, if given) wins, else
    ``$LAUV_STRICT_PARAMETERS``."""
    if override is not None:
        return override is True or str(override).strip().lower() in _TRUE
    env = os.environ if env is None else env
    return str(env.get(STRICT_VARIABLE, "")).strip().lower() in _TRUE
