"""The floor found from the picture alone (no depth, no camera mount), and litter on it.

A robot's camera looks down at the floor, so the bottom of the picture is floor. The floor's
colour is taken from there (the median Lab colour of the bottom rows); the floor region is
every pixel of about that colour, with no strong edge, connected to the bottom of the image
(region growing, 4-connected). Walls, bins and doors are cut off by their colour or by the
edge where they meet the floor (a baseboard is dark, a white wall is bluer than a beige
floor).

Things lying on the floor are holes in that region or notches in its top edge. A closing of
the region with a disc (``close_frac`` of the image width) fills holes and notches narrower
than the disc but leaves a straight wall-floor edge where it is: the filled region is the
*floor extent* (``hull``), and what is in the extent but not floor colour is a candidate. An
item lying against a wall or baseboard is a notch that opens onto the wall: it is found by
its contrast to the local background (brighter, darker or more coloured than the median of
its surroundings) where its bottom edge touches the floor. Such an item is found by its
foot; its sides (vertical edges) are followed up to give its whole box
(:func:`upright_top`), and parts of one thing (a can split by its print) are joined.

Example:
    >>> import numpy as np, cv2
    >>> img = np.zeros((120, 160, 3), np.uint8)
    >>> img[:50] = (235, 235, 235)                      # white wall
    >>> img[50:] = (150, 175, 195)                      # beige floor
    >>> _ = cv2.rectangle(img, (70, 85), (80, 100), (160, 40, 20), -1)   # a blue can
    >>> region = floor_region(img)
    >>> int(region.floor[110, 20]), int(region.floor[20, 20]), int(region.floor[90, 75])
    (1, 0, 0)
    >>> int(region.hull[90, 75])                         # the can's hole is in the extent
    1
    >>> [(round(c.blob.cx), round(c.blob.cy)) for c in litter_on_floor(img, region)]
    [(75, 92)]
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.vision.blobs import Blob, find_blobs
from floorsight.vision.validate import require_bgr


@dataclass(frozen=True)
class FloorRegionParams:
    """Parameters of the photo-alone floor and litter search (fractions of the image).

    Attributes:
        work_width: the search runs at this width (kept if the image is smaller).
        seed_rows: the bottom fraction of the rows whose median colour is the floor's.
        seed_share: floor regions hold at least this share of the bottom rows that the
            largest region holds.
        chroma_tol: Lab (a, b) distance to the floor colour still taken as floor.
        lightness_tol: Lab L distance to the floor colour still taken as floor.
        edge_tol: grey-level gradient (per pixel) that stops the region growing.
        close_frac: disc diameter of the closing that fills holes and notches.
        contrast: a candidate's pixels differ from the local background (median filter over
            ``background_frac`` of the width) by this much grey level, or by this much
            Lab chroma from the floor.
        colour_contrast: Lab (a, b) distance to the floor colour of a coloured thing.
        min_area_frac / max_area_frac: a candidate's area in fractions of the image area.
        max_aspect: longer candidates (lines along the baseboard, door frames) are rejected.
        min_edge_frac: a thing has an outline and print: at least this fraction of a
            candidate's pixels lie on a strong edge (gradient above ``edge_tol``); a floor
            reflection, a shade or a worn patch does not.
        floor_share: a candidate lies on the floor when floor makes up this share of the
            band around its bottom edge (or the floor extent holds its bottom row).
        min_floor_frac: below this much floor in the picture there is no floor to search.
        upright_reach: an upright item (a can, a bottle) standing against a wall is found
            by its foot on the floor; its sides, vertical edges, are followed up to this
            many times its found height to give its whole box (0: not followed). Not for
            a part more than twice as wide as high (a lying thing); the size and shape
            limits above apply to the part found, not to the grown box.
    """

    work_width: int = 256
    seed_rows: float = 0.1
    seed_share: float = 0.5
    chroma_tol: float = 5.0
    lightness_tol: float = 45.0
    edge_tol: float = 20.0
    close_frac: float = 0.12
    background_frac: float = 0.12
    contrast: float = 30.0
    colour_contrast: float = 12.0
    min_area_frac: float = 2e-4
    max_area_frac: float = 0.03
    max_aspect: float = 4.0
    min_edge_frac: float = 0.35
    min_floor_frac: float = 0.05
    floor_share: float = 0.25
    upright_reach: float = 4.0

    def __post_init__(self) -> None:
        for name in ("chroma_tol", "lightness_tol", "edge_tol", "close_frac", "contrast",
                     "colour_contrast",
                     "max_aspect", "background_frac"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InvalidParameterError(f"FloorRegionParams.{name} = {v!r}: must be > 0")
        if not 0 < self.seed_rows < 1:
            raise InvalidParameterError(f"FloorRegionParams.seed_rows = {self.seed_rows!r}: "
                                        "must be between 0 and 1")
        if not (np.isfinite(self.upright_reach) and self.upright_reach >= 0):
            raise InvalidParameterError(f"FloorRegionParams.upright_reach = "
                                        f"{self.upright_reach!r}: must be >= 0")
        if self.work_width < 16:
            raise InvalidParameterError(f"FloorRegionParams.work_width = {self.work_width}: "
                                        "at least 16")


@dataclass(frozen=True)
class FloorRegion:
    """The floor of a picture, at the picture's own size.

    Attributes:
        floor: 0/1 mask of floor-coloured pixels connected to the bottom of the image.
        hull: 0/1 mask of the floor's extent (``floor`` with its holes and notches filled).
        floor_lab: the floor's median Lab colour (OpenCV 8-bit scale).
        top: per column, the row of the extent's top edge (the image height where a column
            has no floor).
    """

    floor: np.ndarray
    hull: np.ndarray
    floor_lab: tuple[float, float, float]
    top: np.ndarray

    @property
    def fraction(self) -> float:
        """Fraction of the picture that is floor extent."""
        return float(self.hull.mean())


@dataclass(frozen=True)
class FloorCandidate:
    """A thing on the floor: its blob (full-image pixels) and what found it.

    ``cue`` is ``hole`` (not floor colour, inside the floor's extent), ``bright``, ``dark``
    or ``colour`` (against its surroundings, touching the floor).
    """

    blob: Blob
    cue: str


def _work_image(bgr: np.ndarray, width: int) -> tuple[np.ndarray, float]:
    H, W = bgr.shape[:2]
    scale = min(1.0, width / W)
    if scale >= 1.0:
        return bgr, 1.0
    size = (max(2, round(W * scale)), max(2, round(H * scale)))
    return cv2.resize(bgr, size, interpolation=cv2.INTER_AREA), scale


def _disc(d: int) -> np.ndarray:
    d = max(3, d | 1)
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (d, d))


def _region_at_work_size(small: np.ndarray, p: FloorRegionParams
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(floor, hull, floor Lab) at work size."""
    h, w = small.shape[:2]
    lab = _lab(cv2.GaussianBlur(small, (5, 5), 0))
    y0 = min(h - 1, int(h * (1 - p.seed_rows)))
    x0, x1 = int(w * 0.1), max(int(w * 0.9), int(w * 0.1) + 1)
    med = np.median(lab[y0:, x0:x1].reshape(-1, 3), axis=0)
    grey = lab[..., 0]
    gx = cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3)
    grad = np.hypot(gx, gy) / 4.0
    smooth = grad < p.edge_tol
    like = _like(lab, med, p) & smooth
    _, labels = cv2.connectedComponents(like.astype(np.uint8), connectivity=4)
    # The floor is the region that holds most of the bottom rows (a wall that reaches the
    # bottom corner of the picture is a region of its own behind its baseboard).
    ids, counts = np.unique(labels[y0:, :], return_counts=True)
    keep = ids[(ids > 0) & (counts >= p.seed_share * counts[ids > 0].max(initial=0))]
    floor: np.ndarray = np.isin(labels, keep).astype(np.uint8)
    floor = cv2.morphologyEx(floor, cv2.MORPH_OPEN, _disc(3))
    hull = cv2.morphologyEx(floor, cv2.MORPH_CLOSE, _disc(round(p.close_frac * w)))
    hull = _fill_holes(hull)
    return floor, hull, med


