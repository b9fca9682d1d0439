"""Bags written by the simulator and processed offline: ROS 1, ROS 2 sqlite and MCAP."""

from __future__ import annotations

import json

import numpy as np
import pytest

from floorsight.errors import BagError
from floorsight.io.bag_source import BagSource
from floorsight.io.bags import SimBagWriter, find_topics, open_bags
from floorsight.robots import robot_profile
from floorsight.runs.garbage import run_garbage
from floorsight.sim.patrol import patrol_frames
from floorsight.sim.simulator import SimStep, Simulator
from tests.cli.test_cli import run

FORMATS = {"ros1": "run.bag", "ros2": "run_ros2", "mcap": "run_mcap"}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """The demo's own source (the simulator patrol) through the pipeline, its steps written
    as bags in all three formats at the same time: the same frames two ways."""
    d = tmp_path_factory.mktemp("bags")
    sim = Simulator("supermarket_aisle", robot_profile("d435_floor", (212, 120)), seed=0)
    writers = {f: SimBagWriter(d / name, f, sim.camera_info, sim.T_base_camera,
                               sim.robot.laser_xyz) for f, name in FORMATS.items()}
    writers["jpeg"] = SimBagWriter(d / "run_jpeg.bag", "ros1", sim.camera_info,
                                   sim.T_base_camera, sim.robot.laser_xyz, compressed=True)

    def record(step: SimStep) -> None:
        for w in writers.values():
            w.write_step(step.frame, step.odom, step.scan, step.truth.pose)

    route = [(sim.pose.x + 0.75, 0.0)]
    live = run_garbage(patrol_frames(sim, route, on_sim_step=record, scan=True))
    for w in writers.values():
        w.close()
    sim.close()
    return d, live.main


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_processing_a_bag_matches_the_live_run(recorded, fmt):
    d, live = recorded
    path = d / FORMATS[fmt]
    if fmt == "mcap":
        path = path / "run_mcap.mcap"          # the file inside the folder works too
    with BagSource([path]) as source:
        run = run_garbage(source)
        assert source.topic_names() == {"rgb": "/camera/rgb/image_raw",
                                        "depth": "/camera/depth/image_raw",
                                        "info": "/camera/rgb/camera_info"}
        assert not source.skipped and not source.bad_messages
    assert run.main.frames == live.frames > 30 and not run.main.skipped
    got = run.main.map.items(confirmed_only=False)
    want = live.map.items(confirmed_only=False)
    assert len(got) == len(want) > 0
    for a, b in zip(got, want, strict=True):
        assert np.hypot(a.x - b.x, a.y - b.y) < 0.001       # depth stored as 32FC1, as live


def test_a_compressed_recording_is_found_decoded_and_maps_the_same_items(recorded):
    d, live = recorded
    with BagSource([d / "run_jpeg.bag"]) as source:
        run = run_garbage(source)
        assert source.topic_names() == {"rgb": "/camera/rgb/image_raw/compressed",
                                        "depth": "/camera/depth/image_raw/compressedDepth",
                                        "info": "/camera/rgb/camera_info"}
        assert not source.skipped and not source.bad_messages
    assert run.main.frames == live.frames
    got = run.main.positions()
    want = live.positions()
    # JPEG at quality 90 and millimetre depth: every live item, in place; the JPEG's
    # block artefacts may confirm one more thing on this tiny (212x120) camera
    assert len(want) > 0 and len(want) <= len(got) <= len(want) + 1
    for x, y in want:
        assert np.hypot(*(got - (x, y)).T).min() < 0.03


def test_missing_topics_list_what_the_bag_has(recorded):
    d, _ = recorded
    reader = open_bags([d / "run.bag"])
    with pytest.raises(BagError, match=r"--rgb /camera/color/image_raw is not in the bag; "
                                       r"the bag has: /camera/depth/camera_info"):
        find_topics(reader, rgb="/camera/color/image_raw")
    reader.close()
    with pytest.raises(BagError, match="no such bag"):
        open_bags([d / "nope.bag"])
    (d / "junk.bag").write_bytes(b"not a bag at all")
    with pytest.raises(BagError, match="cannot read as a bag"):
        open_bags([d / "junk.bag"])


def test_wrong_encodings_are_clear_errors(recorded):
    d, _ = recorded
    with pytest.raises(BagError, match="cannot be both the colour and the depth topic"):
        BagSource([d / "run.bag"], depth="/camera/rgb/image_raw")
    with pytest.raises(BagError, match=r"depth topic /camera/rgb/image_raw has encoding "
                                       r"'bgr8'; allowed: 16UC1"):
        BagSource([d / "run.bag"], rgb="/camera/depth/image_raw",
                  depth="/camera/rgb/image_raw")


