"""Measuring floor-pipeline blobs without depth (an RGB-only camera such as the Waffle Pi's).

Without depth every pixel is placed where its ray meets the floor plane. That is right for
things lying flat, but a *standing* item (a can, a bottle, a crumpled ball) is not on the
floor: its upper pixels meet the floor far behind it (or never, above the horizon), so its
floor-plane footprint is long and thin along the line of sight and reaches past the working
distance. This module tells the two apart from the blob's shape in the image and measures
each the right way (:func:`measure_component`):

- **Outline**: the blob is filled down each column (a big item's middle can match the local
  floor median and drop out of the brightness cue), and the mirror image a standing item
  casts on a glossy floor is cut off below it: the rows under the split look like the rows
  above, flipped and dimmer (:func:`without_mirror_image`). A dark item's mirror image is
  about as dark as the item: it is cut where the rows step to a brighter blend of item and
  floor (:func:`without_dark_mirror`). A standing blob, not dark, with something much
  brighter just above it is itself a detached reflection, and is rejected (a dark item has
  the brighter floor behind it).
- **Contact**: the blob's lowest pixel in each column is where it meets the floor; a low
  percentile of their floor ranges (at the pixels' bottom edge) is its *contact range*. A
  blob is cut by the working distance when its contact is, not when its far pixels are.
- **Flat or standing**: a compact footprint lies flat. Otherwise a flat mark lying along
  the line of sight (a painted lane line) narrows in the image towards the vanishing point,
  its pixel width falling as 1 / range, while an upright item keeps its pixel width up its
  rows: the log-log slope of row width against floor range decides.
- **Standing size and position**: width across the line of sight and height on a vertical
  plane at the contact range; position is the contact point moved back by half the item's
  smaller side (a camera sees an item's near face). **Flat**: the floor-plane footprint and
  its median, as with depth.

Measured on the simulated aisle patrols (docs/garbage.md), the cleaning robot's D435
mount (0.45 m, 35 degrees down) gets close to its RGB-D figures; the Waffle Pi's level camera
10 cm above a glossy floor does not: at its grazing angle one work-image row spans 6-11 cm of
floor at 1.5-2 m, and large items fall apart in the brightness cue.

Example:
    >>> import numpy as np
    >>> from floorsight.types import CameraInfo
    >>> from floorsight.geometry.transform import R_LINK_OPTICAL, Transform
    >>> cam = CameraInfo.from_fov(200, 150, np.deg2rad(60))
    >>> mount = Transform(R_LINK_OPTICAL, np.array([0.0, 0.0, 0.1]))  # level, 10 cm high
    >>> dirs, points = floor_rays(cam, mount)
    >>> region = np.isfinite(points[..., 0]) & (np.hypot(points[..., 0], points[..., 1]) < 2.8)
    >>> box = standing_box_mask(cam, mount, (1.0, 0.0), 0.06, 0.10)   # a can at 1 m
    >>> m = measure_component(box, 0, 0, points, dirs, region, mount.t, cam.K[0, 0],
    ...                       FloorLimits())
    >>> m.rejected, m.standing, round(float(m.position[0]), 2), round(m.height_m, 2)
    (None, True, 1.0, 0.11)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from floorsight.geometry.camera import floor_ray_scale, pixel_rays, project
from floorsight.geometry.transform import Transform, contiguous_bearings
from floorsight.types import CameraInfo

__all__ = [
    "FloorLimits",
    "RgbMeasurement",
    "RgbOnlyParams",
    "filled",
    "floor_rays",
    "measure_component",
    "standing_box_mask",
    "without_dark_mirror",
    "without_mirror_image",
]


@dataclass(frozen=True)
class RgbOnlyParams:
    """Thresholds of the RGB-only measurement (see the module docstring).

    Attributes:
        compact_ratio: a blob whose floor-plane far / near range stays below this, and
            whose footprint is not stretched along the line of sight, lies flat.
        stretch: a footprint this many times longer along the line of sight than across it
            is stretched (a standing item's, or a line's).
        flat_slope: the log-log slope of pixel width against floor range: -1 for a flat
            mark of constant width, 0 for an upright item; a blob with a slope below this
            lies flat.
        contact_percentile: the contact range is this percentile of the ranges of the
            columns' lowest pixels (robust to a ragged bottom edge).
        top_touch: a standing blob whose top touches the upper edge of the region (or of
            the image) over this share of its columns is cut there: its height is a lower
            bound (and not tested against the smallest size).
        mirror_ratio: rows below a blob's split that look like the rows above, flipped
            and dimmer than this share of them, are a standing item's mirror image on the
            glossy floor (:func:`without_mirror_image`).
        mirror_fit: how closely they must look like them (the unexplained share of their
            squared brightness).
        min_rows: a blob of fewer rows is too small to tell flat from standing by its
            shape: it is measured as flat (a guess of standing from a few rows moved
            items more than it found: measured, see the module docstring).
        column_share: an upright item's columns span at least this share of its rows
            (median); a thin diagonal stripe's do not: it lies flat.
        min_width: the narrowest item (m): a flat blob narrower than this, or a standing
            one narrower across the line of sight, is a sliver of a painted line or an edge
            (across the line of sight the width is well measured even far away).
        mirror_gap: a standing blob with image rows more than 1 / ``mirror_ratio`` times
            brighter than itself this many rows or fewer above its top is the detached
            reflection of what stands there.
        dark_mirror_step, dark_mirror_fit: a dark blob's rows are cut where its colour
            steps by at least ``dark_mirror_step`` (BGR distance) to a brighter run below,
            the two runs explaining ``dark_mirror_fit`` of the rows' colour variance: a
            dark item's mirror image (:func:`without_dark_mirror`).
        search_distance: the floor is searched this far (m), beyond the working distance:
            a standing item near the working distance is then seen whole, and a far
            item's mirror image (which a low camera sees on the floor far in front of
            the item) is seen together with the item and cut by the item's contact;
            items still count only within ``max_distance``.
    """

    compact_ratio: float = 1.15
    stretch: float = 2.0
    flat_slope: float = -0.6
    contact_percentile: float = 25.0
    top_touch: float = 0.3
    mirror_ratio: float = 0.75
    mirror_fit: float = 0.02
    mirror_gap: int = 3
    min_rows: int = 4
    column_share: float = 0.25
    min_width: float = 0.02
    search_distance: float = 3.5
    dark_mirror_step: float = 8.0
    dark_mirror_fit: float = 0.7

    def __post_init__(self) -> None:
        for name in ("compact_ratio", "stretch"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 1.0):
                raise ValueError(f"{name} = {v}: must be a finite number >= 1")
        if not (math.isfinite(self.flat_slope) and -2.0 <= self.flat_slope <= 0.0):
            raise ValueError(f"flat_slope = {self.flat_slope}: allowed -2 to 0")
        if not (math.isfinite(self.contact_percentile) and 0 <= self.contact_percentile <= 100):
            raise ValueError(f"contact_percentile = {self.contact_percentile}: allowed 0-100")
        if not (math.isfinite(self.top_touch) and 0 < self.top_touch <= 1):
            raise ValueError(f"top_touch = {self.top_touch}: allowed (0, 1]")
        if not (math.isfinite(self.mirror_ratio) and 0 <= self.mirror_ratio <= 1):
            raise ValueError(f"mirror_ratio = {self.mirror_ratio}: allowed 0-1")
        if not (math.isfinite(self.mirror_fit) and 0 <= self.mirror_fit <= 1):
            raise ValueError(f"mirror_fit = {self.mirror_fit}: allowed 0-1")
        if not (math.isfinite(self.min_width) and 0 <= self.min_width < 1):
            raise ValueError(f"min_width = {self.min_width}: allowed 0 to 1 m")
        if not (math.isfinite(self.column_share) and 0 <= self.column_share <= 1):
            raise ValueError(f"column_share = {self.column_share}: allowed 0-1")
        if not 2 <= self.min_rows <= 100:
            raise ValueError(f"min_rows = {self.min_rows}: allowed 2-100")
        if not (math.isfinite(self.dark_mirror_fit) and 0 <= self.dark_mirror_fit <= 1):
            raise ValueError(f"dark_mirror_fit = {self.dark_mirror_fit}: allowed 0-1")
        if not (math.isfinite(self.dark_mirror_step) and self.dark_mirror_step >= 0):
            raise ValueError(f"dark_mirror_step = {self.dark_mirror_step}: must be >= 0")
        if not (math.isfinite(self.search_distance) and self.search_distance > 0):
            raise ValueError(f"search_distance = {self.search_distance}: must be > 0 m")
        if not 1 <= self.mirror_gap <= 50:
            raise ValueError(f"mirror_gap = {self.mirror_gap}: allowed 1-50")


class FloorLimitsLike(Protocol):
    """The floor pipeline's size and reach limits (``FloorParams`` has them all)."""

    @property
    def max_distance(self) -> float: ...
    @property
    def edge_margin(self) -> float: ...
    @property
    def min_size(self) -> float: ...
    @property
    def max_size(self) -> float: ...
    @property
    def min_area_m2(self) -> float: ...
    @property
    def line_aspect(self) -> float: ...
    @property
    def line_length(self) -> float: ...
    @property
    def near_face_max_shift(self) -> float: ...
    @property
    def rgb_only(self) -> RgbOnlyParams: ...


