"""Scoring detections in labelled images (boxes drawn by a person) with the centroid rule.

A label is *found* when the centroid of at least one detection lies inside the label's box
grown to ``grow`` (1.4) times its width and height about its centre. A detection that finds
no label is a *false detection*. Recall is found labels over all labels, precision is
detections that found a label over all detections; false detections per image is their count
over the number of images. A detection inside two grown boxes finds both.

:func:`score_boxes` is the stricter, VOC-style rule of object-detection benchmarks: each
label is matched to at most one detection box and each box to at most one label, the pairs
taken in order of their overlap (intersection over union, not of detection confidence), and
a match needs at least ``min_iou`` (0.5). It tells
whether the detected box covers the thing, and it counts a thing found as two boxes once.

Example:
    >>> truth = [LabelBox(100, 100, 20, 40)]             # centre (100, 100), 20 x 40 px
    >>> score_image(truth, [(113.0, 100.0), (300.0, 50.0)]).found   # 113 < 100 + 1.4*20/2
    [True]
    >>> s = score_image(truth, [(113.0, 100.0), (300.0, 50.0)])
    >>> s.hits, s.false_detections
    ([True, False], 1)
    >>> m = summarise([s, score_image(truth, [])])
    >>> m.recall, m.precision, m.false_per_image
    (0.5, 0.5, 0.5)
    >>> both = score_boxes(truth, [(90, 80, 20, 20), (90, 100, 20, 20)])   # two halves
    >>> both.found, both.hits                      # each half overlaps 0.5: one match
    ([True], [True, False])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from floorsight.errors import InvalidParameterError

GROW = 1.4


@dataclass(frozen=True)
class LabelBox:
    """A labelled box in pixels: centre ``(cx, cy)``, width ``w``, height ``h``, class id."""

    cx: float
    cy: float
    w: float
    h: float
    cls: int = 0

    @property
    def xywh(self) -> tuple[float, float, float, float]:
        """``(x, y, w, h)`` with ``(x, y)`` the top-left corner."""
        return self.cx - self.w / 2, self.cy - self.h / 2, self.w, self.h

    def contains(self, x: float, y: float, grow: float = GROW) -> bool:
        """Whether ``(x, y)`` lies inside the box grown ``grow`` times about its centre.

        Args:
            x: column of the point (pixels).
            y: row of the point (pixels).
            grow: how many times the box's width and height are grown about its centre.

        Returns:
            True when the point lies inside (edges included).

        Example:
            >>> box = LabelBox(10, 10, 10, 10)          # grown: 3 .. 17
            >>> box.contains(16.9, 10), box.contains(17.1, 10)
            (True, False)
        """
        return abs(x - self.cx) <= grow * self.w / 2 and abs(y - self.cy) <= grow * self.h / 2


@dataclass(frozen=True)
class ImageScore:
    """One image: which labels were found, which detections hit a label."""

    found: list[bool]
    hits: list[bool]

    @property
    def false_detections(self) -> int:
        """Detections that found no label."""
        return sum(not h for h in self.hits)


@dataclass(frozen=True)
class LabelledMetrics:
    """Totals over a set of images."""

    images: int
    labels: int
    found: int
    detections: int
    false_detections: int

    @property
    def recall(self) -> float | None:
        """Found labels / labels; None ("n/a") for no labels: nothing to find is not all
        found."""
        return self.found / self.labels if self.labels else None

    @property
    def precision(self) -> float:
        """Detections that found a label / detections (1.0 for no detections)."""
        return (self.detections - self.false_detections) / self.detections \
            if self.detections else 1.0

    @property
    def false_per_image(self) -> float:
        """False detections per image."""
        return self.false_detections / self.images if self.images else 0.0

    def to_dict(self) -> dict[str, float | int | None]:
        """JSON-friendly numbers, including recall, precision and false detections/image."""
        return {"images": self.images, "labels": self.labels, "found": self.found,
                "detections": self.detections, "false_detections": self.false_detections,
                "recall": self.recall, "precision": self.precision,
                "false_per_image": self.false_per_image}


def score_image(labels: Sequence[LabelBox], centroids: Sequence[tuple[float, float]],
                grow: float = GROW) -> ImageScore:
    """Score one image's detection centroids against its labels (see the module doc).

    Args:
        labels: the image's labelled boxes (pixels).
        centroids: the detections' centroids (column, row) in pixels.
        grow: the labels' boxes are grown this many times about their centres.

    Returns:
        Which labels were found and which detections found a label.

    Raises:
        InvalidParameterError: ``grow`` not a positive finite number.
    """
    if not grow > 0 or grow == float("inf"):
        raise InvalidParameterError(f"grow {grow!r}: must be a positive number")
    inside = [[lab.contains(x, y, grow) for lab in labels] for x, y in centroids]
    found = [any(row[j] for row in inside) for j in range(len(labels))]
    hits = [any(row) for row in inside]
    return ImageScore(found, hits)


def summarise(scores: Sequence[ImageScore]) -> LabelledMetrics:
    """Totals of per-image scores."""
    return LabelledMetrics(
        images=len(scores),
        labels=sum(len(s.found) for s in scores),
        found=sum(sum(s.found) for s in scores),
        detections=sum(len(s.hits) for s in scores),
        false_detections=sum(s.false_detections for s in scores),
    )


def box_iou(a: Sequence[float], b: Sequence[float]) -> float:
    """Intersection over union of two ``(x, y, w, h)`` boxes (0 for boxes without area).

    Example:
        >>> box_iou((0, 0, 10, 10), (5, 0, 10, 10))
        0.3333333333333333
    """
    ix = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
    iy = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
    inter = max(0.0, ix) * max(0.0, iy)
    union = a[2] * a[3] + b[2] * b[3] - inter
    return float(inter / union) if union > 0 else 0.0


def score_boxes(labels: Sequence[LabelBox], boxes: Sequence[Sequence[float]],
                min_iou: float = 0.5) -> ImageScore:
    """Score one image's detection boxes against its labels, one to one by overlap (see
    the module doc).

    Args:
        labels: the image's labelled boxes (pixels).
        boxes: the detections' ``(x, y, w, h)`` boxes in pixels.
        min_iou: the least intersection over union of a match.

    Returns:
        Which labels were matched and which boxes matched a label.

    Raises:
        InvalidParameterError: ``min_iou`` not in (0, 1].
    """
    if not 0 < min_iou <= 1:
        raise InvalidParameterError(f"min_iou {min_iou!r}: must be in (0, 1]")
    pairs = sorted(((box_iou(lab.xywh, b), j, i) for j, lab in enumerate(labels)
                    for i, b in enumerate(boxes)), key=lambda t: (-t[0], t[1], t[2]))
    found = [False] * len(labels)
    hits = [False] * len(boxes)
    for overlap, j, i in pairs:
        if overlap < min_iou:
            break
        if not found[j] and not hits[i]:
            found[j] = hits[i] = True
    return ImageScore(found, hits)
