"""The ``main()`` every LAUV node shares: rclpy.init, spin, clean exit on Ctrl-C or external
shutdown; a bad parameter at start is reported on one line and gives exit code 2."""
from __future__ import annotations

import sys
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException

from .core.errors import ParameterError


def _log_error(name: str, exc: Exception) -> None:
    print(f"[{name}] bad parameter: {exc}", file=sys.stderr, flush=True)


def _lean_spin(node) -> None:
    from .spin import LeanExecutor

    LeanExecutor(node).spin()


def run_node(make_node: Callable[[], "rclpy.node.Node"], name: str, args=None, *,
             spin: Callable | None = None, finish: Callable | None = None,
             report: Callable[[str, Exception], None] = _log_error) -> int:
    """Build the node with ``make_node()``, spin it (``spin(node)``, default a
    :class:`lauv_msgs_py.spin.LeanExecutor`),
    then ``finish(node)`` (e.g. log a summary) and destroy it. Returns the exit code."""
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = make_node()
        from .matched import MatchReporter

        MatchReporter(node)
        (spin or _lean_spin)(node)
    except ParameterError as exc:
        report(name, exc)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            if finish is not None:
                finish(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return code
