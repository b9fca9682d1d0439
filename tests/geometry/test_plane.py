"""The floor plane from depth: synthetic scenes with walls and noise, and the two real
rtabmap RGB-D frames, whose fitted plane must match the recorded camera mount."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from floorsight.errors import ConfigError, InvalidParameterError
from floorsight.geometry.camera import deproject, floor_depth
from floorsight.geometry.plane import (
    Plane,
    check_mount_on_floor,
    fit_floor_plane,
    floor_problem,
    mount_from_plane,
    mount_from_transform,
    mount_on_plane,
)
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, rpy_to_matrix
from floorsight.io.camera_info import load_camera_info, load_local_transform
from floorsight.io.images import read_depth, read_image
from floorsight.types import CameraInfo
from floorsight.vision.garbage import segment_floor

RTAB = Path(__file__).resolve().parents[1] / "data" / "real" / "rtabmap_rgbd_floor"


def mount(height: float, pitch_deg: float, roll_deg: float = 0.0) -> Transform:
    R = rpy_to_matrix(math.radians(roll_deg), math.radians(pitch_deg), 0.0)
    return Transform(R @ R_LINK_OPTICAL, np.array([0.1, 0.0, height]))


def points_of(cam: CameraInfo, depth: np.ndarray) -> np.ndarray:
    v, u = np.mgrid[0 : depth.shape[0], 0 : depth.shape[1]]
    return deproject(cam, u, v, depth).reshape(-1, 3)


@pytest.mark.parametrize(("height", "pitch", "roll"), [(0.45, 35, 0), (0.2, 10, 4),
                                                      (0.42, -3.4, -0.5)])
def test_the_plane_of_a_floor_with_a_wall_and_noise_gives_back_the_mount(height, pitch, roll):
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    T = mount(height, pitch, roll)
    depth = floor_depth(cam, T)
    rng = np.random.default_rng(0)
    depth = depth + rng.normal(0, 0.004, depth.shape).astype(np.float32)
    wall = depth.copy()
    wall[:, :50] = 1.2                       # a wall facing the camera on the left third
    depth = np.where(np.isfinite(depth) & (np.arange(160) >= 50), depth, wall)
    plane = fit_floor_plane(points_of(cam, depth))
    h, p, r = mount_from_plane(plane)
    assert abs(h - height) < 0.005
    assert abs(math.degrees(p) - pitch) < 0.5 and abs(math.degrees(r) - roll) < 0.5
    assert plane.rms < 0.006
    assert mount_from_transform(T) == pytest.approx((height, math.radians(pitch),
                                                     math.radians(roll)), abs=1e-9)


def test_walls_are_never_the_floor_and_bad_input_is_an_error():
    rng = np.random.default_rng(0)
    wall = np.stack([rng.uniform(-1, 1, 300), rng.uniform(-1, 1, 300), np.full(300, 2.0)], 1)
    with pytest.raises(InvalidParameterError, match="no plane"):
        fit_floor_plane(wall)
    with pytest.raises(InvalidParameterError, match="at least 3"):
        fit_floor_plane(np.full((10, 3), np.nan))
    with pytest.raises(InvalidParameterError, match="threshold"):
        fit_floor_plane(wall, threshold=0.0)


def test_mount_on_plane_keeps_position_and_yaw_and_puts_the_plane_at_z_0():
    T = Transform(rpy_to_matrix(0.02, 0.5, 0.3) @ R_LINK_OPTICAL, np.array([0.2, -0.1, 0.6]))
    cam = CameraInfo.from_fov(80, 60, 1.2)
    true = Transform(rpy_to_matrix(0.0, 0.45, 0.3) @ R_LINK_OPTICAL, np.array([0.2, -0.1, 0.5]))
    plane = fit_floor_plane(points_of(cam, floor_depth(cam, true)))
    fixed = mount_on_plane(T, plane)
    assert np.allclose(fixed.t, true.t, atol=1e-6) and np.allclose(fixed.R, true.R, atol=1e-6)


# ------------------------------------------------------------- real rtabmap frames ----


def frame(name: str):
    calib = RTAB / "calib" / f"{name}.yaml"
    cam = load_camera_info(calib)
    T = load_local_transform(calib)
    assert T is not None
    return (read_image(RTAB / "rgb" / f"{name}.jpg"), read_depth(RTAB / "depth" / f"{name}.png"),
            cam, T)


@pytest.mark.parametrize("name", ["17", "154"])
def test_real_floor_plane_matches_the_recorded_mount(name):
    _, depth, cam, T = frame(name)
    assert (cam.width, cam.height, cam.fx) == (640, 480, 525.0)
    plane = fit_floor_plane(points_of(cam, depth))
    h, p, r = mount_from_plane(plane)
    h0, p0, r0 = mount_from_transform(T)
    assert h0 == pytest.approx(0.4289, abs=1e-4) and math.degrees(p0) == pytest.approx(-3.44,
                                                                                     abs=0.01)
    assert abs(h - h0) < 0.02                               # measured: 1.4 cm
    assert abs(math.degrees(p - p0)) < 1.0                  # measured: 0.01 and 0.11 degrees
    assert abs(math.degrees(r - r0)) < 1.0
    assert plane.rms < 0.006 and plane.inliers > 5000


def test_real_empty_floor_gives_no_detection_but_the_cable_in_frame_17():
    bgr, depth, cam, T = frame("17")
    fixed = mount_on_plane(T, fit_floor_plane(points_of(cam, depth)))
    seg = segment_floor(bgr, cam, fixed, depth)
    assert len(seg.candidates) <= 1
    for c in seg.candidates:                 # the thin dark cable at the bottom left
        x, y, _, _ = c.blob.bbox
        assert x < 100 and y > 400 and c.cue == "dark" and (c.height_m or 0) < 0.01


def test_real_frame_154_finds_only_the_small_dark_mark_on_the_floor():
    # Not litter-free after all: a dark mark ~8 cm long lies on the floor at (66..79,
    # 404..409), visibly darker than the speckle; it is the only detection.
    bgr, depth, cam, T = frame("154")
    fixed = mount_on_plane(T, fit_floor_plane(points_of(cam, depth)))
    seg = segment_floor(bgr, cam, fixed, depth)
    assert len(seg.candidates) <= 1
    for c in seg.candidates:
        x, y, _, _ = c.blob.bbox
        assert 55 < x < 80 and 395 < y < 415 and (c.height_m or 0) < 0.01


def test_the_recorded_mount_alone_is_not_exact_enough_for_the_height_cue():
    # 1.4 cm too high and 0.4 degrees of roll: the floor's left part looks 2-3 cm raised.
    bgr, depth, cam, T = frame("17")
    seg = segment_floor(bgr, cam, T, depth)
    assert sum(c.cue == "height" for c in seg.candidates) >= 3


def test_local_transform_must_be_a_rotation(tmp_path):
    text = (RTAB / "calib" / "17.yaml").read_text().replace("-9.99999106e-01", "-3.0")
    (tmp_path / "c.yaml").write_text(text)
    with pytest.raises(ConfigError, match="not a rotation"):
        load_local_transform(tmp_path / "c.yaml")
    (tmp_path / "n.yaml").write_text("image_width: 4\n")
    assert load_local_transform(tmp_path / "n.yaml") is None


# ---------------------------------------------------------------- the mount check ----


@pytest.mark.parametrize(("recorded", "verdict"), [
    ((0.42, 20.0, 0.0), "agrees"),           # exact
    ((0.425, 20.0, 0.0), "agrees"),          # 5 mm high: within the 1 cm tolerance
    ((0.44, 20.0, 0.5), "corrected"),        # 2 cm high and 0.5 degrees of roll
    ((0.42, 23.0, 0.0), "corrected"),        # 3 degrees of pitch
    ((0.70, 20.0, 0.0), "not_floor"),        # 28 cm off: that plane is not this floor
    ((0.42, 40.0, 0.0), "not_floor"),        # 20 degrees off
])
def test_a_recorded_mount_is_checked_against_the_floor_in_depth(recorded, verdict):
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    true = mount(0.42, 20.0)
    rng = np.random.default_rng(0)
    depth = floor_depth(cam, true) + rng.normal(0, 0.003, (120, 160)).astype(np.float32)
    check = check_mount_on_floor(mount(*recorded), points_of(cam, depth))
    assert check.verdict == verdict, check.to_dict()
    h, p, r = mount_from_transform(check.T_base_cam)
    if verdict == "corrected":                # the floor's height, pitch and roll
        assert abs(h - 0.42) < 0.003 and abs(math.degrees(p) - 20.0) < 0.3
        assert abs(math.degrees(r)) < 0.3
    else:                                     # the recorded mount, untouched
        assert check.T_base_cam is not None and h == pytest.approx(recorded[0])
    assert check.offset_m >= 0 and 0.5 < check.floor_share <= 1.0
    assert check.to_dict()["verdict"] == verdict


def test_the_real_frames_recorded_mount_is_corrected_and_the_cable_is_all_that_is_left():
    bgr, depth, cam, T = frame("17")
    check = check_mount_on_floor(T, points_of(cam, depth))
    assert check.verdict == "corrected"
    assert 0.015 < check.offset_m < 0.03                    # measured: 2.1 cm
    assert check.recorded[0] - check.floor[0] == pytest.approx(0.014, abs=0.003)
    assert len(segment_floor(bgr, cam, check.T_base_cam, depth).candidates) <= 1


def test_a_mount_check_without_a_floor_is_an_error():
    rng = np.random.default_rng(0)
    wall = np.stack([rng.uniform(-1, 1, 300), rng.uniform(-1, 1, 300), np.full(300, 2.0)], 1)
    with pytest.raises(InvalidParameterError, match="no plane"):
        check_mount_on_floor(mount(0.4, 0.0), wall)


def test_an_upside_down_camera_is_checked_with_its_roll_wrapped():
    cam = CameraInfo.from_fov(160, 120, math.radians(80))
    depth = floor_depth(cam, mount(0.42, 10.0, 180.0))          # mounted upside down
    for recorded in ((0.44, 10.0, 180.0), (0.44, 10.0, -179.0), (0.42, 10.0, 178.0)):
        check = check_mount_on_floor(mount(*recorded), points_of(cam, depth))
        assert check.verdict == "corrected", (recorded, check.to_dict())
        assert abs(mount_from_transform(check.T_base_cam)[0] - 0.42) < 0.003


def test_a_floor_is_below_the_camera_at_a_robots_height_and_holds_enough_points():
    assert floor_problem(Plane(np.array([0.0, -1.0, 0.0]), 0.42, inliers=5000)) is None
    assert "411.5" in floor_problem(Plane(np.array([0.0, -1.0, 0.0]), 411.5, inliers=5000))
    assert "3 points" in floor_problem(Plane(np.array([0.0, -1.0, 0.0]), 0.42, inliers=3))
    rng = np.random.default_rng(0)
    ceiling = np.stack([rng.uniform(-1, 1, 400), np.full(400, -1.0),
                        rng.uniform(1, 4, 400)], axis=1)        # 1 m above a level camera
    with pytest.raises(InvalidParameterError, match="no plane"):   # a ceiling is none
        fit_floor_plane(ceiling)
    floor = ceiling[:150] * [1, -1, 1]                          # 150 floor points 1 m down
    plane = fit_floor_plane(np.concatenate([ceiling, floor]))   # the larger ceiling beside
    assert plane.offset == pytest.approx(1.0) and plane.normal[1] < -0.99
    few = ceiling[:40] * [1, -1, 1]                  # 40 points of a floor 1 m down
    for recorded in (1.0, 0.97):                     # agreeing or not: too few to say
        check = check_mount_on_floor(mount(recorded, 0.0), few)
        assert check.verdict == "not_floor", check.to_dict()
    assert check_mount_on_floor(mount(0.97, 0.0), np.tile(few, (20, 1))).verdict == \
        "corrected"                                  # 800 points: enough
