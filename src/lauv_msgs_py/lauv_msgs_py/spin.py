"""A lean spin loop for the LAUV nodes' message hot path, and the nodes' signal handling.

rclpy's ``SingleThreadedExecutor`` rebuilds its wait set from every entity of the node
(subscriptions, the six parameter services, the type-description service, QoS event
handlers, timers) and wraps each message in a task, on every wake-up: 150-300 us of Python per
message on this kind of machine, which in a lockstep graph of seven processes is most of the
period. :class:`LeanExecutor` waits on the guard conditions, timers and subscriptions only
(and handles them in rclpy's order: guards, timers, subscriptions) and calls the callbacks
directly (with the message info where the callback takes it, as rclpy does). Everything else -
services, clients, QoS events - is left to an ordinary ``SingleThreadedExecutor`` that it polls
without blocking at least every ``service_period_s`` of wall time (default 0.25 s: each poll
rebuilds the full wait set; its cost is in docs/performance.md), so ``ros2 param`` and event callbacks
keep working, only served up to that period late.

Fairness: one wake-up (a *round*) takes at most ``max_batch`` messages from each ready
subscription, then waits again; a subscription with messages left is ready at once, so a
backlog still drains in rounds of ``max_batch``, but between two rounds every due timer runs
and every other ready subscription gets its share. A writer flooding one subscription can
therefore delay a timer by one round at most (``max_batch`` callbacks of each ready
subscription), never starve it.

It uses rclpy's own primitives (``WaitSet``, ``take_message``) and falls back to the plain
executor where those internals are missing (another rclpy version).

Signals: :func:`install_signal_handlers` replaces the SIGINT/SIGTERM handlers with one that only
records the signal (:func:`interrupted`); nothing is raised asynchronously, so no callback is
cut half-way and the context stays valid until the node shuts it down itself. Use it with
``rclpy.init(signal_handler_options=SignalHandlerOptions.NO)`` (rclpy's own handler would shut
the context down under a publishing callback). :meth:`LeanExecutor.spin` returns at the first
wake-up after a signal (wake-ups are at most 0.1 s apart: its wait timeout); loops of their own
check :func:`interrupted`. Any further signal is recorded and changes nothing. Once the node is
cleaned up, :func:`exit_if_interrupted` ends the process without the interpreter's finalization.

Where some other handler does raise KeyboardInterrupt (``lauv run``'s SIGTERM handler), a
KeyboardInterrupt raised while rclpy's C++ ``take_message`` is building the Python message comes
out of pybind11 as ``RuntimeError: Unable to convert call argument ...``; after a signal (or
with the context shut down) :class:`LeanExecutor` re-raises it as the KeyboardInterrupt it was;
otherwise the error stands.
"""
from __future__ import annotations

import signal
import time

from rclpy.executors import SingleThreadedExecutor
from rclpy.subscription import Subscription


_SIGNALS: list = []


def _record(signum, frame):
    _SIGNALS.append(signum)


def install_signal_handlers() -> None:
    """SIGINT/SIGTERM are recorded (:func:`interrupted`), nothing more; also when SIGINT was
    ignored, as for background jobs of a non-interactive shell."""
    signal.signal(signal.SIGINT, _record)
    signal.signal(signal.SIGTERM, _record)


def interrupted() -> bool:
    """True once a SIGINT/SIGTERM has reached the handler of :func:`install_signal_handlers`."""
    return bool(_SIGNALS)


def exit_if_interrupted(code: int) -> None:
    """After a recorded signal, once the node is destroyed and rclpy shut down (nothing left to
    clean up): flush Python's and C's output streams and end the process with ``code`` at once.
    Without a signal it returns. The interpreter's own finalization (module teardown, long with
    numpy/scipy loaded) would both delay the exit and reset the Python-level handler to the
    default action, so that a second signal landing then would kill the process (exit -2 / -15)
    after a clean stop."""
    if not interrupted():
        return
    import ctypes
    import logging
    import os
    import sys

    logging.shutdown()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    try:
        ctypes.CDLL(None).fflush(None)   # rcutils logs through C stdio
    except (OSError, AttributeError):
        pass
    os._exit(code)


