"""Topic names, QoS, REP-103/105 frame conversion and message converters for the LAUV GNC stack."""

__version__ = "0.1.0"
