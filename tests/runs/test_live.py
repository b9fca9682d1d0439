"""The live detector's core, fed messages by hand: every decision on stamps, parameters
checked, the camera frames of real drivers, one warning for a missing frame."""

from __future__ import annotations

import logging
from types import SimpleNamespace as M

import numpy as np
import pytest

from floorsight.errors import ConfigError
from floorsight.geometry.optical import R_BODY_OPTICAL
from floorsight.geometry.transform import Transform
from floorsight.pipeline import mount_from_height_pitch
from floorsight.runs.live import LiveDetector, LiveParams, live_params
from floorsight.types import CameraInfo

MOUNT = mount_from_height_pitch(0.3, 0.5)
MS = 10**6


def feed(det: LiveDetector, frames: int, camera: str = "cam", every_ms: int = 100,
         depth: bool = False, start_s: float = 0.0) -> int:
    """``frames`` images (and infos, poses) every ``every_ms`` from ``start_s``; returns
    the frames completed."""
    done = 0
    cam = CameraInfo.from_fov(160, 120, 1.2, camera)
    for k in range(frames):
        s = int(start_s * 1e9) + (k + 1) * every_ms * MS
        det.add_camera_info(s, cam)
        if depth:
            det.add_depth(s, lambda: np.full((120, 160), 1.0, np.float32))
        done += len(det.add_image(s, camera, lambda: np.full((120, 160, 3), 60, np.uint8)))
        done += len(det.add_transform("map", "base_footprint", s + 5 * MS,
                                      Transform.identity()))
    return done


def test_unknown_and_bad_parameters_are_refused_with_what_is_allowed():
    with pytest.raises(ConfigError, match="unknown parameter 'camera_fame'; known: pipeline"):
        live_params({"camera_fame": "camera"}, "node")
    with pytest.raises(ConfigError, match="use_depth = 'maybe': allowed auto, true, false"):
        live_params({"use_depth": "maybe"})
    with pytest.raises(ConfigError, match="slop"):
        live_params({"slop": 3})
    with pytest.raises(ConfigError, match=r"floor\.bright_contrast"):
        live_params({"floor": {"bright_contrast": -4}})
    p, g = live_params({"check_mount": "false", "slop": "0.1", "learned": {"nms_iou": 0.3}})
    assert (p.check_mount, p.slop, g.learned.nms_iou) == (False, 0.1, 0.3)


def test_rgb_only_is_decided_on_stamps_and_the_first_second_is_kept():
    det = LiveDetector(LiveParams())
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    assert feed(det, 30) >= 28         # the first second's frames too, once decided
    assert det.rgb_only and det.run.frames >= 28


def test_depth_that_comes_keeps_the_detector_waiting_for_it():
    det = LiveDetector(LiveParams(check_mount=False))
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    assert feed(det, 20, depth=True) >= 18
    assert not det.rgb_only


def test_a_missing_camera_frame_is_one_warning_naming_it_and_the_parameter(caplog):
    now = [0.0]
    det = LiveDetector(LiveParams(use_depth="false"), clock=lambda: now[0])
    det.add_transform("base_footprint", "camera_rgb_optical_frame", 0, MOUNT, static=True)
    with caplog.at_level(logging.WARNING, "floorsight"):
        assert feed(det, 40, camera="camera") == 0
        now[0] = 31.0                                  # 30 s later: said again, once
        feed(det, 5, camera="camera", start_s=10.0)
    said = [r.getMessage() for r in caplog.records if "not in TF" in r.getMessage()]
    assert len(said) == 2 and "'camera'" in said[0] and "camera_frame" in said[0]
    assert "camera_rgb_optical_frame" in said[0] and "malformed" not in caplog.text
    assert det.diagnostics()["skipped_frames"]["no_camera_frame"] >= 20
    fixed = LiveDetector(LiveParams(use_depth="false",
                                    camera_frame="camera_rgb_optical_frame"))
    fixed.add_transform("base_footprint", "camera_rgb_optical_frame", 0, MOUNT, static=True)
    assert feed(fixed, 20, camera="camera") >= 18


