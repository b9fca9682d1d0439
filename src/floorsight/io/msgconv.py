"""ROS image and camera messages <-> numpy, without cv_bridge.

Works on any object with the message's fields (rospy messages, rosbags-deserialised
messages, plain dataclasses), so the same code serves live nodes and recorded bags.

Example:
    >>> import numpy as np
    >>> from types import SimpleNamespace as Msg
    >>> fields = image_fields(np.zeros((2, 3, 3), np.uint8), "bgr8")
    >>> image_to_numpy(Msg(**fields)).shape
    (2, 3, 3)
"""

from __future__ import annotations

import logging
import math
import struct
from typing import Any

import cv2
import numpy as np

from floorsight.errors import InvalidImageError, InvalidParameterError, brief
from floorsight.geometry.depth import depth_in_metres
from floorsight.geometry.transform import Transform
from floorsight.image_header import read_header
from floorsight.io.camera_info import check_focal, check_matrix, check_size
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.types import CameraInfo
from floorsight.vision.validate import MIN_SIDE

log = logging.getLogger(__name__)
#: Largest image a message may hold or claim in its compressed header (as --max-pixels).
MAX_MESSAGE_PIXELS = 50_000_000
_warned: set[str] = set()


def _warn_once(kind: str, text: str) -> None:
    """Log ``text`` the first time a ``kind`` of doubtful data is seen in this process."""
    if kind not in _warned:
        _warned.add(kind)
        log.warning("%s (said once)", text)

# encoding -> (dtype, channels)
ENCODINGS: dict[str, tuple[str, int]] = {
    "bgr8": ("u1", 3), "rgb8": ("u1", 3), "bgra8": ("u1", 4), "rgba8": ("u1", 4),
    "mono8": ("u1", 1), "8UC1": ("u1", 1), "mono16": ("u2", 1), "16UC1": ("u2", 1),
    "32FC1": ("f4", 1),
}
DEPTH_ENCODINGS = ("16UC1", "32FC1", "mono16")


def _unsupported(encoding: str) -> InvalidImageError:
    return InvalidImageError(
        f"image encoding {brief(encoding, 40)} is not supported; allowed: {', '.join(ENCODINGS)}"
    )


def image_to_numpy(msg: Any) -> np.ndarray:
    """The pixels of a ``sensor_msgs/Image`` as stored (H x W or H x W x C), honouring the
    row ``step`` padding and ``is_bigendian``.

    Raises:
        InvalidImageError: an unknown encoding, or data shorter than height x step.
    """
    enc = str(msg.encoding)
    if enc not in ENCODINGS:
        raise _unsupported(enc)
    kind, channels = ENCODINGS[enc]
    dtype = np.dtype(kind).newbyteorder(">" if msg.is_bigendian else "<")
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    if h < MIN_SIDE or w < MIN_SIDE:
        raise InvalidImageError(f"{enc} image {w}x{h}: at least {MIN_SIDE}x{MIN_SIDE} pixels "
                                "are needed")
    if h * w > MAX_MESSAGE_PIXELS:
        raise InvalidImageError(f"{enc} image {w}x{h}: more than {MAX_MESSAGE_PIXELS:,} "
                                "pixels")
    row_bytes = w * channels * dtype.itemsize
    raw = msg.data
    data = raw if isinstance(raw, bytes | bytearray | memoryview) else \
        np.asarray(raw, np.uint8).tobytes() if isinstance(raw, np.ndarray) else bytes(raw)
    if step < row_bytes or len(data) < h * step:
        raise InvalidImageError(
            f"{enc} image {w}x{h}: step {step} and {len(data)} bytes of data do not hold "
            f"{h} rows of {row_bytes} bytes"
        )
    rows = np.frombuffer(data, np.uint8, count=h * step).reshape(h, step)[:, :row_bytes]
    arr = np.ascontiguousarray(rows).view(dtype).reshape(h, w, channels)
    arr = arr.astype(dtype.newbyteorder("="), copy=False)
    return arr[..., 0] if channels == 1 else arr


