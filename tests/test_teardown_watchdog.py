"""After a signal, a node's teardown is bounded (lauv_msgs_py.node_main.teardown): a
destroy_node that never returns does not keep the process alive past TEARDOWN_GRACE_S; the
process exits with the node's code, one line and the stacks in its output. Without a signal
there is no watchdog: teardown takes as long as it takes."""
from __future__ import annotations

import subprocess
import sys
import textwrap
import time

import pytest

pytestmark = [pytest.mark.faults]

SCRIPT = textwrap.dedent("""
    import ctypes, signal, sys, time
    from lauv_msgs_py import spin
    from lauv_msgs_py.node_main import teardown

    class HangingNode:
        def destroy_node(self):
            if len(sys.argv) > 4:   # a C call that keeps the interpreter lock, as rcl_node_fini does
                ctypes.PyDLL(None).sleep(int(float(sys.argv[2])))
            time.sleep(float(sys.argv[2]))    # a teardown that does not come back in time

    spin.install_signal_handlers()
    if sys.argv[1] == "signal":
        signal.raise_signal(signal.SIGINT)   # recorded only
        assert spin.interrupted()
    teardown(HangingNode(), "hanging_node", int(sys.argv[3]))
    spin.exit_if_interrupted(int(sys.argv[3]))
    print("returned normally", flush=True)
""")


def _run(mode: str, hang_s: float, code: int, *, hold_gil: bool = False):
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-c", SCRIPT, mode, str(hang_s), str(code)]
                       + (["gil"] if hold_gil else []),
                       capture_output=True, text=True, timeout=30)
    return p, time.monotonic() - t0


def test_hung_teardown_after_a_signal_ends_within_the_grace():
    from lauv_msgs_py.node_main import TEARDOWN_GRACE_S

    p, took = _run("signal", 20.0, 0)
    assert p.returncode == 0, p.stderr
    assert "[hanging_node] shutdown: the middleware teardown did not finish within" in p.stderr
    assert "destroy_node" in p.stderr          # the stack says where it hung
    assert "returned normally" not in p.stdout
    # cut at the grace (TEARDOWN_GRACE_S), not after the 20 s hang; interpreter start-up is
    # part of `took`, so only the difference is asserted
    assert TEARDOWN_GRACE_S < took < 15.0


def test_watchdog_exits_with_the_nodes_code():
    p, _ = _run("signal", 20.0, 3)
    assert p.returncode == 3


@pytest.mark.parametrize("code", [0, 3])
def test_a_hang_that_holds_the_interpreter_lock_still_ends_with_the_nodes_code(code):
    """The Python watchdog cannot run while a C call holds the lock; faulthandler dumps the
    stacks and the native timer exits with the node's code (not faulthandler's 1)."""
    from lauv_msgs_py.node_main import TEARDOWN_GRACE_S

    p, took = _run("signal", 20.0, code, hold_gil=True)
    assert p.returncode == code, p.stderr
    assert "Timeout (" in p.stderr and "destroy_node" in p.stderr
    assert "returned normally" not in p.stdout
    assert TEARDOWN_GRACE_S < took < 15.0


def test_quick_teardown_is_not_cut_and_no_watchdog_without_a_signal():
    p, _ = _run("signal", 0.0, 0)
    assert p.returncode == 0 and "did not finish" not in p.stderr
    p, took = _run("none", 1.5, 0)          # longer than the grace, but no signal: waited for
    assert p.returncode == 0 and "returned normally" in p.stdout and "did not finish" not in p.stderr