@dataclass(frozen=True)
class FloorLimits:
    """Stand-alone limits with the floor pipeline's defaults (for tests and examples)."""

    max_distance: float = 2.8
    edge_margin: float = 0.15
    min_size: float = 0.03
    max_size: float = 0.45
    min_area_m2: float = 0.0006
    line_aspect: float = 4.0
    line_length: float = 0.25
    near_face_max_shift: float = 0.06
    rgb_only: RgbOnlyParams = RgbOnlyParams()


@dataclass(frozen=True)
class RgbMeasurement:
    """What the image tells of one blob without depth.

    Attributes:
        standing: measured as an upright item (else as lying flat).
        position: (x, y) on the floor in the base frame.
        length_m, width_m: longer and shorter side (standing: of width and height; flat:
            of the floor footprint).
        height_m: height of a standing item; 0 for a flat one.
        points: floor points of the item (N x 3, base frame): its footprint when flat,
            its contact line when standing.
        sight_line: (contact range, min bearing, max bearing) of a standing item, for the
            mirror-image check; None when flat or rejected (a guess from the shape alone is
            not enough to drop another blob as its reflection).
        rejected: why the blob is not an item (``off_floor``, ``cut_by_distance``,
            ``line``, ``too_large``, ``too_small``, ``reflection``), or None; the other
            fields then hold what was measured before (NaN when nothing).
    """

    standing: bool
    position: np.ndarray
    length_m: float
    width_m: float
    height_m: float
    points: np.ndarray
    sight_line: tuple[float, float, float] | None = None
    rejected: str | None = None


