"""Annotated copies of images: centroids, boxes, contours, labels.

Example:
    >>> import numpy as np
    >>> from floorsight.vision.blobs import largest_blob
    >>> m = np.zeros((20, 20), np.uint8); m[5:10, 5:10] = 255
    >>> out = draw_blob(np.zeros((20, 20, 3), np.uint8), largest_blob(m))
    >>> out.shape
    (20, 20, 3)
"""

from __future__ import annotations

import cv2
import numpy as np

from floorsight.vision.blobs import Blob

GREEN = (0, 255, 0)
RED = (0, 0, 255)
WHITE = (255, 255, 255)


def as_colour(image: np.ndarray) -> np.ndarray:
    """A BGR copy of ``image`` (grey is expanded to 3 channels)."""
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    return image.copy()


def _scale(image: np.ndarray) -> int:
    return max(1, round(max(image.shape[:2]) / 400))


def draw_blob(
    image: np.ndarray, blob: Blob | None, label: str | None = None, colour: tuple = GREEN
) -> np.ndarray:
    """A copy of ``image`` with the blob's contour, box and centroid (a filled circle)."""
    out = as_colour(image)
    if blob is None:
        return out
    s = _scale(out)
    cv2.drawContours(out, [blob.contour.reshape(-1, 1, 2)], -1, colour, s)
    x, y, w, h = blob.bbox
    cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), WHITE, s)
    centre = (round(blob.cx), round(blob.cy))
    cv2.circle(out, centre, 3 * s + 2, RED, -1)
    text = label if label is not None else f"({blob.cx:.0f}, {blob.cy:.0f}) A={blob.area:.0f}"
    cv2.putText(
        out, text, (x, max(12 * s, y - 4 * s)), cv2.FONT_HERSHEY_SIMPLEX, 0.4 * s, colour, s
    )
    return out


def draw_crop_box(image: np.ndarray, x: int, y: int, w: int, h: int) -> np.ndarray:
    """A copy of ``image`` with a rectangle marking a crop."""
    out = as_colour(image)
    cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), (255, 255, 0), _scale(out))
    return out
