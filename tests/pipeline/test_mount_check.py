"""The pipeline checks the camera mount against the floor in the first frames with depth
and corrects it for the run: real rtabmap frames (a recorded mount 1.4 cm high with 0.4
degrees of roll) and simulated floors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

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
        yield PosedFrame(Frame(i * 10**9, cam.frame_id, bgr, cam, depth), Transform.identity(),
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
    frames = [PosedFrame(Frame(i * 10**9, cam.frame_id, bgr, cam, depth),
                         Transform.identity(), T) for i in range(8)]
    a, b = GarbagePipeline("floor"), GarbagePipeline("floor", check_mount=False)
    seen = 0
    for f in frames:
        ra, rb = a.process(f), b.process(f)
        assert [(d.x, d.y) for d in ra.detections] == [(d.x, d.y) for d in rb.detections]
        seen += len(ra.detections)
    assert a.mount_checker.verdict == "agrees" and seen >= 8      # the thing, every frame


def test_frames_that_show_no_floor_do_not_count_and_the_check_gives_up():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    T = mount_from_height_pitch(0.4, 0.0)
    wall = np.full((120, 160), 1.5, np.float32)                  # a wall 1.5 m ahead
    checker = MountChecker(frames=3, attempts=4)
    for k in range(4):
        assert checker.mount(T, cam, wall, k * 10**9) is T
    assert checker.verdict == "unknown" and checker.checks == []
    floor = floor_depth(cam, mount_from_height_pitch(0.38, 0.0))
    assert checker.mount(T, cam, floor, 5 * 10**9) is T          # decided: no more checks
    late = MountChecker(frames=2)
    late.mount(T, cam, wall, 0)
    fixed = [late.mount(T, cam, floor, k * 10**9) for k in (1, 2, 3)]
    assert late.verdict == "corrected" and late.tried == 3
    assert [round(mount_from_transform(m)[0], 3) for m in fixed] == [0.38] * 3


def test_checks_are_spaced_in_time_and_agreeing_frames_count_in_the_median():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    recorded = mount_from_height_pitch(0.40, 0.0)
    checker = MountChecker(frames=3)
    # Three checks 0.5 s apart (the frames between are not checked): 2.0, 0.5, 3.0 cm low.
    for stamp, h in ((0, 0.38), (2 * 10**8, 0.30), (5 * 10**8, 0.395), (10**9, 0.37)):
        checker.mount(recorded, cam, floor_depth(cam, mount_from_height_pitch(h, 0.0)), stamp)
    assert checker.tried == 3 and [c.verdict for c in checker.checks] == \
        ["corrected", "agrees", "corrected"]
    assert checker.verdict == "corrected"
    assert checker.correction[0] == pytest.approx(-0.02, abs=1e-3)   # the median of all 3


def test_an_upside_down_camera_is_corrected_with_its_roll_wrapped():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    true = mount_from_height_pitch(0.40, 0.0, math.radians(180.0))
    checker = MountChecker(frames=4)
    for k, roll in enumerate((179.7, -179.8, 179.5, 179.6)):      # either side of 180
        rec = mount_from_height_pitch(0.42, 0.0, math.radians(roll))
        checker.mount(rec, cam, floor_depth(cam, true), k * 10**9)
    assert checker.verdict == "corrected"
    assert abs(math.degrees(checker.correction[2])) < 1.0, checker.to_dict()
    used = checker.mount(mount_from_height_pitch(0.42, 0.0, math.radians(179.7)), cam,
                         floor_depth(cam, true), 9 * 10**9)
    h, _, r = mount_from_transform(used)
    assert abs(h - 0.40) < 0.003 and abs(abs(math.degrees(r)) - 180.0) < 0.5


def test_another_cameras_mount_is_not_corrected():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    recorded = mount_from_height_pitch(0.42, 0.0)
    checker = MountChecker(frames=1)
    checker.mount(recorded, cam, floor_depth(cam, mount_from_height_pitch(0.40, 0.0)), 0)
    assert checker.verdict == "corrected"
    tilted = mount_from_height_pitch(0.42, math.radians(10))      # a tilt joint moved
    assert checker.mount(tilted, cam, np.zeros((120, 160), np.float32), 10**9) is tilted
    other = CameraInfo.from_fov(160, 120, math.radians(80), frame_id="other_optical")
    assert checker.mount(recorded, other, np.zeros((120, 160), np.float32), 10**9) is recorded
    assert mount_from_transform(checker.mount(recorded, cam, np.zeros((120, 160)), 2 * 10**9)
                                )[0] == pytest.approx(0.40, abs=1e-3)


def test_a_frame_with_depth_of_another_shape_is_skipped_not_an_error():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    T = mount_from_height_pitch(0.4, math.radians(20))
    bgr = np.full((120, 160, 3), 60, np.uint8)
    gp = GarbagePipeline("floor")
    for depth in (np.ones((120, 160, 1), np.float32), np.ones((60, 80), np.float32)):
        assert gp.process(PosedFrame(Frame(0, cam.frame_id, bgr, cam, depth),
                                     Transform.identity(), T)) is None
    assert gp.skipped["bad_frame"] == 2 and gp.mount_checker.tried == 0
