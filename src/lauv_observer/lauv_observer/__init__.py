"""Sliding-mode observer and GPS / dead-reckoning navigation for the LAUV."""

__version__ = "0.1.0"
