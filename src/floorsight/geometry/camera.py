"""Camera geometry: project, deproject with depth, and rays onto the floor plane, with the
lens distortion of ``CameraInfo.D`` (``plumb_bob``, ``rational_polynomial``, ``equidistant``)
applied: pixels are undistorted before they become rays, points distorted when projected.

Back-projection uses K and the depth value (z along the optical axis), never a unit ray
times Z: ``X = x_n * Z``, ``Y = y_n * Z`` with ``(x_n, y_n)`` the undistorted normalised
coordinates (``((u - cx) / fx, (v - cy) / fy)`` without distortion).

Example:
    >>> from floorsight.types import CameraInfo
    >>> cam = CameraInfo.from_fov(640, 480, np.deg2rad(90))
    >>> p = deproject(cam, 319.5 + 64.0, 239.5, 2.0)      # 64 px right of centre, 2 m away
    >>> np.round(p, 3).tolist()
    [0.4, 0.0, 2.0]
    >>> np.round(project(cam, p), 3).tolist()
    [383.5, 239.5]
"""

from __future__ import annotations

import cv2
import numpy as np

from floorsight.geometry.transform import Transform
from floorsight.types import CameraInfo

_UNDISTORT_STOP = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)


def normalised(cam: CameraInfo, u: np.ndarray | float, v: np.ndarray | float
               ) -> tuple[np.ndarray, np.ndarray]:
    """Undistorted normalised image coordinates ``(x_n, y_n)`` of pixels ``(u, v)``.

    Args:
        cam: the camera model (``K``, ``D``, ``distortion_model``).
        u: pixel column(s).
        v: pixel row(s), the same shape as ``u``.

    Returns:
        ``x_n`` and ``y_n``, each of ``u``'s shape: the ray through the pixel is
        ``(x_n, y_n, 1)`` in the optical frame.

    Example:
        >>> cam = CameraInfo(640, 480, [[500, 0, 320], [0, 500, 240], [0, 0, 1]],
        ...                  D=[-0.3, 0.1, 0, 0, 0])
        >>> x, y = normalised(cam, np.array([620.0]), np.array([240.0]))
        >>> round(float(x[0]), 3)    # barrel distortion: the true ray is further out
        0.68
    """
    uu = np.asarray(u, np.float64)
    vv = np.asarray(v, np.float64)
    if not cam.distorted:
        return (uu - cam.cx) / cam.fx, (vv - cam.cy) / cam.fy
    pts = np.stack([uu.ravel(), vv.ravel()], axis=-1).reshape(-1, 1, 2)
    if cam.distortion_model == "equidistant":
        n = cv2.fisheye.undistortPoints(pts, cam.K, cam.D[:4])
    else:
        n = cv2.undistortPoints(pts, cam.K, cam.D, None, None, None, _UNDISTORT_STOP)
    n = n.reshape(-1, 2)
    return n[:, 0].reshape(uu.shape), n[:, 1].reshape(vv.shape)


