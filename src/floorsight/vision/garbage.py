"""Segmenting litter on a supermarket floor: the reference (``thesis``) pipeline and the
``floor`` pipeline that fixes what the reference gets wrong.

``thesis``: lower half → grey → 3x3 blur → top-hat (15 px ellipse) → Otsu → open 3x3 →
dilate 5x5 → copy the colour image through that mask → RGB >= 153 on all channels, plus the
inverted YCrCb range (Y 0-215, Cb 115-255) → open 3x3 → dilate 5x5 → contours → centroids.

``floor`` (default) works at a fixed processing width, keeps only pixels on the floor plane
within a working distance (from depth, or from the camera mount for RGB only), finds bright,
dark and coloured things against the floor's own appearance plus anything standing up from
the floor in depth, and rejects long thin straight marks and items of implausible real
size. Lamp reflections look like paper in one frame; they move across the floor as the robot
moves, which the garbage map uses to reject them (:mod:`floorsight.mapping.garbage_map`).

Example:
    >>> import numpy as np, cv2
    >>> img = np.full((120, 160, 3), 30, np.uint8)
    >>> _ = cv2.rectangle(img, (70, 90), (85, 100), (240, 240, 240), -1)   # white paper
    >>> seg = segment_thesis(img)
    >>> [(round(b.cx), round(b.cy)) for b in seg.blobs]
    [(78, 95)]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import cv2
import numpy as np

from floorsight.errors import InvalidImageError, InvalidParameterError
from floorsight.geometry.camera import floor_ray_scale, pixel_rays
from floorsight.geometry.transform import Transform, contiguous_bearings, wrap_angle
from floorsight.types import CameraInfo
from floorsight.vision import rgb_only
from floorsight.vision.blobs import Blob, find_blobs
from floorsight.vision.crop import CropBox
from floorsight.vision.floor_region import FloorRegionParams
from floorsight.vision.learned import LearnedParams
from floorsight.vision.morphology import kernel
from floorsight.vision.rgb_only import RgbOnlyParams
from floorsight.vision.validate import require_bgr

PIPELINES = ("floor", "thesis", "learned")


@dataclass(frozen=True)
class Candidate:
    """One segmented item, in full-image pixels, with what the pipeline measured of it.

    Attributes:
        blob: region in full-image pixels.
        points_base: sample of the item's 3-D points in the base frame (N x 3), or None.
        length_m, width_m: real size on the floor (from the min-area rectangle), or None.
        height_m: how far it stands above the floor (95th percentile), or None.
        mean_bgr: mean colour.
        cue: what found it: ``bright``, ``dark``, ``colour``, ``height`` (or ``thesis``).
        floor_xy: where the item is on the floor (base frame): with depth the median of its
            own points (for a standing item, not its mirror image on a glossy floor), which
            :func:`~floorsight.mapping.localise.localise` then moves back by half a tall
            item's height (its near face); without depth where
            :mod:`floorsight.vision.rgb_only` placed it, that shift included; None when not
            known.
        score: how sure the pipeline is that this is litter, 0-1 (the learned network's
            heat; for the rule-based pipelines the item's contrast to its surround,
            :func:`contrast_score`); a higher operating point keeps fewer items.
    """

    blob: Blob
    mean_bgr: tuple[float, float, float]
    cue: str
    points_base: np.ndarray | None = None
    length_m: float | None = None
    width_m: float | None = None
    height_m: float | None = None
    floor_xy: tuple[float, float] | None = None
    score: float | None = None


@dataclass(frozen=True)
class GarbageSegmentation:
    """The result of a pipeline: final mask (full size), candidates, and the step images."""

    mask: np.ndarray
    candidates: list[Candidate]
    steps: dict[str, np.ndarray] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)

    @property
    def blobs(self) -> list[Blob]:
        """The candidates' blobs."""
        return [c.blob for c in self.candidates]


# --------------------------------------------------------------------------- thesis ----


@dataclass(frozen=True)
class ThesisParams:
    """The reference method's parameters, with its defaults."""

    tophat_kernel: int = 15
    rgb_min: int = 153
    ycrcb_lower: tuple[int, int, int] = (0, 0, 115)
    ycrcb_upper: tuple[int, int, int] = (215, 255, 255)
    min_area: float = 0.0

    def __post_init__(self) -> None:
        if not 1 <= self.tophat_kernel <= 255:
            raise ValueError(f"tophat_kernel = {self.tophat_kernel}: allowed 1-255")
        values = (self.rgb_min, *self.ycrcb_lower, *self.ycrcb_upper)
        if not all(0 <= v <= 255 for v in values):
            raise ValueError("rgb_min and the YCrCb bounds must lie in 0-255")
        if not (math.isfinite(self.min_area) and self.min_area >= 0):
            raise ValueError(f"min_area = {self.min_area}: must be a finite number >= 0")