def _rejected(reason: str, sight_line: tuple[float, float, float] | None = None
              ) -> RgbMeasurement:
    nan = float("nan")
    return RgbMeasurement(sight_line is not None, np.full(2, nan), nan, nan, nan,
                          np.zeros((0, 3)), sight_line, reason)


def floor_rays(camera: CameraInfo, T_base_cam: Transform) -> tuple[np.ndarray, np.ndarray]:
    """Every pixel's ray direction in the base frame (optical z = 1) and where it meets the
    floor plane z = 0 (NaN for rays that do not go down to it): H x W x 3 each.

    Example:
        >>> from floorsight.geometry.transform import R_LINK_OPTICAL
        >>> cam = CameraInfo.from_fov(40, 30, np.deg2rad(60))
        >>> d, p = floor_rays(cam, Transform(R_LINK_OPTICAL, np.array([0, 0, 0.1])))
        >>> d.shape, bool(np.isnan(p[0, 0, 0])), bool(p[29, 20, 0] > 0)
        ((30, 40, 3), True, True)
    """
    v, u = np.mgrid[0 : camera.height, 0 : camera.width]
    d = pixel_rays(camera, u.ravel(), v.ravel()) @ T_base_cam.R.T
    s = floor_ray_scale(d[:, 2], float(T_base_cam.t[2]))
    pts = T_base_cam.t + d * s[:, None]
    shape = (camera.height, camera.width, 3)
    return d.reshape(shape), pts.reshape(shape)


