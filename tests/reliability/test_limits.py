"""Finding 3: memory and CPU exhaustion from tiny inputs.

A 67 KB JPEG whose header says 20000x20000 made ``edges`` use 12.8 GB; a 358-byte YAML
bomb took 77 s and 12 GB; ``morph --kernel rect:99999`` 19 GB; ``edges --blur 99999``
never ended. Each is now refused from the header or the YAML events, in a separate process
whose peak memory is measured (the limit of the issue: 200 MB, which includes the ~170 MB
the CLI takes to start at all).
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from floorsight.errors import ConfigError, ImageReadError, InvalidImageError
from floorsight.image_header import read_header
from floorsight.io.camera_info import load_camera_info
from floorsight.io.images import image_info, read_image, write_image
from floorsight.io.maps import load_map_server
from floorsight.io.presets import load_presets
from floorsight.safe_yaml import MAX_YAML_BYTES, MAX_YAML_DEPTH, load_yaml
from floorsight.sim.world import load_world

from .helpers import billion_laughs, lying_jpeg, lying_png, one_line_error, run, run_measured

# Many commands end to end: make test runs them, make unit leaves them.
pytestmark = pytest.mark.slow

PEAK_MB = 200.0


@pytest.fixture(scope="module")
def bombs(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("bombs")
    files = {"jpeg": d / "big.jpg", "png": d / "big.png", "png50k": d / "huge.png",
             "yaml": d / "laughs.yaml"}
    files["jpeg"].write_bytes(lying_jpeg(20000, 20000))
    files["png"].write_bytes(lying_png(20000, 20000))
    files["png50k"].write_bytes(lying_png(50000, 50000, idat=False))
    files["yaml"].write_text(billion_laughs())
    return files


@pytest.mark.parametrize("kind", ["jpeg", "png"])
@pytest.mark.parametrize("command", [
    ["edges", "--sobel", "--canny", "50,150"],
    ["filter", "--color", "blue"],
    ["morph"],
    ["tune"],
])
def test_lying_header_is_refused_before_decoding(bombs, tmp_path, kind, command):
    m = run_measured(command[0], str(bombs[kind]), *command[1:], "--out", str(tmp_path / "o"))
    line = one_line_error(m)
    assert "20000x20000" in line and "--max-pixels" in line
    assert m.peak_mb < PEAK_MB, f"peak {m.peak_mb:.0f} MB"
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


@pytest.mark.parametrize("kind", ["jpeg", "png"])
def test_info_reports_a_huge_image_from_its_header_without_decoding(bombs, kind):
    m = run_measured("info", str(bombs[kind]), "--json")
    assert m.code == 0, m.err
    data = json.loads(m.out)
    assert (data["width"], data["height"], data["channels"]) == (20000, 20000, 3)
    assert data["bytes_in_memory"] == 20000 * 20000 * 3
    assert m.peak_mb < PEAK_MB, f"peak {m.peak_mb:.0f} MB"


def test_a_69_byte_png_of_50000_squared_is_one_line(bombs, capsys):
    assert bombs["png50k"].stat().st_size < 80
    line = one_line_error(run(capsys, "edges", str(bombs["png50k"]), "--sobel"))
    assert "50000x50000" in line


def test_max_pixels_can_be_raised_and_lowered(tmp_path, capsys):
    p = tmp_path / "small.png"
    write_image(p, np.zeros((100, 100, 3), np.uint8))
    line = one_line_error(run(capsys, "edges", str(p), "--sobel", "--max-pixels", "9999",
                              "--out", str(tmp_path / "o")))
    assert "100x100" in line
    code, _, err = run(capsys, "edges", str(p), "--sobel", "--max-pixels", "10000",
                       "--out", str(tmp_path / "o"))
    assert code == 0, err
    one_line_error(run(capsys, "info", str(p), "--max-pixels", "0"))


def test_billion_laughs_presets_refused_fast_and_small(bombs, tmp_path):
    img = tmp_path / "a.png"
    write_image(img, np.zeros((8, 8, 3), np.uint8))
    assert len(billion_laughs()) < 400
    m = run_measured("filter", str(img), "--color", "lol", "--presets", str(bombs["yaml"]),
                     "--out", str(tmp_path / "o"))
    line = one_line_error(m)
    assert "aliases" in line and len(line) < 300
    assert m.peak_mb < PEAK_MB, f"peak {m.peak_mb:.0f} MB"


@pytest.mark.parametrize("loader", [load_presets, load_world, load_camera_info,
                                    load_map_server])
def test_every_yaml_reader_refuses_aliases(bombs, loader):
    with pytest.raises(ConfigError, match="anchors and aliases"):
        loader(bombs["yaml"])


def test_deep_nesting_is_a_config_error_not_recursion(tmp_path):
    p = tmp_path / "deep.yaml"
    p.write_text("name: x\npillars: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError, match=f"more than {MAX_YAML_DEPTH} levels"):
        load_world(p)
    with pytest.raises(ConfigError):
        load_yaml("{a: " * 3000 + "1" + "}" * 3000, "x")


def test_oversized_yaml_is_refused_before_parsing(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_text("a: [" + "1," * (MAX_YAML_BYTES // 2) + "1]\n")
    for loader in (load_presets, load_world, load_camera_info):
        with pytest.raises(ConfigError, match="bytes is more than"):
            loader(p)


def test_yaml_error_messages_are_short(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("blue: " + "x" * 200_000 + "\n")
    with pytest.raises(ConfigError) as info:
        load_presets(p)
    assert len(str(info.value)) < 300
    p.write_text("a: [" + "'" + "y" * 100_000 + "\n")
    with pytest.raises(ConfigError) as info:
        load_presets(p)
    assert len(str(info.value)) < 400


@pytest.mark.parametrize("argv", [
    ["morph", "--kernel", "rect:99999"],
    ["morph", "--kernel", "ellipse:" + "9" * 5000],
    ["edges", "--canny", "50,150", "--blur", "99999"],
    ["edges", "--canny", "nan,150"],
])
def test_kernel_and_blur_sizes_are_capped(tmp_path, capsys, argv):
    img = tmp_path / "a.png"
    write_image(img, np.zeros((32, 32, 3), np.uint8))
    line = one_line_error(run(capsys, argv[0], str(img), *argv[1:], "--out",
                              str(tmp_path / "o")))
    assert len(line) < 300


def _encoded(ext: str, image: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(ext, image)
    assert ok
    return buf.tobytes()


@pytest.mark.parametrize("ext,image", [
    (".png", np.zeros((31, 47), np.uint8)),
    (".png", np.zeros((31, 47, 3), np.uint8)),
    (".png", np.zeros((31, 47, 4), np.uint8)),
    (".png", np.zeros((31, 47), np.uint16)),
    (".jpg", np.zeros((31, 47), np.uint8)),
    (".jpg", np.zeros((31, 47, 3), np.uint8)),
    (".bmp", np.zeros((31, 47, 3), np.uint8)),
    (".webp", np.zeros((31, 47, 3), np.uint8)),
    (".tiff", np.zeros((31, 47, 3), np.uint8)),
    (".ppm", np.zeros((31, 47, 3), np.uint8)),
    (".pgm", np.zeros((31, 47), np.uint8)),
])
def test_header_parser_agrees_with_opencv(ext, image):
    data = _encoded(ext, image)
    h = read_header(data)
    assert h is not None and (h.width, h.height) == (47, 31)
    decoded = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if h.channels is not None:
        assert h.channels == (1 if decoded.ndim == 2 else decoded.shape[2])
    if h.dtype is not None:
        assert h.dtype == str(decoded.dtype)


def test_lossless_webp_header(tmp_path):
    data = bytes(cv2.imencode(".webp", np.zeros((20, 33, 3), np.uint8),
                              [cv2.IMWRITE_WEBP_QUALITY, 101])[1])
    h = read_header(data)
    assert h is not None and (h.width, h.height) == (33, 20)


def test_info_from_header_matches_decoding(tmp_path):
    p = tmp_path / "d.png"
    write_image(p, np.zeros((30, 40), np.uint16))
    i = image_info(p)
    assert (i.width, i.height, i.channels, i.dtype, i.bytes_in_memory) == \
        (40, 30, 1, "uint16", 2400)


@pytest.mark.parametrize("data", [b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"BM\x00",
                                  b"RIFF\x00\x00\x00\x00WEBPVP8 ", b"II*\x00\xff\xff\xff\xff",
                                  b"P6 12", b"garbage"])
def test_truncated_headers_are_one_error(tmp_path, data):
    assert read_header(data) is None or read_header(data).width >= 0
    p = tmp_path / "t.img"
    p.write_bytes(data)
    with pytest.raises((ImageReadError, InvalidImageError)):
        read_image(p)


def test_a_file_too_large_for_max_pixels_says_so(tmp_path):
    p = tmp_path / "big.raw"
    p.write_bytes(b"\x00" * (40 * 8 + (1 << 20) + 1))
    with pytest.raises(ImageReadError, match="too large a file"):
        read_image(p, max_pixels=40)
    with pytest.raises(ImageReadError, match="no such file"):
        read_image(tmp_path / "missing.png")
