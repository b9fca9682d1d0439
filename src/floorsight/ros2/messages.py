"""Core types <-> ROS 2 (Jazzy) messages as rosbags' classes (the ROS 2 side of
:mod:`floorsight.ros1.convert`, on top of :mod:`floorsight.io.msgconv`).

Example:
    >>> import numpy as np
    >>> m = image_msg(np.zeros((2, 3, 3), np.uint8), "rgb8", 1_500_000_000, "cam")
    >>> m.header.stamp.sec, m.header.stamp.nanosec, m.step
    (1, 500000000, 9)
    >>> stamp_ns(m.header.stamp)
    1500000000
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from floorsight.geometry.transform import Transform, matrix_to_quaternion
from floorsight.io import msgconv
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.ros2.wire import msg_class
from floorsight.types import CameraInfo, Pose2D
from floorsight.types import LaserScan as CoreScan

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
SCAN = "sensor_msgs/msg/LaserScan"
ODOM = "nav_msgs/msg/Odometry"
TF = "tf2_msgs/msg/TFMessage"
CLOCK = "rosgraph_msgs/msg/Clock"
TWIST = "geometry_msgs/msg/Twist"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
POSE_ARRAY = "geometry_msgs/msg/PoseArray"
STRING = "std_msgs/msg/String"
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
IMU = "sensor_msgs/msg/Imu"
JOINT_STATE = "sensor_msgs/msg/JointState"
ALL_TYPES = (IMAGE, COMPRESSED, CAMERA_INFO, SCAN, ODOM, TF, CLOCK, TWIST, TWIST_STAMPED,
             MARKER_ARRAY, POSE_ARRAY, STRING, OCCUPANCY_GRID, IMU, JOINT_STATE)
"""Every message type the ROS 2 nodes publish or subscribe to."""


def _m(name: str) -> Any:
    return msg_class(name)


def time_msg(stamp: int) -> Any:
    """A builtin_interfaces/msg/Time from nanoseconds."""
    return _m("builtin_interfaces/msg/Time")(sec=stamp // 10**9, nanosec=stamp % 10**9)


def stamp_ns(t: Any) -> int:
    """Nanoseconds of a builtin_interfaces/msg/Time."""
    return int(t.sec) * 10**9 + int(t.nanosec)


def header(stamp: int, frame_id: str) -> Any:
    """A std_msgs/msg/Header (ROS 2: no seq)."""
    return _m("std_msgs/msg/Header")(stamp=time_msg(stamp), frame_id=frame_id)


def image_msg(array: np.ndarray, encoding: str, stamp: int, frame_id: str) -> Any:
    """A sensor_msgs/msg/Image.

    Args:
        array: H x W (x C) pixels.
        encoding: a ROS encoding (``rgb8``, ``bgr8``, ``mono8``, ``16UC1``, ``32FC1`` ...).
        stamp: nanoseconds.
        frame_id: the camera's optical frame.

    Returns:
        The message.
    """
    return _m(IMAGE)(header=header(stamp, frame_id), **msgconv.image_fields(array, encoding))


def depth_msg(depth_m: np.ndarray, stamp: int, frame_id: str, encoding: str = "32FC1"
              ) -> Any:
    """A depth image (32FC1 metres, as Gazebo's depth camera; or 16UC1 mm).

    Args:
        depth_m: float metres, NaN where invalid.
        stamp: nanoseconds.
        frame_id: the camera's optical frame.
        encoding: ``32FC1`` or ``16UC1``.

    Returns:
        The message.
    """
    return _m(IMAGE)(header=header(stamp, frame_id), **msgconv.depth_fields(depth_m, encoding))


def compressed_msg(bgr: np.ndarray, stamp: int, frame_id: str, quality: int = 90) -> Any:
    """A sensor_msgs/msg/CompressedImage (jpeg), as image_transport's compressed plugin.

    Args:
        bgr: the colour image.
        stamp: nanoseconds.
        frame_id: the camera's optical frame.
        quality: JPEG quality 0..100.

    Returns:
        The message.
    """
    import cv2

    ok, jpg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, quality])
    assert ok
    return _m(COMPRESSED)(header=header(stamp, frame_id), format="rgb8; jpeg compressed bgr8",
                          data=np.frombuffer(jpg.tobytes(), np.uint8))


def bgr_of(msg: Any) -> np.ndarray:
    """BGR pixels of an Image or a (jpeg/png) CompressedImage."""
    if hasattr(msg, "format"):
        return msgconv.compressed_to_bgr(msg)
    return msgconv.image_to_bgr(msg)


def depth_of(msg: Any) -> np.ndarray:
    """Depth in metres of a depth Image or a ``compressedDepth`` CompressedImage."""
    if hasattr(msg, "format"):
        return msgconv.compressed_depth_to_metres(msg)
    return msgconv.depth_to_metres(msg)


def compressed_depth_msg(depth_m: np.ndarray, stamp: int, frame_id: str) -> Any:
    """image_transport's ``compressedDepth`` CompressedImage (16UC1 mm in a PNG).

    Args:
        depth_m: float metres, NaN where invalid.
        stamp: nanoseconds.
        frame_id: the camera's optical frame.

    Returns:
        The message.
    """
    return _m(COMPRESSED)(header=header(stamp, frame_id),
                          **msgconv.compressed_depth_fields(depth_m))


def camera_info_msg(cam: CameraInfo, stamp: int) -> Any:
    """A sensor_msgs/msg/CameraInfo (ROS 2 lower-case matrices)."""
    f = msgconv.camera_info_fields(cam, ros2=True)
    roi = _m("sensor_msgs/msg/RegionOfInterest")(x_offset=0, y_offset=0, height=0, width=0,
                                                 do_rectify=False)
    return _m(CAMERA_INFO)(
        header=header(stamp, cam.frame_id), height=f["height"], width=f["width"],
        distortion_model=f["distortion_model"],
        **{k: np.asarray(f[k], np.float64) for k in "dkrp"},
        binning_x=0, binning_y=0, roi=roi)


def scan_msg(scan: CoreScan) -> Any:
    """A sensor_msgs/msg/LaserScan."""
    n = len(scan.ranges)
    return _m(SCAN)(
        header=header(scan.stamp_ns, scan.frame_id), angle_min=scan.angle_min,
        angle_max=scan.angle_min + scan.angle_increment * (n - 1),
        angle_increment=scan.angle_increment, time_increment=0.0, scan_time=0.0,
        range_min=scan.range_min, range_max=scan.range_max,
        ranges=np.asarray(scan.ranges, np.float32), intensities=np.zeros(0, np.float32))


def _vec(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
    return _m("geometry_msgs/msg/Vector3")(x=float(x), y=float(y), z=float(z))


def _quat(q: tuple[float, float, float, float]) -> Any:
    return _m("geometry_msgs/msg/Quaternion")(x=float(q[0]), y=float(q[1]), z=float(q[2]),
                                              w=float(q[3]))


def transform_msg(stamp: int, parent: str, child: str, T: Transform) -> Any:
    """A geometry_msgs/msg/TransformStamped.

    Args:
        stamp: nanoseconds.
        parent: the header's frame.
        child: the child frame.
        T: the transform parent <- child.

    Returns:
        The message.
    """
    q = matrix_to_quaternion(T.R)
    return _m("geometry_msgs/msg/TransformStamped")(
        header=header(stamp, parent), child_frame_id=child,
        transform=_m("geometry_msgs/msg/Transform")(translation=_vec(*T.t),
                                                    rotation=_quat(q)))


def tf_msg(transforms: list[Any]) -> Any:
    """A tf2_msgs/msg/TFMessage."""
    return _m(TF)(transforms=transforms)


def transform_of(m: Any) -> Transform:
    """The Transform of a geometry_msgs/msg/TransformStamped (the one conversion:
    :func:`floorsight.io.msgconv.transform_from_msg`, NaN and zero rotations refused)."""
    return msgconv.transform_from_msg(m)


def pose_msg(x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> Any:
    """A geometry_msgs/msg/Pose on the floor.

    Args:
        x: metres.
        y: metres.
        yaw: radians about z.
        z: metres.

    Returns:
        The message.
    """
    return _m("geometry_msgs/msg/Pose")(
        position=_m("geometry_msgs/msg/Point")(x=float(x), y=float(y), z=float(z)),
        orientation=_quat((0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))))


def yaw_of(q: Any) -> float:
    """The yaw of a geometry_msgs/msg/Quaternion."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def odom_msg(stamp: int, pose: Pose2D, linear: float, angular: float,
             child: str = "base_footprint") -> Any:
    """A nav_msgs/msg/Odometry in ``odom``.

    Args:
        stamp: nanoseconds.
        pose: the planar pose in ``odom``.
        linear: forward speed, m/s.
        angular: turn rate, rad/s.
        child: the robot's base frame.

    Returns:
        The message.
    """
    cov = np.zeros(36, np.float64)
    return _m(ODOM)(
        header=header(stamp, "odom"), child_frame_id=child,
        pose=_m("geometry_msgs/msg/PoseWithCovariance")(
            pose=pose_msg(pose.x, pose.y, pose.yaw), covariance=cov),
        twist=_m("geometry_msgs/msg/TwistWithCovariance")(
            twist=twist_msg(linear, angular), covariance=cov.copy()))


