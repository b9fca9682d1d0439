"""ROS camera_info YAML, as ``camera_calibration_parsers`` reads and writes it.

Example:
    >>> import tempfile, os
    >>> cam = CameraInfo.from_fov(424, 240, 1.487, frame_id="camera")
    >>> p = os.path.join(tempfile.mkdtemp(), "c.yaml")
    >>> save_camera_info(p, cam, camera_name="d435")
    >>> round(load_camera_info(p).fx, 3) == round(cam.fx, 3)
    True
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from floorsight.atomic import write_text_atomic
from floorsight.errors import ConfigError, FloorsightError, brief
from floorsight.geometry.transform import Transform
from floorsight.safe_yaml import read_yaml_mapping
from floorsight.types import CameraInfo


def _matrix(name: str, rows: int, cols: int, m: np.ndarray) -> dict[str, Any]:
    return {"rows": rows, "cols": cols, "data": [float(v) for v in np.asarray(m).ravel()]}


def camera_info_to_yaml(cam: CameraInfo, camera_name: str = "camera") -> str:
    """The YAML text of ``cam``."""
    doc = {
        "image_width": int(cam.width),
        "image_height": int(cam.height),
        "camera_name": camera_name,
        "camera_matrix": _matrix("K", 3, 3, cam.K),
        "distortion_model": cam.distortion_model,
        "distortion_coefficients": _matrix("D", 1, len(cam.D), cam.D),
        "rectification_matrix": _matrix("R", 3, 3, cam.R),
        "projection_matrix": _matrix(
            "P", 3, 4, cam.P if cam.P is not None else np.zeros((3, 4))),
    }
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)


def save_camera_info(path: str | Path, cam: CameraInfo, camera_name: str = "camera") -> None:
    """Write ``cam`` as a camera_info YAML file (atomically)."""
    write_text_atomic(path, camera_info_to_yaml(cam, camera_name))


#: Largest image side a camera model may claim, and most distortion coefficients (OpenCV's).
MAX_CAMERA_SIDE = 100_000
MAX_DISTORTION = 14


def check_size(source: str, key: str, value: object,
               error: type[FloorsightError] = ConfigError) -> int:
    """Check an image side (``image_width``, ``height`` …): a whole number of pixels from 2
    to :data:`MAX_CAMERA_SIDE`.

    Args:
        source: the file or message, for the error.
        key: the field's name, for the error.
        value: what the field holds.
        error: the error class to raise.

    Returns:
        The side as an int.

    Example:
        >>> check_size("c.yaml", "image_width", 640)
        640
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or \
            not 2 <= int(value) <= MAX_CAMERA_SIDE:
        raise error(f"{source}: key '{key}' must be a whole number of pixels from 2 to "
                    f"{MAX_CAMERA_SIDE} (got {brief(value, 40)})")
    return int(value)


def check_matrix(source: str, key: str, values: object, count: int | None,
                 error: type[FloorsightError] = ConfigError) -> np.ndarray:
    """Check that ``values`` is a list of ``count`` finite numbers (any count up to
    :data:`MAX_DISTORTION` when ``count`` is None) and return them as float64.

    A string (``data: '123456789'``) is not a list of numbers, though it iterates as one.

    Args:
        source: the file or message, for the error.
        key: the field's name, for the error.
        values: what the field holds.
        count: how many numbers are needed (None: up to :data:`MAX_DISTORTION`).
        error: the error class to raise.

    Returns:
        The numbers as a flat float64 array.

    Example:
        >>> check_matrix("c.yaml", "R", [1, 0, 0, 0, 1, 0, 0, 0, 1], 9).shape
        (9,)
    """
    if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__len__"):
        raise error(f"{source}: key '{key}' must be a list of numbers, not "
                    f"{brief(values, 40)}")
    n = len(values)
    limit = count if count is not None else MAX_DISTORTION
    if (count is not None and n != count) or n > limit:
        raise error(f"{source}: key '{key}' has {n} numbers, "
                    f"{count if count is not None else f'at most {limit}'} are needed")
    try:
        data = np.array([float(v) for v in values], np.float64)  # type: ignore[attr-defined]
    except (TypeError, ValueError, OverflowError):
        raise error(f"{source}: key '{key}' must be a list of numbers") from None
    if not np.all(np.isfinite(data)):
        raise error(f"{source}: key '{key}' holds NaN or infinity")
    return data