def _lab(bgr: np.ndarray) -> np.ndarray:
    """Lab in float on OpenCV's 8-bit scale (L 0-255, a and b 128 for grey), unrounded:
    the floor's colour spread is a few units, which 8-bit rounding would quantise."""
    lab: np.ndarray = cv2.cvtColor(bgr.astype(np.float32) / 255.0, cv2.COLOR_BGR2Lab).astype(
        np.float32, copy=False)
    lab[..., 0] *= 255.0 / 100.0
    lab[..., 1:] += 128.0
    return lab


def _like(lab: np.ndarray, ref: np.ndarray, p: FloorRegionParams) -> np.ndarray:
    chroma = np.hypot(lab[..., 1] - ref[1], lab[..., 2] - ref[2])
    return (chroma < p.chroma_tol) & (np.abs(lab[..., 0] - ref[0]) < p.lightness_tol)


def _fill_holes(mask: np.ndarray) -> np.ndarray:
    """``mask`` (0/1) with every hole not connected to the image border filled."""
    h, w = mask.shape
    flood = np.zeros((h + 2, w + 2), np.uint8)
    flood[1:-1, 1:-1] = mask
    outside = flood.copy()
    cv2.floodFill(outside, None, (0, 0), 2)
    holes = outside[1:-1, 1:-1] == 0
    out = mask.copy()
    out[holes] = 1
    return out


