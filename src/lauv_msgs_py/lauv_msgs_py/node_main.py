"""The ``main()`` every LAUV node shares: rclpy.init, spin, clean exit on a signal or external
shutdown; a bad parameter at start is reported on one line and gives exit code 2.

Signals (SIGINT, SIGTERM, once or repeated, to the process or its whole group) are only
recorded (:func:`lauv_msgs_py.spin.install_signal_handlers`; rclpy's own handler is off, so the
context stays valid under a publishing callback): the spin loop returns at its next wake-up,
then ``finish(node)`` runs, the node is destroyed, rclpy shut down, exit code 0.
"""
from __future__ import annotations

import sys
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from .core.errors import ParameterError
from .spin import LeanExecutor, exit_if_interrupted, install_signal_handlers, interrupted


def _log_error(name: str, exc: Exception) -> None:
    print(f"[{name}] bad parameter: {exc}", file=sys.stderr, flush=True)


def init_ros(args=None) -> None:
    """What every LAUV node's main() does first: signals only recorded
    (:func:`lauv_msgs_py.spin.install_signal_handlers`), DDS discovery on this machine unless the
    user chose a range (:func:`lauv_msgs_py.core.dds.ensure_local_discovery`), then
    ``rclpy.init`` without rclpy's own signal handler."""
    from .core.dds import ensure_local_discovery

    install_signal_handlers()
    ensure_local_discovery()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)


def _lean_spin(node) -> None:
    LeanExecutor(node).spin()


def run_node(make_node: Callable[[], "rclpy.node.Node"], name: str, args=None, *,
             spin: Callable | None = None, finish: Callable | None = None,
             report: Callable[[str, Exception], None] = _log_error) -> int:
    """Build the node with ``make_node()``, spin it (``spin(node)``, default a
    :class:`lauv_msgs_py.spin.LeanExecutor`; a custom ``spin`` must return once
    :func:`lauv_msgs_py.spin.interrupted` is true), then ``finish(node)`` (e.g. log a summary)
    and destroy it. Returns the exit code: 0, or 2 for a bad parameter."""
    init_ros(args)
    node = None
    code = 0
    try:
        node = make_node()
        from .matched import MatchReporter

        MatchReporter(node)
        if not interrupted():
            (spin or _lean_spin)(node)
    except ParameterError as exc:
        report(name, exc)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            try:
                if finish is not None:
                    finish(node)
            finally:
                node.destroy_node()
        rclpy.try_shutdown()
    exit_if_interrupted(code)
    return code
