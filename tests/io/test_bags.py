"""Bags written by the simulator and processed offline: ROS 1, ROS 2 sqlite and MCAP."""

from __future__ import annotations

import json

import numpy as np
import pytest

from floorsight.errors import BagError
from floorsight.io.bag_source import BagSource
from floorsight.io.bags import SimBagWriter, find_topics, open_bags
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.robots import robot_profile
from floorsight.runs.garbage import run_garbage
from floorsight.sim.patrol import patrol_frames
from floorsight.sim.simulator import SimStep, Simulator
from floorsight.sim.world_map import occupancy_from_world
from tests.cli.test_cli import run

# Every test here reads or writes real bags: make test runs them, make unit leaves them.
pytestmark = pytest.mark.slow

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
        # Noetic's TurtleBot3 topic names in ROS 1 bags, Jazzy's in ROS 2 bags
        ros1 = fmt == "ros1"
        assert source.topic_names() == {
            "rgb": "/camera/rgb/image_raw" if ros1 else "/camera/image_raw",
            "depth": "/camera/depth/image_raw",
            "info": "/camera/rgb/camera_info" if ros1 else "/camera/camera_info"}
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


@pytest.fixture(scope="module")
def short_drive():
    """45 steps of the aisle (three items ahead), for bags with and without a map."""
    with Simulator("supermarket_aisle", robot_profile("d435_floor", (212, 120)), seed=0) as sim:
        steps = [sim.step((0.25, 0.0), 1 / 15) for _ in range(45)]
        return steps, sim.camera_info, sim.T_base_camera, sim.robot.laser_xyz, \
            occupancy_from_world(sim.world)


def write_bag(path, fmt, drive, grids=()):
    steps, camera, mount, laser, _ = drive
    with SimBagWriter(path, fmt, camera, mount, laser) as w:
        for topic, grid, yaw in grids:
            w.write_grid(topic, grid, steps[0].stamp_ns, yaw)
        for step in steps:
            w.write_step(step.frame, step.odom, step.scan, step.truth.pose)
    return path


def processed(capsys, bag, out, *more):
    code, _, err = run(capsys, "process", str(bag), "--out", str(out), *more)
    assert code == 0, err
    items = json.loads((out / "garbage.json").read_text())["items"]
    return np.array([it["position"][:2] for it in items]).reshape(-1, 2), \
        json.loads((out / "metrics.json").read_text())["run"]


@pytest.mark.parametrize("fmt", ["ros1", "ros2"])
def test_a_bag_that_recorded_its_map_drops_detections_in_it(fmt, short_drive, capsys,
                                                            tmp_path):
    """/map in the bag (as map_server publishes it, latched) is read back cell for cell and
    used as --map is: a map with one block occupied over one item drops that item and keeps
    the others (so rows, origin and resolution are read the right way round)."""
    ext = ".bag" if fmt == "ros1" else ""
    plain, _ = processed(capsys, write_bag(tmp_path / f"plain{ext}", fmt, short_drive),
                         tmp_path / "p_plain")
    assert len(plain) >= 2
    world = short_drive[4]
    block = world.data.copy()
    r, c = world.world_to_cell(*plain[0])
    block[r - 2 : r + 3, c - 2 : c + 3] = 100              # 25 cm over the first item
    grid = OccupancyGrid(block, world.resolution, world.origin)
    bag = write_bag(tmp_path / f"mapped{ext}", fmt, short_drive, [("/map", grid, 0.0)])
    with BagSource([bag]) as source:
        back, info = source.occupancy_map()
    assert info == {"map": "/map"} and back.resolution == grid.resolution
    assert back.origin == pytest.approx(grid.origin) and np.array_equal(back.data, grid.data)
    got, run_info = processed(capsys, bag, tmp_path / "p_mapped")
    assert run_info["map"] == "/map" and run_info["rejected_in_map"] > 0
    assert len(got) == len(plain) - 1
    assert np.min(np.hypot(*(got - plain[0]).T)) > 0.2          # that item is gone
    for q in plain[1:]:                                         # the others stay
        assert np.min(np.hypot(*(got - q).T)) < 0.01
    again, run_info = processed(capsys, bag, tmp_path / "p_no_map", "--no-map")
    assert len(again) == len(plain) and run_info["map"] is None


def test_a_bag_map_that_cannot_be_used_is_left_out_and_said(short_drive, capsys, tmp_path):
    """A rotated map, a map in another frame and a costmap are not used, and the run goes
    on (the map was not asked for): metrics.json says why; a costmap is not a map at all."""
    world = short_drive[4]
    full = OccupancyGrid(np.full_like(world.data, 100), world.resolution, world.origin)
    odom = OccupancyGrid(full.data, world.resolution, world.origin, frame_id="odom")
    plain, _ = processed(capsys, write_bag(tmp_path / "plain.bag", "ros1", short_drive),
                         tmp_path / "p_plain")
    for name, grids, why in (
            ("rotated", [("/map", full, 0.5)], "rotated"),
            ("odom", [("/map", odom, 0.0)], "in frame 'odom', the run in 'map'"),
            ("costmap", [("/move_base/local_costmap/costmap", full, 0.0)], None)):
        got, run_info = processed(capsys, write_bag(tmp_path / f"{name}.bag", "ros1",
                                                    short_drive, grids), tmp_path / name)
        assert len(got) == len(plain) > 0 and run_info["map"] is None, name
        assert (why is None and "map_problem" not in run_info) or \
            why in run_info["map_problem"], run_info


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
