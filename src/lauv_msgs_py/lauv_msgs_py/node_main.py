"""The ``main()`` every LAUV node shares: rclpy.init, spin, clean exit on a signal or external
shutdown; a bad parameter at start is reported on one line and gives exit code 2, and so do a
params file that is missing or not YAML and any other argument rcl refuses (:func:`init_ros`).
A parameter the node does not declare (a misspelled key) is a warning naming the closest
declared name, an error (exit 2) with ``LAUV_STRICT_PARAMETERS=1`` or ``-p strict_parameters:=true``
(:func:`check_parameter_names`).

Signals (SIGINT, SIGTERM, once or repeated, to the process or its whole group) are only
recorded (:func:`lauv_msgs_py.spin.install_signal_handlers`; rclpy's own handler is off, so the
context stays valid under a publishing callback): the spin loop returns at its next wake-up,
then ``finish(node)`` runs, the node is destroyed, rclpy shut down, exit code 0.
"""
from __future__ import annotations

import gc
import re
import sys
from pathlib import Path
from typing import Callable

import rclpy
import rclpy.logging as rlog
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerOptions

from .core.errors import ParameterError
from .spin import LeanExecutor, exit_if_interrupted, install_signal_handlers, interrupted


def _log_error(name: str, exc: Exception) -> None:
    print(f"[{name}] bad parameter: {exc}", file=sys.stderr, flush=True)


def init_ros(args=None) -> None:
    """What every LAUV node's main() does first: signals only recorded
    (:func:`lauv_msgs_py.spin.install_signal_handlers`), DDS discovery on this machine unless the
    user chose a range (:func:`lauv_msgs_py.core.dds.ensure_local_discovery`), then
    ``rclpy.init`` without rclpy's own signal handler. Arguments rcl refuses (a params file that
    is missing or not YAML, a malformed rule) end the process with one line on stderr, exit 2."""
    from .core.dds import ensure_local_discovery

    install_signal_handlers()
    ensure_local_discovery()
    argv = sys.argv if args is None else args
    # rcl logs its own "Failed to parse global arguments" before raising: quiet while it parses
    # (unless the user set log levels, which rclpy.init applies)
    quiet = not any(str(a).startswith("--log-level") for a in argv)
    if quiet:
        rlog.set_logger_level("rcl", rlog.LoggingSeverity.FATAL)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except _rclpy.RCLError as exc:       # a params file that is missing or not YAML, a bad rule
        print(f"[{Path(sys.argv[0]).name}] bad arguments: {rcl_error_line(exc)}", file=sys.stderr, flush=True)
        raise SystemExit(2) from None
    finally:
        if quiet:
            rlog.set_logger_level("rcl", rlog.LoggingSeverity.UNSET)


def rcl_error_line(exc: Exception) -> str:
    """One line of an rcl error: without the ``failed to initialize rcl:`` prefix and the
    ``, at /path/file.c:N`` source locations."""
    text = str(exc).replace("failed to initialize rcl: ", "")
    text = re.sub(r",? at [^\s,]+\.c:\d+", "", text)
    return " ".join(text.split())


def check_parameter_names(node) -> list[str]:
    """Warn about every parameter given to ``node`` (params file, ``-p``, overrides) that it did
    not declare, naming the closest declared name (:mod:`lauv_msgs_py.core.paramkeys`); in
    strict mode raise ParameterError for the first. Call it once the node has declared all its
    parameters (a node whose construction takes long may call it early; later calls do nothing).
    Returns the warnings."""
    from .core import paramkeys

    if getattr(node, "_lauv_names_checked", False):
        return []
    node._lauv_names_checked = True
    given = getattr(node, "_parameter_overrides", {}) or {}
    declared = set(node._parameters)
    found = paramkeys.unknown_keys(given, declared)
    over = given.get(paramkeys.STRICT_KEY)
    strict = paramkeys.strict(override=None if over is None else over.value)
    lines = [paramkeys.describe(k, s) for k, s in found]
    if strict and found:
        key, sug = found[0]
        raise ParameterError(key, given[key].value, f"unknown parameter ({paramkeys.hint(sug)}; "
                             f"an error since {paramkeys.STRICT_VARIABLE} or {paramkeys.STRICT_KEY} is set)")
    for line in lines:
        node.get_logger().warning(f"{line}: ignored (set {paramkeys.STRICT_VARIABLE}=1 or "
                                  f"-p {paramkeys.STRICT_KEY}:=true to make this an error)")
    return lines


def node_ready(node) -> None:
    """What every LAUV node does once it is built, before it spins: its matched-count reporter
    (:class:`lauv_msgs_py.matched.MatchReporter`), and everything built so far (modules, the
    node, its caches: ~10^5 objects with numpy/scipy loaded) moved out of the cyclic garbage
    collector (``gc.freeze``): it lives until exit, and a full collection would otherwise walk
    all of it inside some message callback."""
    from .matched import MatchReporter

    MatchReporter(node)
    gc.freeze()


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
        check_parameter_names(node)
        node_ready(node)
        if not interrupted():
            (spin or _lean_spin)(node)
    except ParameterError as exc:
        report(name, exc)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:
            if node is not None and finish is not None:
                finish(node)
        finally:
            teardown(node, name, code)
    exit_if_interrupted(code)
    return code


