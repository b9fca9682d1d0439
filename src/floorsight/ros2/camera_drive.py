"""The transport of a camera behaviour on ROS 2: ``/camera/image_raw`` in (or its
``/compressed`` stream with ``-p image_transport:=compressed``) with ``/camera/camera_info``
(the camera's model; until one comes, an ideal camera of ``-p hfov:=``), ``/cmd_vel``
(TwistStamped, or Twist with ``-p cmd_vel_stamped:=false``) and ``~/state`` out.
Malformed images are counted and skipped; the node keeps running."""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable
from typing import Any

from floorsight.control.behaviours import Command
from floorsight.errors import FloorsightError
from floorsight.io import msgconv
from floorsight.ros2 import messages as msgs
from floorsight.ros2 import tb3
from floorsight.ros2.node import Node
from floorsight.ros2.qos import DEFAULT
from floorsight.types import CameraInfo, Frame

log = logging.getLogger(__name__)

HFOV = 1.3439  # TurtleBot3 Waffle camera (Gazebo)


def frame_of(msg: Any, hfov: float = HFOV, camera: CameraInfo | None = None) -> Frame:
    """A core Frame of an Image or CompressedImage.

    Args:
        msg: the image message.
        hfov: the ideal camera's horizontal field of view, when no model fits.
        camera: the camera's model from its camera_info (used when its size matches).

    Returns:
        The frame, with the camera's model or an ideal camera of ``hfov``.
    """
    bgr = msgs.bgr_of(msg)
    h, w = bgr.shape[:2]
    fid = str(msg.header.frame_id)
    if camera is None or (camera.width, camera.height) != (w, h):
        camera = CameraInfo.from_fov(w, h, hfov, fid)
    return Frame(msgs.stamp_ns(msg.header.stamp), fid, bgr, camera)


def drive_from_camera(node: Node, step: Callable[[Frame], Command],
                      describe: Callable[[Command], str]) -> None:
    """Run ``step`` on each camera image and publish its command until shutdown.

    Args:
        node: the node (its parameters: ``cmd_vel_stamped``, ``hfov``, ``image_transport``).
        step: the behaviour: a frame in, a velocity command out.
        describe: the ``~/state`` text of a command.
    """
    stamped = bool(node.param("cmd_vel_stamped", True))
    hfov = float(node.param("hfov", HFOV))
    cmd_type = tb3.cmd_vel_type(stamped)
    pub = tb3.publisher(node, tb3.CMD_VEL, cmd_type)
    state = node.create_publisher("~/state", msgs.STRING, DEFAULT)
    bad: Counter[str] = Counter()
    camera: list[CameraInfo] = []

    def on_info(msg: Any) -> None:
        try:
            camera[:] = [msgconv.camera_info_from_msg(msg, str(msg.header.frame_id))]
        except FloorsightError as err:
            bad["camera_info"] += 1
            if bad["camera_info"] <= 3:
                log.warning("camera_info: skipped a malformed message: %s", err)

    def on_image(msg: Any) -> None:
        try:
            frame = frame_of(msg, hfov, camera[0] if camera else None)
        except FloorsightError as err:
            bad["image"] += 1
            if bad["image"] <= 3 or bad["image"] % 100 == 0:
                log.warning("image: skipped a malformed message (%d so far): %s",
                            bad["image"], err)
            return
        c = step(frame)
        pub.publish(msgs.twist_stamped_msg(c.linear, c.angular, frame.stamp_ns) if stamped
                    else msgs.twist_msg(c.linear, c.angular))
        state.publish(msgs.string_msg(describe(c)))

    topic, msgtype = tb3.camera_topic(tb3.IMAGE, str(node.param("image_transport", "raw")))
    tb3.subscription(node, topic, on_image, msgtype)
    tb3.subscription(node, tb3.CAMERA_INFO, on_info)
    node.spin()