def _column_top(hull: np.ndarray) -> np.ndarray:
    h = hull.shape[0]
    has = hull.any(axis=0)
    top = np.where(has, hull.argmax(axis=0), h)
    return top.astype(np.int32)


def floor_region(bgr: np.ndarray, params: FloorRegionParams = FloorRegionParams()
                 ) -> FloorRegion:
    """The floor of a photo taken by a camera looking down at it (see the module doc).

    Raises:
        InvalidImageError: not a BGR image.
    """
    require_bgr(bgr, "colour image")
    H, W = bgr.shape[:2]
    small, _ = _work_image(bgr, params.work_width)
    floor, hull, med = _region_at_work_size(small, params)
    if small.shape[:2] != (H, W):
        floor = cv2.resize(floor, (W, H), interpolation=cv2.INTER_NEAREST)
        hull = cv2.resize(hull, (W, H), interpolation=cv2.INTER_NEAREST)
    return FloorRegion(floor, hull, (float(med[0]), float(med[1]), float(med[2])),
                       _column_top(hull))


def litter_cues(bgr: np.ndarray, region: FloorRegion,
                params: FloorRegionParams = FloorRegionParams()) -> dict[str, np.ndarray]:
    """Candidate pixel masks (0/1, full size) by cue: ``hole``, ``bright``, ``dark``,
    ``colour``; only those inside the floor's extent or just above its top edge.

    Args:
        bgr: the photo.
        region: its floor (:func:`floor_region`).
        params: the thresholds.

    Returns:
        Cue name -> uint8 mask of the photo's size.
    """
    H, W = bgr.shape[:2]
    small, scale = _work_image(bgr, params.work_width)
    h, w = small.shape[:2]
    floor = cv2.resize(region.floor, (w, h), interpolation=cv2.INTER_NEAREST)
    hull = cv2.resize(region.hull, (w, h), interpolation=cv2.INTER_NEAREST)
    lab = cv2.cvtColor(cv2.GaussianBlur(small, (3, 3), 0), cv2.COLOR_BGR2Lab)
    grey = lab[..., 0]
    bg = cv2.medianBlur(grey, max(3, round(params.background_frac * w) | 1))
    diff = grey.astype(np.int16) - bg.astype(np.int16)
    la = lab[..., 1].astype(np.float32) - region.floor_lab[1]
    lb = lab[..., 2].astype(np.float32) - region.floor_lab[2]
    chroma = np.hypot(la, lb)
    # Just above the extent's top edge: where an item against a wall stands.
    reach = max(3, round(0.1 * h) | 1)
    near = cv2.dilate(hull, np.ones((reach, 3), np.uint8), anchor=(1, 0))
    hole = (hull > 0) & (floor == 0)
    strong = diff.astype(np.float32)
    cues = {
        "hole": hole,
        "bright": (strong > params.contrast) & (near > 0),
        "dark": (strong < -params.contrast) & (near > 0) & (hull > 0),
        "colour": (chroma > params.colour_contrast) & (near > 0),
    }
    out = {}
    for k, v in cues.items():
        m = v.astype(np.uint8)
        out[k] = cv2.resize(m, (W, H), interpolation=cv2.INTER_NEAREST) if scale < 1 else m
    return out