#: after a signal, wall time (s) the middleware teardown (destroy_node, rclpy shutdown, exit) may
#: take before the process ends without it (see :func:`teardown`)
TEARDOWN_GRACE_S = 1.0


def _expire(name: str, code: int) -> None:
    """The teardown watchdog fired: say so with every thread's stack (straight to fd 2, no
    stdio lock), flush C stdio from a helper thread that may not block the exit, and exit."""
    import faulthandler
    import os
    import threading

    os.write(2, (f"[{name}] shutdown: the middleware teardown did not finish within "
                 f"{TEARDOWN_GRACE_S:g} s of the node's stop; exiting with code {code} without it. "
                 "Stacks:\n").encode())
    faulthandler.dump_traceback(all_threads=True)

    def flush():
        try:
            import ctypes

            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):
            pass

    t = threading.Thread(target=flush, daemon=True)
    t.start()
    t.join(0.2)
    os._exit(code)


def _native_exit_timer(after_s: float, code: int) -> bool:
    """Arm a POSIX timer (``timer_create`` with ``SIGEV_THREAD``, CLOCK_MONOTONIC) whose
    expiry runs ``_exit(code)`` on a thread libc creates: it needs no interpreter lock, so it
    ends the process even while a C call holds the lock (a DDS teardown that never returns
    does). ``union sigval`` carries ``code`` in its low 32 bits, where ``_exit`` reads its
    argument (x86-64 and AArch64 calling conventions). Returns False where libc has no such
    timer (the caller falls back to ``faulthandler``'s exit, code 1)."""
    import ctypes

    class Timespec(ctypes.Structure):
        _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]

    class Itimerspec(ctypes.Structure):
        _fields_ = [("it_interval", Timespec), ("it_value", Timespec)]

    class Sigevent(ctypes.Structure):       # glibc's 64-byte struct sigevent, SIGEV_THREAD arm
        _fields_ = [("sigev_value", ctypes.c_void_p), ("sigev_signo", ctypes.c_int),
                    ("sigev_notify", ctypes.c_int), ("function", ctypes.c_void_p),
                    ("attribute", ctypes.c_void_p), ("pad", ctypes.c_int * 8)]

    if sys.platform != "linux" or ctypes.sizeof(Sigevent) != 64:
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        create, settime = libc.timer_create, libc.timer_settime
        exit_fn = ctypes.cast(libc._exit, ctypes.c_void_p).value
    except (OSError, AttributeError):
        return False
    sev = Sigevent(sigev_value=code, sigev_notify=2, function=exit_fn)   # 2: SIGEV_THREAD
    timer = ctypes.c_void_p()
    if create(1, ctypes.byref(sev), ctypes.byref(timer)) != 0:          # 1: CLOCK_MONOTONIC
        return False
    whole = int(after_s)
    spec = Itimerspec(it_value=Timespec(whole, int((after_s - whole) * 1e9)))
    return settime(timer, 0, ctypes.byref(spec), None) == 0


#: after the grace, how long the GIL-free fallbacks wait: faulthandler dumps the stacks at
#: +0.2 s, the native timer exits at +0.4 s (:func:`teardown`)
_FALLBACK_DUMP_S, _FALLBACK_EXIT_S = 0.2, 0.4


def teardown(node, name: str, code: int = 0) -> None:
    """Destroy ``node`` (if any) and shut rclpy down: the end of every LAUV node's main().

    After a signal the stop must stay bounded (a terminal's Ctrl-C, ``ros2 launch`` and
    ``lauv run`` wait for it): the node's own work is done by then (summary logged, files
    closed), and what is left is DDS teardown, which has been seen to hang, rarely, inside
    ``rcl_node_fini`` with the interpreter lock held (docs/realtime.md). So:

    - a watchdog thread ends the process with ``code`` if teardown and exit take more than
      :data:`TEARDOWN_GRACE_S`, logging one line and every thread's stack;
    - should the hang hold the interpreter lock, that thread cannot run: ``faulthandler``
      (its own C thread) dumps the stacks ("Timeout ...!") 0.2 s later, and a native POSIX timer
      (:func:`_native_exit_timer`) exits with ``code`` 0.4 s later. Where that timer is not
      available, ``faulthandler`` exits with 1 instead."""
    if interrupted():
        import faulthandler
        import threading

        if _native_exit_timer(TEARDOWN_GRACE_S + _FALLBACK_EXIT_S, code):
            faulthandler.dump_traceback_later(TEARDOWN_GRACE_S + _FALLBACK_DUMP_S, exit=False)
        else:
            faulthandler.dump_traceback_later(TEARDOWN_GRACE_S + _FALLBACK_EXIT_S, exit=True)
        watchdog = threading.Timer(TEARDOWN_GRACE_S, _expire, (name, code))
        watchdog.daemon = True
        watchdog.start()
    if node is not None:
        node.destroy_node()
    rclpy.try_shutdown()