def test_a_body_frame_camera_is_placed_as_its_optical_frame():
    body = MOUNT @ Transform(R_BODY_OPTICAL, np.zeros(3)).inverse()
    det = LiveDetector(LiveParams(use_depth="false"))
    det.add_transform("base_footprint", "camera_rgb_frame", 0, body, static=True)
    np.testing.assert_allclose(det.mount("camera_rgb_frame", 0).matrix(), MOUNT.matrix(),
                               atol=1e-12)


def test_a_non_unit_quaternion_is_counted_not_used():
    det = LiveDetector(LiveParams())
    t = M(header=M(frame_id="map", stamp=0), child_frame_id="base_footprint",
          transform=M(translation=M(x=0.0, y=0.0, z=0.0), rotation=M(x=0.0, y=0.0, z=0.0,
                                                                     w=1.2)))
    det.add_tf_message(M(transforms=[t]), False, lambda _s: 0)
    assert det.bad["tf"] == 1 and not det.tree.has("base_footprint")


def test_results_are_written_every_write_every_seconds(tmp_path):
    now = [0.0]
    det = LiveDetector(LiveParams(use_depth="false", out=str(tmp_path / "out"),
                                  write_every=10.0), clock=lambda: now[0])
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    feed(det, 15)
    assert not (tmp_path / "out" / "garbage.json").exists()
    now[0] = 11.0
    feed(det, 3, start_s=10.0)
    assert (tmp_path / "out" / "garbage.json").exists()


def test_tf_that_stops_is_counted_and_said_at_30_hz(caplog):
    det = LiveDetector(LiveParams(use_depth="false"))
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    feed(det, 10, every_ms=33)
    cam = CameraInfo.from_fov(160, 120, 1.2, "cam")
    with caplog.at_level(logging.WARNING, "floorsight"):
        for k in range(300):                       # images go on, /tf has stopped
            s = 10**9 + k * 33 * MS
            det.add_camera_info(s, cam)
            det.add_image(s, "cam", lambda: np.full((120, 160, 3), 60, np.uint8))
    skipped = det.diagnostics()["skipped_frames"]
    assert skipped.get("no_pose", 0) >= 250, skipped
    assert "no transform from base_footprint" in caplog.text


def test_time_going_back_starts_again():
    det = LiveDetector(LiveParams(use_depth="false"))
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    assert feed(det, 30, start_s=100.0) >= 28
    assert feed(det, 30, start_s=0.0) >= 28            # a bag played again from its start


def test_the_map_frame_is_chosen_once():
    det = LiveDetector(LiveParams(use_depth="false"))
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    cam = CameraInfo.from_fov(160, 120, 1.2, "cam")
    for k in range(60):
        s = (k + 1) * 100 * MS
        det.add_camera_info(s, cam)
        det.add_image(s, "cam", lambda: np.full((120, 160, 3), 60, np.uint8))
        det.add_transform("odom", "base_footprint", s + 5 * MS, Transform.identity())
        if k == 40:                                  # a localiser starts late
            det.add_transform("map", "odom", s, Transform.identity(), static=True)
    assert det.map_frame == "odom" and det.run.frames >= 55


def test_keep_frames_into_a_bad_folder_warns_and_maps_on(tmp_path, caplog):
    out = tmp_path / "out"
    det = LiveDetector(LiveParams(use_depth="false", out=str(out), keep_frames=True))
    (out / "posed").write_text("a file where the folder would be")
    det.add_transform("base_footprint", "cam", 0, MOUNT, static=True)
    with caplog.at_level(logging.WARNING, "floorsight"):
        assert feed(det, 20) >= 18
    assert "could not keep the frame" in caplog.text


def test_steep_mounts_are_read_in_the_right_convention():
    from floorsight.geometry.optical import optical_mount

    for deg in (-80, -45, -31, 0, 35, 65, 89):
        optical = mount_from_height_pitch(0.3, np.radians(deg))
        body = optical @ Transform(R_BODY_OPTICAL, np.zeros(3)).inverse()
        assert not optical_mount(optical)[1], deg
        T, converted = optical_mount(body)
        assert converted, deg
        np.testing.assert_allclose(T.matrix(), optical.matrix(), atol=1e-12)


def test_numbers_and_frames_are_checked():
    with pytest.raises(ConfigError, match="slop = True: expected a number"):
        live_params({"slop": True})
    with pytest.raises(ConfigError, match="map_frame is empty"):
        live_params({"map_frame": ""})
