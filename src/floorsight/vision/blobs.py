"""Colour blobs from masks: area (m00), centroid from image moments, box and contour.

Coordinates are image pixels: ``cx`` is the column (the course's ``cy``), ``cy`` is the row
(the course's ``cz``).

Example:
    >>> import numpy as np, cv2
    >>> m = np.zeros((50, 80), np.uint8); _ = cv2.circle(m, (30, 20), 6, 255, -1)
    >>> b = largest_blob(m)
    >>> round(b.cx), round(b.cy)
    (30, 20)
    >>> mask_centroid(np.zeros((5, 5), np.uint8)) is None     # no blob, not a division by 0
    True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from floorsight.vision.crop import CropBox
from floorsight.vision.validate import as_mask_u8


@dataclass(frozen=True)
class Blob:
    """One connected region of a mask.

    Attributes:
        area: m00 of the region's contour fill, in pixels.
        cx, cy: centroid (m10/m00, m01/m00) in pixels.
        bbox: ``(x, y, w, h)``.
        contour: N x 2 int32 outline points.
    """

    area: float
    cx: float
    cy: float
    bbox: tuple[int, int, int, int]
    contour: np.ndarray = field(repr=False, compare=False)

    def shifted(self, box: CropBox) -> Blob:
        """The same blob in full-image pixels, for a blob found inside ``box``."""
        x, y, w, h = self.bbox
        return Blob(
            self.area,
            self.cx + box.x,
            self.cy + box.y,
            (x + box.x, y + box.y, w, h),
            self.contour + np.array([box.x, box.y], np.int32),
        )

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly summary (without the contour)."""
        return {
            "area": self.area,
            "centroid": [self.cx, self.cy],
            "bbox": list(self.bbox),
        }


def mask_centroid(mask: np.ndarray) -> tuple[float, float, float] | None:
    """``(m00, cx, cy)`` of the whole mask from its moments, or ``None`` for an empty mask.

    m00 counts set pixels (a 0/255 mask is treated as binary).
    """
    m = cv2.moments(as_mask_u8(mask), binaryImage=True)
    if m["m00"] <= 0:
        return None
    return m["m00"], m["m10"] / m["m00"], m["m01"] / m["m00"]


def find_blobs(mask: np.ndarray, min_area: float = 0.0) -> list[Blob]:
    """The connected blobs of ``mask``, largest first, each at least ``min_area`` pixels.

    Area and centroid come from the pixel moments of each connected component (holes are not
    counted), so a filled disc of radius r has area ~ pi r^2 and its true centre as centroid.
    """
    m8 = as_mask_u8(mask)
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(
        (m8 > 0).astype(np.uint8), connectivity=8
    )
    blobs = []
    for i in range(1, count):
        area = float(stats[i, cv2.CC_STAT_AREA])
        if area < min_area:
            continue
        x, y, w, h = (int(stats[i, k]) for k in (0, 1, 2, 3))
        sub = (labels[y : y + h, x : x + w] == i).astype(np.uint8)
        contours, _ = cv2.findContours(sub, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        outline = max(contours, key=len).reshape(-1, 2) + np.array([x, y], np.int32)
        cx, cy = centroids[i]
        blobs.append(Blob(area, float(cx), float(cy), (x, y, w, h), outline.astype(np.int32)))
    blobs.sort(key=lambda b: b.area, reverse=True)
    return blobs


def largest_blob(mask: np.ndarray, min_area: float = 0.0) -> Blob | None:
    """The largest blob of ``mask`` with at least ``min_area`` pixels, or ``None``."""
    blobs = find_blobs(mask, min_area)
    return blobs[0] if blobs else None
