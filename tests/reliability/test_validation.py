"""Findings 7, 9, 10 and 11: invalid values accepted silently or ending in a traceback.

Each bad value now gives one clear line (exit 2) naming the option, key or field and what
is allowed.
"""

from __future__ import annotations

import logging
import xml.etree.ElementTree as ET
from pathlib import Path
from types import SimpleNamespace as Msg

import numpy as np
import pytest
import yaml

from floorsight.errors import ConfigError, FloorsightError, InvalidImageError
from floorsight.io import msgconv
from floorsight.io.camera_info import load_camera_info, save_camera_info
from floorsight.io.images import write_image
from floorsight.io.maps import load_map_server, save_map_server
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.robots import robot_profile
from floorsight.sim.scene import build_scene
from floorsight.sim.world import load_world
from floorsight.types import CameraInfo

from .helpers import one_line_error, run, run_measured


@pytest.fixture
def img(tmp_path: Path) -> str:
    p = tmp_path / "a.png"
    write_image(p, np.full((40, 60, 3), 120, np.uint8))
    return str(p)


# -- finding 7 / 10: CLI options --------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["filter", "{img}", "--color", "blue", "--min-area", "nan"],
    ["filter", "{img}", "--color", "blue", "--min-area", "-5"],
    ["tune", "{img}", "--percentile", "nan"],
    ["run", "line-follow", "--linear", "nan"],
    ["run", "line-follow", "--kp", "inf"],
    ["run", "line-follow", "--max-seconds", "-1"],
    ["run", "line-follow", "--sweep-kp", "1,nan"],
    ["run", "colour-search", "--max-seconds", "-1"],
    ["run", "colour-search", "--wait", "nan"],
    ["sim", "drive", "coloured_pillars", "--cmd", "nan,nan"],
    ["sim", "drive", "coloured_pillars", "--seconds", "inf"],
    ["sim", "drive", "coloured_pillars", "--seed", "-1"],
    ["sim", "drive", "coloured_pillars", "--x", "nan"],
    ["sim", "drive", "coloured_pillars", "--size", "100000x100000"],
    ["sim", "record", "coloured_pillars", "--rate", "0"],
    ["sim", "board-images", "--square", "nan"],
    ["sim", "map", "coloured_pillars", "--resolution", "0"],
    ["calibrate", "intrinsics", "{img}", "--square", "nan"],
    ["demo", "--seed", "-1"],
    ["demo", "--max-seconds", "0"],
    ["run", "line-follow", "--world", "coloured_pillars"],
])
def test_bad_option_is_one_line(capsys, img, tmp_path, argv):
    argv = [a.format(img=img) for a in argv]
    out = str(tmp_path / ("rec.bag" if "record" in argv else "o"))
    line = one_line_error(run(capsys, *argv, "--out", out))
    assert len(line) < 300


def test_detect_mount_nan_is_one_line(capsys, img, tmp_path):
    one_line_error(run(capsys, "detect-garbage", img, "--mount", "nan,0,0.2,0,20,0",
                       "--camera-info", str(_camera_yaml(tmp_path, 60, 40)),
                       "--out", str(tmp_path / "o")))


def _camera_yaml(tmp_path: Path, w: int, h: int) -> Path:
    p = tmp_path / "cam.yaml"
    save_camera_info(p, CameraInfo.from_fov(w, h, 1.2))
    return p


# -- finding 7: camera_info -------------------------------------------------------------

GOOD_CAMERA = """image_width: 60
image_height: 40
camera_name: c
camera_matrix: {rows: 3, cols: 3, data: %s}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [50, 0, 30, 0, 0, 50, 20, 0, 0, 0, 1, 0]}
"""


@pytest.mark.parametrize("k,match", [
    ("[.nan, 0, 30, 0, 50, 20, 0, 0, 1]", "NaN or infinity"),
    ("[50, 0, .inf, 0, 50, 20, 0, 0, 1]", "NaN or infinity"),
    ("'123456789'", "must be a list of numbers"),
    ("[50, 0, 30, 0, 50, 20, 0, 0]", "has 8 numbers"),
    ("[50, 0, 30, 0, 50, 20, 0, 0, 1, 5]", "has 10 numbers"),
    ("[0, 0, 30, 0, 0, 20, 0, 0, 1]", "fx and fy must be > 0"),
    ("[a, b, c, d, e, f, g, h, i]", "must be a list of numbers"),
])
def test_bad_camera_info_yaml_is_one_clear_line(tmp_path, k, match):
    p = tmp_path / "cam.yaml"
    p.write_text(GOOD_CAMERA % k)
    with pytest.raises(ConfigError, match=match):
        load_camera_info(p)


