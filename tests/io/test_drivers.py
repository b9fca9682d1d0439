"""Recordings as real drivers make them: a Noetic Waffle Pi (cv_camera's frame ``camera``,
JPEG, the URDF's TF chain, no depth) and ROS 2 Jazzy's Gazebo camera (a body frame, no
depth) map the same items as the simulator's own optical-frame recording of the same drive,
offline (``process``) and through the live core fed the same messages."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from floorsight.geometry.optical import is_body_frame, optical_mount
from floorsight.io.bag_source import BagSource
from floorsight.io.bags import SimBagWriter, find_topics, open_bags, read_stream
from floorsight.io.drivers import driver_style
from floorsight.pipeline import mount_from_height_pitch
from floorsight.robots import robot_profile
from floorsight.runs.garbage import run_garbage
from floorsight.runs.live import LiveDetector, LiveParams
from floorsight.sim.simulator import Simulator

STYLES = {"sim": ("sim.bag", False), "sim_jpeg": ("sim_jpeg.bag", True),
          "jazzy_gazebo": ("jazzy.bag", False), "noetic_cv_camera": ("noetic.bag", False)}
SECONDS, RATE = 9.0, 10


def test_the_driver_chains_compose_to_the_mount_and_a_body_frame_is_recognised():
    mount = mount_from_height_pitch(0.125, 0.35, x=0.07)
    for name in ("noetic_cv_camera", "jazzy_gazebo"):
        links = driver_style(name).links(mount)
        assert [p for p, _, _ in links[1:]] == [c for _, c, _ in links[:-1]]   # a chain
        chain = links[0][2]
        for _, _, link in links[1:]:
            chain = chain @ link
        end, converted = optical_mount(chain)
        assert converted == (name == "jazzy_gazebo") == is_body_frame(chain)
        np.testing.assert_allclose(end.matrix(), mount.matrix(), atol=1e-12)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """One RGB-only Waffle Pi drive down the aisle, written in every style at once."""
    d = tmp_path_factory.mktemp("drivers")
    sim = Simulator("supermarket_aisle", robot_profile("waffle_pi", (320, 240)), seed=0,
                    garbage_seed=0)
    writers = {}
    for style, (name, jpeg) in STYLES.items():
        writers[style] = SimBagWriter(d / name, "ros1", sim.camera_info, sim.T_base_camera,
                                      sim.robot.laser_xyz, compressed=jpeg,
                                      driver="sim" if style.startswith("sim") else style)
    for _ in range(int(SECONDS * RATE)):
        step = sim.step((0.25, 0.0), 1 / RATE)
        frame = dataclasses.replace(step.frame, depth=None)   # a camera without depth
        for w in writers.values():
            w.write_step(frame, step.odom, step.scan, step.truth.pose)
    for w in writers.values():
        w.close()
    sim.close()
    return d


def _process(bag: Path, out: Path, *extra: str) -> np.ndarray:
    code, _, err = run_cli_quiet("process", str(bag), "--out", str(out), *extra)
    assert code == 0, err
    items = json.loads((out / "garbage.json").read_text())["items"]
    return np.array([it["position"] for it in items]).reshape(-1, 2)


def run_cli_quiet(*args: str) -> tuple[int, str, str]:
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "floorsight.cli.main", *args],
                       capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


@pytest.mark.integration
def test_a_jazzy_body_frame_camera_maps_what_the_optical_recording_maps(recorded, tmp_path):
    want = _process(recorded / "sim.bag", tmp_path / "sim")
    got = _process(recorded / "jazzy.bag", tmp_path / "jazzy")
    assert len(want) >= 2
    np.testing.assert_allclose(got, want, atol=1e-6)


@pytest.mark.integration
def test_a_noetic_cv_camera_recording_needs_and_takes_camera_frame(recorded, tmp_path):
    code, _, err = run_cli_quiet("process", str(recorded / "noetic.bag"), "--out",
                                 str(tmp_path / "no"))
    assert code == 2
    lines = [x for x in err.splitlines() if "error" in x]
    assert len(lines) == 1 and "'camera'" in lines[0] and "--camera-frame" in lines[0], err
    want = _process(recorded / "sim_jpeg.bag", tmp_path / "sim_jpeg")
    got = _process(recorded / "noetic.bag", tmp_path / "noetic", "--camera-frame",
                   "camera_rgb_optical_frame")
    assert len(want) >= 2
    np.testing.assert_allclose(got, want, atol=1e-6)


@pytest.mark.integration
@pytest.mark.parametrize("style", ["jazzy_gazebo", "noetic_cv_camera"])
def test_the_live_core_fed_a_recording_maps_what_process_maps(recorded, style):
    """The messages of a bag, in bag order, through the live core (what both ROS nodes run)
    give the map that the offline path gives."""
    bag = recorded / STYLES[style][0]
    camera = "camera_rgb_optical_frame" if style == "noetic_cv_camera" else ""
    from floorsight.geometry.frames import FrameNames

    with BagSource([bag], names=FrameNames(camera=camera)) as source:
        offline = run_garbage(source).main.positions()
    core = LiveDetector(LiveParams(camera_frame=camera, use_depth="auto"))
    reader = open_bags([bag])
    try:
        topics = find_topics(reader)
        for kind, item in read_stream(reader, topics):
            if kind == "tf":
                stamp, parent, child, T, static = item
                core.add_transform(parent, child, stamp, T, static)
            elif kind == "frame":
                core.add_camera_info(item.stamp_ns, item.camera_info)
                core.add_image(item.stamp_ns, item.frame_id, lambda f=item: f.bgr)
    finally:
        reader.close()
    live = core.pipeline.positions()
    assert core.rgb_only and core.run.frames >= SECONDS * RATE - 12
    assert len(offline) >= 2
    matched = sum(np.min(np.hypot(*(offline - p).T)) < 0.01 for p in live)
    assert matched >= len(offline) - 1 and abs(len(live) - len(offline)) <= 1, (live, offline)
