"""The pipeline checks the camera mount against the floor in the first frames with depth
and corrects it for the run: real rtabmap frames (a recorded mount 1.4 cm high with 0.4
degrees of roll) and simulated floors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from floorsight.geometry.camera import floor_depth
from floorsight.geometry.plane import mount_from_transform
from floorsight.geometry.transform import Transform
from floorsight.io.camera_info import load_camera_info, load_local_transform
from floorsight.io.images import read_depth, read_image
from floorsight.pipeline import GarbagePipeline, PosedFrame
from floorsight.pipeline.garbage import MountChecker, mount_from_height_pitch
from floorsight.types import CameraInfo, Frame

RTAB = Path(__file__).resolve().parents[1] / "data" / "real" / "rtabmap_rgbd_floor"


def rtab_frames(n: int):
    calib = RTAB / "calib" / "17.yaml"
    cam, T = load_camera_info(calib), load_local_transform(calib)
    bgr, depth = read_image(RTAB / "rgb" / "17.jpg"), read_depth(RTAB / "depth" / "17.png")
    for i in range(n):       # the robot standing still: the same view n times
        yield PosedFrame(Frame(i * 10**8, cam.frame_id, bgr, cam, depth), Transform.identity(),
                         T, "map")


def test_a_run_on_real_frames_corrects_the_recorded_mount_and_drops_the_false_items():
    unchecked = GarbagePipeline("floor", check_mount=False)
    checked = GarbagePipeline("floor")
    n_unchecked = [len(unchecked.process(f).detections) for f in rtab_frames(7)]
    n_checked = [len(checked.process(f).detections) for f in rtab_frames(7)]
    assert min(n_unchecked) >= 3                  # the floor's left part looks raised
    assert max(n_checked) <= 1, n_checked         # the cable only
    mc = checked.mount_checker.to_dict()
    assert mc["verdict"] == "corrected" and mc["frames_seen"] == 5
    assert abs(mc["height_m"] + 0.014) < 0.003                  # 1.4 cm lower
    assert abs(mc["roll_deg"] + 0.42) < 0.15


def test_an_exact_mount_is_left_alone_and_gives_the_same_detections():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    T = mount_from_height_pitch(0.45, math.radians(35))
    rng = np.random.default_rng(0)
    bgr = rng.integers(60, 70, (120, 160, 3), dtype=np.uint8)
    bgr[70:80, 70:85] = (30, 200, 230)                          # a yellow thing
    depth = floor_depth(cam, T) + rng.normal(0, 0.002, (120, 160)).astype(np.float32)
    frames = [PosedFrame(Frame(i * 10**8, cam.frame_id, bgr, cam, depth),
                         Transform.identity(), T) for i in range(8)]
    a, b = GarbagePipeline("floor"), GarbagePipeline("floor", check_mount=False)
    seen = 0
    for f in frames:
        ra, rb = a.process(f), b.process(f)
        assert [(d.x, d.y) for d in ra.detections] == [(d.x, d.y) for d in rb.detections]
        seen += len(ra.detections)
    assert a.mount_checker.verdict == "agrees" and seen >= 8      # the thing, every frame


def test_frames_that_show_no_floor_do_not_count_and_the_check_gives_up():
    cam = CameraInfo.from_fov(80, 60, math.radians(80))
    T = mount_from_height_pitch(0.4, 0.0)
    wall = np.full((60, 80), 1.5, np.float32)                    # a wall 1.5 m ahead
    checker = MountChecker(frames=3, attempts=4)
    for _ in range(4):
        assert checker.mount(T, cam, wall) is T
    assert checker.verdict == "unknown" and checker.checks == []
    floor = floor_depth(cam, mount_from_height_pitch(0.38, 0.0))
    assert checker.mount(T, cam, floor) is T                     # decided: no more checks
    late = MountChecker(frames=2)
    late.mount(T, cam, wall)
    fixed = [late.mount(T, cam, floor) for _ in range(3)]
    assert late.verdict == "corrected" and late.tried == 3
    assert [round(mount_from_transform(m)[0], 3) for m in fixed] == [0.38] * 3