def check_focal(source: str, key: str, K: np.ndarray,
                error: type[FloorsightError] = ConfigError) -> None:
    """Check that the 3x3 camera matrix ``K`` has positive focal lengths fx, fy.

    Args:
        source: the file or message, for the error.
        key: the field's name, for the error.
        K: the 3x3 camera matrix.
        error: the error class to raise.

    Example:
        >>> check_focal("c.yaml", "K", np.eye(3))
    """
    if not (K[0, 0] > 0 and K[1, 1] > 0):
        raise error(f"{source}: key '{key}': fx and fy must be > 0 (a zero focal length: "
                    "uncalibrated camera?)")


def _read_matrix(source: str, doc: Mapping, key: str, rows: int, cols: int | None
                 ) -> np.ndarray:
    m = doc.get(key)
    if not isinstance(m, Mapping) or "data" not in m:
        raise ConfigError(f"{source}: key '{key}' is missing or has no 'data' list")
    data = check_matrix(source, f"{key}.data", m["data"],
                        rows * cols if cols is not None else None)
    return data.reshape(rows, -1) if cols is not None else data


def load_camera_info(path: str | Path, frame_id: str = "camera_rgb_optical_frame"
                     ) -> CameraInfo:
    """Read a camera_info YAML file (ROS ``camera_calibration_parsers`` layout).

    Raises:
        ConfigError: naming the file and the key that is missing or malformed.
    """
    doc = read_yaml_mapping(path, "camera info",
                            "a camera_info mapping (image_width, camera_matrix …)")
    src = str(path)
    width = check_size(src, "image_width", doc.get("image_width"))
    height = check_size(src, "image_height", doc.get("image_height"))
    K = _read_matrix(src, doc, "camera_matrix", 3, 3)
    D = _read_matrix(src, doc, "distortion_coefficients", 1, None) \
        if "distortion_coefficients" in doc else np.zeros(5)
    R = _read_matrix(src, doc, "rectification_matrix", 3, 3) \
        if "rectification_matrix" in doc else np.eye(3)
    P = _read_matrix(src, doc, "projection_matrix", 3, 4) if "projection_matrix" in doc else None
    check_focal(src, "camera_matrix", K)
    return CameraInfo(width, height, K, D, R, P,
                      str(doc.get("distortion_model", "plumb_bob"))[:64], frame_id)


def load_local_transform(path: str | Path) -> Transform | None:
    """The camera mount in a calibration file, if it has one: rtabmap's ``local_transform``
    (3x4, the camera's optical frame in the base frame), as optical-to-base; else None.

    Raises:
        ConfigError: naming the file, for a ``local_transform`` that is not 12 numbers with a
            rotation (orthonormal) part.
    """
    doc = read_yaml_mapping(path, "calibration", "a calibration mapping")
    if "local_transform" not in doc:
        return None
    T = _read_matrix(str(path), doc, "local_transform", 3, 4)
    R = T[:, :3]
    if not np.all(np.isfinite(T)) or not np.allclose(R @ R.T, np.eye(3), atol=1e-3):
        raise ConfigError(f"{path}: key 'local_transform': the 3x3 part is not a rotation")
    if np.linalg.det(R) < 0:
        raise ConfigError(f"{path}: key 'local_transform': the 3x3 part is a reflection "
                          "(determinant -1), not a rotation")
    return Transform(R, T[:, 3])