def test_camera_info_size_must_be_whole_pixels(tmp_path):
    p = tmp_path / "cam.yaml"
    p.write_text((GOOD_CAMERA % "[50, 0, 30, 0, 50, 20, 0, 0, 1]").replace("60", "true"))
    with pytest.raises(ConfigError, match="image_width"):
        load_camera_info(p)


def test_camera_info_cli_is_one_line(capsys, tmp_path):
    p = tmp_path / "cam.yaml"
    p.write_text(GOOD_CAMERA % "'123456789'")
    line = one_line_error(run(capsys, "calibrate", "camera-laser", "a.png:b.json",
                              "--camera-info", str(p)))
    assert "camera_matrix" in line


# -- finding 7: depth that yields nothing is said -------------------------------------

def test_all_zero_and_big_endian_depth_are_warned(caplog):
    msgconv._warned.clear()
    zeros = Msg(**msgconv.image_fields(np.zeros((4, 5), np.uint16), "16UC1"))
    with caplog.at_level(logging.WARNING, logger="floorsight.io.msgconv"):
        assert np.isnan(msgconv.depth_to_metres(zeros)).all()
    assert "no valid pixel" in caplog.text
    fields = msgconv.image_fields(np.full((4, 5), 1000, np.uint16), "16UC1")
    fields["is_bigendian"] = 1
    with caplog.at_level(logging.WARNING, logger="floorsight.io.msgconv"):
        msgconv.depth_to_metres(Msg(**fields))
    assert "big-endian" in caplog.text


# -- finding 9: worlds ------------------------------------------------------------------

WORLD = """name: evil
cylinders:
  - {name: %s, position: [0.5, 0.0], colour: red}
"""


def test_world_names_cannot_inject_xml(tmp_path):
    p = tmp_path / "w.yaml"
    evil = 'x"/><geom name="injected" type="sphere" size="9"/><geom name="y'
    p.write_text(WORLD % ("'" + evil + "'"))
    world = load_world(p)
    xml = build_scene(world, robot_profile("waffle", (64, 48)), None).xml
    root = ET.fromstring(xml)
    names = [g.get("name") for g in root.iter("geom")]
    assert "injected" not in names
    assert any(n is not None and n.endswith('x"/><geom name="injected" type="sphere" '
                                            'size="9"/><geom name="y') for n in names)


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_world_nan_and_inf_are_config_errors(tmp_path, value):
    p = tmp_path / "w.yaml"
    p.write_text(f"name: w\ncylinders:\n  - {{name: a, position: [{value}, 0.0]}}\n")
    with pytest.raises(ConfigError, match=r"cylinders\.0\.position"):
        load_world(p)


@pytest.mark.parametrize("name", ["''", "'" + "n" * 100 + "'", '"a\\nb"'])
def test_world_names_are_short_and_printable(tmp_path, name):
    p = tmp_path / "w.yaml"
    p.write_text(WORLD % name)
    with pytest.raises(ConfigError, match="printable"):
        load_world(p)


# -- finding 10: map files --------------------------------------------------------------

@pytest.mark.parametrize("key,value,match", [
    ("resolution", "0", "resolution"),
    ("resolution", "-0.05", "resolution"),
    ("resolution", "abc", "resolution"),
    ("resolution", ".nan", "resolution"),
    ("origin", "5", "origin"),
    ("origin", "[.inf, 0, 0]", "origin"),
    ("origin", "abc", "origin"),
    ("origin", "[0, 0, 0.5]", "rotated maps are not supported"),
    ("occupied_thresh", "7", "occupied_thresh"),
    ("image", "nope.pgm", "image"),
])
def test_bad_map_file_is_a_config_error(tmp_path, key, value, match):
    y, _ = save_map_server(OccupancyGrid(np.zeros((4, 4), np.int8), 0.05), tmp_path / "m.yaml")
    meta = yaml.safe_load(y.read_text())
    meta[key] = yaml.safe_load(value)
    y.write_text(yaml.safe_dump(meta))
    with pytest.raises(ConfigError, match=match):
        load_map_server(y)


