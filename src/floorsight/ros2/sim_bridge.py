"""The ROS 2 sim_bridge: the embedded simulator as a ROS 2 Gazebo stand-in with the
Jazzy TurtleBot3 topics (the only ROS 2 module that imports the simulator).

Publishes ``/camera/image_raw`` (rgb8, as Gazebo), ``/camera/camera_info``,
``/camera/depth/image_raw`` (32FC1 m) and ``/camera/depth/camera_info`` (``-p depth:=``,
by default when the profile's camera has depth), ``/camera/image_raw/compressed`` and
``/camera/depth/image_raw/compressedDepth`` (``-p compressed:=true``), ``/scan``,
``/odom``, ``/imu``, ``/joint_states``, ``/tf`` (map -> odom -> base_footprint),
``/tf_static`` (the URDF's tree: base_footprint -> base_link -> camera_link ->
camera_rgb_frame -> camera_rgb_optical_frame, base_scan, imu_link; transient local) and
``/clock`` (simulated time: run the other nodes with ``use_sim_time``). The images are
stamped as the profile's Gazebo camera stamps them (``-p profile:=waffle_jazzy``:
``camera_rgb_frame``, a body frame, as Jazzy's Gazebo does). Drives the
robot from ``/cmd_vel`` (TwistStamped; ``-p cmd_vel_stamped:=false`` for Twist). A command
older than 0.5 s simulated time stops the robot, as the TurtleBot3 firmware does.

Example:
    floorsight ros2 sim_bridge --ros-args -p world:=line_following -p size:=424x240
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import replace

import numpy as np

from floorsight.geometry.transform import Transform
from floorsight.robots import robot_profile
from floorsight.ros2 import messages as msgs
from floorsight.ros2 import tb3
from floorsight.ros2.node import Node, Publisher
from floorsight.sim.simulator import BASE_FRAME, Simulator
from floorsight.sim.world import load_world
from floorsight.sim.world_map import occupancy_from_world
from floorsight.vision.crop import parse_size

log = logging.getLogger(__name__)


def run(node: Node) -> None:
    """Step the simulator and publish until the node shuts down (or ``-p duration:=S``
    simulated seconds have passed)."""
    p = node.param
    world = load_world(p("world", "line_following"))
    world = world.with_spawn(p("x", None), p("y", None), p("yaw", None))
    # Jazzy's TurtleBot3 by default (its Gazebo camera: no depth, a body frame)
    prof = robot_profile(p("profile", "waffle_jazzy"), parse_size(str(p("size", "424x240"))))
    rate = float(p("rate", 15.0))
    rtf = float(p("real_time_factor", 1.0))
    duration = float(p("duration", 0.0))
    with_depth = bool(p("depth", prof.camera.has_depth))
    with_compressed = bool(p("compressed", False))
    stamped = bool(p("cmd_vel_stamped", True))
    sim = Simulator(world, prof, seed=int(p("seed", 0)), garbage_seed=p("garbage_seed", None))

    def pub(topic: str) -> Publisher:
        return tb3.publisher(node, topic)

    image, info = pub(tb3.IMAGE), pub(tb3.CAMERA_INFO)
    depth = pub(tb3.DEPTH) if with_depth else None
    depth_info = pub(tb3.DEPTH_INFO) if with_depth else None
    compressed = pub(tb3.COMPRESSED) if with_compressed else None
    compressed_depth = pub(tb3.COMPRESSED_DEPTH) if with_compressed and with_depth else None
    scan, odom, tf, tf_static, clock = (pub(t) for t in (
        tb3.SCAN, tb3.ODOM, tb3.TF_TOPIC, tb3.TF_STATIC, tb3.CLOCK))
    cmd = {"v": 0.0, "w": 0.0, "t": -1.0}
    lock = threading.Lock()

    def on_cmd(msg: object) -> None:
        v, w = msgs.velocity_of(msg)
        with lock:
            cmd.update(v=v, w=w, t=sim.time_s)

    tb3.subscription(node, tb3.CMD_VEL, on_cmd, tb3.cmd_vel_type(stamped))
    s0 = sim.stamp_ns
    if bool(p("publish_map", True)):
        # as Nav2's map_server would (transient local); off when map_server or SLAM runs
        pub(tb3.MAP).publish(msgs.occupancy_msg(occupancy_from_world(world), s0))
    tf_static.publish(msgs.tf_msg([msgs.transform_msg(s0, parent, child, T)
                                   for parent, child, T in prof.urdf_links()]))
    imu, joints = pub(tb3.IMU), pub(tb3.JOINT_STATES)
    cam_info = replace(sim.camera_info, frame_id=prof.image_frame)
    wheels = np.zeros(2)
    last_v = 0.0
    dt = 1.0 / rate
    log.info("ros2 sim_bridge on %s: %s, %s camera %dx%d at %.0f Hz",
                node.transport.name, world.name, prof.name, prof.camera.width,
                prof.camera.height, rate)
    wall0 = time.monotonic()
    try:
        while node.ok and (duration <= 0 or sim.time_s < duration):
            node.spin_once(0.0)
            with lock:
                stale = sim.time_s - cmd["t"] > 0.5 or cmd["t"] < 0
                v, w = (0.0, 0.0) if stale else (cmd["v"], cmd["w"])
            step = sim.step((v, w), dt)
            s = step.stamp_ns
            clock.publish(msgs.clock_msg(s))
            o = step.odom
            T_odom_base = Transform.from_pose2d(o.pose)
            T_map_base = Transform.from_pose2d(step.truth.pose)
            tf.publish(msgs.tf_msg([
                msgs.transform_msg(s, "map", "odom", T_map_base @ T_odom_base.inverse()),
                msgs.transform_msg(s, "odom", BASE_FRAME, T_odom_base)]))
            odom.publish(msgs.odom_msg(s, o.pose, o.linear, o.angular, BASE_FRAME))
            v_now, w_now = sim.drive.v, sim.drive.w
            half = prof.wheel_separation / 2
            wheels += np.array([v_now - w_now * half, v_now + w_now * half]) * dt \
                / prof.wheel_radius
            imu.publish(msgs.imu_msg(s, step.truth.pose.yaw, w_now,
                                     ((v_now - last_v) / dt, v_now * w_now, 9.81)))
            last_v = v_now
            joints.publish(msgs.joint_state_msg(s, ["wheel_left_joint", "wheel_right_joint"],
                                                wheels.tolist()))
            if step.scan is not None:
                scan.publish(msgs.scan_msg(step.scan))
            if step.frame is not None:
                f = step.frame
                fid = cam_info.frame_id
                info.publish(msgs.camera_info_msg(cam_info, s))
                image.publish(msgs.image_msg(f.bgr[..., ::-1], "rgb8", s, fid))
                if compressed is not None:
                    compressed.publish(msgs.compressed_msg(f.bgr, s, fid))
                if depth is not None and depth_info is not None and f.depth is not None:
                    depth_info.publish(msgs.camera_info_msg(cam_info, s))
                    depth.publish(msgs.depth_msg(f.depth, s, fid))
                    if compressed_depth is not None:
                        compressed_depth.publish(msgs.compressed_depth_msg(f.depth, s, fid))
            while rtf > 0 and node.ok:  # pace to real time, handling /cmd_vel meanwhile
                ahead = sim.time_s / rtf - (time.monotonic() - wall0)
                if ahead <= 0:
                    break
                node.spin_once(ahead)
    finally:
        sim.close()
