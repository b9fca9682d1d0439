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

from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np

from floorsight.vision.blobs import Blob
from floorsight.vision.colour_filter import ColourFilterResult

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
    """A copy of ``image`` with the blob's contour, box and centroid (a filled circle).

    Line widths grow with the image size (one pixel per 400 of its longer side).

    Args:
        image: BGR uint8 or grey image (grey is drawn on as BGR).
        blob: the blob, in ``image`` pixels; None returns the plain copy.
        label: text above the box; None writes the centroid and area.
        colour: BGR colour of the contour and text.

    Returns:
        H x W x 3 BGR uint8 copy with the drawing.
    """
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
    """A copy of ``image`` with a rectangle (cyan) marking a crop.

    Args:
        image: BGR uint8 or grey image (grey is drawn on as BGR).
        x: column of the crop's left edge, in pixels.
        y: row of the crop's top edge, in pixels.
        w: crop width, in pixels.
        h: crop height, in pixels.

    Returns:
        H x W x 3 BGR uint8 copy with the rectangle.
    """
    out = as_colour(image)
    cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), (255, 255, 0), _scale(out))
    return out


def depth_colormap(depth: np.ndarray, max_m: float | None = None) -> np.ndarray:
    """A viewable BGR picture of a depth image (near = warm, far = cool, invalid = black).

    Example:
        >>> depth_colormap(np.array([[0.5, np.nan], [1.0, 2.0]], np.float32)).shape
        (2, 2, 3)
    """
    valid = np.isfinite(depth)
    top = max_m if max_m is not None else (float(np.max(depth[valid])) if valid.any() else 1.0)
    scaled = np.zeros(depth.shape, np.uint8)
    scaled[valid] = np.clip(255 - depth[valid] / max(top, 1e-6) * 255, 0, 255).astype(np.uint8)
    out = cv2.applyColorMap(scaled, cv2.COLORMAP_TURBO)
    out[~valid] = 0
    return out


def ids_colormap(ids: np.ndarray) -> np.ndarray:
    """A BGR picture of an object-id image: each id its own colour, 0 black.

    Example:
        >>> ids_colormap(np.array([[0, 1], [2, 1]], np.int32))[0, 0].tolist()
        [0, 0, 0]
    """
    rng = np.random.default_rng(7)
    palette = rng.integers(60, 256, (int(ids.max()) + 1, 3), dtype=np.uint8)
    palette[0] = 0
    return palette[ids]


def scored_label(text: str, score: float | None) -> str:
    """A detection's label with its score, as drawn on images and in Foxglove.

    Example:
        >>> scored_label("can", 0.834), scored_label("can", None)
        ('can 0.83', 'can')
    """
    return text if score is None else f"{text} {score:.2f}"


def detection_labels(detections: Sequence[Any]) -> list[str]:
    """``kind score`` for each detection (anything with ``kind`` and ``score``)."""
    return [scored_label(d.kind, d.score) for d in detections]


def draw_scored(image: np.ndarray, detections: Sequence[Any]) -> np.ndarray:
    """A copy of ``image`` with each detection's box and ``kind score`` label (anything
    with ``bbox``, ``kind`` and ``score``), as every annotated frame shows them.

    Args:
        image: BGR uint8 or grey image.
        detections: the detections (e.g. a frame result's).

    Returns:
        H x W x 3 BGR uint8 copy with the drawing.
    """
    return draw_detections(image, [d.bbox for d in detections], detection_labels(detections))


def draw_detections(image: np.ndarray, boxes: list[tuple[int, int, int, int]],
                    labels: list[str], colour: tuple = GREEN) -> np.ndarray:
    """A copy of ``image`` with labelled boxes (x, y, w, h).

    Args:
        image: BGR uint8 or grey image (grey is drawn on as BGR).
        boxes: (x, y, width, height) boxes in pixels.
        labels: one text per box (same length as ``boxes``).
        colour: BGR colour of the boxes and labels.

    Returns:
        H x W x 3 BGR uint8 copy with the drawing.
    """
    out = as_colour(image)
    s = _scale(out)
    for (x, y, w, h), text in zip(boxes, labels, strict=True):
        cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), colour, s)
        cv2.putText(out, text, (x, max(10, y - 3)), cv2.FONT_HERSHEY_SIMPLEX, 0.35 * s,
                    colour, s)
    return out


def colour_filter_steps(result: ColourFilterResult) -> dict[str, np.ndarray]:
    """The step images of :func:`~floorsight.vision.colour_filter.colour_filter` under the
    course's names (``step2_cropping`` is the crop itself, as the course saves it), plus
    ``crop_box`` (where the crop lies in the full image) and ``step5_centroid`` (the blob and
    its centroid on the full image).

    Example:
        >>> from floorsight.samples import pillars_scene
        >>> from floorsight.vision.color import preset
        >>> from floorsight.vision.colour_filter import colour_filter
        >>> list(colour_filter_steps(colour_filter(pillars_scene(160, 120), preset("blue"))))[:2]
        ['step1_original', 'step2_cropping']
    """
    c = result.crop
    return {
        "step1_original": result.original,
        "step2_cropping": result.cropped,
        "step3_image_mask": result.mask,
        "step4_filtered_image": result.filtered,
        "step5_centroid": draw_blob(result.original, result.blob_full),
        "crop_box": draw_crop_box(result.original, c.x, c.y, c.width, c.height),
    }
