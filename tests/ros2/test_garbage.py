"""The ROS 2 garbage_detector fed by the ROS 2 sim_bridge (supermarket aisle, d435_floor,
DDS, separate processes), with depth and without, makes the same map as the offline
pipeline on the frames it received."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from floorsight.pipeline import GarbagePipeline
from floorsight.robots import robot_profile
from floorsight.runs.live import load_frame
from floorsight.sim.scene import build_scene
from floorsight.sim.world import load_world
from floorsight.sim.world_map import occupancy_from_world
from tests.ros2 import idl
from tests.ros2.conftest import Procs, wait_for
from tests.ros2.dds_helpers import LATCHED, RELIABLE, SENSOR, Inbox, driving

SECONDS = 8.0


# The offline pipeline: the one path, on the frames the node recorded, with the map the
# bridge published (as map_server's) and the node used.
def offline_pipeline(pipeline: str = "floor") -> GarbagePipeline:
    return GarbagePipeline(pipeline,
                           grid=occupancy_from_world(load_world("supermarket_aisle")))


def _stamp(t: idl.Time) -> int:
    return int(t.sec) * 10**9 + int(t.nanosec)


def test_ros2_garbage_detector_matches_the_offline_pipeline(
        procs: Procs, dds_domain: int, tmp_path: Path) -> None:
    detect_and_compare(procs, dds_domain, tmp_path, [], with_depth=True)


def test_ros2_garbage_detector_maps_from_a_camera_without_depth(
        procs: Procs, dds_domain: int, tmp_path: Path) -> None:
    """The ROS 2 TurtleBot3 simulation's camera has no depth: the detector notices (no depth
    for a second of images), places items on the floor plane from the mount, and maps what
    the offline pipeline maps from the same frames."""
    detect_and_compare(procs, dds_domain, tmp_path, ["-p", "depth:=false"], with_depth=False)


def test_ros2_garbage_detector_runs_the_learned_pipeline(
        procs: Procs, dds_domain: int, tmp_path: Path) -> None:
    """-p pipeline:=learned: the network in the live node maps what it maps offline."""
    detect_and_compare(procs, dds_domain, tmp_path, [], with_depth=True, pipeline="learned")


def detect_and_compare(procs: Procs, dds_domain: int, tmp_path: Path, bridge_args: list[str],
                       with_depth: bool, pipeline: str = "floor") -> None:
    """The detector on the bridge's aisle drive; its map against the offline pipeline's on
    the frames it kept."""
    rec = tmp_path / "rec"
    d = str(dds_domain)
    detector = procs.start("ros2", "garbage_detector", "--domain-id", d, "--ros-args",
                           "-p", f"out:={rec}", "-p", "keep_frames:=true",
                           "-p", f"pipeline:={pipeline}",
                           name="garbage_detector")
    bridge = procs.start("ros2", "sim_bridge", "--domain-id", d, "--ros-args",
                         "-p", "world:=supermarket_aisle", "-p", "profile:=d435_floor",
                         "-p", "size:=424x240", "-p", "rate:=10", "-p", "garbage_seed:=0",
                         "-p", f"duration:={SECONDS}", *bridge_args, name="sim_bridge")
    dp = DomainParticipant(dds_domain)
    images, states, poses = Inbox(), Inbox(), Inbox()
    _r = [DataReader(dp, Topic(dp, "rt/camera/image_raw", idl.Image), SENSOR,
                     listener=images.listener()),
          DataReader(dp, Topic(dp, "rt/garbage_detector/state", idl.String), RELIABLE,
                     listener=states.listener()),
          DataReader(dp, Topic(dp, "rt/garbage/poses", idl.PoseArray), LATCHED,
                     listener=poses.listener())]
    cmd = DataWriter(dp, Topic(dp, "rt/cmd_vel", idl.TwistStamped), RELIABLE)
    wait_for(lambda: images.last() is not None, 60, "the first image", procs=[bridge])
    with driving(cmd, 0.25):
        wait_for(lambda: bridge.poll() is not None, 60, "the sim_bridge's run to end",
                 procs=[bridge, detector])
    assert bridge.returncode == 0, procs.logs()
    last = images.last()
    assert isinstance(last, idl.Image)
    last_stamp = _stamp(last.header.stamp)

    def caught_up() -> bool:
        s = states.last()
        return isinstance(s, idl.String) and (json.loads(s.data)["stamp"] or 0) >= (
            last_stamp - 5 * 10**8)
    wait_for(caught_up, 60, "the detector to process the last frames", procs=[detector])
    state = states.last()
    assert isinstance(state, idl.String)
    diag = json.loads(state.data)
    world_map = occupancy_from_world(load_world("supermarket_aisle"))
    assert diag["map"] == f"{world_map.width}x{world_map.height} cells at " \
        f"{world_map.resolution:g} m", diag
    # With depth the simulated (exact) mount is checked and agrees; without, not checked.
    verdict = (diag["mount_check"] or {}).get("verdict")
    assert (verdict == "agrees") == with_depth, diag
    assert diag["rgb_only"] == (not with_depth), diag
    assert procs.stop(detector) == 0, procs.logs()

    # The node wrote the files `floorsight process` writes, with the same writer.
    from floorsight.runs.results import FILES

    assert all((rec / f).exists() for f in FILES), sorted(p.name for p in rec.iterdir())
    saved = json.loads((rec / "garbage.json").read_text())
    metrics = json.loads((rec / "metrics.json").read_text())
    files = sorted((rec / "posed").glob("frame_*.npz"))
    assert all((load_frame(f).frame.depth is not None) == with_depth for f in files)
    # A detector slower than the camera drops frames (keep-last, as in ROS 2): on a loaded
    # 2-core machine it keeps about half; whatever it kept is what is compared below.
    assert metrics["run"]["frames"] == len(files) >= 0.3 * SECONDS * 10
    assert metrics["run"]["source"] == "ros2"
    live = np.array([it["position"][:2] for it in saved["items"]]).reshape(-1, 2)
    # Sanity: most of what the node mapped lies on true litter (the glossy floor's lamp
    # reflections can add a false item, as in the offline pipeline).
    scene = build_scene(load_world("supermarket_aisle"), robot_profile("d435_floor"), 0)
    truth = np.array([o.position[:2] for o in scene.objects if o.category == "garbage"])
    err = np.linalg.norm(live[:, None, :] - truth[None, :, :], axis=2).min(axis=1)
    assert (err < 0.05).sum() >= 3, err

    offline: GarbagePipeline | None = None
    for f in files:
        posed = load_frame(f)
        if offline is None:
            offline = offline_pipeline(pipeline)
        offline.process(posed)
    assert offline is not None
    np.testing.assert_allclose(offline.positions(), live, atol=1e-9)
    # ... and the map the node published on /garbage/poses (transient local) is that map
    pa = poses.last()
    assert isinstance(pa, idl.PoseArray)
    published = np.array([[p.position.x, p.position.y] for p in pa.poses]).reshape(-1, 2)
    np.testing.assert_allclose(published, live, atol=1e-9)


def test_a_jazzy_recording_played_into_the_node_maps_what_process_maps(
        procs: Procs, dds_domain: int, tmp_path: Path) -> None:
    """A recording as ROS 2 Jazzy's Gazebo TurtleBot3 makes it (no depth, images stamped
    with the body frame ``camera_rgb_frame``, the URDF's chain), played by ``floorsight
    ros2 play`` into the ROS 2 garbage_detector: the node places its items as ``process``
    places them from the same bag, within 10 cm of the true litter."""
    import dataclasses

    from floorsight.io.bags import SimBagWriter
    from floorsight.sim.simulator import Simulator

    bag = tmp_path / "jazzy"
    with Simulator("supermarket_aisle", robot_profile("waffle_pi", (320, 240)), seed=0,
                   garbage_seed=0) as sim, \
            SimBagWriter(bag, "mcap", sim.camera_info, sim.T_base_camera,
                         sim.robot.laser_xyz, driver="jazzy_gazebo") as w:
        w.write_map(occupancy_from_world(sim.world), sim.stamp_ns)
        for _ in range(90):
            step = sim.step((0.25, 0.0), 1 / 10)
            w.write_step(dataclasses.replace(step.frame, depth=None), step.odom, step.scan,
                         step.truth.pose)
        truth = np.array([o.position[:2] for o in sim.scene.objects
                          if o.category == "garbage"])
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "floorsight.cli.main", "process", str(bag),
                        "--out", str(tmp_path / "p")], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    offline = np.array([it["position"] for it in json.loads(
        (tmp_path / "p" / "garbage.json").read_text())["items"]]).reshape(-1, 2)
    out = tmp_path / "live"
    d = str(dds_domain)
    detector = procs.start("ros2", "garbage_detector", "--domain-id", d, "--ros-args",
                           "-p", f"out:={out}", name="garbage_detector")
    player = procs.start("ros2", "play", str(bag), "--domain-id", d, "--rate", "0.5",
                         name="play")
    wait_for(lambda: player.poll() is not None, 120, "ros2 play to finish",
             procs=[player, detector])
    assert player.returncode == 0, procs.logs()
    import time

    time.sleep(1.0)
    assert procs.stop(detector) == 0, procs.logs()
    metrics = json.loads((out / "metrics.json").read_text())
    live = np.array([it["position"] for it in json.loads(
        (out / "garbage.json").read_text())["items"]]).reshape(-1, 2)
    assert metrics["run"]["frames"] >= 60 and metrics["run"]["rgb_only"], metrics
    assert len(offline) >= 2
    matched = sum(np.min(np.hypot(*(offline - q).T)) < 0.05 for q in live)
    assert matched >= len(offline) - 1 and abs(len(live) - len(offline)) <= 1, \
        (live.tolist(), offline.tolist())
    near = np.linalg.norm(live[:, None] - truth[None], axis=2).min(axis=1)
    assert (near < 0.10).sum() >= 2, near
