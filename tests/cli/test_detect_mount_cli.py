"""``detect-garbage`` with a known mount (--mount, --hfov, --robot), a calibration with the
mount in it, and the floor fitted to real depth."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from floorsight.cli.detect import parse_mount
from floorsight.errors import InvalidParameterError
from floorsight.geometry.plane import mount_from_transform
from floorsight.io.images import read_depth
from floorsight.robots import PROFILES
from tests.cli.test_cli import run

REAL = Path(__file__).resolve().parents[1] / "data" / "real"
PHOTO = REAL / "trashbot_corridor_dev" / "images" / "custom13.jpg"
RTAB = REAL / "rtabmap_rgbd_floor"


@pytest.mark.parametrize(("text", "height", "pitch", "roll"), [
    ("0.45,35", 0.45, 35.0, 0.0), ("0.3, 20, -2", 0.3, 20.0, -2.0),
    ("0.12,0,0.45,0,35,0", 0.45, 35.0, 0.0),
])
def test_mount_short_and_full_forms(text, height, pitch, roll):
    h, p, r = mount_from_transform(parse_mount(text))
    assert (h, math.degrees(p), math.degrees(r)) == pytest.approx((height, pitch, roll))


@pytest.mark.parametrize(("text", "words"), [
    ("0.45", "1 value(s)"), ("1,2,3,4", "4 value(s)"), ("0.4,nan", "not a finite number"),
    ("0.4,inf,0", "not a finite number"), ("0.4,abc", "not a number"),
    ("-0.1,20", "height must be > 0"), ("0.4,95", "pitch must lie in -90..90"),
])
def test_bad_mounts_are_one_clear_error(text, words):
    with pytest.raises(InvalidParameterError, match=re.escape(words)):
        parse_mount(text)


def test_waffle_pi_profile_is_the_raspberry_pi_camera():
    cam = PROFILES["waffle_pi"].camera
    assert (cam.width, cam.height) == (640, 480)
    assert math.degrees(cam.hfov) == pytest.approx(62.2)


def test_detect_with_mount_and_hfov_or_a_robot_profile_gives_floor_positions(capsys, tmp_path):
    for extra in (["--mount", "0.3,20", "--hfov", "70"], ["--robot", "d435_floor"]):
        code, out, err = run(capsys, "detect-garbage", str(PHOTO), *extra, "--out",
                             str(tmp_path / "o"), "--json")
        assert code == 0, err
        dets = json.loads(out)["detections"]
        assert all(d["position"] is not None and d["size_m"] is not None for d in dets)
    assert (tmp_path / "o" / "f2_floor_region.png").exists()


def test_detect_bad_mount_options(capsys, tmp_path):
    cases = [(["--mount", "0.3,nan", "--hfov", "70"], "not a finite number"),
             (["--mount", "0.3,20"], "--mount needs a camera model"),
             (["--hfov", "200"], "between 1 and 179"),
             (["--robot", "r2d2"], "allowed waffle, waffle_pi, d435_floor"),
             (["--fit-floor"], "--fit-floor needs --depth")]
    for extra, words in cases:
        code, _, err = run(capsys, "detect-garbage", str(PHOTO), *extra, "--out",
                           str(tmp_path / "o"))
        assert code == 2 and words in err, (extra, err)


def test_detect_on_real_rgbd_takes_the_mount_from_the_calibration_and_fits_the_floor(
        capsys, tmp_path):
    args = ["detect-garbage", str(RTAB / "rgb" / "17.jpg"), "--depth",
            str(RTAB / "depth" / "17.png"), "--camera-info", str(RTAB / "calib" / "17.yaml"),
            "--out", str(tmp_path / "o")]
    code, recorded, err = run(capsys, *args, "--no-fit-floor", "--json")
    assert code == 0, err
    code, fitted, err = run(capsys, *args, "--fit-floor", "--json")
    assert code == 0, err
    n_recorded = len(json.loads(recorded)["detections"])
    assert "mount_check" not in json.loads(recorded)
    dets = json.loads(fitted)["detections"]
    assert len(dets) <= 1 < n_recorded        # only the cable once the floor is fitted
    for d in dets:
        assert np.hypot(*d["position"][:2]) < 2.5
    # By default the recorded mount is checked against the floor in depth, and corrected.
    code, checked, err = run(capsys, *args, "--json")
    assert code == 0, err
    data = json.loads(checked)
    assert data["mount_check"]["verdict"] == "corrected"
    assert data["mount_check"]["recorded"]["height_m"] == pytest.approx(0.4289, abs=1e-4)
    assert data["mount_check"]["floor"]["height_m"] == pytest.approx(0.415, abs=0.003)
    assert [d["bbox"] for d in data["detections"]] == [d["bbox"] for d in dets]
    code, text, err = run(capsys, *args)
    assert code == 0, err
    assert "mount corrected" in text and "--no-fit-floor" in text


def test_detect_with_depth_and_no_mount_takes_the_mount_from_the_floor(capsys, tmp_path):
    calib = (RTAB / "calib" / "17.yaml").read_text()
    (tmp_path / "cam.yaml").write_text(calib[: calib.index("local_transform")])
    args = ["detect-garbage", str(RTAB / "rgb" / "17.jpg"), "--depth",
            str(RTAB / "depth" / "17.png"), "--camera-info", str(tmp_path / "cam.yaml"),
            "--out", str(tmp_path / "o")]
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["mount_check"]["verdict"] == "from_floor"
    assert data["mount_check"]["floor"]["height_m"] == pytest.approx(0.415, abs=0.003)
    assert len(data["detections"]) <= 1                     # the cable
    code, text, err = run(capsys, *args)
    assert code == 0 and "no mount given: floor from depth: camera 0.41" in text, err


def test_depth_that_shows_no_floor_never_gives_a_mount(capsys, tmp_path):
    from floorsight.io.images import write_depth_png

    calib = (RTAB / "calib" / "17.yaml").read_text()
    (tmp_path / "cam.yaml").write_text(calib[: calib.index("local_transform")])
    ceiling = np.full((480, 640), np.nan, np.float32)       # a ceiling 1 m above, no floor
    rows = np.arange(200)[:, None] - 239.5                   # pixel rows above the centre
    ceiling[:200] = np.broadcast_to(-1.0 / (rows / 525.0), (200, 640))
    write_depth_png(tmp_path / "ceiling.png", ceiling)
    import cv2

    kilo = np.asarray(read_depth(RTAB / "depth" / "17.png")) * 1000.0   # mm written as m
    assert cv2.imwrite(str(tmp_path / "kilo.tiff"), np.nan_to_num(kilo).astype(np.float32))
    base = ["detect-garbage", str(RTAB / "rgb" / "17.jpg"), "--camera-info",
            str(tmp_path / "cam.yaml"), "--out", str(tmp_path / "o")]
    for depth in ("ceiling.png", "kilo.tiff"):
        code, out, err = run(capsys, *base, "--depth", str(tmp_path / depth), "--json")
        assert code == 0, err
        check = json.loads(out)["mount_check"]
        assert check["verdict"] == "no_floor" and depth in check["why"], check
        code, _, err = run(capsys, *base, "--depth", str(tmp_path / depth), "--fit-floor")
        assert code == 2 and f"--depth {tmp_path / depth}: no floor" in err, err
    mirror = ("local_transform:\n   rows: 3\n   cols: 4\n   data: [ 1., 0., 0., 0., 0., 1., 0., "
              "0., 0., 0., -1., 0.4 ]\n")                      # determinant -1
    (tmp_path / "mirror.yaml").write_text(calib[: calib.index("local_transform")] + mirror)
    code, _, err = run(capsys, "detect-garbage", str(RTAB / "rgb" / "17.jpg"),
                       "--camera-info", str(tmp_path / "mirror.yaml"), "--out",
                       str(tmp_path / "o"))
    assert code == 2 and "mirror.yaml" in err and "reflection" in err, err
