"""``sim_bridge``: the simulator as a Gazebo TurtleBot3 stand-in (the only ROS node that
imports the simulator).

Like ``turtlebot3_gazebo``: the URDF's TF chain (``base_footprint -> base_link ->
camera_link -> camera_rgb_frame -> camera_rgb_optical_frame``, ``base_scan``, ``imu_link``)
latched on ``/tf_static``, ``odom -> base_footprint`` on ``/tf`` (and ``map -> odom`` unless
``~publish_map_odom`` is false, when a localiser runs), the world's occupancy map latched on
``map`` as map_server would (``~publish_map``, by default as ``~publish_map_odom``),
``/clock`` at ``~clock_rate`` (100 Hz) with the camera at ``~camera_rate`` (30 Hz) and the
laser at 5 Hz, rgb8 images with their ``compressed`` (and ``compressedDepth``) siblings for
subscribers that ask, ``odom``, ``scan``, ``imu`` and ``joint_states``; odometry starts at
the spawn pose, as Gazebo's; the ``reset_simulation`` service (std_srvs/Empty) puts the
robot back at its spawn. Topics are relative (``ROS_NAMESPACE`` moves them); ``~tf_prefix``
prefixes the frame names for several robots on one roscore. When the machine cannot keep up,
it says so (throttled) with the real-time factor it reaches.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import replace
from typing import Any

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Quaternion, Twist
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Odometry as OdometryMsg
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo as CameraInfoMsg
from sensor_msgs.msg import CompressedImage, Image, Imu, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg
from std_srvs.srv import Empty, EmptyResponse

from floorsight.errors import ConfigError
from floorsight.geometry.transform import Transform
from floorsight.io import msgconv
from floorsight.robots import robot_profile
from floorsight.ros1 import convert
from floorsight.ros1.common import frame_name, number_param, param, run_node, start_node
from floorsight.sim.simulator import SimStep, Simulator
from floorsight.sim.world import load_world
from floorsight.sim.world_map import occupancy_from_world
from floorsight.types import Pose2D
from floorsight.vision.crop import parse_size

ENCODINGS = ("rgb8", "bgr8")


class _Publishers:
    """The bridge's topics (relative names) and frame names (with the tf prefix)."""

    def __init__(self, prefix: str, has_depth: bool) -> None:
        self.f = lambda name: frame_name(prefix, name)
        q = 2
        self.rgb = rospy.Publisher("camera/rgb/image_raw", Image, queue_size=q)
        self.rgb_c = rospy.Publisher("camera/rgb/image_raw/compressed", CompressedImage,
                                     queue_size=q)
        self.rgb_info = rospy.Publisher("camera/rgb/camera_info", CameraInfoMsg, queue_size=q)
        self.depth = self.depth_c = self.depth_info = None
        if has_depth:
            self.depth = rospy.Publisher("camera/depth/image_raw", Image, queue_size=q)
            self.depth_c = rospy.Publisher("camera/depth/image_raw/compressedDepth",
                                           CompressedImage, queue_size=q)
            self.depth_info = rospy.Publisher("camera/depth/camera_info", CameraInfoMsg,
                                              queue_size=q)
        self.odom = rospy.Publisher("odom", OdometryMsg, queue_size=10)
        self.scan = rospy.Publisher("scan", LaserScanMsg, queue_size=2)
        self.imu = rospy.Publisher("imu", Imu, queue_size=10)
        self.joints = rospy.Publisher("joint_states", JointState, queue_size=10)
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        self.tf = tf2_ros.TransformBroadcaster()
        self.static = tf2_ros.StaticTransformBroadcaster()
        self.odom_in_world: Any = None
        self.map: Any = None


def _quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def main() -> None:
    """Start the node."""
    run_node(_main)


