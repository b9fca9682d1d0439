"""The ROS 1 nodes. Each is a thin adapter: messages in, core call, messages out.

Parameters come from the private namespace (``_world:=line_following`` on the command line,
``<param>`` in a launch file); topics are remappable as usual (``image:=/my/camera``).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseArray, Twist
from nav_msgs.msg import Odometry as OdometryMsg
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo as CameraInfoMsg
from sensor_msgs.msg import Image
from sensor_msgs.msg import LaserScan as LaserScanMsg
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from floorsight.control.behaviours import (
    ColourSearch,
    ColourSearchConfig,
    Command,
    LineFollowConfig,
    LineFollower,
    line_setpoint,
)
from floorsight.errors import FloorsightError
from floorsight.geometry.transform import Transform
from floorsight.io import msgconv
from floorsight.mapping.garbage_pipeline import GarbagePipeline
from floorsight.ros1 import convert
from floorsight.sim.robot import robot_profile
from floorsight.sim.simulator import BASE_FRAME, Simulator
from floorsight.sim.world import load_world
from floorsight.types import CameraInfo, Frame, Pose2D
from floorsight.vision.crop import parse_size
from floorsight.viz.draw import draw_detections

log = logging.getLogger(__name__)


def _param(name: str, default: Any) -> Any:
    return rospy.get_param("~" + name, default)


class _Counted:
    """Counts and logs malformed messages; the node keeps running."""

    def __init__(self) -> None:
        self.bad: Counter[str] = Counter()

    def bad_message(self, topic: str, err: Exception) -> None:
        self.bad[topic] += 1
        if self.bad[topic] <= 3 or self.bad[topic] % 100 == 0:
            rospy.logwarn("%s: skipped a malformed message (%d so far): %s", topic,
                          self.bad[topic], err)


# ------------------------------------------------------------------- sim_bridge ----


def sim_bridge() -> None:
    """The simulator as a Gazebo stand-in, with the TurtleBot3 topic names."""
    rospy.init_node("sim_bridge")
    world = load_world(_param("world", "line_following"))
    x, y, yaw = _param("x", None), _param("y", None), _param("yaw", None)
    world = world.with_spawn(x, y, yaw)
    prof = robot_profile(_param("profile", "waffle"), parse_size(_param("size", "424x240")))
    rate = float(_param("rate", 15.0))
    rtf = float(_param("real_time_factor", 1.0))
    sim = Simulator(world, prof, seed=int(_param("seed", 0)),
                    garbage_seed=_param("garbage_seed", None))
    rospy.set_param("/use_sim_time", True)
    pubs = {
        "rgb": rospy.Publisher("/camera/rgb/image_raw", Image, queue_size=2),
        "rgb_info": rospy.Publisher("/camera/rgb/camera_info", CameraInfoMsg, queue_size=2),
        "depth": rospy.Publisher("/camera/depth/image_raw", Image, queue_size=2),
        "depth_info": rospy.Publisher("/camera/depth/camera_info", CameraInfoMsg,
                                      queue_size=2),
        "odom": rospy.Publisher("/odom", OdometryMsg, queue_size=10),
        "scan": rospy.Publisher("/scan", LaserScanMsg, queue_size=2),
        "clock": rospy.Publisher("/clock", Clock, queue_size=10),
    }
    tf_pub = tf2_ros.TransformBroadcaster()
    static = tf2_ros.StaticTransformBroadcaster()
    cmd = {"v": 0.0, "w": 0.0, "t": 0.0}
    lock = threading.Lock()

    def on_cmd(msg: Twist) -> None:
        with lock:
            cmd.update(v=float(msg.linear.x), w=float(msg.angular.z), t=sim.time_s)

    rospy.Subscriber("/cmd_vel", Twist, on_cmd, queue_size=1)
    s0 = sim.stamp_ns
    T_base_laser = Transform(np.eye(3), np.array(prof.laser_xyz))
    static.sendTransform([
        convert.transform_msg(s0, BASE_FRAME, sim.camera_info.frame_id, sim.T_base_camera),
        convert.transform_msg(s0, BASE_FRAME, "base_scan", T_base_laser),
    ])
    dt = 1.0 / rate
    rospy.loginfo("sim_bridge: %s, %s camera %dx%d at %.0f Hz", world.name, prof.name,
                  prof.camera.width, prof.camera.height, rate)
    wall0 = time.monotonic()
    while not rospy.is_shutdown():
        with lock:
            stale = sim.time_s - cmd["t"] > 0.5
            v, w = (0.0, 0.0) if stale else (cmd["v"], cmd["w"])
        step = sim.step((v, w), dt)
        s = step.stamp_ns
        pubs["clock"].publish(Clock(clock=convert.ros_time(s)))
        odom = step.odom
        T_odom_base = Transform.from_matrix(odom.pose.to_matrix())
        T_map_base = Transform.from_matrix(step.truth.pose.to_matrix())
        tf_pub.sendTransform([
            convert.transform_msg(s, "map", "odom", T_map_base @ T_odom_base.inverse()),
            convert.transform_msg(s, "odom", BASE_FRAME, T_odom_base),
        ])
        om = OdometryMsg(header=convert.header(s, "odom"), child_frame_id=BASE_FRAME)
        om.pose.pose = convert.pose_msg(odom.pose.x, odom.pose.y, odom.pose.yaw)
        om.twist.twist.linear.x, om.twist.twist.angular.z = odom.linear, odom.angular
        pubs["odom"].publish(om)
        if step.scan is not None:
            pubs["scan"].publish(convert.scan_msg(step.scan))
        if step.frame is not None:
            fid = step.frame.camera_info.frame_id
            pubs["rgb"].publish(convert.image_msg(step.frame.bgr, "bgr8", s, fid))
            pubs["rgb_info"].publish(convert.camera_info_msg(step.frame.camera_info, s))
            if step.frame.depth is not None:
                pubs["depth"].publish(convert.depth_msg(step.frame.depth, s, fid))
                pubs["depth_info"].publish(convert.camera_info_msg(step.frame.camera_info, s))
        if rtf > 0:
            ahead = sim.time_s / rtf - (time.monotonic() - wall0)
            if ahead > 0:
                time.sleep(ahead)
    sim.close()


# ------------------------------------------------------------------- behaviours ----


def _frame_of(msg: Image, hfov: float = 1.3439) -> Frame:
    bgr = msgconv.image_to_bgr(msg)
    h, w = bgr.shape[:2]
    cam = CameraInfo.from_fov(w, h, hfov, msg.header.frame_id)
    return Frame(convert.stamp_ns(msg.header.stamp), msg.header.frame_id, bgr, cam)


def line_follower() -> None:
    """Follow a line: camera image in, /cmd_vel out (and ~state)."""
    rospy.init_node("line_follower")
    base = LineFollowConfig()
    cfg = LineFollowConfig(
        line_colour=_param("color", base.line_colour), kp=float(_param("kp", base.kp)),
        ki=float(_param("ki", base.ki)), kd=float(_param("kd", base.kd)),
        linear=float(_param("linear", base.linear)), band=float(_param("band", base.band)),
        finish_colour=_param("finish_color", base.finish_colour) or None,
        setpoint=float(_param("setpoint", _waffle_setpoint(base.band))))
    behaviour = LineFollower(cfg)
    odom: dict[str, Pose2D] = {}
    rospy.Subscriber("/odom", OdometryMsg, lambda m: odom.update(p=_pose_of_odom(m)),
                     queue_size=1)
    _drive_from_camera(lambda f: behaviour.step(f, odom.get("p")), lambda c: c.state)


def _drive_from_camera(step: Callable[[Frame], Command],
                       describe: Callable[[Command], str]) -> None:
    """The transport of a camera behaviour: ``image`` in, ``/cmd_vel`` and ``~state`` out;
    malformed images are counted and skipped."""
    pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    state = rospy.Publisher("~state", String, queue_size=1)
    counted = _Counted()

    def on_image(msg: Image) -> None:
        try:
            frame = _frame_of(msg)
        except FloorsightError as err:
            counted.bad_message("image", err)
            return
        c = step(frame)
        t = Twist()
        t.linear.x, t.angular.z = c.linear, c.angular
        pub.publish(t)
        state.publish(String(data=describe(c)))

    rospy.Subscriber("image", Image, on_image, queue_size=1, buff_size=2**24)
    rospy.spin()


def _waffle_setpoint(band: float) -> float:
    cam = robot_profile("waffle", (424, 240)).camera
    return line_setpoint(cam.info(), cam.T_base_optical(), band)


def _pose_of_odom(m: OdometryMsg) -> Pose2D:
    q = m.pose.pose.orientation
    return Pose2D(m.pose.pose.position.x, m.pose.pose.position.y,
                  math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)))


def colour_search() -> None:
    """Face each coloured pillar in turn: camera image in, /cmd_vel out (and ~state)."""
    rospy.init_node("colour_search")
    colours = [c.strip() for c in str(_param("colours", "blue,turquoise,green,red")).split(",")]
    behaviour = ColourSearch(colours, ColourSearchConfig(wait_s=float(_param("wait", 2.0))))
    _drive_from_camera(
        behaviour.step,
        lambda c: f"{c.state} faced={','.join(s.colour for s in behaviour.faced)}")


# -------------------------------------------------------------- garbage_detector ----


def garbage_detector() -> None:
    """Colour + depth + camera info in (approximately synchronised), transforms looked up
    at the image stamp; /garbage/markers, /garbage/poses and an annotated image out."""
    import message_filters

    rospy.init_node("garbage_detector")
    pipeline = _param("pipeline", "floor")
    map_frame = _param("map_frame", "map")
    base_frame = _param("base_frame", BASE_FRAME)
    buf = tf2_ros.Buffer(rospy.Duration(30.0))
    tf2_ros.TransformListener(buf)
    markers = rospy.Publisher("/garbage/markers", MarkerArray, queue_size=1, latch=True)
    poses = rospy.Publisher("/garbage/poses", PoseArray, queue_size=1, latch=True)
    image_pub = rospy.Publisher("/garbage/image", Image, queue_size=1)
    counted = _Counted()
    state: dict[str, Any] = {}

    def on_frames(rgb: Image, depth: Image, info: CameraInfoMsg) -> None:
        stamp = rgb.header.stamp
        try:
            cam = msgconv.camera_info_from_msg(info, rgb.header.frame_id)
            frame = Frame(convert.stamp_ns(stamp), rgb.header.frame_id,
                          msgconv.image_to_bgr(rgb), cam, msgconv.depth_to_metres(depth))
        except FloorsightError as err:
            counted.bad_message("camera", err)
            return
        try:
            T_mb = convert.transform_of(buf.lookup_transform(map_frame, base_frame, stamp,
                                                             rospy.Duration(0.3)))
            if "gp" not in state:
                T_bc = convert.transform_of(buf.lookup_transform(
                    base_frame, rgb.header.frame_id, rospy.Time(0), rospy.Duration(0.3)))
                state["gp"] = GarbagePipeline(pipeline, T_bc)
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                tf2_ros.ConnectivityException) as err:
            counted.bad_message("tf", err)
            return
        gp: GarbagePipeline = state["gp"]
        pose = convert.planar_of(T_mb)
        result = gp.process(frame, pose_at=lambda _s: pose)
        if result is None:
            return
        _publish_map(gp, markers, poses, map_frame, stamp)
        if image_pub.get_num_connections():
            img = draw_detections(frame.bgr, [d.bbox for d in result.detections],
                                  [d.kind for d in result.detections])
            image_pub.publish(convert.image_msg(img, "bgr8", frame.stamp_ns, frame.frame_id))

    subs = [message_filters.Subscriber(t, m) for t, m in (
        ("/camera/rgb/image_raw", Image), ("/camera/depth/image_raw", Image),
        ("/camera/rgb/camera_info", CameraInfoMsg))]
    sync = message_filters.ApproximateTimeSynchronizer(subs, queue_size=10, slop=0.05)
    sync.registerCallback(on_frames)
    rospy.spin()


def _publish_map(gp: GarbagePipeline, markers: Any, poses: Any, frame: str,
                 stamp: Any) -> None:
    items = gp.map.items()
    arr = MarkerArray()
    pa = PoseArray()
    pa.header.frame_id, pa.header.stamp = frame, stamp
    for it in items:
        m = Marker()
        m.header.frame_id, m.header.stamp = frame, stamp
        m.ns, m.id, m.type, m.action = "garbage", it.id, Marker.CYLINDER, Marker.ADD
        m.pose = convert.pose_msg(it.x, it.y)
        m.pose.position.z = 0.02
        m.scale.x = m.scale.y = 0.12
        m.scale.z = 0.04
        m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.3, 0.1, 0.9
        m.text = it.kind
        arr.markers.append(m)
        pa.poses.append(convert.pose_msg(it.x, it.y))
    markers.publish(arr)
    poses.publish(pa)


NODES = {
    "sim_bridge": sim_bridge,
    "line_follower": line_follower,
    "colour_search": colour_search,
    "garbage_detector": garbage_detector,
}
