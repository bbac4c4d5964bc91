"""The child processes of ``lauv run``, ``lauv up`` and ``lauv rerun``: their errors, their
environment, starting, watching and stopping them, and reading counts from their logs.

Each child is its own session (a terminal's Ctrl-C reaches only the parent) with a parent-death
signal (``setpriv --pdeathsig KILL`` where available), so even a killed parent leaves nothing
behind. The stop is SIGINT, then SIGTERM, then SIGKILL after timeouts, the recorder last
(:data:`STOP_ORDER`).
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from lauv_msgs_py.core import lockstep as L

#: order in which nodes are stopped: the start order (the recorder last, so it records everything in flight)
STOP_ORDER = L.NODES


class RunError(Exception):
    """A run failed; ``str()`` is the one-line reason, ``exit_code`` the process exit code."""

    exit_code = 1


class BadInput(RunError):
    """Bad input found before any process was started (exit code 2)."""

    exit_code = 2


class Interrupted(RunError):
    """SIGINT/SIGTERM to the runner: every node was stopped (exit code 130, as a shell expects)."""

    exit_code = 130


class NodeDied(RunError):
    """A node process exited while the run needed it."""

    def __init__(self, node: str, code: int, tail: str, t_sim: float | None):
        self.node, self.code, self.tail = node, code, tail
        when = f" at t={t_sim:.2f} s" if t_sim is not None else " during start-up"
        super().__init__(f"node {node} exited with code {code}{when}: {tail or '(empty log)'}")


def find_executable(exe: str) -> str:
    """Console script ``exe`` next to the running Python (the venv), else on PATH."""
    here = Path(sys.executable).parent / exe
    if here.is_file() and os.access(here, os.X_OK):
        return str(here)
    found = shutil.which(exe)
    if found is None:
        raise RunError(f"executable '{exe}' not found next to {sys.executable} or on PATH "
                       "(is the package installed? run `make setup`)")
    return found


def log_tail(path: Path, lines: int = 3, width: int = 400) -> str:
    """The last non-empty lines of a log, joined by ' | ' on one line."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - 8192))
            text = f.read().decode(errors="replace")
    except OSError:
        return ""
    rows = [r.strip() for r in text.splitlines() if r.strip()]
    out = " | ".join(rows[-lines:])
    return out if len(out) <= width else "..." + out[-width:]


_SETPRIV = shutil.which("setpriv")


class NodeProcess:
    """One child process with its log file; started in its own session."""

    def __init__(self, name: str, cmd: list[str], log_path: Path, env: dict):
        self.name = name
        self.cmd = cmd
        self.log_path = log_path
        self.env = env
        self.popen: subprocess.Popen | None = None
        self._log = None

    def start(self) -> None:
        self._log = open(self.log_path, "wb")
        cmd = self.cmd
        if _SETPRIV is not None:
            cmd = [_SETPRIV, "--pdeathsig", "KILL", "--", *cmd]
        self.popen = subprocess.Popen(cmd, env=self.env, stdin=subprocess.DEVNULL,
                                      stdout=self._log, stderr=subprocess.STDOUT,
                                      start_new_session=True)

    @property
    def pid(self) -> int | None:
        return None if self.popen is None else self.popen.pid

    def poll(self) -> int | None:
        return None if self.popen is None else self.popen.poll()

    def signal(self, sig: int) -> None:
        if self.popen is not None and self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
            except ProcessLookupError:
                pass

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
            self._log = None


class ProcessSet:
    """The run's child processes: start, watch, stop (SIGINT -> SIGTERM -> SIGKILL)."""

    def __init__(self):
        self.procs: dict[str, NodeProcess] = {}
        self.stop_notes: list[str] = []

    def start(self, proc: NodeProcess) -> None:
        self.procs[proc.name] = proc
        proc.start()

    def check(self, t_sim: float | None = None) -> None:
        """Raise NodeDied for the first node that has exited."""
        for p in self.procs.values():
            code = p.poll()
            if code is not None:
                raise NodeDied(p.name, code, log_tail(p.log_path), t_sim)

    def cpu_seconds(self) -> dict[str, float]:
        """User + system CPU time of each live child so far (Linux /proc), s."""
        tick = os.sysconf("SC_CLK_TCK")
        out = {}
        for name, p in self.procs.items():
            try:
                fields = Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()
                out[name] = (int(fields[11]) + int(fields[12])) / tick
            except (OSError, IndexError, ValueError, TypeError):
                continue
        return out

    def pids(self) -> list[int]:
        return [p.pid for p in self.procs.values() if p.pid is not None]

    def stop(self, names=None, sigint_timeout: float = 10.0, sigterm_timeout: float = 3.0) -> None:
        """Stop ``names`` (default all), each group SIGINT, wait, SIGTERM, wait, SIGKILL."""
        group = [self.procs[n] for n in (names or list(self.procs)) if n in self.procs]
        for sig, timeout in ((signal.SIGINT, sigint_timeout), (signal.SIGTERM, sigterm_timeout),
                             (signal.SIGKILL, 5.0)):
            alive = [p for p in group if p.poll() is None]
            if not alive:
                break
            if sig != signal.SIGINT:
                self.stop_notes.append(
                    f"{', '.join(p.name for p in alive)} needed {signal.Signals(sig).name}")
            for p in alive:
                p.signal(sig)
            deadline = time.monotonic() + timeout
            for p in alive:
                try:
                    p.popen.wait(max(0.01, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        for p in group:
            if p.popen is not None and p.popen.poll() is None:  # pragma: no cover - last resort
                p.signal(signal.SIGKILL)
                p.popen.wait()
            p.close()

    def stop_all(self, **kw) -> None:
        order = [n for n in STOP_ORDER if n in self.procs]
        order += [n for n in self.procs if n not in order]
        rec = [n for n in order if n == L.RECORDER]
        self.stop([n for n in order if n not in rec], **kw)
        if rec:
            self.stop(rec, **kw)


def child_env(domain_id: int | None) -> dict:
    """Environment of every child: DDS on localhost unless the user chose otherwise, with the
    Fast DDS profile of :func:`lauv_msgs_py.core.dds.ensure_local_discovery`."""
    from lauv_msgs_py.core.dds import local_discovery_env

    env = local_discovery_env()
    if not env.get("RMW_IMPLEMENTATION", "").strip():
        env["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env["PYTHONUNBUFFERED"] = "1"
    env["RCUTILS_COLORIZED_OUTPUT"] = "0"
    env.setdefault("RCUTILS_CONSOLE_OUTPUT_FORMAT", "[{severity}] [{time}] [{name}]: {message}")
    return env


def last_count(log: Path, pattern: str) -> int | None:
    """The integer of ``pattern``'s one group in its LAST match in a node's log (its exit
    summary), or None if the log is missing or has no match."""
    try:
        hits = re.findall(pattern, log.read_text(errors="replace"))
    except OSError:
        return None
    return int(hits[-1]) if hits else None


def simulator_timeouts(log: Path) -> int | None:
    """The lockstep timeout count of the simulator's exit summary ("N lockstep timeouts")."""
    return last_count(log, r"(\d+) lockstep timeouts")


def recorded_truth(log: Path) -> int | None:
    """truth/odometry messages written to run.mcap, from the recorder's exit summary
    ("<topic>: received N, written M")."""
    return last_count(log, r"truth/odometry: received \d+, written (\d+)")
