"""The simulator window: MuJoCo's own interactive viewer (passive mode) on a running
:class:`~floorsight.sim.simulator.Simulator`, with the robot's camera image overlaid in a
corner, and keyboard teleop like ``turtlebot3_teleop``.

Keys (the window must have the focus): Up / W faster forward, Down / X slower (backwards
below zero), Left / A turn left more, Right / D turn right more, Space / S stop. Each press
is one step of 0.01 m/s or 0.1 rad/s, as in ``turtlebot3_teleop``, within the robot's
limits. (MuJoCo's viewer also binds some letters to its render flags; the arrows bind
nothing else.)

The viewer needs a display and GLFW (``MUJOCO_GL`` does not matter for the window; the
camera keeps rendering offscreen with EGL): without one, :func:`open_viewer` raises
:class:`ViewerUnavailableError` with one line to show.

Example:
    >>> t = Teleop(max_linear=0.26, max_angular=1.82)
    >>> for key in (KEY_UP, KEY_UP, KEY_LEFT):
    ...     t.key(key)
    >>> t.command()
    (0.02, 0.1)
    >>> t.key(KEY_SPACE); t.command()
    (0.0, 0.0)
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from floorsight.errors import FloorsightError
from floorsight.sim.simulator import SimStep, Simulator

WINDOW_OPENED = False
"""Whether this process opened MuJoCo's window. MuJoCo's passive viewer can crash the
process with SIGSEGV while Python shuts down (its GLFW window torn down after the
interpreter's state: mujoco issues #790, #1265; seen here in about one run in five under
Xvfb, with the run's files all written); the CLI then ends the process at once instead
(:func:`floorsight.cli.main.main`)."""

# GLFW key codes, as the viewer's key callback receives them.
KEY_SPACE, KEY_A, KEY_D, KEY_S, KEY_W, KEY_X = 32, 65, 68, 83, 87, 88
KEY_RIGHT, KEY_LEFT, KEY_DOWN, KEY_UP = 262, 263, 264, 265

LIN_STEP = 0.01
"""m/s per key press (turtlebot3_teleop's LIN_VEL_STEP_SIZE)."""
ANG_STEP = 0.1
"""rad/s per key press (turtlebot3_teleop's ANG_VEL_STEP_SIZE)."""


class ViewerUnavailableError(FloorsightError):
    """The simulator window cannot open here (no display, no GLFW)."""


@dataclass
class Teleop:
    """Keyboard teleop state: linear and angular speed, stepped by key presses and clamped
    to the robot's limits."""

    max_linear: float
    max_angular: float
    linear: float = 0.0
    angular: float = 0.0
    presses: int = 0

    def key(self, keycode: int) -> None:
        """Apply one key press (unknown keys are ignored)."""
        if keycode in (KEY_UP, KEY_W):
            self.linear += LIN_STEP
        elif keycode in (KEY_DOWN, KEY_X):
            self.linear -= LIN_STEP
        elif keycode in (KEY_LEFT, KEY_A):
            self.angular += ANG_STEP
        elif keycode in (KEY_RIGHT, KEY_D):
            self.angular -= ANG_STEP
        elif keycode in (KEY_SPACE, KEY_S):
            self.linear = self.angular = 0.0
        else:
            return
        self.presses += 1
        self.linear = round(float(np.clip(self.linear, -self.max_linear, self.max_linear)), 4)
        self.angular = round(float(np.clip(self.angular, -self.max_angular,
                                           self.max_angular)), 4)

    def command(self) -> tuple[float, float]:
        """The current (linear m/s, angular rad/s) command."""
        return self.linear, self.angular


def display_problem() -> str | None:
    """Why a window cannot open here, or None when a display is set."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "no display (DISPLAY is not set): run it on a desktop, or under xvfb-run"
    return None


def require_display() -> None:
    """Check, before a run starts, that the simulator window can open.

    Raises:
        ViewerUnavailableError: no display.
    """
    problem = display_problem()
    if problem is not None:
        raise ViewerUnavailableError(f"cannot open the simulator window: {problem}")


class SimViewer:
    """MuJoCo's passive viewer on ``sim``, with the camera image in the lower-left corner.

    Args:
        sim: the running simulator (its model and data are shown).
        teleop: keyboard teleop to feed from the window, or None.
        image_scale: the camera image's size in the window, as a fraction of its width.

    Raises:
        ViewerUnavailableError: no display, or the window cannot open.
    """

    def __init__(self, sim: Simulator, teleop: Teleop | None = None,
                 image_scale: float = 0.33) -> None:
        require_display()
        try:
            import mujoco.viewer
        except Exception as err:        # pragma: no cover - GLFW missing
            raise ViewerUnavailableError(f"cannot open the simulator window: {err}") from err
        self.sim = sim
        self.teleop = teleop
        self.image_scale = image_scale
        self.keys: list[int] = []
        try:
            self.handle = mujoco.viewer.launch_passive(
                sim.model, sim.data, key_callback=self._on_key, show_left_ui=False,
                show_right_ui=False)
        except Exception as err:
            raise ViewerUnavailableError(f"cannot open the simulator window: {err}") from err
        global WINDOW_OPENED
        WINDOW_OPENED = True
        import mujoco

        with self.handle.lock():    # follow the robot from behind (azimuth 0: along +x)
            cam = self.handle.cam
            cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            cam.trackbodyid = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "robot")
            cam.distance, cam.elevation, cam.azimuth = 2.2, -35.0, 0.0
            self.handle.opt.geomgroup[3] = 1    # the robot (hidden from its own camera)

    def _on_key(self, keycode: int) -> None:
        self.keys.append(keycode)
        if self.teleop is not None:
            self.teleop.key(keycode)

    @property
    def running(self) -> bool:
        """Whether the window is still open."""
        return bool(self.handle.is_running())

    def update(self, bgr: np.ndarray | None = None, text: str = "") -> None:
        """Show the simulator's current state, the camera image (BGR) and a status line.

        The overlays are set outside the viewer's lock: ``set_images`` waits for the
        render thread, which needs that lock (holding it deadlocks).
        """
        import cv2
        import mujoco

        self.handle.sync()
        vp = self.handle.viewport
        if bgr is not None and vp is not None and vp.width > 0:
            w = max(16, int(vp.width * self.image_scale))
            h = max(9, int(w * bgr.shape[0] / bgr.shape[1]))
            rgb = cv2.cvtColor(cv2.resize(bgr, (w, h), interpolation=cv2.INTER_AREA),
                               cv2.COLOR_BGR2RGB)
            self.handle.set_images((mujoco.MjrRect(0, 0, w, h), rgb))
        if text:
            self.handle.set_texts((mujoco.mjtFontScale.mjFONTSCALE_150,
                                   mujoco.mjtGridPos.mjGRID_TOPLEFT, text, ""))

    def close(self) -> None:
        """Close the window, and wait (up to 5 s) until MuJoCo's viewer thread has let go
        of it: a process that exits while that thread still tears the GLFW window down dies
        with SIGSEGV (mujoco issues #790, #1265; seen here under Xvfb after a run)."""
        self.handle.close()
        deadline = time.monotonic() + 5.0
        while self.handle.is_running() and time.monotonic() < deadline:
            time.sleep(0.02)

    def __enter__(self) -> SimViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class RunWatcher:
    """The simulator window during a run: ``on_step`` shows each step (a no-op when the
    run was not asked to be watched, or after the user closed the window).

    Args:
        sim: the simulator of the run.
        view: open the window (False: every call does nothing).

    Raises:
        ViewerUnavailableError: ``view`` and no display.
    """

    def __init__(self, sim: Simulator, view: bool) -> None:
        self.viewer = SimViewer(sim) if view else None

    def on_step(self, step: SimStep) -> None:
        """Show one step: the scene and the camera frame."""
        if self.viewer is not None and self.viewer.running:
            p = step.truth.pose
            self.viewer.update(None if step.frame is None else step.frame.bgr,
                               f"t {self.viewer.sim.time_s:5.1f} s\nx {p.x:+.2f}  "
                               f"y {p.y:+.2f}  yaw {p.yaw:+.2f}")

    def close(self) -> None:
        """Close the window, if one is open."""
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None
