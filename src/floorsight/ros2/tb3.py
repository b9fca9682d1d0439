"""The ROS 2 (Jazzy) TurtleBot3 topics: names, types and QoS, as the robot's bringup and
the Gazebo simulation publish them, plus floorsight's own outputs.

Example:
    >>> TOPICS["/camera/image_raw"]
    ('sensor_msgs/msg/Image', QoS(reliable=False, transient_local=False, depth=5))
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from floorsight.errors import InvalidParameterError
from floorsight.ros2 import messages as msgs
from floorsight.ros2.node import Node, Publisher, Subscription
from floorsight.ros2.qos import DEFAULT, LATCHED, SENSOR_DATA, TF, QoS

IMAGE = "/camera/image_raw"
COMPRESSED = "/camera/image_raw/compressed"
CAMERA_INFO = "/camera/camera_info"
DEPTH = "/camera/depth/image_raw"
COMPRESSED_DEPTH = "/camera/depth/image_raw/compressedDepth"
DEPTH_INFO = "/camera/depth/camera_info"
SCAN = "/scan"
ODOM = "/odom"
TF_TOPIC = "/tf"
TF_STATIC = "/tf_static"
CLOCK = "/clock"
CMD_VEL = "/cmd_vel"
MARKERS = "/garbage/markers"
POSES = "/garbage/poses"
GARBAGE_IMAGE = "/garbage/image"
MAP = "/map"
IMU = "/imu"
JOINT_STATES = "/joint_states"

TOPICS: dict[str, tuple[str, QoS]] = {
    IMAGE: (msgs.IMAGE, SENSOR_DATA),
    COMPRESSED: (msgs.COMPRESSED, SENSOR_DATA),
    CAMERA_INFO: (msgs.CAMERA_INFO, SENSOR_DATA),
    DEPTH: (msgs.IMAGE, SENSOR_DATA),
    COMPRESSED_DEPTH: (msgs.COMPRESSED, SENSOR_DATA),
    DEPTH_INFO: (msgs.CAMERA_INFO, SENSOR_DATA),
    SCAN: (msgs.SCAN, SENSOR_DATA),
    ODOM: (msgs.ODOM, DEFAULT),
    TF_TOPIC: (msgs.TF, TF),
    TF_STATIC: (msgs.TF, LATCHED),
    CLOCK: (msgs.CLOCK, DEFAULT),
    CMD_VEL: (msgs.TWIST_STAMPED, DEFAULT),
    MARKERS: (msgs.MARKER_ARRAY, LATCHED),
    POSES: (msgs.POSE_ARRAY, LATCHED),
    GARBAGE_IMAGE: (msgs.IMAGE, SENSOR_DATA),
    MAP: (msgs.OCCUPANCY_GRID, LATCHED),
    IMU: (msgs.IMU, SENSOR_DATA),
    JOINT_STATES: (msgs.JOINT_STATE, DEFAULT),
}
"""Topic -> (type, QoS). ``/cmd_vel`` is TwistStamped on Jazzy's TurtleBot3; the nodes
take ``-p cmd_vel_stamped:=false`` for robots that still listen to Twist."""


TRANSPORTS = {"raw": "", "compressed": "/compressed", "compressedDepth": "/compressedDepth"}


def camera_topic(base: str, transport: str = "raw") -> tuple[str, str]:
    """(topic, type) of a camera stream under image_transport's naming: ``raw`` is the
    Image itself, ``compressed`` (jpeg/png) and ``compressedDepth`` add a suffix and carry
    CompressedImage.

    Example:
        >>> camera_topic(IMAGE, "compressed")
        ('/camera/image_raw/compressed', 'sensor_msgs/msg/CompressedImage')

    Raises:
        InvalidParameterError: an unknown transport.
    """
    if transport not in TRANSPORTS:
        raise InvalidParameterError(f"image transport {transport!r}: allowed "
                                    f"{', '.join(TRANSPORTS)}")
    return base + TRANSPORTS[transport], msgs.IMAGE if transport == "raw" else msgs.COMPRESSED


GLOBAL = (TF_TOPIC, TF_STATIC, CLOCK)
"""Topics ROS 2 keeps global; a namespaced robot remaps them (``-r /tf:=tf``)."""


def relative(topic: str) -> str:
    """The name a node uses for a TurtleBot3 topic: relative, so that ``-r __ns:=/tb3_0``
    moves it under the robot's namespace as in a multi-robot launch, except the global
    ``/tf``, ``/tf_static`` and ``/clock``.

    Example:
        >>> relative(IMAGE), relative(TF_TOPIC)
        ('camera/image_raw', '/tf')
    """
    return topic if topic in GLOBAL else topic.lstrip("/")


def publisher(node: Node, topic: str, msgtype: str | None = None) -> Publisher:
    """A publisher of a TurtleBot3 topic with its type and QoS from :data:`TOPICS`.

    Args:
        node: the node.
        topic: a key of :data:`TOPICS`.
        msgtype: another type than the table's (``/cmd_vel`` as Twist).

    Returns:
        The publisher.
    """
    t, qos = TOPICS[topic]
    return node.create_publisher(relative(topic), msgtype or t, qos)


def subscription(node: Node, topic: str, callback: Callable[[Any], None],
                 msgtype: str | None = None) -> Subscription:
    """A subscription to a TurtleBot3 topic with its type and QoS from :data:`TOPICS`.

    Args:
        node: the node.
        topic: a key of :data:`TOPICS`.
        callback: gets each message.
        msgtype: another type than the table's (compressed streams, Twist).

    Returns:
        The subscription.
    """
    t, qos = TOPICS[topic]
    return node.create_subscription(relative(topic), msgtype or t, callback, qos)


def cmd_vel_type(stamped: bool) -> str:
    """``geometry_msgs/msg/TwistStamped`` (Jazzy TurtleBot3) or ``Twist``."""
    return msgs.TWIST_STAMPED if stamped else msgs.TWIST