def _main() -> None:
    start_node("sim_bridge")
    world = load_world(str(param("world", "line_following")))
    x, y, yaw = param("x", None), param("y", None), param("yaw", None)
    world = world.with_spawn(x, y, yaw)
    size = str(param("size", "424x240"))
    prof = robot_profile(str(param("profile", "waffle")), parse_size(size) if size else None)
    camera_rate = number_param("camera_rate", number_param("rate", 30.0, above=0.0),
                               above=0.0, hi=200.0)
    clock_rate = number_param("clock_rate", 100.0, above=0.0, hi=1000.0)
    rtf = number_param("real_time_factor", 1.0, lo=0.0)
    encoding = str(param("encoding", "rgb8"))
    if encoding not in ENCODINGS:
        raise ConfigError(f"~encoding = {encoding!r}: allowed {', '.join(ENCODINGS)}")
    publish_map_odom = bool(param("publish_map_odom", True))
    publish_clock = bool(param("publish_clock", True))
    prefix = str(param("tf_prefix", ""))
    sim = Simulator(world, prof, seed=int(number_param("seed", 0, lo=0)),
                    garbage_seed=param("garbage_seed", None),
                    start_ns=time.time_ns() if not publish_clock else 1_000_000_000)
    if publish_clock:
        rospy.set_param("/use_sim_time", True)
    pub = _Publishers(prefix, prof.camera.has_depth)
    pub.odom_in_world = sim.odom_in_world
    f = pub.f
    cmd = {"v": 0.0, "w": 0.0, "t": 0.0}
    lock = threading.Lock()

    def on_cmd(msg: Twist) -> None:
        with lock:
            cmd.update(v=float(msg.linear.x), w=float(msg.angular.z), t=sim.time_s)

    rospy.Subscriber("cmd_vel", Twist, on_cmd, queue_size=1)
    spawn = world.spawn

    def on_reset(_req: Any) -> EmptyResponse:
        # Gazebo's reset: the robot back at its spawn, still, odometry restarted.
        with lock:
            cmd.update(v=0.0, w=0.0, t=-1.0)
            sim.drive.stop()
            sim.set_pose(Pose2D(spawn.x, spawn.y, spawn.yaw))
            sim.drive.odom = Pose2D(0.0, 0.0, 0.0)
        rospy.loginfo("sim_bridge: reset to the spawn (%.2f, %.2f, %.2f)", spawn.x, spawn.y,
                      spawn.yaw)
        return EmptyResponse()

    rospy.Service("reset_simulation", Empty, on_reset)
    s0 = sim.stamp_ns
    if bool(param("publish_map", publish_map_odom)):
        # as map_server would (latched); off when map_server or SLAM publishes the map
        pub.map = rospy.Publisher("map", OccupancyGridMsg, queue_size=1, latch=True)
        pub.map.publish(convert.occupancy_msg(occupancy_from_world(world), s0))
    pub.static.sendTransform([convert.transform_msg(s0, f(p), f(c), T)
                              for p, c, T in prof.urdf_links()])
    cam_info = replace(sim.camera_info, frame_id=f(sim.camera_info.frame_id))
    dt = 1.0 / clock_rate
    camera_rate = min(camera_rate, clock_rate)
    every_scan = max(1, round(clock_rate / 5.0))
    every_odom = max(1, round(clock_rate / 50.0))
    wheels = np.zeros(2)
    last_v = 0.0
    rospy.loginfo("sim_bridge: %s, %s camera %dx%d%s at %.0f Hz, clock at %.0f Hz%s",
                  world.name, prof.name, prof.camera.width, prof.camera.height,
                  "" if prof.camera.has_depth else " (RGB only)", camera_rate,
                  clock_rate, f", frames {prefix}/…" if prefix else "")
    wall0 = time.monotonic()
    n = 0
    while not rospy.is_shutdown():
        with lock:
            stale = sim.time_s - cmd["t"] > 0.5
            v, w = (0.0, 0.0) if stale else (cmd["v"], cmd["w"])
            # a frame whenever the camera's own clock ticks: 30 Hz on a 100 Hz clock is
            # 30 frames a second (3, 3, 4 steps apart), not every 3rd step (33.3 Hz)
            camera_step = n == 0 or int(n * camera_rate / clock_rate) != \
                int((n - 1) * camera_rate / clock_rate)
            step = sim.step((v, w), dt, render=camera_step, scan=n % every_scan == 0)
        s = step.stamp_ns
        if publish_clock:
            pub.clock.publish(Clock(clock=convert.ros_time(s)))
        vel = (sim.drive.v, sim.drive.w)
        half = prof.wheel_separation / 2
        wheels += np.array([vel[0] - vel[1] * half, vel[0] + vel[1] * half]) * dt \
            / prof.wheel_radius
        if n % every_odom == 0:
            _publish_motion(pub, step, s, publish_map_odom, wheels, (vel[0] - last_v) /
                            (dt * every_odom), vel)
            last_v = vel[0]
        if step.scan is not None:
            pub.scan.publish(convert.scan_msg(replace(step.scan, frame_id=f("base_scan"))))
        if step.frame is not None:
            _publish_camera(pub, step, s, cam_info, encoding)
        n += 1
        if rtf > 0:
            ahead = sim.time_s / rtf - (time.monotonic() - wall0)
            if ahead > 0:
                time.sleep(ahead)
            elif ahead < -1.0:
                rospy.logwarn_throttle(
                    10.0, "sim_bridge: the machine does not keep up: %.2fx real time "
                    "(camera %dx%d at %.0f Hz); lower ~size or ~camera_rate",
                    sim.time_s / max(1e-9, time.monotonic() - wall0), prof.camera.width,
                    prof.camera.height, camera_rate)
    sim.close()


