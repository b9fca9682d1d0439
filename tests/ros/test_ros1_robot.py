"""floorsight_ros dropped into a real robot's setup: a catkin workspace, namespaced robots
on one roscore, the URDF's TF chain, parameters checked at start."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from tests.ros.conftest import HAVE_ROS, WHY, driving, wait_for
from tests.ros.test_ros1 import Latest

pytestmark = [pytest.mark.skipif(not HAVE_ROS, reason=WHY), pytest.mark.integration]
REPO = Path(__file__).resolve().parents[2]


def test_catkin_make_builds_a_workspace_with_floorsight_ros(tmp_path):
    ws = tmp_path / "ws"
    shutil.copytree(REPO / "ros" / "floorsight_ros", ws / "src" / "floorsight_ros")
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    # Debian's catkin runs Python scripts at configure time: with a pyenv python3 first
    # on PATH, it must be told to use the system one (as docs/ros.md says).
    build = subprocess.run(
        ["catkin_make", "-C", str(ws), "-DPYTHON_EXECUTABLE=/usr/bin/python3"], cwd=ws,
        env=env, capture_output=True, text=True, timeout=300, check=False)
    assert build.returncode == 0, build.stdout[-2000:] + build.stderr[-2000:]
    found = subprocess.run(
        ["bash", "-c", "source devel/setup.bash && rospack find floorsight_ros && "
                       "roslaunch --files floorsight_ros garbage_detector.launch"],
        cwd=ws, env=dict(env, PWD=str(ws)), capture_output=True, text=True, timeout=60,
        check=False)
    assert found.returncode == 0, found.stderr
    lines = found.stdout.split()
    assert lines[0] == str(ws / "src" / "floorsight_ros")
    assert lines[1].endswith("launch/garbage_detector.launch")


def test_the_bridge_publishes_the_urdf_chain_and_gazebo_topics(nodes):
    import rospy
    import tf2_ros
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import CompressedImage, Imu, JointState

    nodes.node("sim_bridge", "_world:=line_following", "_profile:=waffle_pi",
               "_size:=160x120", "_publish_map_odom:=false")
    clock = Latest("/clock", Clock)
    imu = Latest("/imu", Imu)
    joints = Latest("/joint_states", JointState)
    jpeg = Latest("/camera/rgb/image_raw/compressed", CompressedImage)
    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
    try:
        wait_for(lambda: len(clock.msgs) > 50 and jpeg.last is not None and
                 imu.last is not None and joints.last is not None, 60, "the bridge's topics")
        stamps = [m.clock.to_sec() for m in clock.msgs[-20:]]
        assert 0.005 < float(np.median(np.diff(stamps))) < 0.015        # /clock at 100 Hz
        assert jpeg.last.format.endswith("jpeg compressed bgr8")
        assert joints.last.name == ["wheel_left_joint", "wheel_right_joint"]
        wait_for(lambda: buf.can_transform("base_footprint", "camera_rgb_optical_frame",
                                           rospy.Time(0)), 30, "the camera's TF chain")
        T = buf.lookup_transform("base_footprint", "camera_rgb_optical_frame", rospy.Time(0))
        t = T.transform.translation
        assert (t.x, t.y, t.z) == pytest.approx((0.076, 0.0, 0.103), abs=1e-6)
        laser = buf.lookup_transform("base_link", "base_scan", rospy.Time(0)).transform
        assert laser.translation.z == pytest.approx(0.122)              # the URDF's offset
        assert not buf.can_transform("map", "odom", rospy.Time(0))      # left to a localiser
    finally:
        for s in (clock, imu, joints, jpeg):
            s.close()


def test_two_namespaced_robots_each_get_their_own_detections(nodes):
    import rosgraph
    import rospy
    from geometry_msgs.msg import Twist
    from visualization_msgs.msg import MarkerArray

    from floorsight.robots import robot_profile
    from floorsight.sim.scene import build_scene
    from floorsight.sim.world import load_world

    truth = np.array([o.position[:2] for o in build_scene(
        load_world("supermarket_aisle"), robot_profile("d435_floor", (212, 120))).objects
        if o.category == "garbage"])
    master = rosgraph.Master("/pytest")
    master.setParam("/use_sim_time", False)      # two simulators: each on the wall clock
    robots = {"tb3_0": ("-4.6", "0.0"), "tb3_1": ("-1.5", "0.0")}
    subs, pubs = {}, {}
    stop = threading.Event()
    try:
        for ns, (x, y) in robots.items():
            ros = (sys.executable, "-m", "floorsight.cli.main", "ros")
            nodes.start(f"sim_bridge_{ns}", *ros, "sim_bridge", f"__ns:={ns}",
                        "_world:=supermarket_aisle",
                        "_profile:=d435_floor", "_size:=212x120", "_camera_rate:=15",
                        "_publish_clock:=false", f"_tf_prefix:={ns}", f"_x:={x}", f"_y:={y}",
                        "_yaw:=0.0")
            nodes.start(f"garbage_detector_{ns}", *ros, "garbage_detector", f"__ns:={ns}",
                        f"_base_frame:={ns}/base_footprint")
            subs[ns] = Latest(f"/{ns}/garbage/markers", MarkerArray)
            pubs[ns] = rospy.Publisher(f"/{ns}/cmd_vel", Twist, queue_size=1)
        drive = Twist()
        drive.linear.x = 0.25

        def publish() -> None:
            while not stop.wait(0.1):
                for p in pubs.values():
                    p.publish(drive)

        threading.Thread(target=publish, daemon=True).start()

        def items(ns: str) -> list:
            last = subs[ns].last
            return [] if last is None else [m for m in last.markers if m.action == m.ADD]

        wait_for(lambda: all(len(items(ns)) >= 1 for ns in robots), 150,
                 "a confirmed item from each robot")
        for ns in robots:
            for m in items(ns):
                assert m.header.frame_id == "map"
                d = np.min(np.hypot(truth[:, 0] - m.pose.position.x,
                                    truth[:, 1] - m.pose.position.y))
                assert d < 0.12, (ns, m.id, d)
        # Each map is the robot's own: the two robots started 3 m apart, so their first
        # items differ.
        first = {ns: (items(ns)[0].pose.position.x, items(ns)[0].pose.position.y)
                 for ns in robots}
        assert np.hypot(*np.subtract(first["tb3_0"], first["tb3_1"])) > 0.2, first
    finally:
        stop.set()
        for s in subs.values():
            s.close()
        master.setParam("/use_sim_time", True)


def test_reset_puts_the_robot_back_at_its_spawn(nodes):
    import rospy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from std_srvs.srv import Empty

    nodes.node("sim_bridge", "_world:=line_following", "_size:=64x48", "_x:=1.0", "_y:=2.0",
               "_yaw:=0.0")
    odom = Latest("/odom", Odometry)
    pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    drive = Twist()
    drive.linear.x = 0.2
    try:
        wait_for(lambda: odom.last is not None, 30, "/odom")
        assert (odom.last.pose.pose.position.x, odom.last.pose.pose.position.y) == \
            pytest.approx((1.0, 2.0), abs=0.01)
        wait_for(lambda: (pub.publish(drive), odom.last.pose.pose.position.x > 1.2)[1], 30,
                 "the robot to drive 0.2 m")
        rospy.wait_for_service("/reset_simulation", timeout=10)
        rospy.ServiceProxy("/reset_simulation", Empty)()
        n = len(odom.msgs)
        wait_for(lambda: len(odom.msgs) > n + 3, 10, "odometry after the reset")
        p = odom.last.pose.pose.position
        assert (p.x, p.y) == pytest.approx((1.0, 2.0), abs=0.02)
    finally:
        odom.close()


def test_a_malformed_frame_never_wedges_the_detector(nodes):
    """The NaN 32FC1 image on the colour topic (which used to leave message_filters' lock
    taken for good), then 30 valid frames: all are handled (the NaN frame is read as black,
    see msgconv.image_to_bgr) and reported in ~diagnostics."""
    import json

    import rosgraph
    import rospy
    import tf2_ros
    from sensor_msgs.msg import CameraInfo as CameraInfoMsg
    from sensor_msgs.msg import Image
    from std_msgs.msg import String

    from floorsight.geometry.transform import Transform
    from floorsight.io import msgconv
    from floorsight.pipeline import mount_from_height_pitch
    from floorsight.ros1 import convert
    from floorsight.types import CameraInfo

    master = rosgraph.Master("/pytest")
    master.setParam("/use_sim_time", False)
    publishers: list = []
    try:
        nodes.node("garbage_detector", "_use_depth:=false")
        diag = Latest("/garbage_detector/diagnostics", String)
        img_pub = rospy.Publisher("/camera/rgb/image_raw", Image, queue_size=40)
        info_pub = rospy.Publisher("/camera/rgb/camera_info", CameraInfoMsg, queue_size=40)
        static = tf2_ros.StaticTransformBroadcaster()
        publishers += [img_pub, info_pub, static.pub_tf]
        mount = mount_from_height_pitch(0.45, 0.6)
        static.sendTransform([
            convert.transform_msg(0, "map", "base_footprint", Transform.identity()),
            convert.transform_msg(0, "base_footprint", "camera", mount)])
        cam = CameraInfo.from_fov(64, 48, 1.2, "camera")
        wait_for(lambda: img_pub.get_num_connections() > 0
                 and info_pub.get_num_connections() > 0, 30, "the detector to subscribe")

        def send(image: Image) -> None:
            now = time.time_ns()
            image.header = convert.header(now, "camera")
            img_pub.publish(image)
            info_pub.publish(convert.camera_info_msg(cam, now))

        bad = np.full((48, 64), np.nan, np.float32)
        send(Image(**{**msgconv.image_fields(bad, "32FC1"), "data": bad.tobytes()}))
        good = np.full((48, 64, 3), 70, np.uint8)
        for _ in range(30):
            time.sleep(0.1)                   # a camera's pace, not synchronisation
            send(Image(**{**msgconv.image_fields(good, "rgb8"), "data": good.tobytes()}))

        def counts() -> dict:
            return {} if diag.last is None else json.loads(diag.last.data)

        wait_for(lambda: counts().get("frames", 0) >= 31, 30, "all 31 frames handled")
        assert counts()["bad_messages"] == {} and counts()["images"] == 31, counts()
    finally:
        master.setParam("/use_sim_time", True)
        # This process's latched /tf_static (map -> base_footprint) would otherwise live
        # until the broadcaster is garbage-collected, and a later test's rosbag record on
        # the same roscore would record it: base_footprint with two parents.
        for pub in publishers:
            pub.unregister()


def test_floorsight_bags_replay_like_recorded_ones(nodes, tmp_path):
    """rosbag check finds nothing to migrate (the map's definition included), and rosbag
    play gives /tf_static to a subscriber that comes late (it is latched), with the camera
    mount in it."""
    from tf2_msgs.msg import TFMessage

    from floorsight.io.bags import SimBagWriter
    from floorsight.robots import robot_profile
    from floorsight.sim.simulator import Simulator
    from floorsight.sim.world_map import occupancy_from_world

    bag = tmp_path / "run.bag"
    with Simulator("supermarket_aisle", robot_profile("d435_floor", (64, 48)), seed=0) as sim, \
            SimBagWriter(bag, "ros1", sim.camera_info, sim.T_base_camera,
                         sim.robot.laser_xyz) as w:
        w.write_map(occupancy_from_world(sim.world), sim.stamp_ns)
        for _ in range(15):
            step = sim.step((0.2, 0.0), 1 / 15)
            w.write_step(step.frame, step.odom, step.scan, step.truth.pose)
    check = subprocess.run(["rosbag", "check", str(bag)], capture_output=True, text=True,
                           env=nodes.env, timeout=60, check=False)
    assert "does not need any migrations" in check.stdout, check.stdout + check.stderr
    player = nodes.start("rosbag_play", "rosbag", "play", "--keep-alive", str(bag))
    # --keep-alive: rosbag keeps its latched publishers after the 0.93 s bag; wait until
    # its clock is past the end.
    wait_for(lambda: b"Duration: 1." in (nodes.logdir / "rosbag_play.log").read_bytes()
             or player.poll() is not None, 60, "rosbag play to play the bag")
    late = Latest("/tf_static", TFMessage)           # subscribes after the playback
    try:
        wait_for(lambda: late.last is not None, 20, "/tf_static for a late subscriber")
        children = {t.child_frame_id for t in late.last.transforms}
        assert "camera_rgb_optical_frame" in children
    finally:
        late.close()


def test_a_waffle_pi_rgb_only_compressed_recording_live_and_offline(nodes, tmp_path):
    """The Waffle Pi profile (RGB only) publishing JPEG, recorded by Debian's rosbag record
    with the URDF's TF chain: the live detector on the compressed stream and `process` on
    the bag both map items on the floor plane from the mount, and agree."""
    import json

    from std_msgs.msg import String
    from visualization_msgs.msg import MarkerArray

    from floorsight.robots import robot_profile
    from floorsight.sim.scene import build_scene
    from floorsight.sim.world import load_world
    from floorsight.sim.world_map import occupancy_from_world
    truth = np.array([o.position[:2] for o in build_scene(
        load_world("supermarket_aisle"), robot_profile("waffle_pi", (320, 240))).objects
        if o.category == "garbage"])
    bag = tmp_path / "waffle_pi.bag"
    nodes.node("sim_bridge", "_world:=supermarket_aisle", "_profile:=waffle_pi",
               "_size:=320x240", "_camera_rate:=10", "_x:=-2.0", "_y:=0.35", "_yaw:=0.0")
    nodes.node("garbage_detector", "_transport:=compressed")
    recorder = nodes.start("rosbag", "rosbag", "record", "-O", str(bag),
                           "/camera/rgb/image_raw/compressed", "/camera/rgb/camera_info",
                           "/tf", "/tf_static", "/map")
    markers = Latest("/garbage/markers", MarkerArray)
    diag = Latest("/garbage_detector/diagnostics", String)
    import rosgraph

    def listeners() -> list[str]:
        _, subs, _ = rosgraph.Master("/pytest").getSystemState()
        return [n for t, ns in subs if t == "/camera/rgb/image_raw/compressed" for n in ns]

    wait_for(lambda: any(n.startswith("/record") for n in listeners()) and
             "/garbage_detector" in listeners(), 60, "recorder and detector to subscribe")
    try:
        def added() -> list:
            last = markers.last
            return [] if last is None else [m for m in last.markers if m.action == m.ADD]

        with driving("/cmd_vel", 0.2):
            # One confirmed item is the bar: on a loaded machine the detector drops frames,
            # and an item needs sightings from 0.3 m apart.
            wait_for(lambda: len(added()) >= 1, 200, "an item from the RGB-only detector")
        live = [(m.pose.position.x, m.pose.position.y) for m in added()]
        # the bridge's latched map (as map_server's) reached the detector
        wait_for(lambda: diag.last is not None and json.loads(diag.last.data)["map"], 10,
                 "the detector to report the map")
        world_map = occupancy_from_world(load_world("supermarket_aisle"))
        assert json.loads(diag.last.data)["map"] == \
            f"{world_map.width}x{world_map.height} cells at {world_map.resolution:g} m"
    finally:
        markers.close()
        diag.close()
    nodes.stop(recorder)
    wait_for(bag.exists, 30, "rosbag to finish the bag")
    near = [float(np.min(np.hypot(truth[:, 0] - x, truth[:, 1] - y))) for x, y in live]
    assert sum(d < 0.15 for d in near) >= len(live) - 1, near
    code, _, err = run_cli("process", str(bag), "--out", str(tmp_path / "p"))
    assert code == 0, err
    saved = json.loads((tmp_path / "p" / "garbage.json").read_text())["items"]
    offline = np.array([it["position"] for it in saved]).reshape(-1, 2)
    assert len(offline) >= len(live) - 1, (live, offline.tolist())
    matched = sum(len(offline) and np.min(np.hypot(offline[:, 0] - x, offline[:, 1] - y)) < 0.1
                  for x, y in live)
    assert matched >= len(live) - 1, (live, offline.tolist())
    run_info = json.loads((tmp_path / "p" / "metrics.json").read_text())["run"]
    assert run_info["topics"]["rgb"] == "/camera/rgb/image_raw/compressed"
    assert run_info["topics"]["depth"] is None
    assert run_info["map"] == "/map"          # recorded beside the images, used by process


def run_cli(*argv: str) -> tuple[int, str, str]:
    """The CLI as its own process."""
    proc = subprocess.run([sys.executable, "-m", "floorsight.cli.main", *argv],
                          capture_output=True, text=True, timeout=300, check=False)
    return proc.returncode, proc.stdout, proc.stderr


def test_a_noetic_waffle_pi_recording_replayed_live_maps_what_process_maps(nodes, tmp_path):
    """A recording made as a real Noetic Waffle Pi records (cv_camera stamps its JPEG images
    ``camera``, a frame the URDF's TF chain does not have; no depth), played by Debian's
    rosbag play into the live node: without ``_camera_frame:=`` one clear warning names the
    frame and the parameter and nothing is mapped; with it, the node maps what ``process
    --camera-frame`` maps from the same bag."""
    import json

    from floorsight.io.bags import SimBagWriter
    from floorsight.robots import robot_profile
    from floorsight.sim.simulator import Simulator
    from floorsight.sim.world_map import occupancy_from_world

    bag = tmp_path / "noetic.bag"
    with Simulator("supermarket_aisle", robot_profile("waffle_pi", (320, 240)), seed=0,
                   garbage_seed=0) as sim, \
            SimBagWriter(bag, "ros1", sim.camera_info, sim.T_base_camera,
                         sim.robot.laser_xyz, driver="noetic_cv_camera") as w:
        w.write_map(occupancy_from_world(sim.world), sim.stamp_ns)
        for _ in range(90):
            step = sim.step((0.25, 0.0), 1 / 10)
            w.write_step(step.frame, step.odom, step.scan, step.truth.pose)
    code, _, err = run_cli("process", str(bag), "--out", str(tmp_path / "p"),
                           "--camera-frame", "camera_rgb_optical_frame")
    assert code == 0, err
    offline = np.array([it["position"] for it in json.loads(
        (tmp_path / "p" / "garbage.json").read_text())["items"]]).reshape(-1, 2)
    assert len(offline) >= 2
    for camera_frame in ("", "camera_rgb_optical_frame"):
        out = tmp_path / f"live_{camera_frame or 'none'}"
        name = f"garbage_detector_{camera_frame or 'none'}"
        detector = nodes.start(name, sys.executable, "-m", "floorsight.cli.main", "ros",
                               "garbage_detector", f"__name:={name}", "_transport:=compressed",
                               f"_camera_frame:={camera_frame}", f"_out:={out}")
        import rosgraph

        def listening(n: str = name) -> bool:
            _, subs, _ = rosgraph.Master("/pytest").getSystemState()
            return any(f"/{n}" in ns for t, ns in subs
                       if t == "/camera/rgb/image_raw/compressed")
        wait_for(listening, 60, "the detector to subscribe")
        player = nodes.start(f"play_{name}", "rosbag", "play", "--clock", "-r", "0.5",
                             str(bag))
        wait_for(lambda p=player: p.poll() is not None, 120, "rosbag play to finish")
        time.sleep(1.0)
        nodes.stop(detector)                        # SIGINT: the node writes its results
        log = (nodes.logdir / f"{name}.log").read_text()
        metrics = json.loads((out / "metrics.json").read_text())
        live = np.array([it["position"] for it in json.loads(
            (out / "garbage.json").read_text())["items"]]).reshape(-1, 2)
        if not camera_frame:
            warned = [x for x in log.splitlines() if "'camera' is not in TF" in x]
            assert len(warned) == 1 and "camera_frame" in warned[0], log
            assert "malformed" not in log and metrics["run"]["frames"] == 0 and not len(live)
            continue
        assert metrics["run"]["frames"] >= 60, metrics
        matched = sum(np.min(np.hypot(*(offline - p).T)) < 0.05 for p in live)
        assert matched >= len(offline) - 1 and abs(len(live) - len(offline)) <= 1, \
            (live.tolist(), offline.tolist())
