"""What every ROS 1 node shares: private parameters, counted bad messages, and the camera
-> /cmd_vel transport of the camera-driven behaviours.

Parameters come from the private namespace (``_world:=line_following`` on the command line,
``<param>`` in a launch file); topics are remappable as usual (``image:=/my/camera``).
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Callable
from typing import Any

import rospy
from geometry_msgs.msg import Twist
from sensor_msgs.msg import Image
from std_msgs.msg import String

from floorsight.control.behaviours import Command
from floorsight.errors import ConfigError, FloorsightError
from floorsight.io import msgconv
from floorsight.ros1 import convert
from floorsight.types import CameraInfo, Frame


def param(name: str, default: Any) -> Any:
    """The node's private parameter ``~name`` (``default`` when unset)."""
    return rospy.get_param("~" + name, default)


def number_param(name: str, default: float, lo: float | None = None,
                 hi: float | None = None, above: float | None = None) -> float:
    """``~name`` as a finite number within its range.

    Args:
        name: the private parameter's name.
        default: its value when unset.
        lo: smallest allowed value; hi: largest; above: the value must be larger than this.

    Returns:
        The value.

    Raises:
        ConfigError: not a number, not finite, or out of range (one line naming it).
    """
    raw = param(name, default)
    try:
        v = float(raw)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"~{name} = {raw!r}: must be a number") from err
    if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi) \
            or (above is not None and v <= above):
        span = f"> {above:g}" if above is not None else \
            f"{'' if lo is None else f'{lo:g}'}..{'' if hi is None else f'{hi:g}'}"
        raise ConfigError(f"~{name} = {raw!r}: must be a finite number, {span}")
    return v


class RosLogHandler(logging.Handler):
    """floorsight's own log records (the core's warnings) as the node's rosout lines."""

    def emit(self, record: logging.LogRecord) -> None:
        text = f"{rospy.get_name()}: {record.getMessage()}"
        if record.levelno >= logging.ERROR:
            rospy.logerr(text)
        elif record.levelno >= logging.WARNING:
            rospy.logwarn(text)
        else:
            rospy.loginfo(text)


def start_node(name: str) -> None:
    """``rospy.init_node``, floorsight's log into rosout, and forget private parameters a
    previous run left on the parameter server when this one stops (they would be reused
    on a restart)."""
    rospy.init_node(name)
    me = rospy.get_name()
    fs = logging.getLogger("floorsight")
    if not any(isinstance(h, RosLogHandler) for h in fs.handlers):
        fs.addHandler(RosLogHandler())
        fs.setLevel(logging.INFO)
        fs.propagate = False

    def forget() -> None:
        try:
            if rospy.has_param(me):
                rospy.delete_param(me)
        except Exception:  # the master may already be gone
            pass

    rospy.on_shutdown(forget)


def run_node(main: Callable[[], None]) -> None:
    """Run a node's main; a configuration error is one fatal log line and exit status 2."""
    try:
        main()
    except FloorsightError as err:
        rospy.logfatal("%s: %s", rospy.get_name(), err)
        raise SystemExit(2) from err


def frame_name(prefix: str, name: str) -> str:
    """A tf frame name with the robot's ``tf_prefix`` (multi-robot setups).

    Example:
        >>> frame_name("tb3_0", "base_footprint"), frame_name("", "odom")
        ('tb3_0/base_footprint', 'odom')
    """
    return f"{prefix.strip('/')}/{name}" if prefix.strip("/") else name


def camera_info_topic(image_topic: str) -> str:
    """The camera_info topic beside an image topic, as image_transport pairs them.

    Example:
        >>> camera_info_topic("/tb3_0/camera/rgb/image_raw")
        '/tb3_0/camera/rgb/camera_info'
    """
    return image_topic.rsplit("/", 1)[0] + "/camera_info" if "/" in image_topic \
        else "camera_info"


