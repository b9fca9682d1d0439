"""Patrol lanes from the camera's floor footprint."""

from __future__ import annotations

import math

import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.mapping.coverage import coverage_lanes, floor_reach, lane_waypoints
from floorsight.pipeline.garbage import mount_from_height_pitch
from floorsight.robots import robot_profile
from floorsight.sim.patrol import aisle_waypoints, litter_strip
from floorsight.sim.world import load_world
from floorsight.types import CameraInfo


def test_a_level_cameras_reach_is_the_range_times_its_half_field_of_view():
    cam = CameraInfo.from_fov(640, 480, math.radians(62.2))
    for x, r in ((0.0, 1.0), (0.2, 1.5)):
        reach = floor_reach(cam, mount_from_height_pitch(0.1, 0.0, x=x), r)
        # the image's last column is half a pixel inside its edge
        assert reach == pytest.approx(r * math.tan(math.radians(31.1)), abs=0.005)


def test_a_camera_looking_down_reaches_further_and_one_off_centre_less():
    cam = CameraInfo.from_fov(640, 480, math.radians(62.2))
    level = floor_reach(cam, mount_from_height_pitch(0.1, 0.0))
    down = floor_reach(cam, mount_from_height_pitch(0.45, math.radians(35)))
    # the optical depth of a floor point 1 m ahead: 1 cos 35 + 0.45 sin 35
    assert down == pytest.approx((math.cos(math.radians(35)) + 0.45 * math.sin(math.radians(35)))
                                 * math.tan(math.radians(31.1)), abs=0.005)
    assert down > level
    off = floor_reach(cam, mount_from_height_pitch(0.1, 0.0, y=-0.1))
    assert off == pytest.approx(level - 0.1, abs=0.005)


def test_the_reach_follows_the_lens_distortion():
    """Barrel distortion (k1 < 0) pulls the image's edges in: the same image holds a wider
    view, and the reach is measured through the distortion model."""
    cam = CameraInfo.from_fov(640, 480, math.radians(62.2))
    barrel = CameraInfo(640, 480, cam.K, D=np.array([-0.3, 0.08, 0.0, 0.0, 0.0]))
    mount = mount_from_height_pitch(0.1, 0.0)
    assert floor_reach(barrel, mount) > floor_reach(cam, mount) + 0.05
    # k1 = -0.45 folds: the distorted radius peaks at 1 / sqrt(3 * 0.45) = 0.86 (inside the
    # image) and falls beyond, so points far outside the view project back into the image;
    # the reach stops at the fold (measured 0.838 m at 1 m), not at 1.7 m
    folded = CameraInfo(640, 480, cam.K, D=np.array([-0.45, 0.0, 0.0, 0.0, 0.0]))
    assert 0.80 <= floor_reach(folded, mount) <= 0.87


def test_a_camera_that_does_not_see_the_floor_ahead_is_an_error():
    cam = CameraInfo.from_fov(640, 480, math.radians(62.2))
    with pytest.raises(InvalidParameterError,
                       match="floor 1 m ahead of it: it sees no floor straight ahead"):
        floor_reach(cam, mount_from_height_pitch(0.1, 0.0, yaw=math.pi / 2))
    with pytest.raises(InvalidParameterError, match="close_range_m"):
        floor_reach(cam, mount_from_height_pitch(0.1, 0.0), 0.0)


def test_lanes_cover_the_strip_within_reach():
    assert coverage_lanes(-0.75, 0.75, 0.8) == [0.0]
    assert coverage_lanes(-0.75, 0.75, 0.6) == pytest.approx([-0.375, 0.375])
    assert coverage_lanes(-0.75, 0.75, 0.25) == pytest.approx([-0.5, 0.0, 0.5])
    assert coverage_lanes(0.0, 0.0, 0.5) == [0.0]
    for y0, y1, reach in ((-0.75, 0.75, 0.3), (-1.0, 2.0, 0.7), (0.2, 0.9, 0.05)):
        lanes = coverage_lanes(y0, y1, reach)
        ys = np.linspace(y0, y1, 301)
        gap = np.min(np.abs(ys[:, None] - np.array(lanes)[None, :]), axis=1)
        assert gap.max() <= reach + 1e-9
        assert len(lanes) == 1 or (y1 - y0) / (len(lanes) - 1) > 2 * reach   # no spare lane
    with pytest.raises(InvalidParameterError, match="reach"):
        coverage_lanes(-0.75, 0.75, 0.0)
    with pytest.raises(InvalidParameterError, match="y_min <= y_max"):
        coverage_lanes(0.75, -0.75, 0.5)


def test_lane_waypoints_go_back_and_forth():
    assert lane_waypoints(0.0, 4.0, [-0.4, 0.0, 0.4]) == [
        (0.0, -0.4), (4.0, -0.4), (4.0, 0.0), (0.0, 0.0), (0.0, 0.4), (4.0, 0.4)]


def test_the_aisle_patrol_is_planned_for_the_camera():
    """The shipped cameras on the aisle (litter within 0.75 m of the centre line): the D435
    mount reaches 0.99 m to each side 1 m ahead and drives down the middle; the Waffle Pi
    reaches 0.60 m and drives two lanes; the Waffle, whose camera sits 4.7 cm right of the
    centre line, reaches 0.748 m on its short side, 2 mm too little for one lane."""
    world = load_world("supermarket_aisle")
    assert litter_strip(world) == (-0.75, 0.75)
    lanes, reach = {}, {}
    for name in ("d435_floor", "waffle_pi", "waffle"):
        cam = robot_profile(name).camera
        reach[name] = floor_reach(cam.info(), cam.T_base_optical())
        lanes[name] = sorted({y for _, y in aisle_waypoints(world, reach=reach[name])})
    assert reach == pytest.approx({"d435_floor": 0.989, "waffle_pi": 0.602, "waffle": 0.748},
                                  abs=0.001)
    assert lanes["d435_floor"] == [0.0]
    assert lanes["waffle_pi"] == pytest.approx([-0.375, 0.375])
    assert len(lanes["waffle"]) == 2
    centre = aisle_waypoints(world)
    assert centre == aisle_waypoints(world, reach=1.0)
    assert [y for _, y in centre] == [0.0, 0.0]
