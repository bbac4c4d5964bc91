"""Exception hierarchy shared by the LAUV packages (python-control style)."""
from __future__ import annotations


class LauvValueError(ValueError):
    """Base class: a value given to a LAUV function or loader is not acceptable."""


class ParameterError(LauvValueError):
    """A parameter (YAML key, dataclass field, ROS parameter) is missing, unknown or invalid.

    ``key`` names the offending parameter, ``value`` is what was given.
    """

    def __init__(self, key: str, value, reason: str):
        self.key = key
        self.value = value
        self.reason = reason
        super().__init__(f"parameter '{key}' = {value!r}: {reason}")


class ConversionError(LauvValueError):
    """An array or message cannot be converted (NaN/inf, wrong shape, out of range)."""
