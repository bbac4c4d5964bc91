"""The lauv command: scenarios, node graph runner, MCAP recorder, replay, report and benchmarks."""

__version__ = "0.1.0"
