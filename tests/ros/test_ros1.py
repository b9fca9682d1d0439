"""ROS 1 with a real roscore and rospy: the simulator as a Gazebo stand-in, the behaviours
and the garbage detector as separate processes, and rosbag recordings processed offline."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

from tests.ros.conftest import HAVE_ROS, WHY, driving, wait_for

pytestmark = [pytest.mark.skipif(not HAVE_ROS, reason=WHY), pytest.mark.integration]


class Latest:
    """Keeps every message of a topic (thread-safe)."""

    def __init__(self, topic: str, msg_type: type) -> None:
        import rospy

        self.msgs: list = []
        self._lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, msg_type, self._cb, queue_size=50)

    def _cb(self, msg: object) -> None:
        with self._lock:
            self.msgs.append(msg)

    @property
    def last(self):  # type: ignore[no-untyped-def]
        with self._lock:
            return self.msgs[-1] if self.msgs else None

    def close(self) -> None:
        self.sub.unregister()


def test_sim_bridge_and_line_follower_drive_along_the_line(nodes):
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Image

    nodes.node("sim_bridge", "_world:=line_following", "_size:=212x120")
    nodes.node("line_follower", "image:=/camera/rgb/image_raw")
    # A plain rospy subscriber, as a course node would write it.
    images = Latest("/camera/rgb/image_raw", Image)
    cmds = Latest("/cmd_vel", Twist)
    odom = Latest("/odom", Odometry)
    try:
        wait_for(lambda: images.last is not None, 60, "/camera/rgb/image_raw")
        img = images.last
        assert (img.width, img.height, img.encoding) == (212, 120, "rgb8")   # as Gazebo
        assert len(img.data) == img.step * img.height
        wait_for(lambda: cmds.last is not None, 30, "/cmd_vel from line_follower")
        assert cmds.last.linear.x == pytest.approx(0.1)

        wait_for(lambda: odom.last is not None, 30, "/odom")
        start = odom.msgs[0].pose.pose.position
        from floorsight.sim.world import load_world

        spawn = load_world("line_following").spawn
        # Odometry starts at the spawn pose, as Gazebo's does.
        assert (start.x, start.y) == pytest.approx((spawn.x, spawn.y), abs=0.02)

        def travelled() -> float:
            m = odom.last.pose.pose.position
            return math.hypot(m.x - start.x, m.y - start.y)

        wait_for(lambda: travelled() > 0.5, 60, "the robot to drive 0.5 m along the line")
        # Driving along the first straight: the robot keeps to the line it started on.
        p = odom.last.pose.pose.position
        heading = math.atan2(p.y - start.y, p.x - start.x)
        assert abs(math.sin(heading - spawn.yaw)) < 0.1
    finally:
        for s in (images, cmds, odom):
            s.close()


def test_garbage_detector_markers_lie_on_true_items_and_a_bag_gives_the_same(nodes, tmp_path):
    from geometry_msgs.msg import PoseArray
    from nav_msgs.msg import Odometry
    from visualization_msgs.msg import MarkerArray

    from floorsight.io.bag_source import BagSource
    from floorsight.robots import robot_profile
    from floorsight.runs.garbage import run_garbage
    from floorsight.sim.scene import build_scene
    from floorsight.sim.world import load_world

    truth = np.array([o.position[:2] for o in build_scene(
        load_world("supermarket_aisle"), robot_profile("d435_floor", (424, 240))).objects
        if o.category == "garbage"])
    bag = tmp_path / "live.bag"
    nodes.node("sim_bridge", "_world:=supermarket_aisle", "_profile:=d435_floor",
               "_size:=424x240")
    live_out = tmp_path / "live"
    detector = nodes.node("garbage_detector", f"_out:={live_out}")
    recorder = nodes.start("rosbag", "rosbag", "record", "-O", str(bag),
                           "/camera/rgb/image_raw", "/camera/depth/image_raw",
                           "/camera/rgb/camera_info", "/tf", "/tf_static")
    markers = Latest("/garbage/markers", MarkerArray)
    poses = Latest("/garbage/poses", PoseArray)
    odom = Latest("/odom", Odometry)
    # Drive only once the recorder writes and the detector listens, so that the bag and the
    # live detector see the same drive.
    import rosgraph

    def camera_listeners() -> list[str]:
        _, subs, _ = rosgraph.Master("/pytest").getSystemState()
        return [n for t, names in subs if t == "/camera/rgb/image_raw" for n in names]

    wait_for(lambda: any(n.startswith("/record") for n in camera_listeners())
             and "/garbage_detector" in camera_listeners(), 60,
             "rosbag record and garbage_detector to subscribe to the camera")
    try:
        # wall-clock publishing: each test's simulator restarts the ROS clock
        with driving("/cmd_vel", 0.25):
            def added() -> list:
                last = markers.last
                return [] if last is None else [m for m in last.markers if m.action == m.ADD]

            wait_for(lambda: len(added()) >= 3, 150, "three confirmed garbage markers")
            assert markers.msgs[0].markers[0].action == 3          # DELETEALL when it starts
            ids = [m.id for m in added()]
            assert len(set(ids)) == len(ids)
            for m in added():
                d = np.min(np.hypot(truth[:, 0] - m.pose.position.x,
                                    truth[:, 1] - m.pose.position.y))
                assert d < 0.10, f"marker {m.id} is {d:.2f} m from the nearest true item"
            live = [(p.position.x, p.position.y) for p in poses.last.poses]
            # Record on for another metre of driving, so that the bag holds every sighting the
            # live detector had when it confirmed those items, and more.
            x0 = odom.last.pose.pose.position.x
            wait_for(lambda: odom.last.pose.pose.position.x > x0 + 1.0, 60, "1 m more driving")
    finally:
        for s in (markers, poses, odom):
            s.close()
    nodes.stop(detector)                      # SIGINT: the node writes its results files
    nodes.stop(recorder)                                  # SIGINT: rosbag closes the file
    wait_for(bag.exists, 30, f"rosbag to finish {bag.name}")   # renamed from .bag.active
    with BagSource([bag]) as source:
        run = run_garbage(source)
        info = (f"bag: {run.frames} frames, skipped {dict(source.skipped)} "
                f"{dict(run.main.skipped)}, bad {dict(source.bad_messages)}")
    offline = run.main.positions()
    assert len(offline) >= len(live) - 1, info
    # The live detector drops frames when busy and was read when it confirmed; the bag has
    # every frame: the same items, within a few centimetres. One item may differ: an item
    # next to the lamp reflections' line can be voted "moving" from one frame subset and
    # not from another (see the issue notes).
    matched = sum(np.min(np.hypot(offline[:, 0] - x, offline[:, 1] - y)) < 0.08
                  for x, y in live)
    assert matched >= len(live) - 1, (live, offline.tolist())
    # The node wrote the same files, with the same writer, as `floorsight process` does.
    import json

    from floorsight.runs.results import FILES

    assert all((live_out / f).exists() for f in FILES), sorted(p.name for p in live_out.iterdir())
    saved = json.loads((live_out / "garbage.json").read_text())["items"]
    assert len(saved) >= len(live)
    metrics = json.loads((live_out / "metrics.json").read_text())
    assert metrics["run"]["source"] == "ros1" and metrics["run"]["frames"] > 0


def test_roslaunch_brings_up_the_simulator_with_a_behaviour(nodes):
    import os
    import sys
    from pathlib import Path

    from std_msgs.msg import String

    repo = Path(__file__).resolve().parents[2]
    nodes.env = dict(nodes.env, ROS_PACKAGE_PATH=f"{repo / 'ros'}:/usr/share",
                     PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    nodes.start("roslaunch", "roslaunch", "floorsight_ros", "line_follow.launch",
                "world:=line_following_setup")
    state = Latest("/line_follower/state", String)
    try:
        wait_for(lambda: state.last is not None and state.last.data == "follow", 90,
                 "the launched line follower to follow the line")
    finally:
        state.close()


def test_a_malformed_image_is_counted_and_the_node_keeps_running(nodes):
    import rospy
    from geometry_msgs.msg import Twist
    from sensor_msgs.msg import Image
    from std_msgs.msg import String

    from floorsight.io import msgconv

    nodes.node("line_follower", "image:=/test/image", "_finish_color:=")
    pub = rospy.Publisher("/test/image", Image, queue_size=10)
    state = Latest("/line_follower/state", String)
    cmds = Latest("/cmd_vel", Twist)
    wait_for(lambda: pub.get_num_connections() > 0, 30, "line_follower to subscribe")
    bad = Image(height=4, width=4, encoding="yuv422", step=8, data=bytes(32))
    img = np.full((120, 212, 3), 110, np.uint8)
    img[90:, 100:112] = (255, 0, 255)                       # a magenta line ahead
    good = Image(**{**msgconv.image_fields(img, "bgr8"), "data": img.tobytes()})
    try:
        for _ in range(3):
            pub.publish(bad)
        wait_for(lambda: (pub.publish(good), state.last is not None)[1], 30,
                 "a state after the malformed images")
        assert state.last.data == "follow" and cmds.last.linear.x > 0
    finally:
        state.close()
        cmds.close()
    log = (nodes.logdir / "line_follower.log").read_text()
    assert "skipped a malformed message" in log and "yuv422" in log


@pytest.mark.parametrize(("arg", "words"), [
    ("_pipeline:=nosuch", "pipeline = 'nosuch': allowed floor, thesis, learned"),
    ("_camera_fame:=camera", "unknown parameter 'camera_fame'; known: pipeline, map_frame"),
    ("_out:=/proc/nosuch/out", "out = '/proc/nosuch/out': cannot make the folder"),
    ("_floor/bright_contrast:=-4", "floor.bright_contrast = -4: must be >= 1"),
    ("_floor/brightness:=4", "unknown key 'floor.brightness'"),
])
def test_garbage_detector_refuses_bad_parameters_at_start(nodes, arg, words):
    p = nodes.node("garbage_detector", arg)
    wait_for(lambda: p.poll() is not None, 30, "garbage_detector to exit")
    assert p.returncode == 2
    log = (nodes.logdir / "garbage_detector.log").read_text()
    assert words in log, log
