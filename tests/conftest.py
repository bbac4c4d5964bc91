"""Shared fixtures. The ``ros`` tier gets a private ROS_DOMAIN_ID per test and a private rclpy
context; discovery is always waited for by matched counts, never by sleeping."""
from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"
BIN = Path(sys.executable).parent

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
os.environ.setdefault("LAUV_CONFIG_DIR", str(CONFIG))

# the tests' own participants (and the children they start from os.environ) get the Fast DDS
# profile of every LAUV entry point: user data over UDP loopback (lauv_msgs_py.core.dds)
from lauv_msgs_py.core.dds import ensure_local_discovery  # noqa: E402

ensure_local_discovery()

# Domain ids 1..200 (Fast DDS port arithmetic allows up to 232); offset by pid so two suites
# on one machine rarely collide.
_domains = itertools.count()


def _next_domain() -> int:
    return 1 + (os.getpid() * 7 + next(_domains)) % 200


@pytest.fixture
def ros_domain() -> int:
    """A ROS_DOMAIN_ID of this test's own."""
    return _next_domain()


@pytest.fixture
def ros_env(ros_domain) -> dict:
    """Environment for child processes: private domain, discovery on localhost only."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(ros_domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    return env


@pytest.fixture
def rclpy_context(ros_domain):
    """A private, initialised rclpy context on this test's domain."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    try:
        yield ctx
    finally:
        rclpy.shutdown(context=ctx)


def tagged_processes(tag: str) -> list[tuple[int, bytes]]:
    """(pid, cmdline) of live processes whose environment carries LAUV_TEST_TAG=tag (the tests
    set it on a `lauv run` to prove that nothing it started is left behind)."""
    needle = f"LAUV_TEST_TAG={tag}".encode()
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and int(d.name) != os.getpid():
            try:
                if needle in (d / "environ").read_bytes().split(b"\0"):
                    out.append((int(d.name), (d / "cmdline").read_bytes().replace(b"\0", b" ")[:120]))
            except OSError:
                pass
    return out


def wait_until(predicate, timeout: float = 15.0, spin=None, period: float = 0.02) -> bool:
    """Poll ``predicate`` (spinning ``spin()`` between polls if given) until true or timeout."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if spin is not None:
            spin()
        else:
            time.sleep(period)
    return bool(predicate())


class ProcessGroup:
    """Child processes of one test, stopped with SIGINT then SIGKILL at teardown."""

    def __init__(self, env: dict, logdir: Path):
        self.env = env
        self.logdir = logdir
        self.procs: list[tuple[str, subprocess.Popen]] = []

    def start(self, exe: str, *args: str) -> subprocess.Popen:
        log = open(self.logdir / f"{exe}-{len(self.procs)}.log", "wb")
        cmd = [str(BIN / exe), *args]
        p = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True)
        self.procs.append((exe, p))
        return p

    def log(self, index: int) -> str:
        exe, _ = self.procs[index]
        return (self.logdir / f"{exe}-{index}.log").read_text(errors="replace")

    def stop_all(self, timeout: float = 10.0) -> None:
        for _, p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        deadline = time.monotonic() + timeout
        for _, p in self.procs:
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.fixture
def processes(ros_env, tmp_path):
    """Start node executables as processes on this test's domain; all stopped at teardown."""
    group = ProcessGroup(ros_env, tmp_path)
    try:
        yield group
    finally:
        group.stop_all()


def assert_declared_equal_dump(node, name: str, skip: tuple = ()) -> None:
    """``node`` (a built rclpy node named ``name``) declares exactly the parameters of
    ``lauv config dump name`` (loaded as a params file), with those values and types, and the
    descriptors of its table (range, read-only); ``skip``: names given as overrides."""
    import yaml

    from lauv_bringup.core import nodeparams
    from lauv_msgs_py.core import schema

    dumped = schema.flatten(yaml.safe_load(nodeparams.dump(name))[name]["ros__parameters"])
    table = nodeparams.table(name)
    declared = {n for n in node._parameters if n not in ("use_sim_time", "start_type_description_service")}
    assert declared == set(dumped), declared ^ set(dumped)
    for key, want in dumped.items():
        d = node.describe_parameter(key)
        assert d.read_only == table[key][3] and d.description, key
        rng = table[key][2]
        got_rng = d.floating_point_range or d.integer_range
        assert (None if not got_rng else (got_rng[0].from_value, got_rng[0].to_value)) == \
            (None if rng is None else tuple(rng)), key
        if key in skip:
            continue
        got = node.get_parameter(key).value
        if isinstance(want, list):
            assert list(got) == want, key
        else:
            assert type(got) is type(want) and got == want, (key, got, want)