def _slopes(dirs: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return dirs[..., 2] / np.hypot(dirs[..., 0], dirs[..., 1])


def _edge_slope(dirs: np.ndarray, v: np.ndarray, u: np.ndarray, step: int) -> np.ndarray:
    """Slope of the rays at the pixel edge half a row from (v, u) (step +1: lower edge,
    -1: upper edge), from the rays of that pixel and its neighbour."""
    h = dirs.shape[0]
    s0 = _slopes(dirs[v, u])
    vn = np.clip(v + step, 0, h - 1)
    s1 = _slopes(dirs[vn, u])
    same = vn == v                      # at the image border: extrapolate from inside
    vi = np.clip(v - step, 0, h - 1)
    s1 = np.where(same, 2 * s0 - _slopes(dirs[vi, u]), s1)
    return np.asarray(0.5 * (s0 + s1))


def measure_component(inside: np.ndarray, x0: int, y0: int, points: np.ndarray,
                      dirs: np.ndarray, region: np.ndarray, camera_xyz: np.ndarray,
                      fx: float, limits: FloorLimitsLike, bgr: np.ndarray | None = None
                      ) -> RgbMeasurement:
    """Measure one blob of the floor pipeline without depth, or say why it is rejected.

    Args:
        inside: the blob's mask inside its bounding box (bool, bh x bw).
        x0, y0: the box's top-left corner in the work image.
        points: H x W x 3 floor-plane points of the work image (NaN off the floor).
        dirs: H x W x 3 ray directions in the base frame.
        region: the floor region the blob was searched in (H x W bool).
        camera_xyz: the camera's position in the base frame.
        fx: the work image's focal length in pixels.
        limits: size and reach limits (``FloorParams``) and ``rgb_only`` thresholds.
        bgr: the work image, to find a standing item's mirror image by its brightness
            (attached below it, or detached just below it); None skips that.

    Returns:
        The measurement; ``rejected`` names why it is not an item, if it is not.
    """
    p = limits.rgb_only
    inside = filled(inside)
    value = None
    dark = False
    if bgr is not None:
        box = bgr[y0 : y0 + inside.shape[0], x0 : x0 + inside.shape[1]]
        value = box.max(axis=2)
        dark = _darker_than_beside(inside, x0, y0, bgr)
        inside = without_dark_mirror(inside, box, p) if dark else \
            without_mirror_image(inside, value, p)
    cam_h = float(camera_xyz[2])
    cam_xy = np.asarray(camera_xyz[:2], np.float64)
    bh = inside.shape[0]
    cols = np.flatnonzero(inside.any(axis=0))
    if len(cols) == 0:
        return _rejected("off_floor")
    bottom = bh - 1 - np.argmax(inside[::-1, cols], axis=0)
    top = np.argmax(inside[:, cols], axis=0)
    ub, vb, vt = cols + x0, bottom + y0, top + y0
    s_bottom = _edge_slope(dirs, vb, ub, +1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r_bottom = np.where(s_bottom < 0, cam_h / -s_bottom, np.inf)
    if not np.isfinite(r_bottom).any():
        return _rejected("off_floor")
    r_contact = float(np.percentile(r_bottom, p.contact_percentile))
    if not math.isfinite(r_contact) or r_contact > limits.max_distance - limits.edge_margin:
        return _rejected("cut_by_distance")    # seen whole once the robot is nearer
    vs, us = np.nonzero(inside)
    vs, us = vs + y0, us + x0
    d = dirs[vs, us]
    bearing = contiguous_bearings(np.arctan2(d[:, 1], d[:, 0]))   # even looking backwards
    fp = points[vs, us]
    ok = np.isfinite(fp).all(axis=1)
    rng = np.hypot(fp[:, 0] - cam_xy[0], fp[:, 1] - cam_xy[1])
    if _shape(inside, y0, vs, rng, ok, bearing, r_contact, limits) != "standing":
        return _measure_flat(fp[ok], rng[ok], limits)
    # Standing: a vertical plane at the contact range.
    b_lo, b_hi = (float(b) for b in np.percentile(bearing, [2, 98]))
    sight = (r_contact, b_lo, b_hi)
    if value is not None and bgr is not None and not dark and \
            _hangs_below_brighter(inside, vt, ub, value, bgr, p):
        return _rejected("reflection")
    H = region.shape[0]
    touching = ((vt == 0) | ~region[np.clip(vt - 1, 0, H - 1), ub]).mean() > p.top_touch
    slant = math.hypot(r_contact, cam_h)
    width = (b_hi - b_lo) * r_contact + slant / fx
    s_top = float(np.percentile(_edge_slope(dirs, vt, ub, -1), 75))   # near its highest
    height = max(0.0, cam_h + r_contact * s_top)   # a lower bound when cut at the top
    length, short = max(width, height), min(width, height)
    if length >= limits.line_length and length >= limits.line_aspect * max(short, 1e-3):
        return _rejected("line")
    if length > limits.max_size:
        return _rejected("too_large")
    if width < p.min_width or (not touching and (
            length < limits.min_size or length * short < limits.min_area_m2)):
        return _rejected("too_small")
    b_mid = 0.5 * (b_lo + b_hi)
    r_item = r_contact + min(short / 2, limits.near_face_max_shift)
    pos = cam_xy + r_item * np.array([math.cos(b_mid), math.sin(b_mid)])
    b_bottom = _bearing_of(dirs, vb, ub)
    contact = np.column_stack([cam_xy[0] + r_bottom * np.cos(b_bottom),
                               cam_xy[1] + r_bottom * np.sin(b_bottom), np.zeros(len(vb))])
    contact = contact[np.isfinite(contact).all(axis=1)]
    return RgbMeasurement(True, pos, length, short, height, contact, sight)


def _hangs_below_brighter(inside: np.ndarray, vt: np.ndarray, ub: np.ndarray,
                          value: np.ndarray, bgr: np.ndarray, p: RgbOnlyParams) -> bool:
    """Whether a standing blob is the detached mirror image of what stands just above it:
    some row within ``mirror_gap`` rows above its top is, over its columns, brighter than
    the blob by more than 1 / ``mirror_ratio`` (a real item has the darker floor behind
    it; its reflection has the item itself above it)."""
    best = 0.0
    for g in range(1, p.mirror_gap + 1):
        v = vt - g
        on = v >= 0
        if on.mean() < 0.5:
            break
        best = max(best, float(bgr[v[on], ub[on]].max(axis=1).mean()))
    return float(np.median(value[inside])) < p.mirror_ratio * best


def _darker_than_beside(inside: np.ndarray, x0: int, y0: int, bgr: np.ndarray,
                        share: float = 0.9, margin: int = 2) -> bool:
    """Whether a blob is dark: ``share`` of its pixels darker (HSV value) than the median of
    the pixels around it (its box grown by ``margin``, the blob left out: the floor)."""
    h, w = inside.shape
    H, W = bgr.shape[:2]
    ya, yb = max(0, y0 - margin), min(H, y0 + h + margin)
    xa, xb = max(0, x0 - margin), min(W, x0 + w + margin)
    around = bgr[ya:yb, xa:xb].max(axis=2)
    blob = np.zeros(around.shape, bool)
    blob[y0 - ya : y0 - ya + h, x0 - xa : x0 - xa + w] = inside
    beside = around[~blob]
    if len(beside) < 5:
        return False
    return float(np.mean(around[blob] < np.median(beside))) >= share


def without_dark_mirror(inside: np.ndarray, box: np.ndarray, params: RgbOnlyParams
                        ) -> np.ndarray:
    """A dark blob without the mirror image of a dark standing item.

    A dark item's reflection on a glossy floor is about as dark as the item, so the
    flipped-and-dimmer test of :func:`without_mirror_image` cannot find it; but it is a
    blend of the item and the floor, so it is brighter than the item and of another colour:
    the blob's rows fall into two runs, the item above and its reflection below. The split
    is the row that best cuts the rows' mean colours into two runs (least squares, the
    item at least a third of the blob; the top and bottom rows, which blend with the
    floor, left out); it is taken when the two runs explain at least
    ``dark_mirror_fit`` of the rows' colour variance, the lower run is brighter and at
    least ``dark_mirror_step`` away in colour (BGR distance), and the change is a step:
    the rows either side of the split differ by at least half of that (a gradient, such as
    a sheen brightening down a flat dark wrapper, is not cut).

    Args:
        inside: the blob's mask in its box (bool).
        box: the BGR image in the same box.
        params: ``dark_mirror_step`` and ``dark_mirror_fit``.

    Returns:
        The mask, the mirror rows removed (the same array when there is no mirror image).

    Example:
        >>> m = np.ones((10, 3), bool)
        >>> box = np.zeros((10, 3, 3), np.uint8)
        >>> box[:5] = (12, 17, 25); box[5:] = (26, 26, 30)    # a dark can, its reflection
        >>> without_dark_mirror(m, box, RgbOnlyParams()).sum(axis=1).tolist()
        [3, 3, 3, 3, 3, 0, 0, 0, 0, 0]
    """
    n = inside.sum(axis=1)
    have = np.flatnonzero(n)[1:-1]              # the top and bottom rows blend with the floor
    rows = len(have)
    if rows < 4:
        return inside
    sums = np.einsum("rc,rck->rk", inside.astype(np.float64), box.astype(np.float64))
    mean = sums[have] / n[have, None]                    # rows x 3, mean colour per row
    total = float(((mean - mean.mean(axis=0)) ** 2).sum())
    if total <= 0:
        return inside
    # two-run cost of every split k (upper run rows [0, k)) from running sums
    ks = np.arange(max(2, -(-rows // 3)), rows - 1)
    if len(ks) == 0:
        return inside
    c1 = np.cumsum(mean, axis=0)
    c2 = np.cumsum((mean * mean).sum(axis=1))
    s_up, s_lo = c1[ks - 1], c1[-1] - c1[ks - 1]
    cost = c2[-1] - (s_up * s_up).sum(axis=1) / ks - (s_lo * s_lo).sum(axis=1) / (rows - ks)
    i = int(np.argmin(cost))
    best_k = int(ks[i])
    if 1.0 - float(cost[i]) / total < params.dark_mirror_fit:
        return inside
    up, lo = s_up[i] / best_k, s_lo[i] / (rows - best_k)
    apart = float(np.linalg.norm(lo - up))
    if not (lo.max() > up.max() and apart >= params.dark_mirror_step):
        return inside
    # a step, not a gradient (a sheen brightening down a flat wrapper): the rows either
    # side of the split already differ by at least half the two runs' difference
    jump = float(np.linalg.norm(mean[best_k + 1] - mean[best_k - 1]))
    if jump < 0.5 * apart:
        return inside
    out = inside.copy()
    out[have[best_k]:] = False
    return out


def filled(inside: np.ndarray) -> np.ndarray:
    """The blob filled down each column from its top to its bottom pixel (a large item's
    middle can match the local floor median and drop out of the brightness cue; its
    outline is what is measured).

    Example:
        >>> m = np.ones((5, 5), bool); m[1:4, 2] = False
        >>> bool(filled(m)[2, 2])
        True
    """
    rows = np.arange(inside.shape[0])[:, None]
    top = np.argmax(inside, axis=0)
    bottom = inside.shape[0] - 1 - np.argmax(inside[::-1], axis=0)
    out: np.ndarray = (rows >= top) & (rows <= bottom) & inside.any(axis=0)
    return out


def without_mirror_image(inside: np.ndarray, value: np.ndarray, params: RgbOnlyParams
                         ) -> np.ndarray:
    """The blob without the mirror image of a standing item on a glossy floor.

    A standing item's reflection hangs below its contact row, flipped and dimmer: row
    ``k + i`` below the contact looks like row ``k - 1 - i`` above it, times the floor's
    reflectance. The split ``k`` is where the rows' mean brightness below best matches
    the rows above, flipped and scaled (least squares); it is taken when the scale is
    below ``mirror_ratio`` and the match leaves less than ``mirror_fit`` of the rows'
    brightness unexplained. A flat item has no such flipped, dimmer copy.

    Args:
        inside: the blob's mask in its box (bool).
        value: the brightness (HSV value) in the same box.
        params: ``mirror_ratio`` and ``mirror_fit``.

    Returns:
        The mask, the mirror rows removed (the same array when there is no mirror image).

    Example:
        >>> m = np.ones((8, 3), bool)
        >>> v = np.array([200, 180, 150, 120, 60, 75, 90, 100])[:, None].repeat(3, 1)
        >>> without_mirror_image(m, v, RgbOnlyParams()).sum(axis=1).tolist()
        [3, 3, 3, 3, 0, 0, 0, 0]
    """
    n = inside.sum(axis=1).astype(np.float64)
    rows = len(n)
    if np.count_nonzero(n) < 4:
        return inside
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = np.where(inside, value, 0).sum(axis=1) / n          # NaN for empty rows
    best, best_k = params.mirror_fit, -1
    for k in range(2, rows - 1):
        if 2 * k < rows - k:
            continue                     # the reflection is no longer than twice the item
        L = min(k, rows - k)
        up, lo = mu[k - 1 :: -1][:L], mu[k : k + L]
        ok = np.isfinite(up) & np.isfinite(lo)
        if ok.sum() < 2:
            continue
        up, lo = up[ok], lo[ok]
        alpha = float(up @ lo) / max(float(up @ up), 1e-9)
        if not alpha < params.mirror_ratio:
            continue
        err = float(((lo - alpha * up) ** 2).sum()) / max(float(lo @ lo), 1e-9)
        if err < best:
            best, best_k = err, k
    if best_k < 0:
        return inside
    out = inside.copy()
    out[best_k:] = False
    return out


def _bearing_of(dirs: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Bearing (rad, base frame) of the rays of pixels (v, u)."""
    d = dirs[v, u]
    return np.asarray(np.arctan2(d[..., 1], d[..., 0]))


def _shape(inside: np.ndarray, y0: int, vs: np.ndarray, rng: np.ndarray, ok: np.ndarray,
           bearing: np.ndarray, r_contact: float, limits: FloorLimitsLike) -> str:
    """``flat`` when a blob's footprint is compact or its pixel width falls with range like
    a flat mark's, ``standing`` when it keeps its width, ``unsure`` with too few rows or
    too little change of range to tell."""
    p = limits.rgb_only
    if ok.mean() < 0.9:
        return "standing"                  # part of it never meets the floor: upright
    r_far = float(np.percentile(rng[ok], 95))
    b_lo, b_hi = np.percentile(bearing, [5, 95])
    across = max(float(b_hi - b_lo) * r_contact, 1e-3)
    along = r_far - r_contact
    if r_far / r_contact < p.compact_ratio and along < p.stretch * across:
        return "flat"
    # An upright item's columns each span most of its rows; a thin diagonal stripe's (a
    # painted line seen at an angle) span a few of them.
    cols = inside.any(axis=0)
    col_top = np.argmax(inside, axis=0)[cols]
    col_bottom = inside.shape[0] - 1 - np.argmax(inside[::-1], axis=0)[cols]
    n_rows = int(inside.any(axis=1).sum())
    if float(np.median(col_bottom - col_top + 1)) < p.column_share * n_rows:
        return "flat"
    # Pixel width (extent, so that holes do not count) against floor range, row by row.
    have = inside.any(axis=1)
    first = np.argmax(inside, axis=1)
    last = inside.shape[1] - 1 - np.argmax(inside[:, ::-1], axis=1)
    n_row = (last - first + 1)[have].astype(float)
    rv = vs - y0
    sums = np.bincount(rv, weights=np.where(ok, rng, 0.0), minlength=inside.shape[0])
    cnts = np.bincount(rv, weights=ok.astype(float), minlength=inside.shape[0])
    with np.errstate(divide="ignore", invalid="ignore"):
        r_row = (sums / cnts)[have]
    good = np.isfinite(r_row) & (r_row > 0)
    if good.sum() < p.min_rows:
        return "unsure"
    lr, ln = np.log(r_row[good]), np.log(n_row[good])
    if float(np.ptp(lr)) < 0.1:
        return "unsure"
    return "flat" if float(np.polyfit(lr, ln, 1)[0]) < p.flat_slope else "standing"


def _measure_flat(fp: np.ndarray, rng: np.ndarray, limits: FloorLimitsLike
                  ) -> RgbMeasurement:
    """A flat blob: its floor-plane footprint, as with depth."""
    import cv2

    if len(fp) < 3:
        return _rejected("off_floor")
    if float(rng.max()) > limits.max_distance - limits.edge_margin:
        return _rejected("cut_by_distance")
    (_, _), (a, b), _ = cv2.minAreaRect(fp[:, :2].astype(np.float32))
    length, width = float(max(a, b)), float(min(a, b))
    if length >= limits.line_length and length >= limits.line_aspect * max(width, 1e-3):
        return _rejected("line")
    if length > limits.max_size:
        return _rejected("too_large")
    if length < limits.min_size or length * width < limits.min_area_m2 \
            or width < limits.rgb_only.min_width:
        return _rejected("too_small")
    pos = np.median(fp[:, :2], axis=0).astype(np.float64)
    return RgbMeasurement(False, pos, length, width, 0.0, fp.astype(np.float64))


def standing_box_mask(camera: CameraInfo, T_base_cam: Transform, centre: tuple[float, float],
                      size: float, height: float) -> np.ndarray:
    """The image mask of an upright square box (``size`` wide and deep, ``height`` tall)
    standing on the floor at ``centre`` (base frame): for tests and examples.

    Args:
        camera: the camera model (pinhole).
        T_base_cam: the camera mount (optical frame -> base).
        centre: (x, y) of the box's footprint centre in the base frame (m).
        size: its width and depth (m).
        height: its height (m).

    Returns:
        H x W bool mask of the box's silhouette (the convex hull of its corners).

    Example:
        >>> from floorsight.geometry.transform import R_LINK_OPTICAL
        >>> cam = CameraInfo.from_fov(80, 60, np.deg2rad(60))
        >>> m = standing_box_mask(cam, Transform(R_LINK_OPTICAL, np.array([0, 0, 0.1])),
        ...                       (1.0, 0.0), 0.1, 0.1)
        >>> m.dtype == bool and 10 < int(m.sum()) < 300
        True
    """
    import cv2

    cx, cy = centre
    s = size / 2
    corners = np.array([[cx + dx, cy + dy, z] for dx in (-s, s) for dy in (-s, s)
                        for z in (0.0, height)])
    uv = project(camera, T_base_cam.inverse().apply(corners))
    hull = cv2.convexHull(np.round(uv).astype(np.int32))
    mask = np.zeros((camera.height, camera.width), np.uint8)
    cv2.fillConvexPoly(mask, hull, 1)
    return mask.astype(bool)