def test_map_image_with_a_lying_header_is_refused(tmp_path):
    from .helpers import lying_png

    y, pgm = save_map_server(OccupancyGrid(np.zeros((4, 4), np.int8), 0.05), tmp_path / "m.yaml")
    pgm.write_bytes(lying_png(20000, 20000))
    with pytest.raises(ConfigError, match="20000x20000"):
        load_map_server(y)


def test_truth_without_category_is_one_line(capsys, tmp_path, recorded):
    truth = tmp_path / "t.json"
    truth.write_text('{"objects": [{"position": [0, 0]}]}')
    one_line_error(run(capsys, "process", str(recorded / "run.bag"), "--truth", str(truth),
                       "--out", str(tmp_path / "o")))


def test_library_warnings_are_not_printed_before_the_line(tmp_path):
    bad = tmp_path / "crc.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x00\x10\x00\x00\x00\x10"
                    b"\x08\x02\x00\x00\x00\x00\x00\x00\x00")
    m = run_measured("edges", str(bad), "--sobel", "--out", str(tmp_path / "o"))
    one_line_error(m)     # exactly one line: no OpenCV "[ WARN:0@…]" before it


# -- finding 11: message conversion ----------------------------------------------------

def _image(h: int, w: int, enc: str = "mono8", data: bytes | None = None) -> Msg:
    return Msg(height=h, width=w, encoding=enc, is_bigendian=0, step=w,
               data=data if data is not None else b"\x00" * (h * w))


@pytest.mark.parametrize("call", [
    lambda: msgconv.compressed_to_bgr(Msg(format="jpeg", data=b"")),
    lambda: msgconv.compressed_to_bgr(Msg(format="jpeg", data=b"\xff\xd8garbage")),
    lambda: msgconv.compressed_depth_to_metres(
        Msg(format="16UC1; compressedDepth png", data=b"\x00" * 12)),
    lambda: msgconv.compressed_depth_to_metres(
        Msg(format="16UC1; compressedDepth png", data=b"\x00" * 12 + b"\x89PNG")),
    lambda: msgconv.image_to_bgr(_image(0, 0)),
    lambda: msgconv.image_to_bgr(_image(0, 5)),
    lambda: msgconv.image_to_bgr(_image(1, 1)),
    lambda: msgconv.image_to_numpy(_image(5, 5, data=b"")),
])
def test_fuzzed_conversions_raise_floorsight_errors(call):
    with pytest.raises(InvalidImageError):
        call()


def test_compressed_image_with_a_lying_header_is_refused():
    from .helpers import lying_jpeg

    with pytest.raises(InvalidImageError, match="20000x20000"):
        msgconv.compressed_to_bgr(Msg(format="jpeg", data=lying_jpeg(20000, 20000)))


def test_nan_float_image_on_the_colour_topic_converts():
    """Finding 1's trigger: a 32FC1 frame with NaN/inf raised ValueError/OverflowError out of
    image_to_bgr; it now converts (the nodes' own guard is a separate fix)."""
    depth = np.array([[np.nan, np.inf], [-np.inf, 2.0]], np.float32)
    bgr = msgconv.image_to_bgr(Msg(**msgconv.image_fields(depth, "32FC1")))
    assert bgr.shape == (2, 2, 3) and bgr.dtype == np.uint8


@pytest.mark.parametrize("field,values", [("K", [1.0] * 8), ("R", [1.0] * 10),
                                          ("P", [1.0] * 11), ("K", [np.nan] * 9),
                                          ("D", [0.0] * 100), ("K", "123456789")])
def test_camera_info_message_with_bad_matrices(field, values):
    cam = CameraInfo.from_fov(64, 48, 1.2)
    fields = msgconv.camera_info_fields(cam)
    fields[field] = values
    with pytest.raises(FloorsightError):
        msgconv.camera_info_from_msg(Msg(**fields))