def _publish_motion(pub: _Publishers, step: SimStep, s: int, map_odom: bool,
                    wheels: np.ndarray, accel: float, vel: tuple[float, float]) -> None:
    f = pub.f
    odom = step.odom
    # Like Gazebo's diff drive, the odometry frame is the world's (the robot starts at its
    # spawn pose in it); map -> odom carries the drift.
    pose = pub.odom_in_world(odom.pose)
    T_odom_base = Transform.from_pose2d(pose)
    tfs = [convert.transform_msg(s, f("odom"), f("base_footprint"), T_odom_base)]
    if map_odom:
        T_map_base = Transform.from_pose2d(step.truth.pose)
        tfs.insert(0, convert.transform_msg(s, "map", f("odom"),
                                            T_map_base @ T_odom_base.inverse()))
    pub.tf.sendTransform(tfs)
    om = OdometryMsg(header=convert.header(s, f("odom")), child_frame_id=f("base_footprint"))
    om.pose.pose = convert.pose_msg(pose.x, pose.y, pose.yaw)
    om.twist.twist.linear.x, om.twist.twist.angular.z = odom.linear, odom.angular
    pub.odom.publish(om)
    imu = Imu(header=convert.header(s, f("imu_link")))
    imu.orientation = _quaternion(step.truth.pose.yaw)
    imu.angular_velocity.z = vel[1]
    imu.linear_acceleration.x = accel
    imu.linear_acceleration.y = vel[0] * vel[1]
    imu.linear_acceleration.z = 9.81
    pub.imu.publish(imu)
    js = JointState(header=convert.header(s, ""), name=["wheel_left_joint",
                                                         "wheel_right_joint"],
                    position=wheels.tolist(), velocity=[], effort=[])
    pub.joints.publish(js)


def _publish_camera(pub: _Publishers, step: SimStep, s: int, cam_info: Any,
                    encoding: str) -> None:
    import cv2

    frame = step.frame
    assert frame is not None
    fid = cam_info.frame_id
    if pub.rgb.get_num_connections():
        image = cv2.cvtColor(frame.bgr, cv2.COLOR_BGR2RGB) if encoding == "rgb8" else frame.bgr
        pub.rgb.publish(convert.image_msg(image, encoding, s, fid))
    if pub.rgb_c.get_num_connections():
        c = msgconv.compressed_fields(frame.bgr, encoding=encoding)
        pub.rgb_c.publish(CompressedImage(header=convert.header(s, fid), **c))
    pub.rgb_info.publish(convert.camera_info_msg(cam_info, s))
    if frame.depth is not None and pub.depth is not None:
        if pub.depth.get_num_connections():
            pub.depth.publish(convert.depth_msg(frame.depth, s, fid))
        if pub.depth_c is not None and pub.depth_c.get_num_connections():
            c = msgconv.compressed_depth_fields(frame.depth)
            pub.depth_c.publish(CompressedImage(header=convert.header(s, fid),
                                                format=c["format"], data=bytes(c["data"])))
        if pub.depth_info is not None:
            pub.depth_info.publish(convert.camera_info_msg(cam_info, s))
