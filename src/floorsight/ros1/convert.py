"""Core types <-> rospy messages (on top of :mod:`floorsight.io.msgconv`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import rospy
from geometry_msgs.msg import Pose, PoseArray, Quaternion, TransformStamped
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo as CameraInfoMsg
from sensor_msgs.msg import Image, LaserScan
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from floorsight.geometry.transform import Transform
from floorsight.io import msgconv
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.types import CameraInfo
from floorsight.types import LaserScan as CoreScan


def ros_time(stamp_ns: int) -> rospy.Time:
    """A rospy.Time from nanoseconds."""
    return rospy.Time(stamp_ns // 10**9, stamp_ns % 10**9)


def stamp_ns(t: Any) -> int:
    """Nanoseconds of a rospy.Time."""
    return int(t.secs) * 10**9 + int(t.nsecs)


def header(stamp: int, frame_id: str) -> Header:
    """A std_msgs/Header."""
    return Header(stamp=ros_time(stamp), frame_id=frame_id)


def image_msg(array: np.ndarray, encoding: str, stamp: int, frame_id: str) -> Image:
    """A sensor_msgs/Image.

    Args:
        array: image data (H x W or H x W x C) matching ``encoding``, e.g. BGR uint8.
        encoding: ROS image encoding, e.g. ``bgr8``.
        stamp: header time, in int nanoseconds.
        frame_id: header frame id (an optical frame).

    Returns:
        The message, little-endian and unpadded.

    Raises:
        InvalidImageError: ``array`` does not fit ``encoding``.
    """
    f = msgconv.image_fields(array, encoding)
    f["data"] = bytes(f["data"])
    return Image(header=header(stamp, frame_id), **f)


def depth_msg(depth_m: np.ndarray, stamp: int, frame_id: str, encoding: str = "32FC1"
              ) -> Image:
    """A depth sensor_msgs/Image (32FC1 metres, as Gazebo's depth camera publishes).

    Args:
        depth_m: H x W depth in metres, NaN invalid.
        stamp: header time, in int nanoseconds.
        frame_id: header frame id (an optical frame).
        encoding: ``32FC1`` (metres, NaN kept) or ``16UC1`` (millimetres, NaN as 0).

    Returns:
        The message.

    Raises:
        InvalidImageError: an unsupported ``encoding``.
    """
    f = msgconv.depth_fields(depth_m, encoding)
    f["data"] = bytes(f["data"])
    return Image(header=header(stamp, frame_id), **f)


def camera_info_msg(cam: CameraInfo, stamp: int) -> CameraInfoMsg:
    """A sensor_msgs/CameraInfo (ROS 1 upper-case matrices)."""
    f = msgconv.camera_info_fields(cam)
    return CameraInfoMsg(header=header(stamp, cam.frame_id), height=f["height"],
                         width=f["width"], distortion_model=f["distortion_model"],
                         D=list(f["D"]), K=list(f["K"]), R=list(f["R"]), P=list(f["P"]))


def occupancy_msg(grid: OccupancyGrid, stamp: int) -> OccupancyGridMsg:
    """A nav_msgs/OccupancyGrid, as map_server publishes it."""
    f = msgconv.grid_fields(grid)
    m = OccupancyGridMsg(header=header(stamp, grid.frame_id), data=f["data"])
    m.info.map_load_time = ros_time(stamp)
    m.info.resolution, m.info.width, m.info.height = f["resolution"], f["width"], f["height"]
    m.info.origin = pose_msg(*f["origin_xy"])
    return m


def scan_msg(scan: CoreScan) -> LaserScan:
    """A sensor_msgs/LaserScan."""
    n = len(scan.ranges)
    return LaserScan(header=header(scan.stamp_ns, scan.frame_id), angle_min=scan.angle_min,
                     angle_max=scan.angle_min + scan.angle_increment * (n - 1),
                     angle_increment=scan.angle_increment, range_min=scan.range_min,
                     range_max=scan.range_max, ranges=scan.ranges.tolist())


def transform_msg(stamp: int, parent: str, child: str, T: Transform) -> TransformStamped:
    """A geometry_msgs/TransformStamped.

    Args:
        stamp: header time, in int nanoseconds.
        parent: parent frame id (the header's frame).
        child: child frame id.
        T: ``T_parent_child``, mapping points in ``child`` into ``parent`` (metres).

    Returns:
        The message.
    """
    m = TransformStamped()
    m.header = header(stamp, parent)
    m.child_frame_id = child
    xyz, q = msgconv.transform_fields(T)
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = xyz
    m.transform.rotation = Quaternion(*q)
    return m


def pose_msg(x: float, y: float, yaw: float = 0.0) -> Pose:
    """A geometry_msgs/Pose on the floor (z = 0, rotation about z only).

    Args:
        x: position, in metres.
        y: position, in metres.
        yaw: heading about z, in radians.

    Returns:
        The message.
    """
    p = Pose()
    p.position.x, p.position.y = x, y
    p.orientation = Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return p


def garbage_markers(items: list[Any], frame: str, stamp_ns: int, shown: set[int]
                    ) -> tuple[MarkerArray, PoseArray]:
    """The garbage map as RViz shows it: one cylinder per item with its stable id, DELETE
    for ids shown before and merged away (no ghosts), DELETEALL while nothing is shown.

    Args:
        items: the map's confirmed items (``id``, ``x``, ``y``, ``kind``).
        frame: the map frame.
        stamp_ns: the stamp of the frame that changed the map.
        shown: the ids published last time.

    Returns:
        The markers and the items' poses.
    """
    stamp = ros_time(stamp_ns)
    ids = {it.id for it in items}
    arr = MarkerArray()
    if not items and not shown:
        arr.markers.append(Marker(ns="garbage", action=Marker.DELETEALL))
    for gone in sorted(shown - ids):
        arr.markers.append(Marker(ns="garbage", id=gone, action=Marker.DELETE))
    for it in items:
        m = Marker(ns="garbage", id=it.id, type=Marker.CYLINDER, action=Marker.ADD,
                   pose=pose_msg(it.x, it.y), text=it.kind)
        m.pose.position.z = 0.02
        m.scale.x = m.scale.y = 0.12
        m.scale.z = 0.04
        m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.3, 0.1, 0.9
        arr.markers.append(m)
    for m in arr.markers:
        m.header.frame_id, m.header.stamp = frame, stamp
    poses = PoseArray(poses=[pose_msg(it.x, it.y) for it in items])
    poses.header.frame_id, poses.header.stamp = frame, stamp
    return arr, poses
