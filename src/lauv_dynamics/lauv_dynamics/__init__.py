"""6-DOF LAUV dynamics simulator (Fossen 2021), actuators, ocean current and sensor models."""

__version__ = "0.1.0"