def imu_msg(stamp: int, yaw: float, angular: float, accel: tuple[float, float, float],
            frame: str = "imu_link") -> Any:
    """A sensor_msgs/msg/Imu of a robot on a level floor (orientation from its yaw).

    Args:
        stamp: nanoseconds.
        yaw: heading, rad.
        angular: turn rate, rad/s.
        accel: linear acceleration (x, y, z), m/s^2 (z: gravity's 9.81).
        frame: the IMU's frame.

    Returns:
        The message.
    """
    cov = np.zeros(9, np.float64)
    return _m(IMU)(
        header=header(stamp, frame), orientation=_quat((0.0, 0.0, math.sin(yaw / 2),
                                                        math.cos(yaw / 2))),
        orientation_covariance=cov, angular_velocity=_vec(0.0, 0.0, angular),
        angular_velocity_covariance=cov.copy(), linear_acceleration=_vec(*accel),
        linear_acceleration_covariance=cov.copy())


def joint_state_msg(stamp: int, names: list[str], positions: list[float]) -> Any:
    """A sensor_msgs/msg/JointState (positions only, as Gazebo's joint state publisher).

    Args:
        stamp: nanoseconds.
        names: the joints.
        positions: their angles, rad.

    Returns:
        The message.
    """
    return _m(JOINT_STATE)(
        header=header(stamp, ""), name=names, position=np.asarray(positions, np.float64),
        velocity=np.zeros(0, np.float64), effort=np.zeros(0, np.float64))


