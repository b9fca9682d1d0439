"""A contact sheet of a labelled evaluation: every image as a thumbnail with its boxes.

Found labels (hits) are green, missed labels red, false detections orange; each thumbnail
has its name and counts, and the sheet ends with a legend, so that a user sees at a glance
where a pipeline fails.

Example:
    >>> import numpy as np
    >>> tile = SheetImage("a.png", np.zeros((60, 80, 3), np.uint8),
    ...                   labels=[(10, 10, 20, 20)], found=[False],
    ...                   detections=[(50, 30, 8, 8)], hits=[False])
    >>> contact_sheet([tile], thumb_width=160).shape[1]
    160
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

HIT = (60, 200, 60)          # BGR: found label / detection that found one
MISS = (40, 40, 230)         # missed label
FALSE = (0, 150, 255)        # false detection
_FONT = cv2.FONT_HERSHEY_SIMPLEX


@dataclass(frozen=True)
class SheetImage:
    """One image of the sheet: boxes are ``(x, y, w, h)`` in the image's pixels."""

    name: str
    bgr: np.ndarray
    labels: Sequence[tuple[float, float, float, float]]
    found: Sequence[bool]
    detections: Sequence[tuple[float, float, float, float]]
    hits: Sequence[bool]
    scores: Sequence[float | None] | None = None


def _box(img: np.ndarray, box: tuple[float, float, float, float], s: float,
         colour: tuple[int, int, int], thick: int, dashed: bool = False) -> None:
    x, y, w, h = (v * s for v in box)
    p0, p1 = (round(x), round(y)), (round(x + w), round(y + h))
    if not dashed:
        cv2.rectangle(img, p0, p1, colour, thick)
        return
    for (a, b) in (((p0[0], p0[1]), (p1[0], p0[1])), ((p1[0], p0[1]), (p1[0], p1[1])),
                   ((p1[0], p1[1]), (p0[0], p1[1])), ((p0[0], p1[1]), (p0[0], p0[1]))):
        n = max(1, round(np.hypot(b[0] - a[0], b[1] - a[1]) / 6))
        for i in range(0, n, 2):
            q0 = (round(a[0] + (b[0] - a[0]) * i / n), round(a[1] + (b[1] - a[1]) * i / n))
            q1 = (round(a[0] + (b[0] - a[0]) * (i + 1) / n),
                  round(a[1] + (b[1] - a[1]) * (i + 1) / n))
            cv2.line(img, q0, q1, colour, thick)


def thumbnail(item: SheetImage, width: int) -> np.ndarray:
    """One image scaled to ``width`` with its labels (solid: green found, red missed) and
    detections (dashed: green hit, orange false), each with its score when known."""
    h, w = item.bgr.shape[:2]
    s = width / w
    img = item.bgr if item.bgr.ndim == 3 else cv2.cvtColor(item.bgr, cv2.COLOR_GRAY2BGR)
    out = cv2.resize(img, (width, max(1, round(h * s))), interpolation=cv2.INTER_AREA)
    for box, ok in zip(item.labels, item.found, strict=True):
        _box(out, box, s, HIT if ok else MISS, 2)
    for box, ok in zip(item.detections, item.hits, strict=True):
        _box(out, box, s, HIT if ok else FALSE, 2, dashed=True)
    for box, score in zip(item.detections, item.scores or [], strict=False):
        if score is None:
            continue
        x, y = round(box[0] * s), max(26, round(box[1] * s) - 3)
        cv2.putText(out, f"{score:.2f}", (x, y), _FONT, 0.38, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(out, f"{score:.2f}", (x, y), _FONT, 0.38, (255, 255, 255), 1, cv2.LINE_AA)
    n_false = sum(not x for x in item.hits)
    text = f"{item.name}  found {sum(item.found)}/{len(item.found)}  false {n_false}"
    cv2.rectangle(out, (0, 0), (width, 16), (0, 0, 0), -1)
    cv2.putText(out, text, (3, 12), _FONT, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def _legend(width: int, title: str) -> np.ndarray:
    out = np.full((26, width, 3), 255, np.uint8)
    x = 6
    items = [("label found", HIT, False), ("label missed", MISS, False),
             ("detection found a label", HIT, True), ("false detection", FALSE, True)]
    for text, colour, dashed in items:
        _box(out, (x, 6, 22, 14), 1.0, colour, 2, dashed)
        cv2.putText(out, text, (x + 28, 18), _FONT, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
        x += 36 + cv2.getTextSize(text, _FONT, 0.42, 1)[0][0]
    if title:
        cv2.putText(out, title, (x + 10, 18), _FONT, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    return out


def contact_sheet(items: Sequence[SheetImage], thumb_width: int = 256, columns: int = 6,
                  title: str = "") -> np.ndarray:
    """All items as thumbnails in rows of ``columns``, with a legend at the bottom.

    Args:
        items: the images with their labels, hits and false detections.
        thumb_width: each thumbnail's width (pixels).
        columns: thumbnails per row.
        title: the legend's title.

    Returns:
        The sheet, a BGR image.
    """
    if not items:
        return _legend(max(thumb_width, 640), title or "no images")
    thumbs = [thumbnail(it, thumb_width) for it in items]
    cols = max(1, min(columns, len(thumbs)))
    th = max(t.shape[0] for t in thumbs)
    rows = []
    for i in range(0, len(thumbs), cols):
        row = np.full((th, cols * thumb_width, 3), 255, np.uint8)
        for j, t in enumerate(thumbs[i : i + cols]):
            row[: t.shape[0], j * thumb_width : (j + 1) * thumb_width] = t
        rows.append(row)
    sheet = np.vstack(rows)
    legend = _legend(sheet.shape[1], title)
    if legend.shape[1] != sheet.shape[1]:
        legend = cv2.resize(legend, (sheet.shape[1], legend.shape[0]))
    return np.vstack([sheet, legend])
