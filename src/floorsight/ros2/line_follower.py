"""The ROS 2 line_follower: the core :class:`~floorsight.control.behaviours.LineFollower`
on ``/camera/image_raw`` and ``/odom``, publishing ``/cmd_vel`` and ``~/state``.

The setpoint (where the line should sit in the image) follows from the robot's camera:
``-p profile:=`` (default ``waffle_jazzy``, Jazzy's TurtleBot3) or ``-p setpoint:=``.

Example:
    floorsight ros2 line_follower --ros-args -p kp:=4 -p color:=magenta
"""

from __future__ import annotations

from typing import Any

from floorsight.control.behaviours import LineFollowConfig, LineFollower, line_setpoint
from floorsight.robots import robot_profile
from floorsight.ros2 import messages as msgs
from floorsight.ros2 import tb3
from floorsight.ros2.camera_drive import drive_from_camera
from floorsight.ros2.node import Node
from floorsight.types import Pose2D


def _setpoint(profile: str, band: float) -> float:
    cam = robot_profile(profile, (424, 240)).camera
    return line_setpoint(cam.info(), cam.T_base_optical(), band)


def run(node: Node) -> None:
    """Follow the line until shutdown."""
    p = node.param
    base = LineFollowConfig()
    band = float(p("band", base.band))
    cfg = LineFollowConfig(
        line_colour=str(p("color", base.line_colour)), kp=float(p("kp", base.kp)),
        ki=float(p("ki", base.ki)), kd=float(p("kd", base.kd)),
        linear=float(p("linear", base.linear)), band=band,
        finish_colour=str(p("finish_color", base.finish_colour)) or None,
        setpoint=float(p("setpoint", _setpoint(str(p("profile", "waffle_jazzy")), band))))
    behaviour = LineFollower(cfg)
    odom: dict[str, Pose2D] = {}

    def on_odom(m: Any) -> None:
        odom["p"] = msgs.pose_of_odom(m)

    tb3.subscription(node, tb3.ODOM, on_odom)
    drive_from_camera(node, lambda f: behaviour.step(f, odom.get("p")), lambda c: c.state)