def segment_thesis(bgr: np.ndarray, params: ThesisParams = ThesisParams(),
                   keep_steps: bool = False) -> GarbageSegmentation:
    """The reference (``thesis``) pipeline on a BGR image: the lower half, grey, blur,
    top-hat, Otsu, open/dilate, RGB and YCrCb thresholds, contours, centroids.

    Args:
        bgr: the colour image.
        params: the method's thresholds (its published defaults).
        keep_steps: keep the step images (``t1_lower_half`` … ``t10_final``).

    Returns:
        The final mask (full size), one candidate per contour, and the step images.
    """
    require_bgr(bgr, "colour image")
    h, w = bgr.shape[:2]
    box = CropBox(0, h // 2, w, h - h // 2)
    lower = box.apply(bgr)
    grey = cv2.cvtColor(lower, cv2.COLOR_BGR2GRAY)
    blurred = cv2.blur(grey, (3, 3))
    tophat = cv2.morphologyEx(blurred, cv2.MORPH_TOPHAT,
                              kernel("ellipse", params.tophat_kernel))
    _, otsu = cv2.threshold(tophat, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    k3, k5 = kernel("rect", 3), kernel("rect", 5)
    m1 = cv2.dilate(cv2.morphologyEx(otsu, cv2.MORPH_OPEN, k3), k5)
    masked = cv2.bitwise_and(lower, lower, mask=m1)
    lo = params.rgb_min
    rgb_mask = cv2.inRange(masked, (lo, lo, lo), (255, 255, 255))
    ycrcb = cv2.cvtColor(masked, cv2.COLOR_BGR2YCrCb)
    ycrcb_mask = cv2.bitwise_not(cv2.inRange(ycrcb, params.ycrcb_lower, params.ycrcb_upper))
    combined = cv2.add(rgb_mask, ycrcb_mask)
    final = cv2.dilate(cv2.morphologyEx(combined, cv2.MORPH_OPEN, k3), k5)
    full = np.zeros((h, w), np.uint8)
    box.apply(full)[:] = final
    candidates = [
        Candidate(b.shifted(box), _mean_bgr(lower, b), "thesis",
                  score=contrast_score(lower, b))
        for b in find_blobs(final, params.min_area)
    ]
    steps = {}
    if keep_steps:
        steps = {
            "t1_lower_half": lower, "t2_grey": grey, "t3_blur": blurred, "t4_tophat": tophat,
            "t5_otsu": otsu, "t6_open_dilate": m1, "t7_masked": masked, "t8_rgb": rgb_mask,
            "t9_ycrcb": ycrcb_mask, "t10_final": full,
        }
    return GarbageSegmentation(full, candidates, steps)


def contrast_score(image: np.ndarray, blob: Blob, ring: int = 6) -> float:
    """A rule-based item's score: how much it stands out from its surround, 0-1.

    The colour difference (CIE Lab, Delta E 76) between the mean inside the blob's outline
    and the mean of a ``ring``-pixel band around its box, as ``dE / (dE + 25)``: 0.5 at a
    difference of 25, a clear but not striking contrast.

    Example:
        >>> import numpy as np, cv2
        >>> img = np.full((40, 40, 3), 60, np.uint8)
        >>> _ = cv2.rectangle(img, (15, 15), (24, 24), (230, 230, 230), -1)
        >>> c = np.array([[15, 15], [24, 15], [24, 24], [15, 24]], np.int32)
        >>> round(contrast_score(img, Blob(100, 19.5, 19.5, (15, 15, 10, 10), c)), 2)
        0.72

    Args:
        image: the BGR image the blob was found in.
        blob: the item's blob, in that image's pixels.
        ring: the width of the band around the box, in pixels.

    Returns:
        The score in [0, 1).
    """
    H, W = image.shape[:2]
    x, y, w, h = blob.bbox
    x0, y0 = max(0, x - ring), max(0, y - ring)
    x1, y1 = min(W, x + w + ring), min(H, y + h + ring)
    crop = image[y0:y1, x0:x1]
    inside = np.zeros(crop.shape[:2], np.uint8)
    cv2.drawContours(inside, [blob.contour.reshape(-1, 1, 2) - np.array([x0, y0])], -1, 255,
                     -1)
    around = np.full(crop.shape[:2], 255, np.uint8)
    around[max(0, y - y0):y - y0 + h, max(0, x - x0):x - x0 + w] = 0
    if not inside.any() or not around.any():
        return 0.0
    lab = cv2.cvtColor(crop, cv2.COLOR_BGR2LAB).astype(np.float32)
    a = np.array(cv2.mean(lab, mask=inside)[:3])
    b = np.array(cv2.mean(lab, mask=around)[:3])
    diff = (a - b) * np.array([100 / 255, 1.0, 1.0])        # OpenCV's L is 0-255
    de = float(np.linalg.norm(diff))
    return de / (de + 25.0)


def _mean_bgr(image: np.ndarray, blob: Blob) -> tuple[float, float, float]:
    x, y, w, h = blob.bbox
    m = np.zeros((h, w), np.uint8)
    cv2.drawContours(m, [blob.contour.reshape(-1, 1, 2) - np.array([x, y])], -1, 255, -1)
    b, g, r, _ = cv2.mean(image[y : y + h, x : x + w], mask=m)
    return float(b), float(g), float(r)


# ---------------------------------------------------------------------------- floor ----


@dataclass(frozen=True)
class FloorParams:
    """Parameters of the ``floor`` pipeline (sizes in metres, contrasts in grey levels).

    Attributes:
        work_width: images are processed at this width (kept if smaller).
        min_pixels: smaller connected regions (at work width) are noise.
        max_distance: working distance along the floor from the camera.
        max_height: points higher than this above the floor are not floor (shelves).
        bright_contrast / dark_contrast: grey difference to the local floor.
        colour_contrast: Lab chroma distance to the floor colour.
        colour_min_value: a coloured pixel must be at least this bright (HSV value); dimmer
            colour on a dark glossy floor is the mirror image of the shelves' goods.
        min_height: depth height above the floor that marks an object.
        background_px: window (at work width) of the local floor brightness.
        min_size / max_size: allowed longest side of an item.
        min_area_m2: smallest item footprint.
        line_aspect / line_length: marks at least this elongated and long are rejected.
        edge_margin: blobs reaching this close to the working distance are cut off by it
            and left for a nearer view.
        max_item_height: the tallest litter expected; flat blobs are only taken as near as
            an item this tall would mirror from the working distance.
        standing_height: an item whose 95th-percentile height is above this stands up
            (a can, a bottle): its points below ``flat_height`` are its mirror image.
        flat_height: points up to this height are on the floor; a blob no higher is flat.
        near_face_height: an item taller than this is seen by its near face, so its
            position is moved back by half its height (at most ``near_face_max_shift``).
        photo: the photo-alone search (no camera model): the floor from the picture.
        rgb_only: how blobs are told flat or standing and measured without depth
            (:class:`floorsight.vision.rgb_only.RgbOnlyParams`).
    """

    work_width: int = 424
    min_pixels: int = 4
    max_distance: float = 2.8
    max_height: float = 0.3
    bright_contrast: int = 40
    dark_contrast: int = 22
    colour_contrast: float = 14.0
    colour_min_value: int = 90
    min_height: float = 0.02
    background_px: int = 31
    min_size: float = 0.03
    max_size: float = 0.45
    min_area_m2: float = 0.0006
    line_aspect: float = 4.0
    edge_margin: float = 0.15
    max_item_height: float = 0.15
    line_length: float = 0.25
    standing_height: float = 0.02
    flat_height: float = 0.01
    near_face_height: float = 0.015
    near_face_max_shift: float = 0.06

    def __post_init__(self) -> None:
        for name in ("work_width", "min_pixels", "background_px", "bright_contrast",
                     "dark_contrast"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} = {getattr(self, name)}: must be >= 1")
        if self.work_width > 8192 or self.background_px > 255:
            raise ValueError("work_width must be <= 8192 and background_px <= 255")
        for name in ("max_distance", "max_height", "max_size", "line_aspect", "line_length",
                     "max_item_height", "standing_height", "flat_height"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}: must be a finite number > 0")
        for name in ("colour_contrast", "colour_min_value", "min_height", "min_size",
                     "min_area_m2", "edge_margin", "near_face_height", "near_face_max_shift"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} = {v}: must be a finite number >= 0")
        if self.min_size > self.max_size:
            raise ValueError(f"min_size {self.min_size} > max_size {self.max_size}")
    photo: FloorRegionParams = field(default_factory=FloorRegionParams)
    rgb_only: RgbOnlyParams = field(default_factory=RgbOnlyParams)


@dataclass(frozen=True)
class WorkImage:
    """The image, camera and depth at the pipeline's processing width.

    Attributes:
        bgr: the colour image, shrunk to ``work_width`` (kept if smaller).
        camera: the camera model of that image.
        depth: the registered depth at that size (nearest neighbour), or None.
        sx, sy: full-image pixels per work pixel.
    """

    bgr: np.ndarray
    camera: CameraInfo
    depth: np.ndarray | None
    sx: float
    sy: float


def work_image(bgr: np.ndarray, camera: CameraInfo, depth: np.ndarray | None,
               work_width: int) -> WorkImage:
    """Stage 1: shrink the frame to the processing width, with its camera and depth.

    Args:
        bgr: the colour image.
        camera: its camera model.
        depth: registered depth (m) or None.
        work_width: the processing width (kept if the image is narrower).

    Returns:
        The work image, its camera model and depth, and the scale back to full size.
    """
    H, W = bgr.shape[:2]
    scale = min(1.0, work_width / W)
    if scale >= 1:
        return WorkImage(bgr, camera, depth, 1.0, 1.0)
    w, h = max(2, round(W * scale)), max(2, round(H * scale))
    small = shrink(bgr, (w, h))
    d = None if depth is None else cv2.resize(depth, (w, h), interpolation=cv2.INTER_NEAREST)
    return WorkImage(small, _scaled_camera(camera, w / W, h / H), d, W / w, H / h)


def shrink(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """The image shrunk to ``size`` (w, h): halved with area averaging while it is at least
    twice as large (OpenCV's fast path), then bilinear for the last step of less than 2x.
    Close to one area resize (0.5 grey levels apart on average at 1080p) at a sixth of its
    cost at 1920x1080.

    Args:
        image: the image (any channels).
        size: the target (width, height), each no larger than the image's.

    Returns:
        The shrunk image.

    Example:
        >>> shrink(np.zeros((1080, 1920, 3), np.uint8), (424, 238)).shape
        (238, 424, 3)
    """
    w, h = size
    while image.shape[1] >= 2 * w and image.shape[0] >= 2 * h:
        image = cv2.resize(image, (image.shape[1] // 2, image.shape[0] // 2),
                           interpolation=cv2.INTER_AREA)
    if image.shape[:2] == (h, w):
        return image
    return cv2.resize(image, (w, h), interpolation=cv2.INTER_LINEAR)


@dataclass(frozen=True)
class FloorGeometry:
    """Stage 2: where every work pixel is in the base frame, and which pixels are floor.

    Attributes:
        rays: each pixel's ray direction in the base frame (H x W x 3, optical z = 1).
        ray_len: how far along its ray each pixel is (the z-depth; NaN unknown).
        height: the pixels' height above the floor (m).
        region: pixels on the floor within the working distance and below ``max_height``.
        camera_xyz: the camera's position in the base frame.
        ray_hn: the rays' horizontal lengths (so ``ray_hn * ray_len`` is the range).
        plane_points: RGB only, the cached H x W x 3 floor-plane points (else None).
    """

    rays: np.ndarray
    ray_len: np.ndarray
    height: np.ndarray
    region: np.ndarray
    camera_xyz: np.ndarray
    ray_hn: np.ndarray
    plane_points: np.ndarray | None = None

    @property
    def points(self) -> np.ndarray:
        """H x W x 3 base-frame points of every pixel (NaN unknown)."""
        return self.camera_xyz + self.rays * self.ray_len[..., None]

    def horizontal_range_at(self, flat: np.ndarray) -> np.ndarray:
        """Horizontal distance (m) from the camera of the pixels with these flat indices."""
        return self.ray_hn.reshape(-1)[flat] * np.abs(self.ray_len.reshape(-1)[flat])

    def points_at(self, flat: np.ndarray) -> np.ndarray:
        """N x 3 base-frame points of the pixels with these flat (row-major) indices."""
        rays = self.rays.reshape(-1, 3)[flat]
        return self.camera_xyz + rays * self.ray_len.reshape(-1)[flat][:, None]


def floor_geometry(work: WorkImage, T_base_cam: Transform, params: FloorParams
                   ) -> FloorGeometry:
    """Stage 2: every pixel's 3-D point in the base frame (depth, or the pixel's ray on the
    floor plane for RGB only) and the floor region (near enough, low enough).

    Per-pixel work is one channel at a time (height and horizontal range from the cached
    rays); the 3-D points are made only for the pixels that need them
    (:meth:`FloorGeometry.points_at`). For RGB only the whole geometry depends on the camera
    and the mount alone, so it is cached.

    Args:
        work: the work image (stage 1).
        T_base_cam: the camera mount (optical frame -> base).
        params: ``max_height`` and ``max_distance`` bound the floor region.

    Returns:
        The rays and their lengths, the heights, the floor region and the camera's position.
    """
    rays = _pixel_rays_base(work.camera, T_base_cam)
    t = T_base_cam.t.astype(np.float32)
    if work.depth is None:
        ray_len, height, region, points = _floor_plane_geometry(
            rays, tuple(t.tolist()), params.max_height,
            max(params.max_distance, params.rgb_only.search_distance))
        return FloorGeometry(rays.dirs, ray_len, height, region, t, rays.hn, points)
    ray_len = work.depth.astype(np.float32, copy=False)
    height = t[2] + rays.dz * ray_len
    region = _region(height, rays.hn2 * (ray_len * ray_len), params.max_height,
                     params.max_distance)
    return FloorGeometry(rays.dirs, ray_len, height, region, t, rays.hn)


def _region(height: np.ndarray, range2: np.ndarray, max_height: float,
            max_distance: float) -> np.ndarray:
    """Floor pixels: low enough, not below the floor, near enough (False for NaN)."""
    region: np.ndarray = (height < max_height) & (height > -0.1)
    region &= range2 < np.float32(max_distance ** 2)
    return region


@dataclass(frozen=True)
class Components:
    """Stage 4: the candidate mask's connected components that passed the size and shape
    checks, with what was rejected and the standing items' lines of sight."""

    candidates: list[Candidate]
    mask: np.ndarray
    rejected: dict[str, int]
    standing: list[tuple[float, float, float]]


def measure_components(mask: np.ndarray, cues: dict[str, np.ndarray], work: WorkImage,
                       geo: FloorGeometry, params: FloorParams, full_size: tuple[int, int]
                       ) -> Components:
    """Stage 4: measure each connected component of ``mask`` on the floor (real length,
    width, height) and keep those of plausible litter size and shape.

    The per-component statistics (valid points, farthest range, 95th-percentile height,
    cue votes, mean colour) are computed for all components at once on the mask's pixels
    sorted by component; only the size and shape checks of the survivors loop in Python.

    Args:
        mask: the candidate mask (uint8, work size).
        cues: the cue masks, to name what found each component.
        work: the work image; geo: its floor geometry.
        full_size: (W, H) of the full image, to give candidates in full-image pixels.

    Returns:
        The kept candidates, their mask, rejection counts and standing items.
    """
    h, w = mask.shape
    W, H = full_size
    t = geo.camera_xyz
    has_depth = work.depth is not None
    rejected = {"too_small": 0, "too_large": 0, "line": 0, "off_floor": 0,
                "cut_by_distance": 0}
    standing: list[tuple[float, float, float]] = []
    candidates: list[Candidate] = []
    n, labels, stats, centroids = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask, 8, cv2.CV_32S, cv2.CCL_BBDT)   # the same components, ~2x faster than the default
    px = _ComponentPixels(mask, labels, n, geo)
    big = stats[:, cv2.CC_STAT_AREA] >= params.min_pixels
    big[0] = False
    cam_h = float(t[2])
    keep = np.zeros(n, bool)
    # RGB only: every pixel on the floor plane (cached per mount), measured by its shape
    plane_pts = None if has_depth else \
        (geo.plane_points if geo.plane_points is not None else geo.points)
    for i in np.flatnonzero(big).tolist():
        if plane_pts is not None:
            x, y, bw, bh = (int(v) for v in stats[i, :4])
            inside = labels[y : y + bh, x : x + bw] == i
            got = rgb_only.measure_component(inside, x, y, plane_pts, geo.rays, geo.region, t,
                                             float(work.camera.K[0, 0]), params, work.bgr)
            if got.sight_line is not None:
                standing.append(got.sight_line)
            if got.rejected is not None:
                rejected[got.rejected] = rejected.get(got.rejected, 0) + 1
                continue
            keep[i] = True
            blob = _component_blob(inside, x, y, float(stats[i, cv2.CC_STAT_AREA]),
                                   centroids[i])
            candidates.append(Candidate(
                _rescale_blob(blob, W / w, H / h),
                _mean_in(work.bgr[y : y + bh, x : x + bw], inside), px.main_cue(cues, i),
                got.points, got.length_m, got.width_m, got.height_m,
                (float(got.position[0]), float(got.position[1])),
                contrast_score(work.bgr, blob)))
            continue
        p = px.points(i)
        if len(p) < 3:
            rejected["off_floor"] += 1
            continue
        h95 = px.height_percentile(i, 95.0)
        stands = h95 > params.standing_height
        body = p[p[:, 2] > params.flat_height] if stands else p  # not its mirror image
        if stands and len(body):
            standing.append(_sight_line(body, t[:2]))
        limit = params.max_distance
        if has_depth and h95 <= params.flat_height:
            # A flat blob this far may be the mirror image of an item beyond the working
            # distance (mirrored at r * h / (h + z)); it is looked at again from nearer.
            limit *= cam_h / (cam_h + params.max_item_height)
        if px.far[i] > limit - params.edge_margin:
            rejected["cut_by_distance"] += 1    # seen whole once the robot is nearer
            continue
        if len(body) < 3:
            body = p
        length, width = _footprint(body)
        if length >= params.line_length and length >= params.line_aspect * max(width, 1e-3):
            rejected["line"] += 1
            continue
        if length > params.max_size:
            rejected["too_large"] += 1
            continue
        if length < params.min_size or length * width < params.min_area_m2:
            rejected["too_small"] += 1
            continue
        keep[i] = True
        x, y, bw, bh = (int(v) for v in stats[i, :4])
        inside = labels[y : y + bh, x : x + bw] == i
        blob = _component_blob(inside, x, y, float(stats[i, cv2.CC_STAT_AREA]), centroids[i])
        fx, fy = _median(body[:, 0]), _median(body[:, 1])
        candidates.append(Candidate(
            _rescale_blob(blob, W / w, H / h), _mean_in(work.bgr[y : y + bh, x : x + bw], inside),
            px.main_cue(cues, i), p.astype(np.float64), length, width,
            h95 if has_depth else None, (float(fx), float(fy)),
            _floor_score(work.bgr, blob, h95 if has_depth else None, params),
        ))
    final = np.zeros((h, w), np.uint8)
    for i in np.flatnonzero(keep).tolist():
        final.reshape(-1)[px.pixels(i)] = 255
    return Components(candidates, final, rejected, standing)


MAX_COMPONENT_POINTS = 1024
"""A component's shape, footprint and line of sight are measured on at most this many of
its points (an even sample): a 30 cm item seen from 1 m is ~2500 pixels at 424 px."""


class _ComponentPixels:
    """The mask pixels of every connected component, sorted by component (row-major within
    one, as a boolean mask of its box would give them), with per-component statistics of
    their base-frame points: only valid (finite) points count."""

    def __init__(self, mask: np.ndarray, labels: np.ndarray, n: int, geo: FloorGeometry
                 ) -> None:
        flat = labels.reshape(-1)
        idx = _flat_nonzero(mask)
        lab = flat[idx]
        order = np.argsort(lab, kind="stable")
        self.idx, self.lab = idx[order], lab[order]
        self._all_start = np.searchsorted(self.lab, np.arange(n + 1))
        z = geo.height.reshape(-1)[self.idx]
        rng = geo.horizontal_range_at(self.idx)
        ok = np.isfinite(z) & np.isfinite(rng)
        self.valid, vlab, z, rng = self.idx[ok], self.lab[ok], z[ok], rng[ok]
        self.start = np.searchsorted(vlab, np.arange(n + 1))
        has = np.diff(self.start) > 0
        # farthest horizontal range and 95th-percentile height per component
        self.far = np.full(n, -np.inf)
        if len(rng):
            self.far[has] = np.maximum.reduceat(rng, self.start[:-1][has])
        self.z = z
        self._geo = geo

    def points(self, i: int, most: int = MAX_COMPONENT_POINTS) -> np.ndarray:
        """Component ``i``'s valid base-frame points (N x 3, float32): all of them, or for a
        large component an even sample of about ``most`` (every k-th in image order) plus
        each row's first and last pixel, so that the sample spans the whole outline (a
        stride alone can miss the last columns of every row and shrink the footprint)."""
        s, e = int(self.start[i]), int(self.start[i + 1])
        v = self.valid[s:e]
        step = max(1, -(-(e - s) // most))
        if step == 1:
            return self._geo.points_at(v)
        row = v // self._geo.ray_len.shape[1]
        cut = np.flatnonzero(np.diff(row)) + 1          # first pixel of each new row
        ends = np.concatenate(([0], cut, cut - 1, [len(v) - 1]))
        pick = np.union1d(np.arange(0, len(v), step), ends)
        return self._geo.points_at(v[pick])

    def height_percentile(self, i: int, q: float) -> float:
        """``np.percentile`` (linear) of component ``i``'s valid heights, by one partition."""
        z = self.z[self.start[i] : self.start[i + 1]]
        pos = (len(z) - 1) * q / 100.0
        lo = math.floor(pos)
        hi = min(lo + 1, len(z) - 1)
        part = np.partition(z, (lo, hi))
        a, b = float(part[lo]), float(part[hi])
        return a + (b - a) * (pos - lo)

    def pixels(self, i: int) -> np.ndarray:
        """Component ``i``'s flat pixel indices."""
        return self.idx[self._all_start[i] : self._all_start[i + 1]]

    def main_cue(self, cues: dict[str, np.ndarray], i: int) -> str:
        """The cue that marked most of component ``i``'s pixels (the first on a tie)."""
        pix = self.pixels(i)
        votes = {k: int(np.count_nonzero(v.reshape(-1)[pix])) for k, v in cues.items()}
        return max(votes, key=lambda k: votes[k])


def segment_floor(
    bgr: np.ndarray,
    camera: CameraInfo | None,
    T_base_cam: Transform | None,
    depth: np.ndarray | None = None,
    params: FloorParams = FloorParams(),
    keep_steps: bool = False,
) -> GarbageSegmentation:
    """The ``floor`` pipeline: work image → floor geometry → appearance and height cues →
    components measured on the floor → mirror images dropped.

    Args:
        bgr: colour image (H x W x 3).
        camera: the colour camera's model (depth is registered to it); None for a photo
            alone: then only the appearance stages run (no floor region, no real sizes).
        T_base_cam: camera optical frame -> base (the floor is z = 0 in base).
        depth: z-depth in metres (NaN invalid), same size as ``bgr``; None for RGB only
            (pixel rays are intersected with the floor plane instead).
        params: the thresholds.
        keep_steps: keep the step images (``f1_input`` … ``f8_final``).

    Returns:
        The mask, the candidates (full-image pixels, base-frame points and sizes), the
        rejection counts and, with ``keep_steps``, the step images.

    Raises:
        InvalidImageError: camera info or depth of another size than the colour image.
        InvalidParameterError: depth without a camera model.
    """
    require_bgr(bgr, "colour image")
    H, W = bgr.shape[:2]
    if camera is None or T_base_cam is None:
        if depth is not None:
            raise InvalidParameterError("depth needs the camera model (camera info) too")
        return _segment_appearance_only(bgr, params, keep_steps)
    if (camera.width, camera.height) != (W, H):
        raise InvalidImageError(
            f"camera info is for {camera.width}x{camera.height}, the image is {W}x{H}"
        )
    if depth is not None and depth.shape != (H, W):
        raise InvalidImageError(
            f"depth image is {depth.shape[1]}x{depth.shape[0]}, the colour image {W}x{H}: "
            "depth must be registered (aligned) to the colour image"
        )
    work = work_image(bgr, camera, depth, params.work_width)
    geo = floor_geometry(work, T_base_cam, params)
    cues = _appearance_cues(work.bgr, geo.region, params)
    raised = (geo.height > params.min_height) & geo.region if work.depth is not None \
        else np.zeros_like(cues["bright"])
    cues["height"] = raised
    m = _clean((cues["bright"] | cues["dark"] | cues["colour"] | raised) & geo.region)
    comps = measure_components(m, cues, work, geo, params, (W, H))
    candidates, mirrored = _drop_mirror_images(comps.candidates, comps.standing,
                                               geo.camera_xyz[:2], params)
    rejected = {**comps.rejected, "mirror_image": mirrored}
    final = comps.mask
    full_mask = cv2.resize(final, (W, H), interpolation=cv2.INTER_NEAREST) \
        if final.shape != (H, W) else final
    steps = {}
    if keep_steps:
        steps = {
            "f1_input": work.bgr,
            "f2_floor_region": geo.region.astype(np.uint8) * 255,
            "f3_bright": cues["bright"].astype(np.uint8) * 255,
            "f4_dark": cues["dark"].astype(np.uint8) * 255,
            "f5_colour": cues["colour"].astype(np.uint8) * 255,
            "f6_height": raised.astype(np.uint8) * 255,
            "f7_candidates": m,
            "f8_final": final,
        }
    return GarbageSegmentation(full_mask, candidates, steps, rejected)


def _appearance_cues(small: np.ndarray, region: np.ndarray, params: FloorParams
                     ) -> dict[str, np.ndarray]:
    """Bright, dark and coloured pixels against the local floor, inside ``region``.

    Brightness is grey level against the local floor (:func:`floor_background`); colour
    is the Lab (a, b) distance to the floor's median colour, converted only for the region's
    pixels bright enough to count (on a dark floor, a small share of the image).
    """
    grey = cv2.cvtColor(small, cv2.COLOR_BGR2GRAY)
    bg = floor_background(grey, params.background_px)
    diff = cv2.subtract(grey, bg, dtype=cv2.CV_16S)
    # the floor's colour: the median over a sparse grid of its pixels (one in 36)
    floor_px = region[::6, ::6] & (np.abs(diff[::6, ::6]) < params.bright_contrast // 2)
    sample = cv2.cvtColor(np.ascontiguousarray(small[::6, ::6]), cv2.COLOR_BGR2Lab)[floor_px]
    a0, b0 = (_median(sample[:, 1]), _median(sample[:, 2])) if len(sample) > 20 \
        else (128.0, 128.0)
    value = cv2.cvtColor(small, cv2.COLOR_BGR2HSV_FULL)[..., 2]    # max(B, G, R)
    lit = _flat_nonzero((value >= params.colour_min_value) & region)
    colour = np.zeros(region.shape, bool)
    if len(lit):
        lab = cv2.cvtColor(small.reshape(1, -1, 3)[:, lit], cv2.COLOR_BGR2Lab).reshape(-1, 3)
        da = lab[:, 1].astype(np.float32) - np.float32(a0)
        db = lab[:, 2].astype(np.float32) - np.float32(b0)
        colour.reshape(-1)[lit[da * da + db * db > params.colour_contrast ** 2]] = True
    return {"bright": diff > params.bright_contrast, "dark": diff < -params.dark_contrast,
            "colour": colour}


def floor_background(grey: np.ndarray, window: int) -> np.ndarray:
    """The local floor level: the median grey level in a ``window``-pixel square around
    each pixel, taken as a ~7 x 7 median on the image shrunk ``window / 7`` times (area
    average) and brought back with bilinear interpolation. The floor's level changes
    slowly, and a median keeps a lamp reflection or an item from pulling it up as a mean
    would, at a quarter of a full-size median's cost (measured on the aisle: 1.2 grey
    levels from the full 31 px median on average).

    Args:
        grey: the grey image (uint8).
        window: the median window at full size, in pixels.

    Returns:
        The background (uint8, same size).

    Example:
        >>> g = np.full((64, 96), 40, np.uint8); g[30:34, 40:44] = 250   # a small bright item
        >>> int(floor_background(g, 31)[32, 42])
        40
    """
    h, w = grey.shape
    k = max(1, min(round(window / 7), h // 7, w // 7))
    if k == 1:
        return cv2.medianBlur(grey, _odd(window))
    small = cv2.resize(grey, (w // k, h // k), interpolation=cv2.INTER_AREA)
    bg = cv2.medianBlur(small, max(3, _odd(window // k)))
    return cv2.resize(bg, (w, h), interpolation=cv2.INTER_LINEAR)


def _clean(mask: np.ndarray) -> np.ndarray:
    m: np.ndarray = mask.astype(np.uint8) * 255
    m = cv2.morphologyEx(m, cv2.MORPH_OPEN, kernel("ellipse", 3))
    return cv2.morphologyEx(m, cv2.MORPH_CLOSE, kernel("ellipse", 5))


def _segment_appearance_only(bgr: np.ndarray, params: FloorParams, keep_steps: bool
                             ) -> GarbageSegmentation:
    """For a photo alone: the floor found from the picture itself, and the things on it
    (:mod:`floorsight.vision.floor_region`)."""
    from floorsight.vision import floor_region as fr

    p = params.photo
    region = fr.floor_region(bgr, p)
    cues = fr.litter_cues(bgr, region, p)
    found, final, rejected = fr.litter_candidates(bgr, region, cues, p)
    cands = [Candidate(c.blob, _mean_bgr(bgr, c.blob), c.cue,
                       score=contrast_score(bgr, c.blob)) for c in found]
    steps = {}
    if keep_steps:
        steps = {"f1_input": bgr, "f2_floor_region": region.floor * 255,
                 "f2b_floor_extent": region.hull * 255,
                 "f3_bright": cues["bright"] * 255, "f4_dark": cues["dark"] * 255,
                 "f5_colour": cues["colour"] * 255, "f6_hole": cues["hole"] * 255,
                 "f8_final": final}
    return GarbageSegmentation(final, cands, steps, rejected)


@dataclass(frozen=True, eq=False)
class _Rays:
    """Cached per camera and mount: the pixels' ray directions in the base frame (optical
    z = 1), their z components and their squared horizontal lengths, each contiguous."""

    dirs: np.ndarray
    dz: np.ndarray
    hn2: np.ndarray
    hn: np.ndarray


@lru_cache(maxsize=8)
def _pixel_rays_cached(key: tuple) -> _Rays:
    K, w, h, R, D, model = key
    cam = CameraInfo(w, h, np.array(K).reshape(3, 3), np.array(D), distortion_model=model)
    v, u = np.mgrid[0:h, 0:w]
    rays = pixel_rays(cam, u.ravel(), v.ravel()) @ np.array(R).reshape(3, 3).T
    dirs = rays.reshape(h, w, 3).astype(np.float32)
    dz = np.ascontiguousarray(dirs[..., 2])
    hn2 = dirs[..., 0] * dirs[..., 0] + dirs[..., 1] * dirs[..., 1]
    hn = np.sqrt(hn2)
    for a in (dirs, dz, hn2, hn):
        a.setflags(write=False)
    return _Rays(dirs, dz, hn2, hn)


def _pixel_rays_base(cam: CameraInfo, T_base_cam: Transform) -> _Rays:
    """Each pixel's ray direction in the base frame (lens distortion undone), scaled so that
    the optical z is 1 (so ``origin + dir * depth`` is the pixel's 3-D point); cached per
    camera and mount."""
    key = (tuple(cam.K.ravel().tolist()), cam.width, cam.height,
           tuple(T_base_cam.R.ravel().tolist()), tuple(cam.D.ravel().tolist()),
           cam.distortion_model)
    return _pixel_rays_cached(key)


@lru_cache(maxsize=8)
def _floor_plane_geometry(rays: _Rays, cam_t: tuple[float, float, float], max_height: float,
                          max_distance: float
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """RGB only: (ray length, height, region, points) with every pixel on the floor plane;
    it depends on the camera and its mount alone, so it is made once (read-only arrays)."""
    t = np.asarray(cam_t, np.float32)
    ray_len = floor_ray_scale(rays.dz, float(t[2])).astype(np.float32)
    height = t[2] + rays.dz * ray_len
    region = _region(height, rays.hn2 * (ray_len * ray_len), max_height, max_distance)
    points = t + rays.dirs * ray_len[..., None]
    for a in (ray_len, height, region, points):
        a.setflags(write=False)
    return ray_len, height, region, points


def _component_blob(inside: np.ndarray, x: int, y: int, area: float,
                    centroid: np.ndarray) -> Blob:
    """A :class:`Blob` of one connected component given by its mask inside its box."""
    contours, _ = cv2.findContours(inside.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_SIMPLE)
    outline = max(contours, key=len).reshape(-1, 2) + np.array([x, y], np.int32)
    h, w = inside.shape
    return Blob(area, float(centroid[0]), float(centroid[1]), (x, y, w, h),
                outline.astype(np.int32))


def _sight_line(body: np.ndarray, camera_xy: np.ndarray) -> tuple[float, float, float]:
    """(nearest range, min bearing, max bearing) of a standing item's points."""
    d = body[:, :2] - camera_xy
    b = contiguous_bearings(np.arctan2(d[:, 1], d[:, 0]))
    return float(np.hypot(d[:, 0], d[:, 1]).min()), float(b.min()), float(b.max())


def _drop_mirror_images(cands: list[Candidate], standing: list[tuple[float, float, float]],
                        camera_xy: np.ndarray, params: FloorParams
                        ) -> tuple[list[Candidate], int]:
    """Drop flat blobs that lie on the floor just in front of a standing item (kept or
    rejected), on the same line of sight: its mirror image on a glossy floor, which lies on
    the floor plane so that depth alone does not reject it. A point at height z mirrors onto
    the floor at range r * h / (h + z): up to ~40 cm nearer for a 12 cm can at 1.5 m.
    """
    keep, dropped = [], 0
    for c in cands:
        is_flat = c.height_m is not None and c.height_m <= params.flat_height \
            and c.points_base is not None
        if is_flat and standing:
            assert c.points_base is not None
            fxy = c.floor_xy if c.floor_xy is not None else \
                np.median(c.points_base[:, :2], axis=0)
            dx, dy = float(fxy[0] - camera_xy[0]), float(fxy[1] - camera_xy[1])
            r, b = math.hypot(dx, dy), math.atan2(dy, dx)
            if any(lo - 0.02 <= _near(b, (lo + hi) / 2) <= hi + 0.02
                   and r_s - 0.45 <= r < r_s + 0.02 for r_s, lo, hi in standing):
                dropped += 1
                continue
        keep.append(c)
    return keep, dropped


def _floor_score(bgr: np.ndarray, blob: Blob, height: float | None, params: FloorParams
                 ) -> float:
    """A floor-pipeline item's score: its contrast, or with depth its height above the
    floor (1 cm: 0.5), whichever says more."""
    score = contrast_score(bgr, blob)
    if height is not None and height > 0:
        score = max(score, height / (height + 0.01))
    return score


def _mean_in(bgr: np.ndarray, inside: np.ndarray) -> tuple[float, float, float]:
    """Mean colour of the pixels of ``bgr`` where the bool mask ``inside`` is set."""
    b, g, r, _ = cv2.mean(bgr, mask=inside.view(np.uint8))
    return float(b), float(g), float(r)


def _flat_nonzero(mask: np.ndarray) -> np.ndarray:
    """``np.flatnonzero`` of a 2-D bool or uint8 mask, by OpenCV (row-major, ~5x faster)."""
    xy = cv2.findNonZero(mask.view(np.uint8))
    if xy is None:
        return np.zeros(0, np.int64)
    xy = xy.reshape(-1, 2).astype(np.int64)
    return xy[:, 1] * mask.shape[1] + xy[:, 0]


def _near(angle: float, ref: float) -> float:
    """``angle`` plus a multiple of 2 pi, within pi of ``ref`` (sight lines may leave
    [-pi, pi): :func:`~floorsight.geometry.transform.contiguous_bearings`)."""
    return ref + wrap_angle(angle - ref)


def _median(v: np.ndarray) -> float:
    """``np.median`` of a 1-D array by one partition (np.median's overhead is ~10x that on
    the few hundred values of an item)."""
    n = len(v)
    k = n // 2
    part = np.partition(v, (k - 1, k) if n % 2 == 0 and n > 1 else k)
    return float(part[k]) if n % 2 else (float(part[k - 1]) + float(part[k])) / 2


def _odd(n: int) -> int:
    return n if n % 2 else n + 1


def _scaled_camera(cam: CameraInfo, sx: float, sy: float) -> CameraInfo:
    """The camera model of the image resized by (sx, sy) (pixel-centre convention)."""
    K = cam.K.copy()
    K[0, 0] *= sx
    K[1, 1] *= sy
    K[0, 2] = (K[0, 2] + 0.5) * sx - 0.5
    K[1, 2] = (K[1, 2] + 0.5) * sy - 0.5
    return replace(cam, width=round(cam.width * sx), height=round(cam.height * sy), K=K,
                   P=None)


def _rescale_blob(blob: Blob, sx: float, sy: float) -> Blob:
    x, y, w, h = blob.bbox
    return Blob(
        blob.area * sx * sy,
        (blob.cx + 0.5) * sx - 0.5,
        (blob.cy + 0.5) * sy - 0.5,
        (math.floor(x * sx), math.floor(y * sy), math.ceil(w * sx), math.ceil(h * sy)),
        np.round(blob.contour * np.array([sx, sy])).astype(np.int32),
    )


def _footprint(points: np.ndarray) -> tuple[float, float]:
    """Length and width (m) of the min-area rectangle around the points' floor footprint."""
    xy = points[:, :2].astype(np.float32)
    (_, _), (a, b), _ = cv2.minAreaRect(xy)
    return float(max(a, b)), float(min(a, b))


def segment(pipeline: str, bgr: np.ndarray, camera: CameraInfo | None = None,
            T_base_cam: Transform | None = None, depth: np.ndarray | None = None,
            keep_steps: bool = False, floor_params: FloorParams = FloorParams(),
            thesis_params: ThesisParams = ThesisParams(),
            learned_params: LearnedParams = LearnedParams()) -> GarbageSegmentation:
    """Run the pipeline named ``pipeline`` (``floor``, ``thesis`` or ``learned``) on one
    image.

    Args:
        pipeline: ``floor``, ``thesis`` or ``learned``.
        bgr: the colour image.
        camera, T_base_cam, depth: the camera model, its mount and registered depth (see
            :func:`segment_floor`); the thesis pipeline uses none of them.
        keep_steps: keep the step images.
        floor_params, thesis_params, learned_params: the thresholds.

    Returns:
        The segmentation.

    Raises:
        InvalidParameterError: an unknown pipeline.
    """
    if pipeline == "thesis":
        return segment_thesis(bgr, thesis_params, keep_steps=keep_steps)
    if pipeline == "floor":
        return segment_floor(bgr, camera, T_base_cam, depth, floor_params, keep_steps)
    if pipeline == "learned":
        from floorsight.vision.learned import segment_learned

        return segment_learned(bgr, camera, T_base_cam, depth, learned_params, keep_steps)
    raise InvalidParameterError(f"pipeline {pipeline!r} is not known; allowed: "
                                f"{', '.join(PIPELINES)}")
