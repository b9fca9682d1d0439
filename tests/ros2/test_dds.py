"""The ROS 2 sim_bridge over DDS, in its own process, seen and driven by a plain cyclonedds
program written here (hand-written IDL types, its own loopback configuration)."""

from __future__ import annotations

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from tests.ros2 import idl
from tests.ros2.conftest import Procs, wait_for
from tests.ros2.dds_helpers import LATCHED, RELIABLE, SENSOR, Inbox, driving


def test_plain_cyclonedds_sees_images_and_drives_the_sim_bridge(
        procs: Procs, dds_domain: int) -> None:
    bridge = procs.start("ros2", "sim_bridge", "--middleware", "dds", "--domain-id",
                         str(dds_domain), "--ros-args", "-p", "size:=160x120",
                         "-p", "depth:=false", "-p", "duration:=60", name="sim_bridge")
    dp = DomainParticipant(dds_domain)
    images, odoms = Inbox(), Inbox()
    _img = DataReader(dp, Topic(dp, "rt/camera/image_raw", idl.Image), SENSOR,
                      listener=images.listener())
    _odom = DataReader(dp, Topic(dp, "rt/odom", idl.Odometry), RELIABLE,
                       listener=odoms.listener())
    cmd = DataWriter(dp, Topic(dp, "rt/cmd_vel", idl.TwistStamped), RELIABLE)

    wait_for(lambda: images.last() is not None and odoms.last() is not None, 60,
             "the first camera image and odometry", procs=[bridge])
    img = images.last()
    assert isinstance(img, idl.Image)
    assert (img.width, img.height, img.encoding, img.step) == (160, 120, "rgb8", 480)
    assert len(img.data) == 160 * 120 * 3
    assert img.header.frame_id == "camera_rgb_frame"        # Jazzy's Gazebo camera
    first = odoms.last()
    assert isinstance(first, idl.Odometry)
    x0 = first.pose.pose.position.x

    def moved() -> bool:
        o = odoms.last()
        return isinstance(o, idl.Odometry) and o.pose.pose.position.x > x0 + 0.15

    with driving(cmd, 0.2):
        wait_for(moved, 30, "odometry to show the robot moved 15 cm", procs=[bridge])
    last = odoms.last()
    assert isinstance(last, idl.Odometry)
    assert last.twist.twist.linear.x > 0.05
    assert last.header.frame_id == "odom" and last.child_frame_id == "base_footprint"

    # The node is in the ROS 2 graph (what `ros2 node list` reads): ros_discovery_info maps
    # it to its participant and its writers, whose GUIDs discovery reports.
    infos = Inbox()
    _info = DataReader(dp, Topic(dp, "ros_discovery_info", idl.ParticipantEntitiesInfo),
                       LATCHED, listener=infos.listener())
    pubs = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)

    def bridge_info() -> idl.NodeEntitiesInfo | None:
        with infos.lock:
            for p in reversed(infos.items):
                for n in p.node_entities_info_seq:  # type: ignore[attr-defined]
                    if n.node_name == "sim_bridge" and len(n.writer_gid_seq) >= 7:
                        return n
        return None

    wait_for(lambda: bridge_info() is not None, 20, "sim_bridge in ros_discovery_info")
    node = bridge_info()
    assert node is not None and node.node_namespace == "/" and len(node.reader_gid_seq) == 1
    image_writer = next(p.key for p in pubs.read(N=1000)
                        if p.topic_name == "rt/camera/image_raw")
    assert image_writer.bytes in {bytes(g.data) for g in node.writer_gid_seq}

    # what `ros2 topic list -t` / `ros2 topic echo` would show, from the floorsight CLI
    d = str(dds_domain)
    topics = procs.run("ros2", "topics", "--wait", "2", "--domain-id", d)
    assert topics.returncode == 0, topics.stderr
    for line in ("/camera/image_raw [sensor_msgs/msg/Image]",
                 "/cmd_vel [geometry_msgs/msg/TwistStamped]",
                 "/tf_static [tf2_msgs/msg/TFMessage]", "/clock [rosgraph_msgs/msg/Clock]"):
        assert line in topics.stdout.splitlines(), topics.stdout
    echo = procs.run("ros2", "echo", "/odom", "--once", "--domain-id", d)
    assert echo.returncode == 0, echo.stderr
    assert "child_frame_id: base_footprint" in echo.stdout and echo.stdout.count("---") == 1
    static = procs.run("ros2", "echo", "/tf_static", "--once", "--domain-id", d)
    assert "child_frame_id: camera_rgb_optical_frame" in static.stdout, static.stdout
    assert procs.stop(bridge) == 0, procs.logs()


def test_a_jazzy_profile_bridge_publishes_what_jazzy_gazebo_does(
        procs: Procs, dds_domain: int) -> None:
    """``-p profile:=waffle_jazzy``: the URDF's whole static tree, ``/imu`` and
    ``/joint_states``, no depth, and the camera stamped with the body frame
    ``camera_rgb_frame`` at the Jazzy model's field of view."""
    import math
    import re

    d = str(dds_domain)
    bridge = procs.start("ros2", "sim_bridge", "--domain-id", d, "--ros-args",
                         "-p", "profile:=waffle_jazzy", "-p", "size:=160x90",
                         "-p", "duration:=120", name="sim_bridge")

    def echo(topic: str) -> str:
        out = procs.run("ros2", "echo", topic, "--once", "--wait", "5", "--timeout", "30",
                        "--domain-id", d)
        assert out.returncode == 0, out.stderr + procs.logs()
        return out.stdout
    static = echo("/tf_static")
    assert set(re.findall(r"child_frame_id: (\S+)", static)) == {
        "base_link", "base_scan", "imu_link", "camera_link", "camera_rgb_frame",
        "camera_rgb_optical_frame"}, static
    info = echo("/camera/camera_info")
    assert "frame_id: camera_rgb_frame" in info, info
    fx = float(re.search(r"k:\s*\n?\s*-?\s*\[?\s*([0-9.e+-]+)", info).group(1))  # type: ignore[union-attr]
    assert abs(2 * math.atan(80 / fx) - 1.02974) < 1e-3
    imu = echo("/imu")
    assert "frame_id: imu_link" in imu and "z: 9.81" in imu, imu
    assert "wheel_left_joint" in echo("/joint_states")
    topics = procs.run("ros2", "topics", "--wait", "2", "--domain-id", d).stdout
    assert "/camera/image_raw [sensor_msgs/msg/Image]" in topics
    assert "/camera/depth/image_raw" not in topics, topics
    assert procs.stop(bridge) == 0, procs.logs()