def _gradient(bgr: np.ndarray, params: FloorRegionParams
              ) -> tuple[np.ndarray, np.ndarray, float]:
    """(gradient magnitude per pixel, x gradient, work scale), at work size."""
    small, scale = _work_image(bgr, params.work_width)
    grey = cv2.cvtColor(small, cv2.COLOR_BGR2Lab)[..., 0].astype(np.float32)
    gx = cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3) / 4.0
    gy = cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3) / 4.0
    return np.hypot(gx, gy), gx, scale


def _strong(g: np.ndarray, params: FloorRegionParams) -> np.ndarray:
    return (g > params.edge_tol).astype(np.uint8)


def _vertical(g: np.ndarray, gx: np.ndarray, params: FloorRegionParams) -> np.ndarray:
    # |gx| >= 2 |gy|, i.e. gx^2 * 1.25 >= g^2: within about 27 degrees of vertical
    return ((g > params.edge_tol) & (np.abs(gx) * np.sqrt(1.25) >= g)).astype(np.uint8)


def _full_size(mask: np.ndarray, scale: float, shape: tuple[int, ...]) -> np.ndarray:
    H, W = shape[:2]
    return cv2.resize(mask, (W, H), interpolation=cv2.INTER_NEAREST) if scale < 1 else mask


def edge_mask(bgr: np.ndarray, params: FloorRegionParams = FloorRegionParams()) -> np.ndarray:
    """0/1 mask (full size) of strong edges: grey gradient above ``edge_tol`` at work size."""
    g, _, scale = _gradient(bgr, params)
    return _full_size(_strong(g, params), scale, bgr.shape)


def vertical_edge_mask(bgr: np.ndarray, params: FloorRegionParams = FloorRegionParams()
                       ) -> np.ndarray:
    """0/1 mask at work size of strong edges within about 27 degrees of vertical (the x
    gradient at least twice the y gradient): the sides of upright things, not the
    baseboard's lines."""
    g, gx, _ = _gradient(bgr, params)
    return _vertical(g, gx, params)


def upright_top(vertical: np.ndarray, box: tuple[int, int, int, int], reach: float,
                max_gap: int = 3) -> int:
    """The top row of an upright thing whose lower part is ``box``: its left and right
    sides are vertical edges within 30 % of its width (at least a pixel) of the box's first
    and last columns; each is followed up from the box until it has been missing for more
    than ``max_gap`` rows, and the thing ends where the shorter one does.

    Args:
        vertical: a :func:`vertical_edge_mask` (0/1), in the pixels of ``box``.
        box: ``(x, y, w, h)`` of the part found.
        reach: the sides are followed at most this many times ``h`` up.
        max_gap: rows a side may be missing and still go on.

    Returns:
        The top row; ``y`` when a side does not go on above the box, when both still go
        on ``reach`` times ``h`` up (a wall's lines, a door's frame: not a thing's sides),
        or when the box is less than 4 pixels wide (too narrow to tell two sides apart).

    Example:
        >>> v = np.zeros((40, 20), np.uint8); v[5:30, 4] = v[5:30, 12] = 1
        >>> upright_top(v, (4, 24, 9, 6), reach=4.0)    # the sides go on up to row 5
        5
        >>> upright_top(v, (4, 24, 9, 6), reach=1.0)   # still going on 6 rows up: a wall's
        24
        >>> v[8:20, 12] = 0                              # the right side ends at row 20
        >>> upright_top(v, (4, 24, 9, 6), reach=4.0)
        20
    """
    x, y, w, h = box
    W = vertical.shape[1]
    if w < 4:
        return y
    tol = max(1, round(0.3 * w))
    left = np.asarray(vertical[:, max(0, x - tol) : x + tol + 1].any(axis=1))
    right = np.asarray(vertical[:, max(0, x + w - 1 - tol) : min(W, x + w + tol)].any(axis=1))
    seen = [y, y]
    for row in range(y - 1, max(-1, y - 1 - round(reach * h)), -1):
        for k, side in enumerate((left, right)):
            if side[row] and seen[k] - row <= max_gap + 1:
                seen[k] = row
        if max(seen) - row > max_gap:
            return max(seen)
    return y                    # both sides go on past the reach: not a thing's


