"""Image / CompressedImage / CameraInfo messages <-> numpy, without cv_bridge."""

from __future__ import annotations

import struct
from types import SimpleNamespace as Msg

import cv2
import numpy as np
import pytest

from floorsight.errors import InvalidImageError, InvalidParameterError
from floorsight.io import msgconv
from floorsight.types import CameraInfo

RNG = np.random.default_rng(0)


@pytest.mark.parametrize("encoding, shape, dtype", [
    ("bgr8", (5, 7, 3), np.uint8), ("rgb8", (5, 7, 3), np.uint8),
    ("bgra8", (5, 7, 4), np.uint8), ("rgba8", (5, 7, 4), np.uint8),
    ("mono8", (5, 7), np.uint8), ("mono16", (5, 7), np.uint16),
    ("16UC1", (5, 7), np.uint16), ("32FC1", (5, 7), np.float32),
])
def test_round_trip_every_encoding(encoding, shape, dtype):
    a = (RNG.random(shape) * 200).astype(dtype)
    back = msgconv.image_to_numpy(Msg(**msgconv.image_fields(a, encoding)))
    assert back.dtype == dtype and np.array_equal(back, a)


def test_step_padding_and_big_endian_are_honoured():
    a = np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000
    rows = [a[r].astype(">u2").tobytes() + b"\0" * 6 for r in range(3)]     # 8 + 6 bytes
    msg = Msg(height=3, width=4, encoding="16UC1", is_bigendian=1, step=14,
              data=b"".join(rows))
    assert np.array_equal(msgconv.image_to_numpy(msg), a)
    depth = msgconv.depth_to_metres(msg)
    assert np.isnan(depth[0, 0]) and depth[0, 1] == pytest.approx(1.0)


def test_colour_conversions_to_bgr():
    bgr = (RNG.random((4, 4, 3)) * 255).astype(np.uint8)
    rgb_msg = Msg(**msgconv.image_fields(bgr[..., ::-1].copy(), "rgb8"))
    assert np.array_equal(msgconv.image_to_bgr(rgb_msg), bgr)
    mono = Msg(**msgconv.image_fields(bgr[..., 0].copy(), "mono8"))
    assert msgconv.image_to_bgr(mono).shape == (4, 4, 3)


def test_depth_units_and_invalid_pixels():
    m = np.array([[0.5, np.nan], [2.0, 0.0]], np.float32)
    mm = msgconv.depth_to_metres(Msg(**msgconv.depth_fields(m, "16UC1")))
    assert mm[0, 0] == pytest.approx(0.5) and np.isnan(mm[0, 1]) and np.isnan(mm[1, 1])
    f = msgconv.depth_to_metres(Msg(**msgconv.depth_fields(m, "32FC1")))
    assert f[1, 0] == pytest.approx(2.0) and np.isnan(f[1, 1])
    with pytest.raises(InvalidImageError, match="not a depth unit"):
        msgconv.depth_to_metres(Msg(**msgconv.image_fields(np.zeros((2, 2, 3), np.uint8),
                                                           "bgr8")))


def test_unsupported_encoding_and_short_data_are_clear_errors():
    with pytest.raises(InvalidImageError, match="'yuv422' is not supported"):
        msgconv.image_to_numpy(Msg(height=2, width=2, encoding="yuv422", is_bigendian=0,
                                   step=4, data=b"\0" * 8))
    with pytest.raises(InvalidImageError, match="do not hold"):
        msgconv.image_to_numpy(Msg(height=2, width=2, encoding="mono8", is_bigendian=0,
                                   step=2, data=b"\0" * 3))


def test_compressed_jpeg_png_and_compressed_depth():
    bgr = np.zeros((8, 8, 3), np.uint8)
    bgr[:, 4:] = (0, 0, 255)
    for ext in (".png", ".jpg"):
        _, buf = cv2.imencode(ext, bgr)
        out = msgconv.compressed_to_bgr(Msg(format=ext[1:], data=buf.tobytes()))
        err = np.abs(out.astype(int) - bgr)
        assert err.max() == 0 if ext == ".png" else err.mean() < 15
    depth = np.array([[0.5, 1.25], [np.nan, 3.0]], np.float32)
    f = msgconv.compressed_depth_fields(depth)
    back = msgconv.compressed_depth_to_metres(Msg(**f))
    assert back[0, 1] == pytest.approx(1.25) and np.isnan(back[1, 0])
    # 32FC1 compressedDepth: quantised inverse depth.
    qa, qb = 100.0, 10.0
    q = np.array([[qa / 0.5 + qb, qa / 2.0 + qb]], np.float32).round().astype(np.uint16)
    _ok, png = cv2.imencode(".png", q)
    msg = Msg(format="32FC1; compressedDepth png",
              data=struct.pack("<iff", 0, qa, qb) + png.tobytes())
    assert msgconv.compressed_depth_to_metres(msg)[0].tolist() == pytest.approx([0.5, 2.0])


@pytest.mark.parametrize("ros2", [False, True])
def test_camera_info_ros1_and_ros2_field_names(ros2):
    cam = CameraInfo.from_fov(64, 48, 1.2, frame_id="cam")
    f = msgconv.camera_info_fields(cam, ros2=ros2)
    assert ("k" in f) == ros2 and ("K" in f) != ros2
    back = msgconv.camera_info_from_msg(Msg(**f, header=Msg(frame_id="cam")))
    assert np.allclose(back.K, cam.K) and back.frame_id == "cam" and back.width == 64
    f["k" if ros2 else "K"] = np.zeros(9)
    with pytest.raises(InvalidImageError, match="zero focal length"):
        msgconv.camera_info_from_msg(Msg(**f))


def test_occupancy_grid_messages_round_trip_and_bad_ones_are_refused():
    from floorsight.io.msgconv import grid_fields, grid_from_msg
    from floorsight.mapping.occupancy import OccupancyGrid

    data = np.array([[0, 100, -1], [0, 0, 100]], np.int8)
    f = grid_fields(OccupancyGrid(data, 0.05, (-1.0, 0.5), "map"))

    def msg(**over):
        info = dict(resolution=np.float32(f["resolution"]), width=f["width"],
                    height=f["height"], origin=Msg(position=Msg(x=-1.0, y=0.5, z=0.0),
                                                   orientation=Msg(x=0, y=0, z=0, w=1)))
        info.update(over.pop("info", {}))
        return Msg(header=Msg(frame_id="map"), info=Msg(**info),
                   data=over.pop("data", f["data"]))

    # nav_msgs/OccupancyGrid: row-major, row 0 (the origin's row) first
    assert f["data"] == [0, 100, -1, 0, 0, 100]
    g = grid_from_msg(msg())
    assert np.array_equal(g.data, data) and g.resolution == 0.05 and g.origin == (-1.0, 0.5)
    assert g.is_occupied(-0.925, 0.525) and not g.is_occupied(-0.975, 0.525)
    assert not g.is_occupied(-0.875, 0.525)          # unknown (-1) is not occupied
    with pytest.raises(InvalidParameterError, match="rotated"):
        grid_from_msg(msg(info={"origin": Msg(position=Msg(x=0, y=0, z=0),
                                              orientation=Msg(x=0, y=0, z=0.38, w=0.92))}))
    with pytest.raises(InvalidParameterError, match="5 cells for 3x2"):
        grid_from_msg(msg(data=f["data"][:5]))
    with pytest.raises(InvalidParameterError, match="resolution > 0"):
        grid_from_msg(msg(info={"resolution": 0.0}))
