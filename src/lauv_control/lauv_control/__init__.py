"""SMC, MSS, DSC and PID heading and pitch/depth control and speed control for the LAUV."""

__version__ = "0.1.0"