def litter_on_floor(bgr: np.ndarray, region: FloorRegion | None = None,
                    params: FloorRegionParams = FloorRegionParams()) -> list[FloorCandidate]:
    """Things lying on the floor of a photo: the candidates of :func:`litter_cues`, cleaned,
    joined, and kept when they touch the floor and have an item's size and shape.

    Args:
        bgr: the photo.
        region: its floor (found here when None).
        params: the thresholds.

    Returns:
        The kept candidates, in the photo's pixels.
    """
    if region is None:
        region = floor_region(bgr, params)
    return litter_candidates(bgr, region, litter_cues(bgr, region, params), params)[0]


def _on_floor(region: FloorRegion, inside: np.ndarray, x: int, y: int, s: float,
              share: float) -> bool:
    """Whether a thing (mask ``inside`` of its box at (x, y)) lies on the floor: the floor
    extent holds its bottom row, its lower half touches floor within 5 work pixels, or
    floor makes up ``share`` of the band under its bottom edge (a third of its height deep,
    where a shadow or the dark line where it meets the floor may lie)."""
    H, W = region.hull.shape
    h, w = inside.shape
    if region.hull[y + h - 1, x : x + w].any():
        return True
    r = max(1, round(5 * s))
    x0, y0 = max(0, x - r), y + h // 2
    win = region.floor[y0 : min(H, y + h + r), x0 : min(W, x + w + r)]
    low = np.zeros(win.shape, np.uint8)
    part = inside[h // 2 :].astype(np.uint8)
    low[: part.shape[0], x - x0 : x - x0 + w] = part[: win.shape[0]]
    if (cv2.dilate(low, _disc(2 * r)) & win).any():
        return True
    gap = max(r, round(0.3 * h))
    band = region.floor[min(H, y + h) : min(H, y + h + gap), x : x + w]
    return band.size > 0 and float(band.mean()) >= share


def litter_candidates(bgr: np.ndarray, region: FloorRegion, cues: dict[str, np.ndarray],
                      params: FloorRegionParams = FloorRegionParams()
                      ) -> tuple[list[FloorCandidate], np.ndarray, dict[str, int]]:
    """The kept candidates from the cue masks.

    Args:
        bgr: the photo.
        region: its floor.
        cues: the cue masks of :func:`litter_cues`.
        params: the thresholds.

    Returns:
        (kept candidates, their mask, rejected counts by reason).
    """
    H, W = bgr.shape[:2]
    rejected = {"no_floor": 0, "too_small": 0, "too_large": 0, "elongated": 0,
                "off_floor": 0, "no_edges": 0, "cut_by_border": 0}
    final = np.zeros((H, W), np.uint8)
    if region.fraction < params.min_floor_frac:
        rejected["no_floor"] += 1
        return [], final, rejected
    any_cue = np.zeros((H, W), np.uint8)
    for v in cues.values():
        any_cue |= v
    s = max(1.0, W / params.work_width)
    k = _disc(round(3 * s))
    m = cv2.morphologyEx(any_cue * 255, cv2.MORPH_OPEN, k)
    m = cv2.morphologyEx(m, cv2.MORPH_CLOSE, _disc(round(5 * s)))
    g, gx, gscale = _gradient(bgr, params)        # one gradient for both edge masks
    edges = _full_size(_strong(g, params), gscale, bgr.shape)
    out: list[FloorCandidate] = []
    for blob in find_blobs(m, min_area=1.0):
        x, y, bw, bh = blob.bbox
        inside = m[y : y + bh, x : x + bw] > 0
        if x == 0 or y == 0 or x + bw >= W:
            rejected["cut_by_border"] += 1     # a wall or door entering the picture
            continue
        if blob.area < params.min_area_frac * H * W:
            rejected["too_small"] += 1
            continue
        if blob.area > params.max_area_frac * H * W:
            rejected["too_large"] += 1
            continue
        (_, _), (a, b), _ = cv2.minAreaRect(blob.contour.astype(np.float32))
        if max(a, b) > params.max_aspect * max(min(a, b), 1.0):
            rejected["elongated"] += 1
            continue
        if not _on_floor(region, inside, x, y, s, params.floor_share):
            rejected["off_floor"] += 1
            continue
        if float(edges[y : y + bh, x : x + bw][inside].mean()) < params.min_edge_frac:
            rejected["no_edges"] += 1
            continue
        votes = {c: int(v[y : y + bh, x : x + bw][inside].sum()) for c, v in cues.items()}
        out.append(FloorCandidate(blob, max(votes, key=lambda c: votes[c])))
    masks = [_filled(c.blob, (H, W)) for c in out]
    grown = [False] * len(out)
    if params.upright_reach > 0 and out:
        vertical = _vertical(g, gx, params)
        for i, c in enumerate(out):
            x, y, bw, bh = c.blob.bbox
            if bh < 0.5 * bw:
                continue        # more than twice as wide as high: a lying thing, whole
            box = (int(x / s), int(y / s), max(1, round(bw / s)), max(1, round(bh / s)))
            t = upright_top(vertical, box, params.upright_reach)
            if t >= box[1]:
                continue
            top = min(y, round(t * s))
            # Up to the picture's top, or longer than a thing is, the sides are a wall's.
            if top > 0 and y + bh - top <= params.max_aspect * bw:
                masks[i][top:y, x : x + bw] = 1
                grown[i] = True
    out, masks = _join_parts(out, masks, grown, params.max_aspect)
    for mask in masks:
        final[mask > 0] = 255
    return out, final, rejected


def _filled(blob: Blob, shape: tuple[int, int]) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    cv2.drawContours(mask, [blob.contour.reshape(-1, 1, 2)], -1, 1, -1)
    return mask


def _box_of(mask: np.ndarray) -> tuple[int, int, int, int]:
    x, y, w, h = cv2.boundingRect(cv2.findNonZero(mask))
    return x, y, w, h


def _join_parts(cands: list[FloorCandidate], masks: list[np.ndarray], grown: list[bool],
                max_aspect: float) -> tuple[list[FloorCandidate], list[np.ndarray]]:
    """Candidates that are parts of one thing joined: their boxes share at least half the
    narrower one's columns and overlap or lie within 30 % of the shorter one's height of each
    other (a can split by its print into an upper and a lower part), and the joined box is
    no longer than ``max_aspect`` times its width. The blob of a joined or ``grown`` thing
    is the union's (:func:`_blob_of`); its cue is its largest part's."""
    boxes = [_box_of(m) for m in masks]
    group = list(range(len(cands)))

    def root(i: int) -> int:
        while group[i] != i:
            i = group[i]
        return i

    for i, (xi, yi, wi, hi) in enumerate(boxes):
        for j in range(i):
            xj, yj, wj, hj = boxes[j]
            cols = min(xi + wi, xj + wj) - max(xi, xj)
            rows_apart = max(yi, yj) - min(yi + hi, yj + hj)
            tall = max(yi + hi, yj + hj) - min(yi, yj)
            wide = max(xi + wi, xj + wj) - min(xi, xj)
            if (cols >= 0.5 * min(wi, wj) and rows_apart <= 0.3 * min(hi, hj)
                    and tall <= max_aspect * wide):
                group[root(i)] = root(j)
    joined: dict[int, list[int]] = {}
    for i in range(len(cands)):
        joined.setdefault(root(i), []).append(i)
    out, out_masks = [], []
    for parts in joined.values():
        mask = masks[parts[0]].copy()
        for i in parts[1:]:
            mask |= masks[i]
        main = max(parts, key=lambda i: cands[i].blob.area)
        if len(parts) == 1 and not grown[main]:
            out.append(cands[main])
        else:
            out.append(FloorCandidate(_blob_of(mask), cands[main].cue))
        out_masks.append(mask)
    return out, out_masks


def _blob_of(mask: np.ndarray) -> Blob:
    """One blob for all the set pixels of ``mask``, connected or not: their count, centroid
    and box, and the convex hull of them as the outline (which spans the gap between the
    parts of a joined thing)."""
    m = cv2.moments(mask, binaryImage=True)
    points = cv2.findNonZero(mask)
    hull = cv2.convexHull(points).reshape(-1, 2).astype(np.int32)
    return Blob(float(m["m00"]), m["m10"] / m["m00"], m["m01"] / m["m00"], _box_of(mask),
                hull)