class Counted:
    """Counts and logs (throttled) malformed messages and failed callbacks, per kind; the
    node keeps running."""

    def __init__(self) -> None:
        self.bad: Counter[str] = Counter()

    def bad_message(self, topic: str, err: BaseException) -> None:
        """Count one message of ``topic`` that could not be used, and log it now and then."""
        self.bad[topic] += 1
        if self.bad[topic] <= 3 or self.bad[topic] % 100 == 0:
            rospy.logwarn("%s: skipped a malformed message (%d so far): %s: %s", topic,
                          self.bad[topic], type(err).__name__, err)


def frame_of(msg: Any, camera: CameraInfo | None, hfov: float = 1.3439) -> Frame:
    """A core frame of a camera image (raw or compressed), with the camera's model from its
    camera_info, or an ideal camera of ``hfov`` when none came.

    Args:
        msg: a sensor_msgs/Image or CompressedImage.
        camera: the latest camera_info's model, or None.
        hfov: the ideal camera's horizontal field of view (rad) when there is none.

    Returns:
        The frame (BGR image, stamp, frame id, camera model).
    """
    compressed = hasattr(msg, "format")
    bgr = msgconv.compressed_to_bgr(msg) if compressed else msgconv.image_to_bgr(msg)
    h, w = bgr.shape[:2]
    fid = str(msg.header.frame_id)
    if camera is not None and (camera.width, camera.height) == (w, h):
        cam = CameraInfo(w, h, camera.K, camera.D, camera.R, camera.P,
                         camera.distortion_model, fid)
    else:
        cam = CameraInfo.from_fov(w, h, hfov, fid)
    return Frame(convert.stamp_ns(msg.header.stamp), fid, bgr, cam)


def image_subscription(callback: Callable[[Any], None], name: str = "image") -> str:
    """Subscribe ``callback`` to the image topic ``name`` (remappable) with ``~transport``
    ``raw`` (sensor_msgs/Image) or ``compressed`` (``NAME/compressed``, CompressedImage);
    returns the resolved topic.

    Raises:
        ConfigError: an unknown transport.
    """
    from sensor_msgs.msg import CompressedImage

    transport = str(param("transport", "raw"))
    topic = rospy.resolve_name(name)
    if transport == "raw":
        rospy.Subscriber(topic, Image, callback, queue_size=1, buff_size=2**24)
    elif transport == "compressed":
        topic += "/compressed"
        rospy.Subscriber(topic, CompressedImage, callback, queue_size=1, buff_size=2**24)
    else:
        raise ConfigError(f"~transport = {transport!r}: allowed raw, compressed")
    return topic


def drive_from_camera(step: Callable[[Frame], Command],
                      describe: Callable[[Command], str]) -> None:
    """The transport of a camera behaviour: ``image`` (+ its ``camera_info``) in,
    ``cmd_vel`` and ``~state`` out; any image that cannot be used, and any failure of the
    behaviour on it, is counted and logged, and the node goes on."""
    from sensor_msgs.msg import CameraInfo as CameraInfoMsg

    pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
    state = rospy.Publisher("~state", String, queue_size=1)
    counted = Counted()
    camera: dict[str, CameraInfo] = {}
    said: set[str] = set()

    def on_info(msg: CameraInfoMsg) -> None:
        try:
            camera["model"] = msgconv.camera_info_from_msg(msg)
        except Exception as err:  # a bad camera_info is counted
            counted.bad_message("camera_info", err)

    def on_image(msg: Any) -> None:
        try:
            cam = camera.get("model")
            if cam is None and "no_info" not in said:
                said.add("no_info")
                rospy.logwarn("%s: no camera_info yet on %s: using an ideal camera",
                              rospy.get_name(), info_topic)
            c = step(frame_of(msg, cam))
        except Exception as err:  # a bad frame must never stop the node
            counted.bad_message("image", err)
            return
        t = Twist()
        t.linear.x, t.angular.z = c.linear, c.angular
        pub.publish(t)
        state.publish(String(data=describe(c)))

    topic = image_subscription(on_image)
    info_topic = camera_info_topic(topic.removesuffix("/compressed"))
    rospy.Subscriber(info_topic, CameraInfoMsg, on_info, queue_size=1)
    rospy.loginfo("%s: camera %s (camera_info %s), commands on %s", rospy.get_name(), topic,
                  info_topic, rospy.resolve_name("cmd_vel"))
    rospy.spin()
