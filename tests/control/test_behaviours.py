"""Behaviours tick by tick on synthetic frames."""

from __future__ import annotations

import math
from dataclasses import replace

import cv2
import numpy as np
import pytest

from floorsight.control.behaviours import (
    ColourSearch,
    ColourSearchConfig,
    CrossTrack,
    LineFollowConfig,
    LineFollower,
)
from floorsight.types import CameraInfo, Frame, Pose2D

S = 1_000_000_000


def frame(w: int, h: int, stamp: int = 0, draw=None) -> Frame:  # type: ignore[no-untyped-def]
    img = np.full((h, w, 3), 110, np.uint8)
    if draw is not None:
        draw(img)
    return Frame(stamp, "camera", img, CameraInfo.from_fov(w, h, 1.3439))


def pillar(x: int, colour=(255, 0, 0)):  # type: ignore[no-untyped-def]
    def draw(img: np.ndarray) -> None:
        h, w = img.shape[:2]
        cv2.rectangle(img, (x - w // 30, h // 4), (x + w // 30, 3 * h // 4), colour, -1)
    return draw


@pytest.mark.parametrize("w, h", [(424, 240), (1920, 1080)])
def test_colour_search_ticks(w, h):
    cs = ColourSearch(["blue"], ColourSearchConfig(wait_s=1.0))
    assert cs.step(frame(w, h)).angular == -0.5 and cs.state == "search"
    cmd = cs.step(frame(w, h, 1, pillar(int(0.7 * w))))
    assert (cmd.angular, cmd.state) == (-0.1, "approach")
    cmd = cs.step(frame(w, h, 2, pillar(w // 2)))
    assert (cmd.linear, cmd.angular, cmd.state) == (0.0, 0.0, "wait")
    assert cs.faced[0].colour == "blue" and cs.faced[0].centring_error_px <= 0.02 * w
    assert cs.step(frame(w, h, S // 2, pillar(w // 2))).state == "wait"
    assert cs.step(frame(w, h, 2 * S, pillar(w // 2))).state == "done"


def test_colour_search_goes_on_to_the_next_colour_and_ignores_faced_ones():
    cs = ColourSearch(["blue", "red"], ColourSearchConfig(wait_s=0.0))
    cs.step(frame(424, 240, 0, pillar(212)))
    assert cs.faced[-1].colour == "blue"
    assert cs.step(frame(424, 240, 1, pillar(212))).state == "search"   # blue again: ignored
    assert cs.step(frame(424, 240, 2, pillar(300, (0, 0, 255)))).state == "approach"
    cs.step(frame(424, 240, 3, pillar(212, (0, 0, 255))))
    assert [s.colour for s in cs.faced] == ["blue", "red"]
    assert cs.step(frame(424, 240, 4)).state == "done"


def test_colour_search_stops_when_the_centroid_passes_the_centre():
    cs = ColourSearch(["blue"], ColourSearchConfig(centre_tolerance=0.001))
    cs.step(frame(424, 240, 0, pillar(215)))
    assert cs.step(frame(424, 240, 1, pillar(209))).state == "wait"


def line(x_bottom: int, colour=(255, 0, 255)):  # type: ignore[no-untyped-def]
    def draw(img: np.ndarray) -> None:
        h = img.shape[0]
        cv2.line(img, (x_bottom, h - 1), (x_bottom, h // 2), colour, max(2, h // 40))
    return draw


def test_line_follower_steers_towards_the_line_and_clamps():
    lf = LineFollower(LineFollowConfig(kd=0.0))
    cmd = lf.step(frame(424, 240, 0, line(300)))
    assert cmd.state == "follow" and cmd.linear == 0.1 and cmd.angular < 0   # right: turn right
    assert lf.error == pytest.approx((300 - 211.5) / 424, abs=0.01)
    assert lf.step(frame(424, 240, 1, line(100))).angular > 0
    hard = LineFollower(LineFollowConfig(kp=1000.0))
    assert hard.step(frame(424, 240, 0, line(420))).angular == -1.82


def test_gains_carry_across_resolutions():
    a = LineFollower(LineFollowConfig(kd=0.0)).step(frame(424, 240, 0, line(300)))
    b = LineFollower(LineFollowConfig(kd=0.0)).step(frame(1920, 1080, 0, line(1358)))
    assert a.angular == pytest.approx(b.angular, abs=0.02)


def test_line_lost_recovery_turns_towards_where_it_was_last_seen():
    lf = LineFollower()
    lf.step(frame(424, 240, 0, line(100)))           # last seen on the left
    cmd = lf.step(frame(424, 240, 1))
    assert cmd.state == "recover" and cmd.angular > 0 and cmd.linear == 0


def test_explore_drives_then_turns_a_full_circle():
    lf = LineFollower(LineFollowConfig(explore_step_m=0.2))
    assert lf.step(frame(424, 240, 0), Pose2D(0, 0, 0)).linear > 0        # drive first
    cmd = lf.step(frame(424, 240, 1), Pose2D(0.25, 0, 0))
    assert cmd.state == "explore" and cmd.angular > 0 and cmd.linear == 0  # then turn
    yaw = 0.0
    for k in range(70):
        yaw += 0.1
        cmd = lf.step(frame(424, 240, 2 + k), Pose2D(0.25, 0, yaw))
    assert cmd.linear > 0                                                  # a new leg


def test_finish_stops_after_driving_onto_it():
    lf = LineFollower(LineFollowConfig(finish_drive_m=0.3))
    lf.step(frame(424, 240, 0, line(212)), Pose2D(0, 0, 0))

    def finish(img: np.ndarray) -> None:
        line(212)(img)
        cv2.rectangle(img, (150, 200), (270, 239), (0, 0, 255), -1)

    assert lf.step(frame(424, 240, 1, finish), Pose2D(0.1, 0, 0)).state == "finishing"
    assert lf.step(frame(424, 240, 2, finish), Pose2D(0.3, 0, 0)).state == "finishing"
    cmd = lf.step(frame(424, 240, 3, finish), Pose2D(0.41, 0, 0))
    assert (cmd.state, cmd.linear, cmd.angular) == ("finished", 0.0, 0.0)
    assert lf.done


def test_cross_track_distance_to_the_polyline():
    ct = CrossTrack(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]))
    assert ct.distance(1.0, 0.3) == pytest.approx(0.3)
    assert ct.distance(2.5, 1.0) == pytest.approx(0.5)
    assert ct.distance(-1.0, 0.0) == pytest.approx(1.0)
    assert math.isclose(ct.add(1.0, -0.1), 0.1) and ct.errors == [pytest.approx(0.1)]


def test_config_is_data():
    cfg = replace(LineFollowConfig(), kp=2.0)
    assert LineFollower(cfg).pid.kp == 2.0