def image_to_bgr(msg: Any) -> np.ndarray:
    """A colour ``sensor_msgs/Image`` as BGR uint8 (grey and 16-bit are converted)."""
    arr = image_to_numpy(msg)
    enc = str(msg.encoding)
    if enc == "bgr8":
        return arr
    if enc == "rgb8":
        return cv2.cvtColor(arr, cv2.COLOR_RGB2BGR)      # ~10x a numpy channel flip
    if enc == "bgra8":
        return cv2.cvtColor(arr, cv2.COLOR_BGRA2BGR)
    if enc == "rgba8":
        return cv2.cvtColor(arr, cv2.COLOR_RGBA2BGR)
    if arr.dtype != np.uint8:
        values = np.nan_to_num(arr.astype(np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        top = float(values.max())
        values = np.clip(values / top if top > 0 else values, 0.0, 1.0)
        arr = (values * 255).astype(np.uint8)
    return cv2.cvtColor(arr, cv2.COLOR_GRAY2BGR)


def depth_to_metres(msg: Any) -> np.ndarray:
    """A depth ``sensor_msgs/Image`` as float32 metres, NaN where invalid (0, NaN, inf).

    16UC1 / mono16 are millimetres, 32FC1 metres.

    Raises:
        InvalidImageError: a colour encoding, or one that is not depth.
    """
    enc = str(msg.encoding)
    if enc not in DEPTH_ENCODINGS:
        raise InvalidImageError(
            f"depth image encoding {brief(enc, 40)} is not a depth unit; allowed: "
            f"{', '.join(DEPTH_ENCODINGS)} (16-bit millimetres or 32-bit float metres)"
        )
    if msg.is_bigendian:
        _warn_once("bigendian", f"depth image ({enc}) is flagged big-endian: read as such; if "
                   "no depth comes out, the driver may set is_bigendian wrongly")
    return _to_metres(image_to_numpy(msg))


def _to_metres(arr: np.ndarray) -> np.ndarray:
    out = depth_in_metres(arr)
    _check_some_depth(out)
    return out


def _check_some_depth(depth: np.ndarray) -> None:
    if not np.isfinite(depth).any():
        _warn_once("nodepth", "a depth image has no valid pixel (all 0, NaN or inf): no "
                   "3-D position can be found in it")


def image_fields(array: np.ndarray, encoding: str) -> dict[str, Any]:
    """The fields (height, width, encoding, is_bigendian, step, data) of an Image message
    holding ``array`` (little-endian, no padding)."""
    if encoding not in ENCODINGS:
        raise _unsupported(encoding)
    kind, channels = ENCODINGS[encoding]
    arr = np.ascontiguousarray(array, dtype=np.dtype(kind).newbyteorder("<"))
    if (arr.ndim == 2 and channels != 1) or (arr.ndim == 3 and arr.shape[2] != channels):
        raise InvalidImageError(
            f"array of shape {array.shape} does not fit encoding {brief(encoding, 40)} "
            f"({channels} channel(s))"
        )
    h, w = arr.shape[:2]
    return {"height": h, "width": w, "encoding": encoding, "is_bigendian": 0,
            "step": w * channels * arr.dtype.itemsize,
            "data": np.frombuffer(arr.tobytes(), np.uint8)}


def depth_fields(depth_m: np.ndarray, encoding: str = "16UC1") -> dict[str, Any]:
    """Image fields of a float-metres depth image as 16UC1 millimetres or 32FC1 metres."""
    if encoding == "16UC1":
        mm = np.nan_to_num(depth_m * 1000.0, nan=0.0)
        return image_fields(np.clip(np.round(mm), 0, 65535).astype(np.uint16), "16UC1")
    if encoding == "32FC1":
        return image_fields(np.nan_to_num(depth_m, nan=np.nan).astype(np.float32), "32FC1")
    raise InvalidImageError(f"depth encoding {brief(encoding, 40)}: allowed 16UC1, 32FC1")


def compressed_to_bgr(msg: Any) -> np.ndarray:
    """A ``sensor_msgs/CompressedImage`` (jpeg or png) as BGR uint8."""
    img = _decode(bytes(msg.data), cv2.IMREAD_COLOR, f"compressed image (format "
                  f"{brief(str(msg.format), 40)})")
    if img is None:
        raise InvalidImageError(f"compressed image (format {brief(str(msg.format), 40)}) cannot be "
                                "decoded")
    return img


def _decode(data: bytes, flags: int, what: str, min_side: int = MIN_SIDE
            ) -> np.ndarray | None:
    """``cv2.imdecode`` after checking the size in the header; None when undecodable.

    Raises:
        InvalidImageError: empty data, too many pixels, or too small an image.
    """
    if not data:
        raise InvalidImageError(f"{what}: no data")
    header = read_header(data[:1 << 16])
    if header is not None and header.pixels > MAX_MESSAGE_PIXELS:
        raise InvalidImageError(f"{what}: {header.width}x{header.height} is more than "
                                f"{MAX_MESSAGE_PIXELS:,} pixels")
    try:
        img = cv2.imdecode(np.frombuffer(data, np.uint8), flags)
    except cv2.error as err:
        raise InvalidImageError(f"{what}: cannot be decoded") from err
    if img is not None and (img.shape[0] < min_side or img.shape[1] < min_side):
        raise InvalidImageError(f"{what}: {img.shape[1]}x{img.shape[0]} pixels is too small")
    return img


def compressed_fields(bgr: np.ndarray, fmt: str = "jpeg", quality: int = 90,
                      encoding: str = "rgb8") -> dict[str, Any]:
    """``sensor_msgs/CompressedImage`` fields of a BGR image, as image_transport's
    ``compressed`` plugin writes them (``format`` "rgb8; jpeg compressed bgr8").

    Args:
        bgr: the image (BGR uint8).
        fmt: ``jpeg`` or ``png``.
        quality: JPEG quality (1-100).
        encoding: the raw topic's encoding, named in ``format``.

    Returns:
        ``format`` and ``data`` (bytes).

    Raises:
        InvalidImageError: an unknown format or an image OpenCV cannot encode.

    Example:
        >>> f = compressed_fields(np.zeros((4, 6, 3), np.uint8))
        >>> f["format"], compressed_to_bgr(type("M", (), f)).shape
        ('rgb8; jpeg compressed bgr8', (4, 6, 3))
    """
    if fmt not in ("jpeg", "png"):
        raise InvalidImageError(f"compressed format {fmt!r}: allowed jpeg, png")
    params = [cv2.IMWRITE_JPEG_QUALITY, int(quality)] if fmt == "jpeg" else []
    ok, buf = cv2.imencode(".jpg" if fmt == "jpeg" else ".png", bgr, params)
    if not ok:
        raise InvalidImageError(f"the image cannot be encoded as {fmt}")
    return {"format": f"{encoding}; {fmt} compressed bgr8", "data": buf.tobytes()}


def compressed_depth_to_metres(msg: Any) -> np.ndarray:
    """A ``compressedDepth`` CompressedImage (image_transport's) as float32 metres.

    The data is a 12-byte header (format int32, depthQuantA, depthQuantB float32) and a
    PNG: 16UC1 holds millimetres; 32FC1 holds quantised inverse depth,
    depth = depthQuantA / (value - depthQuantB).
    """
    fmt = str(msg.format)
    raw = bytes(msg.data)
    if "compressedDepth" not in fmt or len(raw) < 12:
        raise InvalidImageError(f"not a compressedDepth image (format {brief(fmt, 40)})")
    _, quant_a, quant_b = struct.unpack("<iff", raw[:12])
    if len(raw) == 12:
        raise InvalidImageError(f"compressedDepth image has a header and no PNG ({brief(fmt, 40)})")
    png = _decode(raw[12:], cv2.IMREAD_UNCHANGED, "compressedDepth payload", 1)
    if png is None or png.dtype != np.uint16 or png.ndim != 2:
        raise InvalidImageError(f"compressedDepth payload is not a 16-bit PNG ({brief(fmt, 40)})")
    if fmt.startswith("16UC1") or "16UC1" in fmt.split(";")[0]:
        return _to_metres(png)
    if not (math.isfinite(quant_a) and math.isfinite(quant_b)):
        raise InvalidImageError("compressedDepth header holds NaN or infinity")
    out = np.full(png.shape, np.nan, np.float32)
    ok = png > 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        out[ok] = quant_a / (png[ok].astype(np.float32) - quant_b)
    out[~np.isfinite(out) | (out <= 0)] = np.nan
    _check_some_depth(out)
    return out


def compressed_depth_fields(depth_m: np.ndarray) -> dict[str, Any]:
    """CompressedImage fields of depth as image_transport's ``16UC1; compressedDepth``."""
    mm = np.clip(np.round(np.nan_to_num(depth_m * 1000.0, nan=0.0)), 0, 65535)
    ok, png = cv2.imencode(".png", mm.astype(np.uint16))
    assert ok
    header = struct.pack("<iff", 0, 0.0, 0.0)
    return {"format": "16UC1; compressedDepth png",
            "data": np.frombuffer(header + png.tobytes(), np.uint8)}


def _field(msg: Any, *names: str) -> Any:
    for n in names:
        if hasattr(msg, n):
            return getattr(msg, n)
    raise InvalidImageError(f"camera info has none of the fields {', '.join(names)}")


def camera_info_from_msg(msg: Any, frame_id: str | None = None) -> CameraInfo:
    """A ``sensor_msgs/CameraInfo`` with ROS 1 (``K``, ``D``, ``R``, ``P``) or ROS 2 (``k``,
    ``d``, ``r``, ``p``) field names.

    Raises:
        InvalidImageError: no camera matrix or a zero focal length.
    """
    src, err = "camera info", InvalidImageError
    K = check_matrix(src, "K", _field(msg, "K", "k"), 9, err).reshape(3, 3)
    check_focal(src, "K", K, err)
    D = check_matrix(src, "D", _field(msg, "D", "d"), None, err)
    R = check_matrix(src, "R", _field(msg, "R", "r"), 9, err).reshape(3, 3)
    P = check_matrix(src, "P", _field(msg, "P", "p"), 12, err).reshape(3, 4)
    width = check_size(src, "width", _field(msg, "width"), err)
    height = check_size(src, "height", _field(msg, "height"), err)
    header = getattr(msg, "header", None)
    fid = frame_id or (str(header.frame_id) if header is not None else "camera_optical_frame")
    return CameraInfo(width, height, K, D if D.size else np.zeros(5), R, P,
                      str(msg.distortion_model or "plumb_bob")[:64], fid)


def camera_info_fields(cam: CameraInfo, ros2: bool = False) -> dict[str, Any]:
    """CameraInfo message fields (ROS 1 upper-case or ROS 2 lower-case matrix names)."""
    P = cam.P if cam.P is not None else np.hstack([cam.K, np.zeros((3, 1))])
    mats = {"K": cam.K.ravel(), "D": cam.D.ravel(), "R": cam.R.ravel(), "P": P.ravel()}
    if ros2:
        mats = {k.lower(): v for k, v in mats.items()}
    return {"height": cam.height, "width": cam.width,
            "distortion_model": cam.distortion_model, **mats}


def transform_from_msg(msg: Any) -> Transform:
    """The :class:`Transform` of a ``geometry_msgs/Transform`` or ``TransformStamped``
    (rospy, rosbags or DDS messages alike: fields are read by name).

    Example:
        >>> from types import SimpleNamespace as M
        >>> tr = M(translation=M(x=1.0, y=2.0, z=0.0), rotation=M(x=0.0, y=0.0, z=0.0, w=1.0))
        >>> transform_from_msg(M(transform=tr)).t.tolist()
        [1.0, 2.0, 0.0]

    Raises:
        InvalidParameterError: a non-finite value, or a rotation that is not a unit
            quaternion (its squared norm off 1 by more than 0.01: tf2 ignores such a
            transform too), live and in bags alike.
    """
    tr = getattr(msg, "transform", msg)
    t, q = tr.translation, tr.rotation
    xyz = (float(t.x), float(t.y), float(t.z))
    quat = (float(q.x), float(q.y), float(q.z), float(q.w))
    if not all(math.isfinite(v) for v in (*xyz, *quat)):
        raise InvalidParameterError(f"transform {xyz} {quat}: holds NaN or infinity")
    if abs(sum(v * v for v in quat) - 1.0) > 0.01:
        raise InvalidParameterError(f"transform {xyz} {quat}: rotation is not a unit "
                                    "quaternion")
    return Transform.from_quaternion(xyz, quat)


def transform_fields(T: Transform) -> tuple[tuple[float, float, float],
                                            tuple[float, float, float, float]]:
    """Translation ``(x, y, z)`` and rotation ``(x, y, z, w)`` for a ``geometry_msgs/
    Transform`` message."""
    x, y, z = (float(v) for v in T.t)
    return (x, y, z), T.quaternion()


def grid_from_msg(msg: Any, frame: str | None = None) -> OccupancyGrid:
    """A ``nav_msgs/OccupancyGrid`` (map_server's, gmapping's, cartographer's ``map``) as an
    :class:`~floorsight.mapping.occupancy.OccupancyGrid` (its frame without a leading ``/``).

    Args:
        msg: the message.
        frame: the frame the map must be in (the map frame of its user), or None for any.

    Raises:
        InvalidParameterError: an empty or rotated map, a resolution <= 0, data of another
            length than width x height, or a map in another frame than ``frame``.

    Example:
        >>> from types import SimpleNamespace as M
        >>> info = M(resolution=0.05, width=3, height=2, origin=M(
        ...     position=M(x=-1.0, y=0.5, z=0.0), orientation=M(x=0, y=0, z=0, w=1)))
        >>> g = grid_from_msg(M(header=M(frame_id="map"), info=info, data=[0, 100, 0, -1, 0, 0]))
        >>> g.data.shape, g.origin, g.is_occupied(-0.925, 0.525)
        ((2, 3), (-1.0, 0.5), True)
    """
    info = msg.info
    # the message's float32 resolution back to its shortest decimal (0.05, not 0.0500000007)
    w, h, res = int(info.width), int(info.height), float(str(np.float32(info.resolution)))
    if w <= 0 or h <= 0 or not (math.isfinite(res) and res > 0):
        raise InvalidParameterError(f"map message: {w}x{h} cells at {res} m: needs at least "
                                    "one cell and a resolution > 0")
    q = info.origin.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    if abs(yaw) > 1e-3 or abs(q.x) > 1e-3 or abs(q.y) > 1e-3:
        raise InvalidParameterError(f"map message: its origin is rotated ({math.degrees(yaw):.1f}"
                                    " degrees); only unrotated maps are supported")
    data = np.asarray(bytearray(msg.data) if isinstance(msg.data, bytes | bytearray)
                      else msg.data).astype(np.int8, copy=False)
    if data.size != w * h:
        raise InvalidParameterError(f"map message: {data.size} cells for {w}x{h}")
    frame_id = str(msg.header.frame_id).lstrip("/") or "map"
    if frame is not None and frame_id != frame:
        raise InvalidParameterError(f"map message: in frame {frame_id!r}, the run in {frame!r}")
    return OccupancyGrid(data.reshape(h, w).copy(), res,
                         (float(info.origin.position.x), float(info.origin.position.y)),
                         frame_id)


def grid_fields(grid: OccupancyGrid) -> dict[str, Any]:
    """``info`` values and ``data`` of a ``nav_msgs/OccupancyGrid`` for ``grid`` (row 0 first,
    the origin corner's row, as the message has them).

    Example:
        >>> g = OccupancyGrid(np.zeros((2, 3), np.int8), 0.05, (-1.0, 0.5))
        >>> f = grid_fields(g)
        >>> f["width"], f["height"], f["origin_xy"], len(f["data"])
        (3, 2, (-1.0, 0.5), 6)
    """
    return {"width": grid.width, "height": grid.height, "resolution": float(grid.resolution),
            "origin_xy": (float(grid.origin[0]), float(grid.origin[1])),
            "data": grid.data.astype(np.int8).reshape(-1).tolist()}
