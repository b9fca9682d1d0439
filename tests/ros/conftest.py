"""A real roscore on a free loopback port, nodes as their own processes, and a test node.

Skipped with a visible reason where ROS 1 is not installed; under CI=true a missing ROS is a
failure (CI must test the ROS nodes)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from floorsight.errors import FloorsightError
from floorsight.ros1 import ensure_rospy

try:
    ensure_rospy()
    HAVE_ROS = os.path.exists("/usr/bin/roscore")
    WHY = "roscore is not installed"
except FloorsightError as err:
    HAVE_ROS, WHY = False, str(err)

if not HAVE_ROS and os.environ.get("CI") == "true":
    raise RuntimeError(f"CI=true but ROS 1 is missing: {WHY}")

pytestmark = pytest.mark.skipif(not HAVE_ROS, reason=WHY)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_for(cond: Callable[[], bool], timeout: float, what: str, poll: float = 0.1) -> None:
    """Poll ``cond`` until true; fail naming ``what`` after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


def _die_with_parent() -> None:
    """In the child: SIGTERM when the test process dies, even killed (Linux prctl
    PR_SET_PDEATHSIG), so an interrupted run leaves no roscore or node eating a core."""
    import ctypes

    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)


class Processes:
    """The processes a test started; stopped exactly, by process group."""

    def __init__(self, env: dict[str, str], logdir: Path) -> None:
        self.env = env
        self.logdir = logdir
        self.procs: list[subprocess.Popen] = []

    def start(self, name: str, *argv: str) -> subprocess.Popen:
        log = open(self.logdir / f"{name}.log", "w")  # noqa: SIM115
        p = subprocess.Popen(list(argv), env=self.env, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True, preexec_fn=_die_with_parent)
        self.procs.append(p)
        return p

    def node(self, name: str, *args: str) -> subprocess.Popen:
        return self.start(name, sys.executable, "-m", "floorsight.cli.main", "ros", name,
                          *args)

    def stop(self, p: subprocess.Popen, sig: int = signal.SIGINT) -> None:
        if p.poll() is None:
            os.killpg(p.pid, sig)
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()

    def stop_all(self) -> None:
        for p in reversed(self.procs):
            self.stop(p)
        self.procs.clear()


@pytest.fixture(scope="session")
def roscore(tmp_path_factory) -> Iterator[dict[str, str]]:
    home = tmp_path_factory.mktemp("ros_home")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOSTNAME="127.0.0.1", ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"),
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME",
                                           "ROS_HOME", "ROS_LOG_DIR")})
    procs = Processes(env, home)
    procs.start("roscore", "roscore", "-p", str(port))
    import rosgraph

    wait_for(lambda: rosgraph.is_master_online(env["ROS_MASTER_URI"]), 30, "roscore")
    rosgraph.Master("/pytest").setParam("/use_sim_time", True)
    import rospy

    rospy.init_node("floorsight_test", anonymous=True, disable_signals=True)
    yield env
    procs.stop_all()


@pytest.fixture
def nodes(roscore, tmp_path) -> Iterator[Processes]:
    procs = Processes(roscore, tmp_path)
    yield procs
    procs.stop_all()


@contextmanager
def driving(topic: str, linear: float) -> Iterator[None]:
    """Publish a forward Twist on ``topic`` every 0.1 s (wall clock: each test's simulator
    restarts the ROS clock, and a rospy.Timer on sim time stalls when time moves back)."""
    import rospy
    from geometry_msgs.msg import Twist

    pub = rospy.Publisher(topic, Twist, queue_size=1)
    drive = Twist()
    drive.linear.x = linear
    stop = threading.Event()

    def publish() -> None:
        while not stop.wait(0.1):
            pub.publish(drive)

    threading.Thread(target=publish, daemon=True).start()
    try:
        yield
    finally:
        stop.set()