def project(cam: CameraInfo, points: np.ndarray) -> np.ndarray:
    """Pixel coordinates (u, v) of points (3,) or (N x 3) in the optical frame (no distortion).

    Points behind the camera (z <= 0) give NaN.
    """
    p = np.asarray(points, np.float64)
    z = p[..., 2]
    if cam.distorted:
        flat = p.reshape(-1, 3)
        ok = flat[:, 2] > 0
        uv = np.full((len(flat), 2), np.nan)
        if ok.any():
            obj = flat[ok].reshape(-1, 1, 3)
            if cam.distortion_model == "equidistant":
                img, _ = cv2.fisheye.projectPoints(obj, np.zeros(3), np.zeros(3), cam.K,
                                                   cam.D[:4])
            else:
                img, _ = cv2.projectPoints(obj, np.zeros(3), np.zeros(3), cam.K, cam.D)
            uv[ok] = img.reshape(-1, 2)
        return uv.reshape((*p.shape[:-1], 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        u = cam.fx * p[..., 0] / z + cam.cx
        v = cam.fy * p[..., 1] / z + cam.cy
    uv = np.stack([u, v], axis=-1)
    uv[z <= 0] = np.nan
    return uv


def deproject(cam: CameraInfo, u: float | np.ndarray, v: float | np.ndarray,
              depth: float | np.ndarray) -> np.ndarray:
    """3-D point(s) in the optical frame (z forward, x right, y down) of pixel(s) ``(u, v)``
    with z-depth ``depth`` (pinhole, no distortion). NaN depths give NaN points.

    Args:
        cam: camera intrinsics (``fx``, ``fy``, ``cx``, ``cy``).
        u: pixel column(s), in pixels.
        v: pixel row(s), in pixels.
        depth: z-depth(s) along the optical axis, in metres.

    Returns:
        Array of shape ``broadcast(u, v, depth) + (3,)``: (x, y, z) in metres, float64.
    """
    z = np.asarray(depth, np.float64)
    xn, yn = normalised(cam, u, v)
    return np.stack(np.broadcast_arrays(xn * z, yn * z, z), axis=-1)


def pixel_rays(cam: CameraInfo, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Ray directions in the optical frame (z forward, x right, y down) through pixels
    ``(u, v)``, scaled to z = 1, the lens distortion undone.

    Args:
        cam: camera intrinsics (``K``) and distortion (``D``, ``distortion_model``).
        u: pixel columns, in pixels.
        v: pixel rows, in pixels (same shape as ``u``).

    Returns:
        Array of shape ``u.shape + (3,)`` (N x 3 for 1-D input), float64.
    """
    xn, yn = normalised(cam, u, v)
    return np.stack([xn, yn, np.ones_like(xn)], axis=-1)


def depth_cloud(cam: CameraInfo, depth: np.ndarray, step: int = 1) -> np.ndarray:
    """The 3-D points of a registered z-depth image, the lens distortion undone.

    Args:
        cam: the camera model of the depth image's pixels.
        depth: z-depth in metres (NaN where invalid), ``cam``'s size.
        step: every ``step``-th pixel in each direction.

    Returns:
        N x 3 points in the optical frame (metres), NaN where the depth is invalid.

    Example:
        >>> cam = CameraInfo.from_fov(8, 6, np.deg2rad(90))
        >>> pts = depth_cloud(cam, np.full((6, 8), 2.0, np.float32), step=2)
        >>> pts.shape, float(pts[:, 2].min())
        ((12, 3), 2.0)
    """
    v, u = np.mgrid[0 : depth.shape[0] : step, 0 : depth.shape[1] : step]
    rays = pixel_rays(cam, u.astype(np.float64), v.astype(np.float64))
    return (rays * np.asarray(depth, np.float64)[::step, ::step, None]).reshape(-1, 3)


def floor_ray_scale(dir_z: np.ndarray, origin_z: float, floor_z: float = 0.0) -> np.ndarray:
    """The one floor-ray routine: how far along rays (``origin + s * dir``) from a camera at
    height ``origin_z`` the floor plane ``z = floor_z`` lies, given the rays' z components;
    NaN where a ray does not go down to the floor in front of the camera.

    With rays scaled to optical z = 1 (:func:`pixel_rays`), ``s`` is the z-depth.

    Args:
        dir_z: z components of the ray directions in the base frame (an array, not a
            scalar: the result is written in place).
        origin_z: height of the ray origin (camera) in the base frame, in metres.
        floor_z: height of the floor plane in the base frame, in metres.

    Returns:
        float64 array of ``s`` (same shape as ``dir_z``), NaN where ``s`` is not > 0
        (horizontal or upward rays, NaN directions).

    Example:
        >>> floor_ray_scale(np.array([-0.5, 0.0, 0.2]), 0.4).tolist()
        [0.8, nan, nan]
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (floor_z - origin_z) / np.asarray(dir_z, np.float64)
    return np.where(s > 0, s, np.nan)


def floor_depth(cam: CameraInfo, T_base_cam: Transform, shape: tuple[int, int] | None = None,
                floor_z: float = 0.0) -> np.ndarray:
    """Z-depth image of a flat floor at height ``floor_z`` in the base frame (NaN where the
    pixel's ray does not hit the floor in front of the camera).

    Args:
        cam: camera intrinsics (pinhole, distortion ignored).
        T_base_cam: maps optical-frame points into the base frame (metres).
        shape: (height, width) of the image in pixels; None uses the camera's size.
        floor_z: height of the floor in the base frame, in metres.

    Returns:
        H x W float32 depth image in metres (optical z), NaN where invalid.
    """
    h, w = shape if shape is not None else (cam.height, cam.width)
    v, u = np.mgrid[0:h, 0:w]
    dirs = pixel_rays(cam, u.ravel(), v.ravel()) @ T_base_cam.R.T
    z = floor_ray_scale(dirs[:, 2], float(T_base_cam.t[2]), floor_z)
    return z.reshape(h, w).astype(np.float32)


def floor_points(cam: CameraInfo, T_base_cam: Transform, u: np.ndarray, v: np.ndarray,
                 floor_z: float = 0.0) -> np.ndarray:
    """Where the rays of pixels ``(u, v)`` meet the floor plane, in the base frame (x forward,
    y left, z up); NaN rows for rays that do not go down to the floor.

    Args:
        cam: camera intrinsics (pinhole, distortion ignored).
        T_base_cam: maps optical-frame points into the base frame (metres).
        u: pixel columns, in pixels (scalars are taken as one pixel).
        v: pixel rows, in pixels.
        floor_z: height of the floor plane in the base frame, in metres.

    Returns:
        N x 3 float64 array of (x, y, z) points in metres.
    """
    rays = pixel_rays(cam, np.atleast_1d(u), np.atleast_1d(v)) @ T_base_cam.R.T
    s = floor_ray_scale(rays[:, 2], float(T_base_cam.t[2]), floor_z)
    return T_base_cam.t + rays * s[:, None]