class LeanExecutor:
    """``spin_once`` / ``spin`` for one node: guard conditions, timers and subscriptions on a
    minimal wait set, at most ``max_batch`` messages per subscription per wake-up, the rest
    through a polled ``SingleThreadedExecutor``."""

    def __init__(self, node, context=None, service_period_s: float = 0.25, max_batch: int = 8):
        if int(max_batch) < 1:
            raise ValueError(f"max_batch must be >= 1, got {max_batch!r}")
        self.node = node
        self.context = context if context is not None else node.context
        self.full = SingleThreadedExecutor(context=self.context)
        self.full.add_node(node)
        self.service_period_s = float(service_period_s)
        self.max_batch = int(max_batch)
        self._next_service = 0.0
        #: after a signal, still take messages (a recorder's drain); otherwise a round takes none
        self.take_after_signal = False
        self._key = None
        self._ws = None
        try:
            from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

            self._rclpy = _rclpy
            _rclpy.WaitSet  # noqa: B018 - probe the internal API
        except (ImportError, AttributeError):  # pragma: no cover - other rclpy
            self._rclpy = None

    # ------------------------------------------------------------------ entities
    def _refresh(self) -> None:
        subs = list(self.node.subscriptions)
        guards = list(self.node.guards)
        timers = list(self.node.timers)
        key = (tuple(id(s) for s in subs), tuple(id(g) for g in guards), tuple(id(t) for t in timers))
        if key == self._key:
            return
        self._key = key
        self._subs = subs
        self._guards = guards
        self._timers = timers
        self._timer_by_ptr = {t.handle.pointer: t for t in timers}
        self._sub_by_ptr = {s.handle.pointer: s for s in subs}
        self._guard_by_ptr = {g.handle.pointer: g for g in guards}
        self._with_info = {s.handle.pointer: s._callback_type is Subscription.CallbackType.WithMessageInfo
                           for s in subs}
        self._ws = self._rclpy.WaitSet(len(subs), len(guards), len(timers), 0, 0, 0, self.context.handle)

    # ------------------------------------------------------------------ spinning
    def spin_once(self, timeout_sec: float = 0.1) -> None:
        """One round: wait up to ``timeout_sec`` (capped at the service period) for work, run
        the ready guard conditions and due timers, then up to ``max_batch`` messages of each
        ready subscription (the subscriptions left alone once a signal is recorded); serve
        services/events when their poll is due."""
        if self._rclpy is None:  # pragma: no cover
            self.full.spin_once(timeout_sec=timeout_sec)
            return
        now = time.monotonic()
        if now >= self._next_service:
            self._next_service = now + self.service_period_s
            self.full.spin_once(timeout_sec=0.0)
            now = time.monotonic()
        self._refresh()
        wait_s = max(0.0, min(timeout_sec, self._next_service - now))
        if not self._subs and not self._guards and not self._timers:   # rcl refuses an empty wait set
            self.full.spin_once(timeout_sec=wait_s)
            return
        ws = self._ws
        ws.clear_entities()
        for s in self._subs:
            ws.add_subscription(s.handle)
        for g in self._guards:
            ws.add_guard_condition(g.handle)
        for t in self._timers:
            ws.add_timer(t.handle)
        ws.wait(int(wait_s * 1e9))
        for ptr in ws.get_ready_entities("guard_condition"):
            g = self._guard_by_ptr.get(ptr)
            if g is not None and g.callback is not None:
                g.callback()
        for ptr in ws.get_ready_entities("timer"):
            t = self._timer_by_ptr.get(ptr)
            if t is None:
                continue
            with t.handle:
                if not t.handle.is_timer_ready():   # cancelled, or served by the full executor
                    continue
                t.handle.call_timer()
            t.callback()
        batch = self.max_batch
        for ptr in ws.get_ready_entities("subscription"):
            if _SIGNALS and not self.take_after_signal:   # stopping: leave the rest of the round
                return
            sub = self._sub_by_ptr.get(ptr)
            if sub is None:
                continue
            info = self._with_info[ptr]
            n = batch
            while n:   # (a countdown costs what the unbounded `while True` did; a range more)
                got = self._take(sub)
                if got is None:
                    break
                if info:
                    sub.callback(got[0], got[1])
                else:
                    sub.callback(got[0])
                n -= 1

    def _take(self, sub):
        """``take_message`` of one subscription; the interrupt pybind11 turned into a
        RuntimeError is raised as KeyboardInterrupt (module doc)."""
        try:
            with sub.handle:
                return sub.handle.take_message(sub.msg_type, sub.raw)
        except RuntimeError as e:
            if interrupted() or not self.context.ok():
                raise KeyboardInterrupt from e
            raise

    def spin(self) -> None:
        """Spin until the context shuts down or a signal is recorded (:func:`interrupted`)."""
        while self.context.ok() and not interrupted():
            self.spin_once(0.1)

    def shutdown(self) -> None:
        self.full.shutdown()