def pose_of_odom(m: Any) -> Pose2D:
    """The planar pose of a nav_msgs/msg/Odometry."""
    p = m.pose.pose
    return Pose2D(p.position.x, p.position.y, yaw_of(p.orientation))


def twist_msg(linear: float, angular: float) -> Any:
    """A geometry_msgs/msg/Twist."""
    return _m(TWIST)(linear=_vec(linear), angular=_vec(0.0, 0.0, angular))


def twist_stamped_msg(linear: float, angular: float, stamp: int,
                      frame_id: str = "base_link") -> Any:
    """A geometry_msgs/msg/TwistStamped (TurtleBot3 on Jazzy).

    Args:
        linear: forward speed, m/s.
        angular: turn rate, rad/s.
        stamp: nanoseconds.
        frame_id: the robot's frame.

    Returns:
        The message.
    """
    return _m(TWIST_STAMPED)(header=header(stamp, frame_id), twist=twist_msg(linear, angular))


def velocity_of(m: Any) -> tuple[float, float]:
    """(linear x, angular z) of a Twist or TwistStamped."""
    t = m.twist if hasattr(m, "twist") else m
    return float(t.linear.x), float(t.angular.z)


def clock_msg(stamp: int) -> Any:
    """A rosgraph_msgs/msg/Clock."""
    return _m(CLOCK)(clock=time_msg(stamp))


def string_msg(text: str) -> Any:
    """A std_msgs/msg/String."""
    return _m(STRING)(data=text)


def occupancy_msg(grid: OccupancyGrid, stamp: int) -> Any:
    """A nav_msgs/msg/OccupancyGrid, as Nav2's map_server publishes it."""
    f = msgconv.grid_fields(grid)
    info = _m("nav_msgs/msg/MapMetaData")(
        map_load_time=time_msg(stamp), resolution=f["resolution"], width=f["width"],
        height=f["height"], origin=pose_msg(*f["origin_xy"]))
    return _m(OCCUPANCY_GRID)(header=header(stamp, grid.frame_id), info=info,
                              data=np.asarray(f["data"], np.int8))


def garbage_markers(items: list[Any], frame: str, stamp: int,
                    shown: set[int] | None = None) -> tuple[Any, Any]:
    """The garbage map as the ROS 1 node publishes it.

    Args:
        items: the map's confirmed items (``id``, ``x``, ``y``, ``kind``).
        frame: the map frame.
        stamp: nanoseconds.
        shown: the ids published last time: those merged away get a DELETE (no ghost).

    Returns:
        A visualization_msgs/msg/MarkerArray (one cylinder per item, stable ids) and a
        geometry_msgs/msg/PoseArray.
    """
    Marker = _m("visualization_msgs/msg/Marker")
    colour = _m("std_msgs/msg/ColorRGBA")(r=1.0, g=0.3, b=0.1, a=0.9)
    none = _m("builtin_interfaces/msg/Duration")(sec=0, nanosec=0)
    tex = _m(COMPRESSED)(header=header(0, ""), format="", data=np.zeros(0, np.uint8))
    mesh = _m("visualization_msgs/msg/MeshFile")(filename="", data=np.zeros(0, np.uint8))
    markers = [Marker(
        header=header(stamp, frame), ns="garbage", id=int(it.id), type=Marker.CYLINDER,
        action=Marker.ADD, pose=pose_msg(it.x, it.y, z=0.02), scale=_vec(0.12, 0.12, 0.04),
        color=colour, lifetime=none, frame_locked=False, points=[], colors=[],
        texture_resource="", texture=tex, uv_coordinates=[], text=str(it.kind),
        mesh_resource="", mesh_file=mesh, mesh_use_embedded_materials=False)
        for it in items]
    ids = {int(it.id) for it in items}
    markers += [Marker(
        header=header(stamp, frame), ns="garbage", id=gone, type=Marker.CYLINDER,
        action=Marker.DELETE, pose=pose_msg(0.0, 0.0), scale=_vec(0.12, 0.12, 0.04),
        color=colour, lifetime=none, frame_locked=False, points=[], colors=[],
        texture_resource="", texture=tex, uv_coordinates=[], text="",
        mesh_resource="", mesh_file=mesh, mesh_use_embedded_materials=False)
        for gone in sorted((shown or set()) - ids)]
    poses = _m(POSE_ARRAY)(header=header(stamp, frame),
                           poses=[pose_msg(it.x, it.y) for it in items])
    return _m(MARKER_ARRAY)(markers=markers), poses
