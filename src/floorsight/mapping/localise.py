"""From segmented pixels to stamped garbage detections in the map frame.

With depth, an item's position comes from many pixels, never one: the ``floor`` pipeline's
3-D points (median of their floor footprint, moved back by half the item's height, since a
camera sees the near face of a can or ball), or, for a bare blob, the median of its valid
depth at the blob's centroid. Without depth, the centroid's ray meets the floor plane (lower
confidence).

Example:
    >>> import numpy as np
    >>> from floorsight.types import CameraInfo
    >>> from floorsight.vision.blobs import Blob
    >>> from floorsight.vision.garbage import Candidate, FloorParams
    >>> cam = CameraInfo.from_fov(64, 48, np.deg2rad(90))
    >>> T = Transform(R_LINK_OPTICAL, np.array([0.0, 0.0, 0.0]))   # level camera at base
    >>> depth = np.full((48, 64), 2.0, np.float32)
    >>> box = np.array([[30, 22], [32, 22], [32, 24], [30, 24]], np.int32)
    >>> b = Blob(9.0, 31.5, 23.5, (30, 22, 3, 3), box)
    >>> d = localise([Candidate(b, (0, 0, 0), "thesis")], cam, T, Transform.identity(),
    ...              1, depth)[0]
    >>> round(d.x, 3), round(d.y, 3)
    (2.0, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from floorsight.geometry.camera import deproject, floor_points
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform
from floorsight.types import CameraInfo
from floorsight.vision.garbage import Candidate, FloorParams

__all__ = ["R_LINK_OPTICAL", "Detection", "guess_kind", "localise"]


@dataclass(frozen=True)
class Detection:
    """One sighting of an item, in the map frame.

    Attributes:
        x, y: position on the floor (m) in ``frame_id``.
        cov: 2x2 position covariance (m²).
        length_m, width_m, height_m: real size where measured.
        colour_bgr: mean colour; kind: a guess (``paper``, ``can``, ``bottle`` …).
        confidence: 0-1, of the position (depth-based positions rank above floor-ray
            ones).
        score: 0-1, that it is litter at all (the pipeline's, :attr:`Candidate.score`).
        bbox, centroid, area_px: where it was in the image.
        viewpoint: (x, y) of the camera when seen, in ``frame_id``.
    """

    stamp_ns: int
    x: float
    y: float
    cov: np.ndarray
    bbox: tuple[int, int, int, int]
    centroid: tuple[float, float]
    area_px: float
    colour_bgr: tuple[float, float, float]
    kind: str
    confidence: float
    viewpoint: tuple[float, float]
    length_m: float | None = None
    width_m: float | None = None
    height_m: float | None = None
    frame_id: str = "map"
    source_frame: str = "camera_rgb_optical_frame"
    cue: str = ""
    extra: dict[str, float] = field(default_factory=dict)
    score: float | None = None

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {
            "stamp_ns": self.stamp_ns, "frame_id": self.frame_id,
            "position": [self.x, self.y], "cov": self.cov.tolist(),
            "bbox": list(self.bbox), "centroid": list(self.centroid), "area": self.area_px,
            "colour_bgr": list(self.colour_bgr), "kind": self.kind,
            "confidence": self.confidence, "size_m": [self.length_m, self.width_m],
            "height_m": self.height_m, "cue": self.cue,
            "source_frame": self.source_frame,
            "score": None if self.score is None else round(self.score, 4),
        }


def guess_kind(colour_bgr: tuple[float, float, float], length: float | None,
               width: float | None, height: float | None) -> str:
    """A rough guess of what an item is from its colour and size.

    Height decides first (over 9 cm: can; over 4 cm and longer than 15 cm: bottle), then
    the colour: dark (HSV value < 70), saturated yellow-orange (peel when flatter than 3 cm,
    else wrapper), other saturated colours (can over 4 cm high, else wrapper), else paper.
    An unknown size skips the rules that need it.

    Args:
        colour_bgr: mean colour, BGR in 0-255.
        length: longer side on the floor in metres, or None when unknown.
        width: shorter side on the floor in metres, or None (not used by the rules).
        height: height above the floor in metres, or None when unknown.

    Returns:
        One of ``can``, ``bottle``, ``dark_item``, ``fruit_peel``, ``wrapper``, ``paper``.

    Example:
        >>> guess_kind((240, 240, 240), 0.15, 0.09, 0.003)
        'paper'
    """
    b, g, r = colour_bgr
    hsv = cv2.cvtColor(np.array([[[b, g, r]]], np.uint8), cv2.COLOR_BGR2HSV)[0, 0]
    hue, sat, val = int(hsv[0]), int(hsv[1]), int(hsv[2])
    if height is not None and height > 0.09:
        return "can"
    if height is not None and height > 0.04 and length is not None and length > 0.15:
        return "bottle"
    if val < 70:
        return "dark_item"
    if sat > 90 and 15 <= hue <= 35:
        return "fruit_peel" if (height or 0) < 0.03 else "wrapper"
    if sat > 90:
        return "can" if (height or 0) > 0.04 else "wrapper"
    return "paper"


def _cov(range_m: float, bearing: float, sigma_r: float, sigma_t: float) -> np.ndarray:
    c, s = math.cos(bearing), math.sin(bearing)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([sigma_r**2, sigma_t**2]) @ R.T


def localise(
    candidates: list[Candidate],
    camera: CameraInfo,
    T_base_cam: Transform,
    T_map_base: Transform,
    stamp_ns: int,
    depth: np.ndarray | None = None,
    frame_id: str = "map",
    params: FloorParams = FloorParams(),
) -> list[Detection]:
    """Detections in ``frame_id`` for the candidates of one image.

    A candidate with no valid depth (and no floor-plane ray) is dropped, never placed at a
    guessed position.

    Args:
        candidates: the segmentation's candidates (full-image pixels).
        camera: the colour camera's model.
        T_base_cam: the camera mount (optical frame -> base).
        T_map_base: the base's pose in ``frame_id`` at ``stamp_ns``.
        stamp_ns: the image's stamp.
        depth: registered z-depth (m), or None (then the floor plane is used).
        frame_id: the frame the detections are in.
        params: the floor pipeline's height thresholds (mirror image, near face).

    Returns:
        One detection per candidate that could be placed.
    """
    T_map_cam = T_map_base @ T_base_cam
    cam_xy = (float(T_map_cam.t[0]), float(T_map_cam.t[1]))
    cam_h = max(float(T_base_cam.t[2]), 1e-3)
    f_work = max(1e-6, float(camera.K[1, 1]) * min(1.0, params.work_width / max(camera.width, 1)))
    out = []
    for c in candidates:
        b = c.blob
        confidence = 0.9
        if c.points_base is not None and depth is not None:
            p = c.points_base
            h = max(0.0, c.height_m or 0.0)
            if c.floor_xy is not None:
                base_xy = np.array(c.floor_xy)
            else:
                if h > params.standing_height:
                    # A standing item's own pixels, not its mirror image on a glossy floor
                    # (which lies on the floor plane, nearer to the camera).
                    p = p[p[:, 2] > params.flat_height]
                base_xy = np.median(p[:, :2], axis=0)
            if h > params.near_face_height:
                away = base_xy - T_base_cam.t[:2]
                n = float(np.linalg.norm(away))
                if n > 1e-6:
                    base_xy = base_xy + away / n * min(h / 2, params.near_face_max_shift)
            base_pt = np.array([base_xy[0], base_xy[1], 0.0])
        elif depth is not None:
            z = _blob_depth(depth, c)
            if z is None:
                continue
            base_pt = T_base_cam.apply(deproject(camera, b.cx, b.cy, z))
            base_pt[2] = 0.0
        else:
            fp = floor_points(camera, T_base_cam, np.array([b.cx]), np.array([b.cy]))[0] \
                if c.floor_xy is None else np.array([*c.floor_xy, 0.0])
            if not np.isfinite(fp).all():
                continue
            base_pt = fp
            confidence = 0.5
        m = T_map_base.apply(base_pt)
        dx, dy = m[0] - cam_xy[0], m[1] - cam_xy[1]
        rng = math.hypot(dx, dy)
        if confidence > 0.8:
            sigma_r = 0.01 + 0.002 * rng * rng
        elif c.floor_xy is not None:
            # Placed by its contact on the floor plane (floor pipeline, no depth): the
            # range is as good as that work-image row, which spans (r^2 + h^2) / (h f) of
            # floor: 6 cm at 1.5 m for a level camera 10 cm up; 1 cm at 1 m, 5 cm at 2 m for
            # one 45 cm up at 424 px, 85 degrees.
            sigma_r = 0.01 + min(1.0, (rng * rng + cam_h * cam_h) / (cam_h * f_work))
        else:
            sigma_r = 0.01 + 0.002 * rng * rng + 0.03 * rng     # a centroid's floor ray
        sigma_t = 0.01 + 0.003 * rng
        out.append(Detection(
            stamp_ns=stamp_ns, x=float(m[0]), y=float(m[1]),
            cov=_cov(rng, math.atan2(dy, dx), sigma_r, sigma_t),
            bbox=b.bbox, centroid=(b.cx, b.cy), area_px=b.area, colour_bgr=c.mean_bgr,
            kind=guess_kind(c.mean_bgr, c.length_m, c.width_m, c.height_m),
            confidence=confidence, viewpoint=cam_xy, length_m=c.length_m, width_m=c.width_m,
            height_m=c.height_m, frame_id=frame_id, source_frame=camera.frame_id, cue=c.cue,
            score=c.score,
        ))
    return out


def _blob_depth(depth: np.ndarray, c: Candidate) -> float | None:
    """Median of the valid (finite, > 0) depth inside the blob's contour."""
    x, y, w, h = c.blob.bbox
    H, W = depth.shape
    x0, y0, x1, y1 = max(0, x), max(0, y), min(W, x + w), min(H, y + h)
    if x1 <= x0 or y1 <= y0:
        return None
    m = np.zeros((y1 - y0, x1 - x0), np.uint8)
    cv2.drawContours(m, [c.blob.contour.reshape(-1, 1, 2) - np.array([x0, y0])], -1, 1, -1)
    d = depth[y0:y1, x0:x1][m > 0]
    d = d[np.isfinite(d) & (d > 0)]
    return float(np.median(d)) if len(d) else None