@pytest.mark.parametrize("fmt", ["ros1", "ros2"])
def test_a_bag_that_recorded_its_map_drops_detections_in_it(fmt, capsys, tmp_path):
    """/map in the bag (as map_server publishes it, latched) is read back cell for cell and
    used as --map is: with every cell occupied nothing is mapped, with the world's own map
    the items are."""
    from floorsight.mapping.occupancy import OccupancyGrid
    from floorsight.sim.world_map import occupancy_from_world

    with Simulator("supermarket_aisle", robot_profile("d435_floor", (212, 120)), seed=0) as sim:
        world_map = occupancy_from_world(sim.world)
        steps = [sim.step((0.25, 0.0), 1 / 15) for _ in range(45)]
        camera, mount, laser = sim.camera_info, sim.T_base_camera, sim.robot.laser_xyz
    walls = OccupancyGrid(np.full_like(world_map.data, 100), world_map.resolution,
                          world_map.origin)
    items = {}
    for name, grid in (("walls", walls), ("world", world_map)):
        path = tmp_path / (f"{name}.bag" if fmt == "ros1" else name)
        with SimBagWriter(path, fmt, camera, mount, laser) as w:
            w.write_map(grid, steps[0].stamp_ns)
            for step in steps:
                w.write_step(step.frame, step.odom, step.scan, step.truth.pose)
        with BagSource([path]) as source:
            topic, back = source.occupancy_map()
        assert topic == "/map" and back.resolution == grid.resolution
        assert back.origin == pytest.approx(grid.origin) and np.array_equal(back.data, grid.data)
        code, _, err = run(capsys, "process", str(path), "--out", str(tmp_path / f"p_{name}"))
        assert code == 0, err
        m = json.loads((tmp_path / f"p_{name}" / "metrics.json").read_text())["run"]
        assert m["map"] == "/map"
        assert (m["rejected_in_map"] > 0) == (name == "walls")
        items[name] = len(json.loads((tmp_path / f"p_{name}" / "garbage.json").read_text())
                          ["items"])
    assert items["walls"] == 0 and items["world"] > 0, items


def test_record_and_process_commands(capsys, tmp_path):
    bag = tmp_path / "a.bag"
    code, _, err = run(capsys, "sim", "record", "supermarket_aisle", "--seconds", "2",
                       "--size", "212x120", "--out", str(bag))
    assert code == 0, err
    assert bag.exists() and (tmp_path / "a.bag.truth.json").exists()
    code, _, err = run(capsys, "process", str(bag), "--truth", str(tmp_path / "a.bag.truth.json"),
                       "--out", str(tmp_path / "p"))
    assert code == 0, err
    m = json.loads((tmp_path / "p" / "metrics.json").read_text())
    assert m["run"]["frames"] == 30 and "floor" in m
    assert (tmp_path / "p" / "garbage_map.png").exists()
    code, _, err = run(capsys, "sim", "record", "supermarket_aisle", "--out", str(bag))
    assert code == 2 and "already exists" in err


@pytest.mark.integration
def test_process_with_workers_maps_each_bag_on_its_own(recorded, capsys, tmp_path):
    d, _ = recorded
    bags = [d / FORMATS["ros1"], d / FORMATS["ros2"]]
    code, _, err = run(capsys, "process", *map(str, bags), "--workers", "2",
                         "--out", str(tmp_path / "w"))
    assert code == 0, err
    summary = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert [b["bag"] for b in summary["bags"]] == [str(b) for b in bags]
    # Each bag's own folder holds what processing it alone gives.
    for b, name in zip(bags, ("run", "run_ros2"), strict=True):
        code, _, err = run(capsys, "process", str(b), "--out", str(tmp_path / "one" / name))
        assert code == 0, err
        alone = json.loads((tmp_path / "one" / name / "garbage.json").read_text())["items"]
        par = json.loads((tmp_path / "w" / name / "garbage.json").read_text())["items"]
        assert [i["position"] for i in par] == [i["position"] for i in alone]
        frames_alone = json.loads((tmp_path / "one" / name / "metrics.json").read_text())
        line = summary["bags"][bags.index(b)]
        assert line["frames"] == frames_alone["run"]["frames_read"] > 30
        assert line["items"] == len(alone)
    code, _, err = run(capsys, "process", *map(str, bags), "--workers", "0",
                       "--out", str(tmp_path / "x"))
    assert code == 2 and "--workers 0: allowed 1 to 64" in err
